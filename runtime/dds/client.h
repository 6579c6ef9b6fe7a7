// The controller side of the ctab query service: a Client connects to one
// cell's server over DDS and asks whether the robots' TCPs (or a step from
// current to next TCPs) collide.
//
//   auto c = ctab::dds::Client::Connect({.cell = "two_delta", .dds = {7, "dds.xml"}});
//   (*c)->WaitForService(std::chrono::seconds(5));
//   auto r = (*c)->Query(tcp, 2, nullptr);  // within options.deadline
//   if (r.ok() && r->status == CTAB_FREE) ...  // anything else: hold
//
// Correlation is ROS 2 services style: each Client has a random 64-bit id
// and numbers its queries 1, 2, 3, ...; the server copies both into the
// reply. Replies are keyed by client id; the Client's reader carries a
// filter on its own id (other clients' replies never enter its history) and
// every taken reply is checked again: a reply for another client is counted
// in misrouted() and dropped, never returned.
//
// Several servers (redundancy) all answer every query. By default the
// first reply wins, so a second server costs no latency; but a reply to
// the same query that disagrees with it (another status or pair mask) and
// is taken before the query is collected turns the answer into
// CTAB_COLLISION with the union of the pairs (hold), and counts in
// disagreements(). A disagreeing reply taken after its query was collected
// cannot change that answer; it is counted (late_disagreements()) and
// logged. With ClientOptions::all_servers the client instead waits, up to
// the deadline, for one reply from each server matched when the query was
// sent (distinct participants with a matched reply writer: a server of
// this version may answer over two writers, matched_servers.h; at most
// kMaxServers), and answers
// CTAB_DDS_UNKNOWN unless they all replied: a server that answers `free`
// faster than the others can then never decide alone, at the price of the
// slowest server's latency. Which servers may reply at all is DDS
// Security's to decide (configs/dds-secure.xml: only participants with a
// server identity and permission can write replies); without it any
// participant on the domain can.
//
// Pipelining: Send() several queries, then Collect() each by its sequence
// number, in any order; at most kMaxInFlight outstanding. A reply that
// arrives after its Collect timed out is dropped (counted in late()). A
// second copy of a reply from the same server (a server sends two for a
// while when it starts routing a client's replies, reply_router.h) is
// dropped and counted nowhere: servers are told apart by participant.
//
// Deadlines and the safe state. Every query has a deadline: the
// controller's budget for it (ClientOptions::deadline, or per call). A
// query not answered by its deadline answers CTAB_DDS_UNKNOWN: "hold",
// never free; it is not an error (the result is ok). After
// lost_after_misses missed deadlines in a row (of queries that waited), or
// when no server is matched, the
// client reports the service lost at once (service_lost(), one log line)
// and from then on answers CTAB_DDS_UNKNOWN without waiting, while it
// keeps sending the queries: the first reply to a query sent since the
// loss (even a late one) proves the service is back, the client says so
// and waits again. A reply to an earlier query proves nothing: it may
// have been on its way from a server that is gone since (a second copy,
// a resent one). So a dead server costs a controller a few deadlines,
// not one deadline per query.
//
// Errors: kInvalidArgument for bad input, kIoError for DDS failures,
// kCancelled for WaitForService's timeout. The answer itself (free,
// collision, unknown, outside, no table, ...) is QueryResult::status, as
// the C API's codes.
//
// Real-time mode (ClientOptions::realtime): Connect first puts the calling
// thread, the controller's, in real-time mode (realtime.h: SCHED_FIFO at
// the priority, memory locked, optionally pinned to a CPU), then creates
// the participant, so Cyclone's threads (receive, timed events, delivery,
// lease) inherit all three; it then checks that every thread started
// meanwhile, and every thread named like Cyclone's, runs SCHED_FIFO. It refuses (kUnsupported, naming what is
// missing: CAP_SYS_NICE / RLIMIT_RTPRIO, CAP_IPC_LOCK / RLIMIT_MEMLOCK, or
// a domain this process created earlier without real-time mode) and leaves
// the thread as it was; bad priorities or CPUs are kInvalidArgument. It
// needs the client's own participant (not ClientOptions::participant).
// configs/dds-realtime.xml schedules Cyclone's receive thread explicitly.
//
// Reply counts (reply_counts(), reply_ledger.h): queries sent, answered
// in time, answered late (the first reply came after Collect had answered
// unknown: the controller held, but the service did answer) and not
// answered. At the end of a run, Settle(grace) gives the replies still on
// their way up to `grace` (100 ms is ample on loopback) and returns the
// counts; its `unanswered` are then lost replies (or lost queries: a
// query the server never received counts the same).
//
// Busy-polling (ClientOptions::spin): Collect checks for the reply in a
// loop for up to this long before it sleeps on the waitset
// (busy_poll.h); off (0) by default.
//
// Thread safety: a Client is used by one thread at a time. Use one Client
// per controller thread. No allocation per query on our side once
// connected (Cyclone allocates its serialized samples internally).
#ifndef CTAB_RUNTIME_DDS_CLIENT_H_
#define CTAB_RUNTIME_DDS_CLIENT_H_

