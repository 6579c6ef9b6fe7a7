// Reads the ServerStatus topic like a monitoring tool (tests only).
#ifndef CTAB_TESTS_DDS_STATUS_WATCHER_H_
#define CTAB_TESTS_DDS_STATUS_WATCHER_H_

#include <chrono>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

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

  // Every valid sample seen so far, in the reader's order (reads, keeps the
  // samples): KEEP_LAST 1 per (cell, server_id), so the newest of each server.
  std::vector<ctab_dds_ServerStatus> Samples() {
    void* ptrs[16] = {nullptr};
    dds_sample_info_t infos[16];
    const dds_return_t n = dds_read(reader_, ptrs, infos, 16, 16);
    std::vector<ctab_dds_ServerStatus> out;
    for (int i = 0; i < n; ++i) {
      if (infos[i].valid_data) out.push_back(*static_cast<const ctab_dds_ServerStatus*>(ptrs[i]));
    }
    if (n > 0) dds_return_loan(reader_, ptrs, n);
    return out;
  }

  // The newest status of server_id seen so far.
  bool Latest(uint64_t server_id, ctab_dds_ServerStatus* out) {
    bool found = false;
    for (const ctab_dds_ServerStatus& s : Samples()) {
      if (s.server_id == server_id) {
        *out = s;
        found = true;
      }
    }
    return found;
  }

  // The newest status (by update_time_ns) of any server of `cell` seen so far.
  bool LatestOfCell(const std::string& cell, ctab_dds_ServerStatus* out) {
    bool found = false;
    for (const ctab_dds_ServerStatus& s : Samples()) {
      if (cell == s.cell && (!found || s.update_time_ns > out->update_time_ns)) {
        *out = s;
        found = true;
      }
    }
    return found;
  }

  // Waits up to `timeout` for a status updated after `after_ns` (realtime),
  // polling every 50 ms.
  bool WaitNewer(ctab_dds_ServerStatus* out, int64_t after_ns, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    do {
      bool found = false;
      for (const ctab_dds_ServerStatus& s : Samples()) {
        if (s.update_time_ns > after_ns) {
          *out = s;
          found = true;
        }
      }
      if (found) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    } while (std::chrono::steady_clock::now() < end);
    return false;
  }

 private:
  dds_entity_t pp_ = 0, reader_ = 0;
};

}  // namespace ctab::dds::testing

#endif  // CTAB_TESTS_DDS_STATUS_WATCHER_H_
