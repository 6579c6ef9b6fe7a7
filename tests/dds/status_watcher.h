// Reads the ServerStatus topic like a monitoring tool (tests only).
#ifndef CTAB_TESTS_DDS_STATUS_WATCHER_H_
#define CTAB_TESTS_DDS_STATUS_WATCHER_H_

#include <cstdint>

#include "ctab_dds.h"  // generated from schemas/ctab_dds.idl
#include "runtime/dds/dds_env.h"

namespace ctab::dds::testing {

class StatusWatcher {
 public:
  explicit StatusWatcher(const DdsOptions& o) {
    pp_ = *CreateParticipant(o);
    dds_entity_t t = dds_create_topic(pp_, &ctab_dds_ServerStatus_desc, kServerStatusTopic,
                                      nullptr, nullptr);
    dds_qos_t* q = StatusQos();
    reader_ = dds_create_reader(pp_, t, q, nullptr);
    dds_delete_qos(q);
  }
  ~StatusWatcher() { dds_delete(pp_); }
  StatusWatcher(const StatusWatcher&) = delete;
  StatusWatcher& operator=(const StatusWatcher&) = delete;

  // The newest status of server_id seen so far (reads, keeps the samples).
  bool Latest(uint64_t server_id, ctab_dds_ServerStatus* out) {
    void* ptrs[16] = {nullptr};
    dds_sample_info_t infos[16];
    dds_return_t n = dds_read(reader_, ptrs, infos, 16, 16);
    bool found = false;
    for (int i = 0; i < n; ++i) {
      auto* s = static_cast<ctab_dds_ServerStatus*>(ptrs[i]);
      if (infos[i].valid_data && s->server_id == server_id) {
        *out = *s;
        found = true;
      }
    }
    if (n > 0) dds_return_loan(reader_, ptrs, n);
    return found;
  }

 private:
  dds_entity_t pp_ = 0, reader_ = 0;
};

}  // namespace ctab::dds::testing

#endif  // CTAB_TESTS_DDS_STATUS_WATCHER_H_
