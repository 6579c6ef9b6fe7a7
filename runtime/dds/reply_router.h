// Routed replies: which reply writer(s) of the server a reply goes to, so
// that a client of this version receives its own replies only instead of
// every reply of the cell (docs/dds-protocol.md section 5).
//
// The server has one broadcast reply writer in the default partition:
// every reader of the reply topic receives what it writes and drops the
// other clients' replies with its filter (old and third-party clients
// read only this). For each client it answers, the router also asks, on
// the client's first reply, for a routed writer (same topic, same QoS) in
// a publisher whose only partition is RoutedReplyPartition(client id);
// a client of this version has its reader in that partition too, a legacy
// client never matches it. A reply goes
//   - to the broadcast writer while the routed writer has no matched
//     reader (a legacy client, or one not discovered yet);
//   - to both for options.overlap after the routed writer matched a
//     reader: the writer matches as soon as it knows the reader, the
//     reader accepts the writer's data only once it has discovered the
//     writer in turn, and a reply written in between would be lost. The
//     client takes the first reply per sequence number (as with redundant
//     servers) and drops the second;
//   - then to the broadcast writer alone while the router's thread waits
//     for the reader to acknowledge everything the routed writer wrote
//     (proof that it has discovered it; under load that can take longer
//     than the overlap). The routed writer is idle meanwhile because
//     Cyclone asks readers for an acknowledgement only from a writer that
//     has not written for a heartbeat interval (100 ms): a client asking
//     every millisecond would never be asked, and so never switched;
//   - then to the routed writer only; back to both for a while if the
//     acknowledgement did not come in time; back to broadcast if it loses
//     its reader (e.g. the client left and another id took its place).
//
// Routed writers are created, their acknowledgements waited for and their
// publishers deleted on a thread of the router's own: each takes
// milliseconds (tens under load; a wait up to ack_wait_ns), which the
// query thread, answering every client, must not wait for. Until the
// writer is there the client's replies are broadcast.
//
// Bounds (a client id is whatever a query says): at most options.max_routed
// routed writers, made or being made (0: none, every reply is broadcast),
// at most options.max_creations_per_s requested a second; clients beyond
// either are served by broadcast (creation is asked for again on a later
// reply once there is room). Release(client) deletes the client's routed
// writer and unregisters its broadcast instance: the server calls it for
// every client ClientLimits releases (idle, or beyond its bounds).
//
// Thread safety: Write and Release from one thread (the server's query
// thread); the counters from any thread.
#ifndef CTAB_RUNTIME_DDS_REPLY_ROUTER_H_
#define CTAB_RUNTIME_DDS_REPLY_ROUTER_H_

#include <dds/dds.h>

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <thread>
#include <unordered_map>
#include <vector>

#include "ctab_dds.h"  // generated from schemas/ctab_dds.idl

namespace ctab::dds {

struct ReplyRouterOptions {
  size_t max_routed = 64;                // routed writers at once; 0: routing off
  int64_t overlap_ns = 1'000'000'000;    // both writers after the match (1 s)
  int max_creations_per_s = 32;          // routed writers created per second, >= 1
  // The router thread's wait for a routed writer's acknowledgements (the
  // writer idle meanwhile: a heartbeat interval, 100 ms by default, and a
  // round trip), and the pause before it is asked again if they did not
  // come in time (both writers meanwhile).
  int64_t ack_wait_ns = 500'000'000;     // 500 ms
  int64_t ack_retry_ns = 1'000'000'000;  // 1 s
};

class ReplyRouter {
 public:
  // participant / reply_topic: where routed writers are created;
  // broadcast: the default-partition reply writer (not owned).
  ReplyRouter(dds_entity_t participant, dds_entity_t reply_topic, dds_entity_t broadcast,
              const ReplyRouterOptions& options);
  ~ReplyRouter();  // stops the router thread, deletes the routed writers
  ReplyRouter(const ReplyRouter&) = delete;
  ReplyRouter& operator=(const ReplyRouter&) = delete;

  // Writes reply (to reply.client_id) as described above. Returns 0 if
  // every write made succeeded, else the first failure's return code.
  dds_return_t Write(const ctab_dds_Reply& reply, int64_t now_ns);
  // The client is released: its routed writer is deleted, its instance
  // on the broadcast writer unregistered.
  void Release(uint64_t client_id);

  // Routed writers now, created and deleted so far, creations that failed.
  uint64_t routed() const { return routed_.load(std::memory_order_relaxed); }
  uint64_t created() const { return created_.load(std::memory_order_relaxed); }
  uint64_t deleted() const { return deleted_.load(std::memory_order_relaxed); }
  uint64_t create_failures() const { return create_failures_.load(std::memory_order_relaxed); }
  // Clients whose replies went to their routed writer alone so far (the
  // broadcast copies stopped): the switch counted once per route.
  uint64_t switched() const { return switched_.load(std::memory_order_relaxed); }
  // The longest creation of a routed writer so far (publisher and writer),
  // in nanoseconds, on the router thread: how long a new client's
  // replies are broadcast at least.
  int64_t longest_create_ns() const { return longest_create_ns_.load(std::memory_order_relaxed); }

 private:
  struct Route {
    dds_entity_t publisher = 0;  // owns the writer
    dds_entity_t writer = 0;
    int64_t matched_ns = -1;     // when it matched a reader; -1: no reader
    uint64_t match = 0;          // counts the matches (an answer names the one it is for)
    bool acked = false;          // the reader acknowledged it after the overlap
    bool pending = false;        // asked of the router thread: creation
    bool asking = false;         // asked of the router thread: acknowledgements
    int64_t ask_after_ns = 0;    // not asked again before this
  };
  // The router thread's work, in order: a writer to create, a writer's
  // acknowledgements to wait for, a released client's publisher to delete
  // (there, so that it never waits for a wait on its writer).
  struct Request {
    enum Kind { kCreate, kAckWait, kDelete } kind;
    uint64_t client_id;
    dds_entity_t entity;  // kAckWait: the writer; kDelete: the publisher
    uint64_t match;       // kAckWait: Route::match when asked
  };
  struct Made {
    uint64_t client_id;
    dds_entity_t publisher, writer;  // 0, 0: the creation failed
  };
  struct Acked {
    uint64_t client_id;
    dds_entity_t writer;
    uint64_t match;
    bool ok;
  };
  // The client's route, asked for if there is room; nullptr if none.
  Route* RouteOf(uint64_t client_id, int64_t now_ns);
  void Delete(Route& r);
  // Takes the router thread's finished writers and answers into their
  // routes.
  void Collect();
  void CreateLoop();
  void Ask(const Request& request);
  void Create(uint64_t client_id);

  dds_entity_t participant_, topic_, broadcast_;
  ReplyRouterOptions options_;
  std::unordered_map<uint64_t, Route> routes_;
  int64_t window_start_ns_ = 0;  // creation rate: a one-second window
  int window_creations_ = 0;
  // The router thread's queue and its results (made_, acked_), under mu_.
  std::mutex mu_;
  std::condition_variable wake_;
  std::deque<Request> requests_;
  std::vector<Made> made_;
  std::vector<Acked> acked_;
  bool stop_ = false;
  std::atomic<bool> has_results_{false};
  std::thread creator_;
  std::atomic<uint64_t> routed_{0}, created_{0}, deleted_{0}, create_failures_{0}, switched_{0};
  std::atomic<int64_t> longest_create_ns_{0};
};

}  // namespace ctab::dds

#endif  // CTAB_RUNTIME_DDS_REPLY_ROUTER_H_
