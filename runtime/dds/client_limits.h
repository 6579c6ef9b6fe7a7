// Per-client bookkeeping of the query service, so that a flood of queries
// or of client ids cannot starve other clients or grow the server's memory
// without bound:
//
//   - a token bucket per source (the participant that wrote the query):
//     a query beyond its rate is refused (the server writes no reply; the
//     client sees a missed deadline, i.e. unknown = hold) and counted;
//   - a second bucket per source for new client ids: registering a reply
//     instance (and later unregistering it) costs the server far more than
//     answering a known client, so a source may introduce only a few ids a
//     second (a real client uses one id for its lifetime); queries with
//     ids beyond that are refused like queries beyond the rate;
//   - a bounded set of clients (client ids) whose reply instance the server
//     keeps registered: at most max_clients in all and max_per_source per
//     source. A new client beyond either bound releases the least recently
//     heard client (of its own source first), so a source that invents
//     client ids only churns its own;
//   - clients not heard for idle_ns are released by Sweep.
//
// A released client's reply instance is to be unregistered by the caller
// (released()); if the client comes back its next reply registers it again,
// so a release costs a client nothing but the registration.
//
// Sources are bounded too (max_sources; the least recently heard source is
// forgotten with its clients). No DDS here: the server maps a query's
// publication handle to its participant and calls Check.
//
// Allocation: none for a known client of a known source (hash lookup and
// list splices); new clients and sources allocate their nodes.
//
// Thread safety: none; the server's query thread owns its ClientLimits.
#ifndef CTAB_RUNTIME_DDS_CLIENT_LIMITS_H_
#define CTAB_RUNTIME_DDS_CLIENT_LIMITS_H_

#include <cstddef>
#include <cstdint>
#include <list>
#include <unordered_map>
#include <vector>

namespace ctab::dds {

struct ClientLimitOptions {
  size_t max_clients = 4096;     // reply instances kept registered, >= 1
  size_t max_per_source = 256;   // of which from one participant, >= 1
  size_t max_sources = 1024;     // participants tracked, >= 1
  int64_t idle_ns = 10'000'000'000;  // released after this long unheard (10 s)
  // Queries per second per source; 0 = no rate limit. Burst: the bucket's
  // depth (queries admitted at once after a quiet spell), >= 1.
  double rate = 50000;
  double burst = 5000;
  // New client ids per second per source; 0 = no limit. Burst >= 1.
  double new_client_rate = 100;
  double new_client_burst = 100;
};

class ClientLimits {
 public:
  explicit ClientLimits(const ClientLimitOptions& options);

  // A query from `source` with `client_id` at now_ns (monotonic). True:
  // answer it (the client is registered, possibly releasing others into
  // released()). False: refused by the source's rate limit; nothing else
  // changes.
  bool Admit(uint64_t source, uint64_t client_id, int64_t now_ns);

  // Releases the clients unheard for idle_ns (into released()) and
  // forgets sources that have no client left and a full bucket.
  void Sweep(int64_t now_ns);

  // Client ids released since the caller last cleared this: unregister
  // their reply instances, then clear().
  std::vector<uint64_t>& released() { return released_; }

  size_t clients() const { return clients_.size(); }
  size_t sources() const { return sources_.size(); }
  uint64_t refused() const { return refused_; }
  uint64_t released_total() const { return released_total_; }
  const ClientLimitOptions& options() const { return options_; }

 private:
  struct Source;
  struct Client {
    uint64_t source = 0;
    int64_t last_ns = 0;
    std::list<uint64_t>::iterator lru;         // in lru_
    std::list<uint64_t>::iterator source_lru;  // in its source's lru
  };
  struct Source {
    double tokens = 0;
    double id_tokens = 0;  // new client ids
    int64_t refill_ns = 0;
    int64_t last_ns = 0;
    std::list<uint64_t> lru;  // its clients, least recently heard first
    std::list<uint64_t>::iterator order;  // in source_order_
  };

  Source* FindOrAddSource(uint64_t source, int64_t now_ns);
  void Release(uint64_t client_id);
  void ForgetSource(uint64_t source);

  ClientLimitOptions options_;
  std::unordered_map<uint64_t, Client> clients_;
  std::list<uint64_t> lru_;  // every client, least recently heard first
  std::unordered_map<uint64_t, Source> sources_;
  std::list<uint64_t> source_order_;  // sources, least recently heard first
  std::vector<uint64_t> released_;
  uint64_t refused_ = 0;
  uint64_t released_total_ = 0;
};

}  // namespace ctab::dds

#endif  // CTAB_RUNTIME_DDS_CLIENT_LIMITS_H_
