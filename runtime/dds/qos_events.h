// Logs the QoS mismatches DDS otherwise keeps to itself: a remote reader or
// writer on one of our topics whose QoS is incompatible with our endpoint
// (requested / offered incompatible QoS: reliability, durability, data
// representation, ...) is simply never matched, and neither side gets an
// error. A third-party client with the wrong QoS (docs/dds-protocol.md
// section 4) then sees nothing at all; the server's log names the topic
// and the policy.
//
// Deadline-missed events are not watched: no ctab endpoint sets a DEADLINE
// QoS (the client's deadlines are its own, per query).
//
// Thread safety: the listeners run on Cyclone's threads and only call the
// log function, which must be thread-safe. The QosEventLog must outlive
// every entity created with one of its listeners.
#ifndef CTAB_RUNTIME_DDS_QOS_EVENTS_H_
#define CTAB_RUNTIME_DDS_QOS_EVENTS_H_

#include <dds/dds.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace ctab::dds {

// "RELIABILITY", "DURABILITY", "DATA_REPRESENTATION", ... for a
// dds_qos_policy_id_t; "policy <n>" for an unknown id.
std::string QosPolicyName(uint32_t policy_id);

class QosEventLog {
 public:
  using LogFn = std::function<void(const std::string& line)>;
  explicit QosEventLog(LogFn log);
  ~QosEventLog();
  QosEventLog(const QosEventLog&) = delete;
  QosEventLog& operator=(const QosEventLog&) = delete;

  // A listener to pass to dds_create_reader / dds_create_writer for an
  // endpoint on `topic` (owned by this object).
  const dds_listener_t* ForReader(const std::string& topic);
  const dds_listener_t* ForWriter(const std::string& topic);

  // One endpoint's context (public for the C callbacks in qos_events.cc).
  struct Endpoint {
    QosEventLog* owner = nullptr;
    std::string topic;
    // At most one line per endpoint per second: a peer that keeps
    // rediscovering cannot flood the log; the next line carries the count.
    std::atomic<int64_t> last_log_ns{0};
  };
  void Report(Endpoint& e, bool our_reader, uint32_t total, uint32_t policy_id);

 private:
  LogFn log_;
  std::vector<std::unique_ptr<Endpoint>> endpoints_;
  std::vector<dds_listener_t*> listeners_;
};

}  // namespace ctab::dds

#endif  // CTAB_RUNTIME_DDS_QOS_EVENTS_H_
