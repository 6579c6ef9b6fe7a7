// The reply topic of a cell and its readers and writers with the protocol's
// reply QoS, as the tests that stand in for a server, a legacy client or a
// router make them. Each returns the entity, <= 0 on failure: the caller
// asserts (the tests differ in ASSERT or EXPECT).
#ifndef CTAB_TESTS_DDS_REPLY_ENDPOINTS_H_
#define CTAB_TESTS_DDS_REPLY_ENDPOINTS_H_

#include <dds/dds.h>

#include <string>

#include "ctab_dds.h"
#include "runtime/dds/dds_env.h"

namespace ctab::dds::testing {

inline dds_entity_t ReplyTopic(dds_entity_t participant, const std::string& cell) {
  return dds_create_topic(participant, &ctab_dds_Reply_desc, ReplyTopicName(cell).c_str(), nullptr,
                          nullptr);
}

// parent: a participant, or a publisher (subscriber) with its own partition.
inline dds_entity_t ReplyWriter(dds_entity_t parent, dds_entity_t topic) {
  dds_qos_t* q = ReplyQos();
  const dds_entity_t w = dds_create_writer(parent, topic, q, nullptr);
  dds_delete_qos(q);
  return w;
}
inline dds_entity_t ReplyReader(dds_entity_t parent, dds_entity_t topic) {
  dds_qos_t* q = ReplyQos();
  const dds_entity_t r = dds_create_reader(parent, topic, q, nullptr);
  dds_delete_qos(q);
  return r;
}

}  // namespace ctab::dds::testing

#endif  // CTAB_TESTS_DDS_REPLY_ENDPOINTS_H_
