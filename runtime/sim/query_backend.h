// How the simulated cell asks its collision questions: in process through
// the C API (--local) or over DDS through the ctab Client. Both answer a
// batch of motion queries (ctab_query_motion semantics: conservative over
// the straight-line step from `from` to `to`); the DDS backend pipelines
// the batch (sends all, then collects), so a batch costs about one round
// trip. Every query's latency is recorded.
#ifndef CTAB_RUNTIME_SIM_QUERY_BACKEND_H_
#define CTAB_RUNTIME_SIM_QUERY_BACKEND_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/status.h"

namespace ctab::sim {

struct MotionQuery {
  const double* from = nullptr;  // 3 * robots, base frames
  const double* to = nullptr;
  int status = 0;                // out: CTAB_FREE, CTAB_COLLISION, negative error
  uint64_t pairs = 0;            // out
};

class QueryBackend {
 public:
  virtual ~QueryBackend() = default;
  // Answers every query of the batch. A query that got no answer (DDS
  // timeout) gets a negative status; callers treat it as a collision.
  virtual void Run(MotionQuery* queries, int n) = 0;
  virtual std::string Describe() const = 0;
  // Latencies of all queries so far, nanoseconds.
  const std::vector<int64_t>& latencies_ns() const { return latencies_; }
  uint64_t failures() const { return failures_; }  // no answer at all

 protected:
  std::vector<int64_t> latencies_;
  uint64_t failures_ = 0;
};

Result<std::unique_ptr<QueryBackend>> MakeLocalBackend(const std::string& table_path,
                                                       int robots);
// reply_timeout_ms: a query unanswered after this long counts as failed
// (and as a collision for the cycle). 50 ms is far beyond any loopback
// round trip; tests on a loaded machine pass more.
Result<std::unique_ptr<QueryBackend>> MakeDdsBackend(const std::string& cell, int robots,
                                                     int domain, const std::string& config,
                                                     int reply_timeout_ms = 50);

}  // namespace ctab::sim

#endif  // CTAB_RUNTIME_SIM_QUERY_BACKEND_H_
