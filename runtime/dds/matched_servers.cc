#include "runtime/dds/matched_servers.h"

#include <cstring>

namespace ctab::dds {

uint64_t MatchedServers::ServerOf(dds_instance_handle_t writer) {
  for (const Entry& e : cache_) {
    if (e.writer == writer && writer != 0) return e.server;
  }
  uint64_t server = writer;
  if (dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader_, writer)) {
    uint64_t k[2];
    static_assert(sizeof k == sizeof ep->participant_key.v);
    std::memcpy(k, ep->participant_key.v, sizeof k);
    server = k[0] ^ (k[1] * 0x9e3779b97f4a7c15ull);
    dds_builtintopic_free_endpoint(ep);
  } else {
    return server;  // not cached: it may be matched yet
  }
  cache_[next_] = {writer, server};
  next_ = (next_ + 1) % kMaxWriters;
  return server;
}

int MatchedServers::Count() {
  dds_subscription_matched_status_t sm;
  if (dds_get_subscription_matched_status(reader_, &sm) != 0) return count_;
  if (sm.total_count == seen_total_ && sm.current_count == seen_current_) return count_;
  dds_instance_handle_t writers[kMaxWriters];
  const dds_return_t n = dds_get_matched_publications(reader_, writers, kMaxWriters);
  if (n < 0) return count_;
  uint64_t servers[kMaxWriters];
  int distinct = 0;
  for (int i = 0; i < n && i < kMaxWriters; ++i) {
    const uint64_t s = ServerOf(writers[i]);
    bool known = false;
    for (int k = 0; k < distinct; ++k) known |= servers[k] == s;
    if (!known) servers[distinct++] = s;
  }
  seen_total_ = sm.total_count;
  seen_current_ = sm.current_count;
  count_ = distinct;
  return count_;
}

}  // namespace ctab::dds
