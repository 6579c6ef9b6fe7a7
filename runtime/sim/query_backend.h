// How the simulated cell asks its collision questions: in process through
// the C API (--local) or over DDS through the ctab Client. Both answer a
// batch of motion queries (ctab_query_motion semantics: conservative over
// the straight-line step from `from` to `to`); the DDS backend pipelines
// the batch (sends all, then collects), so a batch costs about one round
// trip. Every query's latency is recorded. Over DDS the queries of one
// control cycle share the cycle's budget: a query unanswered when the
// budget is spent answers CTAB_DDS_UNKNOWN (the robots hold), so a slow or
// dead server never stretches a cycle beyond its budget; a lost service
// answers unknown at once (runtime/dds/client.h).
#ifndef CTAB_RUNTIME_SIM_QUERY_BACKEND_H_
#define CTAB_RUNTIME_SIM_QUERY_BACKEND_H_

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/model/cell.h"
#include "common/status.h"
#include "runtime/dds/realtime.h"
#include "runtime/dds/reply_ledger.h"

namespace ctab::sim {

struct MotionQuery {
  const double* from = nullptr;  // 3 * robots, base frames
  const double* to = nullptr;
  int status = 0;                // out: CTAB_FREE, CTAB_COLLISION, CTAB_DDS_UNKNOWN, negative error
  uint64_t pairs = 0;            // out
  // out, over DDS: the table version and content hash that answered (0 in
  // process and for unanswered queries).
  uint64_t table_version = 0;
  uint64_t table_hash = 0;
  // out, over DDS: two servers' replies differed and status is the hold
  // (dds::QueryResult::disagreed).
  bool disagreed = false;
};

class QueryBackend {
 public:
  virtual ~QueryBackend() = default;
  // Answers every query of the batch. A query that got no answer in time
  // gets CTAB_DDS_UNKNOWN; callers treat it (and every other status but
  // CTAB_FREE) as a collision: hold.
  virtual void Run(MotionQuery* queries, int n) = 0;
  // Called at the start of every control cycle: the cycle's query budget
  // starts now.
  virtual void BeginCycle() {}
  virtual std::string Describe() const = 0;
  // The safe state (DDS only; zero in process).
  virtual uint64_t deadline_misses() const { return 0; }
  virtual uint64_t lost_events() const { return 0; }
  virtual double seconds_lost() const { return 0; }
  virtual bool service_lost() const { return false; }
  // Over DDS, at the end of a run: the client's reply counts once the
  // replies still on their way have had `grace` to arrive
  // (dds::Client::Settle); nothing in process or on a DDS error.
  virtual std::optional<dds::ReplyCounts> SettleReplies(std::chrono::nanoseconds /*grace*/) {
    return std::nullopt;
  }
  // Latencies of all queries so far, nanoseconds.
  const std::vector<int64_t>& latencies_ns() const { return latencies_; }
  // Over DDS, per answered query as latencies_ns(): from send to the
  // server's receive time, and from the server's send time to the reply
  // taken (both ends read CLOCK_MONOTONIC, one clock on one host); the rest
  // of the latency is the server's. Empty in process.
  const std::vector<int64_t>& to_server_ns() const { return to_server_; }
  const std::vector<int64_t>& from_server_ns() const { return from_server_; }
  uint64_t failures() const { return failures_; }  // no answer (unknown)
  // The first query without an answer, in words (which query, what the
  // client said, how long it waited); empty while failures() is 0.
  const std::string& first_failure() const { return first_failure_; }

 protected:
  std::vector<int64_t> latencies_;
  std::vector<int64_t> to_server_, from_server_;
  uint64_t failures_ = 0;
  std::string first_failure_;
};

// A backend that wraps another (an answer audit, an exact comparison): the
// cycle start, the description and the safe state are the inner backend's,
// so a wrapper never hides that the service is lost. Latencies and failures
// are counted by the inner backend; read them there.
class WrappingBackend : public QueryBackend {
 public:
  explicit WrappingBackend(QueryBackend* inner) : inner_(inner) {}
  void BeginCycle() override { inner_->BeginCycle(); }
  std::string Describe() const override { return inner_->Describe(); }
  uint64_t deadline_misses() const override { return inner_->deadline_misses(); }
  uint64_t lost_events() const override { return inner_->lost_events(); }
  double seconds_lost() const override { return inner_->seconds_lost(); }
  bool service_lost() const override { return inner_->service_lost(); }
  std::optional<dds::ReplyCounts> SettleReplies(std::chrono::nanoseconds grace) override {
    return inner_->SettleReplies(grace);
  }

 protected:
  QueryBackend* inner_;  // not owned
};

// Ok if the table at table_path was built from this config's model: its
// config hash is ConfigHash(config), and its cell name, robot names (in
// order) and grid are the config's. Else kMismatch naming what differs
// (a table of another model answers for cells the sim does not use).
Status CheckTableMatchesConfig(const std::string& table_path, const CellConfig& config);

Result<std::unique_ptr<QueryBackend>> MakeLocalBackend(const std::string& table_path,
                                                       int robots);
struct DdsBackendOptions {
  std::string cell;
  int robots = 0;
  int domain = 0;
  std::string config;  // Cyclone XML; empty: CYCLONEDDS_URI / defaults
  // All queries of one cycle are answered within this (0.5 ms of the 1 ms
  // cycle; loopback round trips take tens of us). Tests that need the
  // decisions of an in-process run pass seconds.
  std::chrono::nanoseconds cycle_budget = std::chrono::microseconds(500);
  int lost_after_misses = 3;
  // How long to wait for a server at start. Without one the backend is
  // still made, lost from the start: every query answers unknown (hold)
  // until a server answers. *found_server tells which.
  std::chrono::nanoseconds connect_timeout = std::chrono::seconds(1);
  bool log = true;  // the client's lost / back lines
  // The client's real-time mode and busy-polling (runtime/dds/client.h);
  // Describe() then says what was set.
  std::optional<dds::RealtimeOptions> realtime;
  std::chrono::nanoseconds spin{0};
};
Result<std::unique_ptr<QueryBackend>> MakeDdsBackend(const DdsBackendOptions& options,
                                                     bool* found_server = nullptr);

}  // namespace ctab::sim

#endif  // CTAB_RUNTIME_SIM_QUERY_BACKEND_H_
