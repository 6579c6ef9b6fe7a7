#include "runtime/dds/client_limits.h"

#include <algorithm>

namespace ctab::dds {

ClientLimits::ClientLimits(const ClientLimitOptions& options) : options_(options) {
  options_.max_clients = std::max<size_t>(options_.max_clients, 1);
  options_.max_per_source = std::max<size_t>(options_.max_per_source, 1);
  options_.max_sources = std::max<size_t>(options_.max_sources, 1);
  options_.burst = std::max(options_.burst, 1.0);
  options_.new_client_burst = std::max(options_.new_client_burst, 1.0);
  // Room for the default bounds up front (no rehash while warm); larger
  // bounds grow the tables as clients come.
  clients_.reserve(std::min<size_t>(options_.max_clients, 4096) + 1);
  sources_.reserve(std::min<size_t>(options_.max_sources, 1024) + 1);
  released_.reserve(64);
}

ClientLimits::Source* ClientLimits::FindOrAddSource(uint64_t source, int64_t now_ns) {
  auto it = sources_.find(source);
  if (it != sources_.end()) return &it->second;
  if (sources_.size() >= options_.max_sources) ForgetSource(source_order_.front());
  Source& s = sources_[source];
  s.tokens = options_.burst;
  s.id_tokens = options_.new_client_burst;
  s.refill_ns = now_ns;
  s.last_ns = now_ns;
  s.order = source_order_.insert(source_order_.end(), source);
  return &s;
}

bool ClientLimits::Admit(uint64_t source, uint64_t client_id, int64_t now_ns) {
  Source* s = FindOrAddSource(source, now_ns);
  if (now_ns > s->refill_ns) {
    const double dt = static_cast<double>(now_ns - s->refill_ns) * 1e-9;
    s->tokens = std::min(options_.burst, s->tokens + dt * options_.rate);
    s->id_tokens =
        std::min(options_.new_client_burst, s->id_tokens + dt * options_.new_client_rate);
    s->refill_ns = now_ns;
  }
  if (options_.rate > 0 && s->tokens < 1.0) {
    ++refused_;
    return false;
  }
  auto it = clients_.find(client_id);
  const bool known = it != clients_.end() && it->second.source == source;
  if (!known && options_.new_client_rate > 0 && s->id_tokens < 1.0) {
    ++refused_;
    return false;
  }
  if (options_.rate > 0) s->tokens -= 1.0;
  s->last_ns = now_ns;
  source_order_.splice(source_order_.end(), source_order_, s->order);

  if (known) {
    Client& c = it->second;
    c.last_ns = now_ns;
    lru_.splice(lru_.end(), lru_, c.lru);
    s->lru.splice(s->lru.end(), s->lru, c.source_lru);
    return true;
  }
  if (options_.new_client_rate > 0) s->id_tokens -= 1.0;
  // The same id from another source: it moves (ids are random per client;
  // whoever writes it now is who its replies go to).
  if (it != clients_.end()) Release(client_id);
  if (s->lru.size() >= options_.max_per_source) {
    Release(s->lru.front());
  } else if (clients_.size() >= options_.max_clients) {
    Release(lru_.front());
  }
  // Release may have forgotten nothing about s (it only drops clients).
  Client& c = clients_[client_id];
  c.source = source;
  c.last_ns = now_ns;
  c.lru = lru_.insert(lru_.end(), client_id);
  c.source_lru = s->lru.insert(s->lru.end(), client_id);
  return true;
}

void ClientLimits::Release(uint64_t client_id) {
  auto it = clients_.find(client_id);
  if (it == clients_.end()) return;
  lru_.erase(it->second.lru);
  auto s = sources_.find(it->second.source);
  if (s != sources_.end()) s->second.lru.erase(it->second.source_lru);
  clients_.erase(it);
  released_.push_back(client_id);
  ++released_total_;
}

void ClientLimits::ForgetSource(uint64_t source) {
  auto it = sources_.find(source);
  if (it == sources_.end()) return;
  while (!it->second.lru.empty()) Release(it->second.lru.front());
  source_order_.erase(it->second.order);
  sources_.erase(it);
}

void ClientLimits::Sweep(int64_t now_ns) {
  while (!lru_.empty()) {
    auto it = clients_.find(lru_.front());
    if (now_ns - it->second.last_ns < options_.idle_ns) break;
    Release(lru_.front());
  }
  // Sources with no client left whose buckets have refilled: forgetting
  // them gives nothing back to a flooder (a new source starts with full
  // buckets too).
  while (!source_order_.empty()) {
    auto it = sources_.find(source_order_.front());
    const Source& s = it->second;
    // A source's clients are heard no later than the source itself, so an
    // idle source has none left after the sweep above.
    if (now_ns - s.last_ns < options_.idle_ns || !s.lru.empty()) break;
    const double dt = static_cast<double>(now_ns - s.refill_ns) * 1e-9;
    if (options_.rate > 0 && s.tokens + dt * options_.rate < options_.burst) break;
    if (options_.new_client_rate > 0 &&
        s.id_tokens + dt * options_.new_client_rate < options_.new_client_burst) {
      break;
    }
    ForgetSource(it->first);
  }
}

}  // namespace ctab::dds
