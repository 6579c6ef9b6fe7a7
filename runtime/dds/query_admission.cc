#include "runtime/dds/query_admission.h"

#include <cstring>

namespace ctab::dds {

QueryAdmission::QueryAdmission(dds_entity_t query_reader, ReplyRouter* router,
                               const ClientLimitOptions& options)
    : query_reader_(query_reader), router_(router), limits_(options) {
  sources_.reserve(2 * limits_.options().max_sources + 1);
}

uint64_t QueryAdmission::SourceOf(dds_instance_handle_t publication) {
  auto it = sources_.find(publication);
  if (it != sources_.end()) return it->second;
  // A writer unknown here (gone already, or the lookup fails) is its own
  // source: still rate-limited, just not together with its participant.
  uint64_t source = publication;
  if (dds_builtintopic_endpoint_t* ep =
          dds_get_matched_publication_data(query_reader_, publication)) {
    uint64_t k[2];
    static_assert(sizeof k == sizeof ep->participant_key.v);
    std::memcpy(k, ep->participant_key.v, sizeof k);
    source = k[0] ^ (k[1] * 0x9e3779b97f4a7c15ull);
    dds_builtintopic_free_endpoint(ep);
  }
  // Writers come and go; the map only caches lookups, so clearing it when
  // full bounds it without losing anything but a lookup per writer.
  if (sources_.size() >= 2 * limits_.options().max_sources) sources_.clear();
  sources_.emplace(publication, source);
  return source;
}

bool QueryAdmission::Admit(const dds_sample_info_t& info, uint64_t client_id, int64_t now_ns) {
  if (limits_.Admit(SourceOf(info.publication_handle), client_id, now_ns)) return true;
  refused_.store(limits_.refused(), std::memory_order_relaxed);
  return false;
}

void QueryAdmission::AfterBatch(int64_t now_ns) {
  if (now_ns - last_sweep_ns_ >= 1000000000) {
    limits_.Sweep(now_ns);
    last_sweep_ns_ = now_ns;
  }
  std::vector<uint64_t>& ids = limits_.released();
  if (!ids.empty()) {
    for (uint64_t id : ids) router_->Release(id);
    ids.clear();
  }
  clients_.store(limits_.clients(), std::memory_order_relaxed);
  released_.store(limits_.released_total(), std::memory_order_relaxed);
}

}  // namespace ctab::dds
