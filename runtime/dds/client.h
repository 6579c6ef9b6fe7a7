// The controller side of the ctab query service: a Client connects to one
// cell's server over DDS and asks whether the robots' TCPs (or a step from
// current to next TCPs) collide.
//
//   auto c = ctab::dds::Client::Connect({.cell = "two_delta", .dds = {7, "dds.xml"}});
//   (*c)->WaitForService(std::chrono::seconds(5));
//   auto r = (*c)->Query(tcp, 2, nullptr, std::chrono::milliseconds(5));
//   if (r.ok() && r->status == CTAB_FREE) ...
//
// Correlation is ROS 2 services style: each Client has a random 64-bit id
// and numbers its queries 1, 2, 3, ...; the server copies both into the
// reply. Replies are keyed by client id; the Client's reader carries a
// filter on its own id (other clients' replies never enter its history) and
// every taken reply is checked again: a reply for another client is counted
// in misrouted() and dropped, never returned.
//
// Pipelining: Send() several queries, then Collect() each by its sequence
// number, in any order; at most kMaxInFlight outstanding. A reply that
// arrives after its Collect timed out is dropped (counted in late()).
//
// Errors: Status kCancelled for a timeout ("timeout"), kInvalidArgument for
// bad input, kIoError for DDS failures. The answer itself (free, collision,
// outside, no table, ...) is QueryResult::status, as the C API's codes.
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
#include <string>
#include <vector>

#include "common/status.h"
#include "runtime/dds/dds_env.h"

namespace ctab::dds {

struct ClientOptions {
  std::string cell;
  DdsOptions dds;
  // 0 = create a participant for this client; else an existing participant
  // on the same domain (not owned; must outlive the client).
  dds_entity_t participant = 0;
};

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
  // matched us too.
  Status WaitForService(std::chrono::nanoseconds timeout);
  bool ServiceAvailable() const;

  // tcp: 3 * robots doubles; target (may be nullptr): 3 * robots doubles,
  // then the server answers ctab_query_motion(tcp -> target).
  // REQUIRES: 1 <= robots <= 8.
  Result<QueryResult> Query(const double* tcp, int robots, const double* target,
                            std::chrono::nanoseconds timeout);

  // Pipelining. Send returns the query's sequence number.
  Result<uint64_t> Send(const double* tcp, int robots, const double* target);
  Result<QueryResult> Collect(uint64_t seq, std::chrono::nanoseconds timeout);
  int in_flight() const { return in_flight_; }

  uint64_t client_id() const { return client_id_; }
  const std::string& cell() const { return options_.cell; }
  uint64_t misrouted() const { return misrouted_; }   // replies for another client
  uint64_t late() const { return late_; }             // replies after timeout / duplicates

 private:
  explicit Client(const ClientOptions& options);
  Status Init();
  // Takes every available reply into the ring. Returns false on DDS error.
  bool Drain();

  struct Slot {
    uint64_t seq = 0;  // 0 = free
    bool done = false;
    QueryResult result;
  };

  ClientOptions options_;
  uint64_t client_id_;
  uint64_t next_seq_ = 1;
  int in_flight_ = 0;
  std::vector<Slot> ring_;  // kMaxInFlight slots, slot of seq = seq % size
  bool own_participant_ = false;
  dds_entity_t participant_ = 0;
  dds_entity_t query_writer_ = 0, reply_reader_ = 0, reply_topic_ = 0;
  dds_entity_t waitset_ = 0, read_cond_ = 0;
  uint64_t misrouted_ = 0, late_ = 0;
  uint64_t probe_floor_ = 0;      // last probe's sequence number
  bool probing_allowed_ = false;  // Send accepts robots == 0 (probes)
  struct Buffers;                  // preallocated query + reply samples (client.cc)
  std::unique_ptr<Buffers> bufs_;
};

}  // namespace ctab::dds

#endif  // CTAB_RUNTIME_DDS_CLIENT_H_