#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"
#include "runtime/dds/dds_env.h"
#include "runtime/dds/realtime.h"
#include "runtime/dds/matched_servers.h"
#include "runtime/dds/reply_ledger.h"

namespace ctab::dds {

struct ClientOptions {
  std::string cell;
  DdsOptions dds;
  // 0 = create a participant for this client; else an existing participant
  // on the same domain (not owned; must outlive the client).
  dds_entity_t participant = 0;
  // Default deadline of a query (Query / Collect without one): the
  // controller's cycle budget. Loopback round trips take tens of us.
  std::chrono::nanoseconds deadline = std::chrono::milliseconds(1);
  // Missed deadlines in a row after which the service counts as lost (>= 1).
  int lost_after_misses = 3;
  // The lost / back log lines on stderr.
  bool log = true;
  // Wait for a reply from every matched server (see the top of this file).
  bool all_servers = false;
  // Routed replies (docs/dds-protocol.md section 5): the reply reader is
  // also in the partition RoutedReplyPartition(client_id), so a server of
  // this version sends this client its own replies only. false: the
  // default partition only (every reply of the cell, filtered here), as
  // a client of an earlier version.
  bool routed_replies = true;
  // Real-time mode for the calling thread and Cyclone's (top of this file).
  std::optional<RealtimeOptions> realtime;
  // Busy-poll for a reply this long before sleeping (0: never).
  std::chrono::nanoseconds spin{0};
};

// Most distinct servers whose replies to one query are tracked.
inline constexpr int kMaxServers = 8;

struct QueryResult {
  uint64_t seq = 0;
  int status = 0;          // CTAB_FREE, CTAB_COLLISION, CTAB_E_*, ctab_dds_kStatus*
  uint64_t pairs = 0;      // colliding-pair mask
  uint64_t table_version = 0;
  uint64_t table_hash = 0;
  int64_t server_receive_ns = 0;
  int64_t server_send_ns = 0;
  int64_t send_ns = 0;     // MonotonicNs() when sent
  int64_t receive_ns = 0;  // MonotonicNs() when taken by this client
  // Another server's reply to this query differed: status is the hold
  // (CTAB_COLLISION, the union of the pairs), not one table's answer, while
  // table_version / table_hash name the first reply's table.
  bool disagreed = false;
};

class Client {
 public:
  static Result<std::unique_ptr<Client>> Connect(const ClientOptions& options);
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  // Waits until a server of the cell answers: first until it is matched in
  // both directions (our query writer has a reader and our reply reader a
  // writer), then until a probe query (robot_count 0, answered with
  // ctab_dds_kStatusProbe) comes back, which proves the server's side has
  // matched us too. On timeout the service counts as lost (queries answer
  // CTAB_DDS_UNKNOWN at once until a server answers).
  Status WaitForService(std::chrono::nanoseconds timeout);
  bool ServiceAvailable() const;

  // The safe state (see the top of this file).
  bool service_lost() const { return lost_; }
  // Queries that waited in vain (a query given a zero deadline is answered
  // unknown if its reply is not there, but is no miss: it never waited).
  uint64_t deadline_misses() const { return misses_; }
  uint64_t unknown_answers() const { return unknowns_; }   // misses + answered while lost
  uint64_t lost_events() const { return lost_events_; }
  // Total time spent lost, the current spell included.
  std::chrono::nanoseconds time_lost() const;
  // REQUIRES: deadline >= 0, lost_after_misses >= 1.
  void SetDeadline(std::chrono::nanoseconds deadline, int lost_after_misses);
  // REQUIRES: spin >= 0.
  void SetSpin(std::chrono::nanoseconds spin) { options_.spin = spin; }
  // What real-time mode set ("real-time: SCHED_FIFO priority 80, memory
  // locked, pinned to cpu 0; 5 Cyclone threads SCHED_FIFO"); empty without.
  const std::string& realtime_summary() const { return realtime_summary_; }

  // tcp: 3 * robots doubles; target (may be nullptr): 3 * robots doubles,
  // then the server answers ctab_query_motion(tcp -> target).
  // REQUIRES: 1 <= robots <= 8. deadline: how long to wait for the reply
  // (default options.deadline); after it the answer is CTAB_DDS_UNKNOWN.
  Result<QueryResult> Query(const double* tcp, int robots, const double* target);
  Result<QueryResult> Query(const double* tcp, int robots, const double* target,
                            std::chrono::nanoseconds deadline);

