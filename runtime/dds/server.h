// ctab serve: the query service of one cell over DDS, with live table
// versions.
//
// Threads (both waitset-driven, started by Start, joined by Stop):
//   query thread: takes queries from the cell's query topic into a
//     preallocated sample array, answers each from the live table (see
//     live_table.h) and writes one reply keyed by the client's id. Our code
//     allocates nothing per query (Cyclone allocates its serialized sample
//     per write internally; with loans and SHM off there is no way around
//     that in 0.10).
//   version thread: takes table versions for the cell, checks them fully
//     (version_check.h), swaps accepted ones in, caches them, and publishes
//     the server status on every change and once a second (counters).
// A table version being verified (up to ~100 ms for 64 MiB) therefore
// never delays a query.
//
// Routed replies (reply_router.h): a client of this version receives only
// its own replies, over a writer of its own; other clients get every reply
// of the cell from the default-partition writer, as before.
//
// Per-client limits (query_admission.h): a query over its participant's
// rate is refused without a reply (counted on the status topic); the
// reply instances of clients unheard for a while, or beyond a bound, are
// unregistered. A flood of queries or client ids cannot grow the server's
// memory without bound or take another participant's share.
//
// Durable versions: with cache_dir, a version is stored (table_cache.h)
// before it goes live, so a server killed at any moment restarts with the
// version it last served. A version that cannot be stored (read-only or
// full directory) still goes live, and the status topic says it is live
// but not stored and why (cache_health.h); so do a cache that is not
// writable at start and entries skipped at start (damaged, refused), so a
// restart never serves an older version without saying so. Temporary
// files of stores cut short by a crash are removed at start.
//
// Startup table: the newest usable cache entry under cache_dir if any, else
// the file given with table_path (as version 0), else none (queries get
// kStatusNoTable until a version arrives). A table file given explicitly
// must be for the server's cell.
//
// Model pinning: a server serves one cell model (version_check.h
// CellModel), the one of expect_config or else of the first table it
// loads. A version, a cache entry or a --table file of another model (or
// of more robots than a query carries, or larger than
// limits.max_table_bytes) is refused with the reason; the live table keeps
// serving.
//
// Signed versions: with trust_path (--trust), only versions signed by one of
// its keys are accepted (version_check.h); a signed version may change the
// model only when signed as a model change, and may jump beyond
// max_version_jump. Cache entries need their stored signature and the
// --table file its TABLE.sig (signed_tables.h).
//
// Thread safety: Start/Stop from one thread; accessors from any thread.
#ifndef CTAB_RUNTIME_DDS_SERVER_H_
#define CTAB_RUNTIME_DDS_SERVER_H_

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "common/status.h"
#include "common/trust/trusted_keys.h"
#include "runtime/dds/cache_health.h"
#include "runtime/dds/client_limits.h"
#include "runtime/dds/dds_env.h"
#include "runtime/dds/heap_trim.h"
#include "runtime/dds/live_table.h"
#include "runtime/dds/qos_events.h"
#include "runtime/dds/query_admission.h"
#include "runtime/dds/reply_router.h"
#include "runtime/dds/table_cache.h"
#include "runtime/dds/version_check.h"

