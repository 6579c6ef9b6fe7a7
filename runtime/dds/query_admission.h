// The server's admission of queries (ClientLimits on DDS): which
// participant wrote a query and the writer's LIFESPAN (from the sample's
// publication handle, looked up once per writer and second), whether the
// query is admitted, and the release of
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
  // The LIFESPAN of the writer of a sample admitted last (Admit looks it
  // up): how long its client waits for the reply, in ns; INT64_MAX when
  // the writer sets none (a client of an earlier version) or is unknown.
  int64_t lifespan_ns() const { return lifespan_ns_; }
  // Releases the released clients' replies (router); sweeps idle clients
  // at most once a second.
  void AfterBatch(int64_t now_ns);

  uint64_t refused() const { return refused_.load(std::memory_order_relaxed); }
  uint64_t clients() const { return clients_.load(std::memory_order_relaxed); }
  uint64_t released() const { return released_.load(std::memory_order_relaxed); }

 private:
  struct Writer {
    uint64_t source;      // the participant, or the publication handle
    int64_t lifespan_ns;  // INT64_MAX: none
    int64_t looked_up_ns;
  };
  const Writer& WriterOf(dds_instance_handle_t publication, int64_t now_ns);

  dds_entity_t query_reader_;
  ReplyRouter* router_;
  ClientLimits limits_;
  // Publication handle -> participant and lifespan; bounded (cleared when
  // full), looked up again after a second (a client may change its
  // lifespan with its deadline).
  std::unordered_map<dds_instance_handle_t, Writer> writers_;
  int64_t lifespan_ns_ = INT64_MAX;
  int64_t last_sweep_ns_ = 0;
  std::atomic<uint64_t> refused_{0}, clients_{0}, released_{0};
};

}  // namespace ctab::dds

#endif  // CTAB_RUNTIME_DDS_QUERY_ADMISSION_H_