  // Pipelining. Send returns the query's sequence number. Collect's
  // deadline counts from the call (a batch collected one by one can pass
  // each Collect what is left of the batch's budget).
  Result<uint64_t> Send(const double* tcp, int robots, const double* target);
  Result<QueryResult> Collect(uint64_t seq);
  Result<QueryResult> Collect(uint64_t seq, std::chrono::nanoseconds deadline);
  int in_flight() const { return in_flight_; }

  uint64_t client_id() const { return client_id_; }
  dds_entity_t reply_reader_for_tests() const { return reply_reader_; }
  const std::string& cell() const { return options_.cell; }
  uint64_t misrouted() const { return misrouted_; }   // replies for another client
  uint64_t late() const { return late_; }             // replies after timeout / duplicates
  // Replies that disagreed with an earlier reply to the same query: before
  // it was collected (answer turned into collision) / after.
  uint64_t disagreements() const { return disagreements_; }
  uint64_t late_disagreements() const { return late_disagreements_; }

  // What became of the queries so far (top of this file); unanswered
  // includes the queries still in flight or whose reply is on its way.
  ReplyCounts reply_counts() const { return ledger_.counts(); }
  // For the end of a run: gives up every query still in flight (one whose
  // reply has been taken counts as answered in time), then waits up to
  // `grace` for the replies of the queries given up, and returns the
  // counts. The client stays usable. REQUIRES: grace >= 0.
  Result<ReplyCounts> Settle(std::chrono::nanoseconds grace);

 private:
  explicit Client(const ClientOptions& options);
  Status Init();
  // Takes every available reply into the ring. Returns false on DDS error.
  bool Drain();
  // Entering / leaving the safe state; `why` (a string literal) is only
  // formatted for the log.
  void SetLost(const char* why);
  void SetBack();
  void LogLost(int64_t now);

  // The servers (MatchedServers::ServerOf) one query has replies from.
  struct HeardServers {
    int count = 0;
    uint64_t ids[kMaxServers] = {};
    bool Has(uint64_t server) const {
      for (int k = 0; k < count; ++k) {
        if (ids[k] == server) return true;
      }
      return false;
    }
    void Add(uint64_t server) {
      if (!Has(server) && count < kMaxServers) ids[count++] = server;
    }
  };
  struct Slot {
    uint64_t seq = 0;  // 0 = free
    bool done = false;
    QueryResult result;
    // The answer's status and pairs as first replied (result may be
    // turned into a collision), for comparing later replies; kept after
    // the slot is collected (collected_seq) to spot late disagreements.
    int first_status = 0;
    uint64_t first_pairs = 0;
    uint64_t collected_seq = 0;
    int collected_status = 0;
    uint64_t collected_pairs = 0;
    int servers_wanted = 1;  // all_servers: matched servers at Send
    HeardServers heard;      // the query in flight
    // The collected query's, apart: the slot's next query must not count
    // a late copy of the previous one's reply as its own.
    HeardServers collected_heard;
  };
  // A reply r (status, pairs) from `server` for the slot's query.
  void Merge(Slot& slot, int status, uint64_t pairs, uint64_t server);
  void NoteLateDisagreement();

  ClientOptions options_;
  uint64_t client_id_;
  uint64_t next_seq_ = 1;
  int in_flight_ = 0;
  std::vector<Slot> ring_;  // kMaxInFlight slots, slot of seq = seq % size
  bool own_participant_ = false;
  dds_entity_t participant_ = 0;
  dds_entity_t query_writer_ = 0, reply_reader_ = 0, reply_topic_ = 0, subscriber_ = 0;
  MatchedServers servers_;  // of reply_reader_
  dds_entity_t waitset_ = 0, read_cond_ = 0;
  uint64_t misrouted_ = 0, late_ = 0;
  ReplyLedger ledger_;
  uint64_t disagreements_ = 0, late_disagreements_ = 0;
  int64_t last_disagreement_log_ns_ = 0;
  uint64_t probe_floor_ = 0;      // last probe's sequence number
  bool probing_allowed_ = false;  // Send accepts robots == 0 (probes)
  bool lost_ = false;
  bool probing_ = false;  // inside WaitForService
  int misses_in_row_ = 0;
  uint64_t misses_ = 0, unknowns_ = 0, lost_events_ = 0;
  int64_t lost_since_ns_ = 0, lost_total_ns_ = 0;
  uint64_t lost_from_seq_ = 0;  // the first query sent since the loss
  int64_t last_log_ns_ = 0;    // last "lost" line
  uint64_t logged_events_ = 0; // lost_events_ at that line
  bool logged_spell_ = false;  // this spell's "lost" line was printed
  const char* lost_why_ = "";  // a string literal
  std::string realtime_summary_;
  struct Buffers;                  // preallocated query + reply samples (client.cc)
  std::unique_ptr<Buffers> bufs_;
};

}  // namespace ctab::dds

#endif  // CTAB_RUNTIME_DDS_CLIENT_H_
