// The server's admission of queries (ClientLimits on DDS): which
// participant wrote a query (from the sample's publication handle, looked
// up once per writer), whether the query is admitted, and the release of
// released clients' replies (ReplyRouter::Release: the routed writer, the
// broadcast instance).
//
//   QueryAdmission adm(query_reader, &router, options);
//   for each taken query: if (!adm.Admit(info, q.client_id, now)) skip it;
//   after each take:      adm.AfterBatch(now);
//   with no query for a second: adm.AfterBatch(now) (idle clients).
//
// A refused query gets no reply: the client sees a missed deadline, which
// it answers unknown (hold), never free.
//
// Thread safety: Admit and AfterBatch from the query thread only; the
// counters from any thread.
#ifndef CTAB_RUNTIME_DDS_QUERY_ADMISSION_H_
#define CTAB_RUNTIME_DDS_QUERY_ADMISSION_H_

#include <dds/dds.h>

#include <atomic>
#include <cstdint>
#include <unordered_map>

#include "runtime/dds/client_limits.h"
#include "runtime/dds/reply_router.h"

namespace ctab::dds {

class QueryAdmission {
 public:
  // router: not owned, outlives this.
  QueryAdmission(dds_entity_t query_reader, ReplyRouter* router,
                 const ClientLimitOptions& options);
  QueryAdmission(const QueryAdmission&) = delete;
  QueryAdmission& operator=(const QueryAdmission&) = delete;

  bool Admit(const dds_sample_info_t& info, uint64_t client_id, int64_t now_ns);
  // Releases the released clients' replies (router); sweeps idle clients
  // at most once a second.
  void AfterBatch(int64_t now_ns);

  uint64_t refused() const { return refused_.load(std::memory_order_relaxed); }
  uint64_t clients() const { return clients_.load(std::memory_order_relaxed); }
  uint64_t released() const { return released_.load(std::memory_order_relaxed); }

 private:
  uint64_t SourceOf(dds_instance_handle_t publication);

  dds_entity_t query_reader_;
  ReplyRouter* router_;
  ClientLimits limits_;
  // Publication handle -> participant; bounded (cleared when full).
  std::unordered_map<dds_instance_handle_t, uint64_t> sources_;
  int64_t last_sweep_ns_ = 0;
  std::atomic<uint64_t> refused_{0}, clients_{0}, released_{0};
};

}  // namespace ctab::dds

#endif  // CTAB_RUNTIME_DDS_QUERY_ADMISSION_H_