namespace ctab::dds {

struct ServerOptions {
  std::string cell;
  std::string table_path;  // optional
  std::string cache_dir;   // optional
  // optional: the cell model to serve (ParseExpectedModel: a config hash or
  // a table file); empty: the model of the first table the server loads.
  std::string expect_config;
  VersionLimits limits;    // --max-table-bytes, --max-version-jump
  // --trust FILE|DIR: the public keys (.pub) a version must be signed by;
  // empty: signatures are not checked (a warning at start).
  std::string trust_path;
  // Per-client limits (client_limits.h): --max-clients, --client-idle-ms,
  // --max-query-rate.
  ClientLimitOptions client_limits;
  // Routed replies: --max-routed-clients (0: every reply broadcast),
  // --routed-overlap-ms.
  ReplyRouterOptions routing;
  DdsOptions dds;
  bool log = true;         // one line per event on stderr
  // Busy-poll (busy_poll.h): after a batch of queries the query thread
  // checks for the next one this long before it sleeps (0: never).
  std::chrono::nanoseconds spin{0};
  // Freed heap memory given back to the system (heap_trim.h), by the
  // version thread at most this often and only after clients were
  // released (--heap-trim-s; 0: never).
  std::chrono::nanoseconds heap_trim_interval = std::chrono::seconds(10);
};

struct ServerCounters {
  uint64_t queries = 0;
  uint64_t query_errors = 0;  // replies with a negative status
  uint64_t versions_accepted = 0;
  uint64_t versions_rejected = 0;
  uint64_t queries_refused = 0;   // over a participant's rate: no reply
  uint64_t clients = 0;           // reply instances registered now
  uint64_t clients_released = 0;  // reply instances unregistered so far
  uint64_t reply_write_failures = 0;  // answered, but dds_write failed
  uint64_t routed_clients = 0;        // routed reply writers now
  uint64_t routed_created = 0;        // routed reply writers created so far
  uint64_t routed_switched = 0;       // clients switched to their routed writer alone
  uint64_t routed_create_failures = 0;
  int64_t routed_longest_create_ns = 0;  // ReplyRouter::longest_create_ns
  uint64_t heap_trims = 0;               // HeapTrim::trims
  int64_t heap_trim_longest_ns = 0;      // HeapTrim::longest_ns
};

class Server {
 public:
  static Result<std::unique_ptr<Server>> Start(const ServerOptions& options);
  ~Server();  // Stop()
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  void Stop();

  uint64_t server_id() const { return server_id_; }
  const std::string& cell() const { return options_.cell; }
  // Live table version and hash; has_table false before the first table.
  bool has_table() const;
  uint64_t live_version() const;
  uint64_t live_hash() const;
  ServerCounters counters() const;
  std::string last_rejection() const;
  CacheHealth::Snapshot cache_health() const { return cache_health_.Get(); }
  const LiveTable& live() const { return live_; }

 private:
  explicit Server(const ServerOptions& options);
  Status Init();
  void QueryLoop();
  void VersionLoop();
  void HandleVersion(const void* sample);
  // Pins the model of t if only a hash (or nothing) is pinned yet.
  void PinModelOf(const LoadedTable& t, const std::string& source);
  void Reject(uint64_t version, const std::string& reason);
  // Opens the cache: stale temporary files, writability, the newest usable
  // entry (made live). Failures go to cache_health_, never stop the start.
  void OpenCache(uint64_t now_ms);
  void CacheFailure(const std::string& what);
  void PublishStatus();
  void Log(const std::string& line) const;

  ServerOptions options_;
  uint64_t server_id_;
  LiveTable live_;
  std::unique_ptr<TableCache> cache_;
  std::unique_ptr<trust::TrustedKeys> trust_;  // --trust; nullptr without
  CacheHealth cache_health_;
  // The model served (version thread, or Init before it starts); unset
  // until expect_config or the first table gives one.
  bool has_model_ = false;
  CellModel model_;
  char cell_key_[64] = {};  // the version topic filter's argument

  // Listeners of the endpoints below; destroyed after the participant
  // (~Server deletes it in its body).
  std::unique_ptr<QosEventLog> qos_log_;
  dds_entity_t participant_ = 0;
  dds_entity_t query_reader_ = 0, reply_writer_ = 0;
  dds_entity_t version_reader_ = 0, status_writer_ = 0;
  dds_entity_t query_ws_ = 0, version_ws_ = 0;
  std::unique_ptr<ReplyRouter> router_;        // query thread; counters any
  std::unique_ptr<QueryAdmission> admission_;  // query thread; counters any
  dds_entity_t stop_guard_ = 0, stop_guard2_ = 0;
  std::thread query_thread_, version_thread_;
  std::atomic<bool> stop_{false};
  HeapTrim heap_trim_;  // version thread; counters any

  std::atomic<uint64_t> queries_{0}, query_errors_{0}, reply_write_failures_{0};
  std::atomic<uint64_t> accepted_{0}, rejected_{0};
  // Mirror of the live table's identity for accessors on other threads.
  std::atomic<bool> has_table_{false};
  std::atomic<uint64_t> live_version_{0}, live_hash_{0};
  mutable std::mutex rejection_mu_;
  std::string last_rejection_;
  uint64_t rejected_version_ = 0;
};

// `ctab serve` / ctab-serve: parses the command line, runs a Server until
// SIGINT or SIGTERM. argv[0] is the command name. Returns the exit code.
int RunServeCommand(int argc, char** argv);

}  // namespace ctab::dds

#endif  // CTAB_RUNTIME_DDS_SERVER_H_
