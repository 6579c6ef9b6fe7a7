#include "runtime/sim/answer_audit.h"

#include "runtime/dds/ctab_dds_client.h"

namespace ctab::sim {

namespace {
constexpr uint64_t kDetailed = 5;  // differences printed in full
}  // namespace

Result<std::unique_ptr<AnswerAudit>> AnswerAudit::Create(QueryBackend* inner,
                                                         const std::vector<std::string>& tables) {
  std::unique_ptr<AnswerAudit> a(new AnswerAudit(inner));
  int robots = -1;
  for (const std::string& path : tables) {
    ctab_table* t = nullptr;
    const int rc = ctab_open(path.c_str(), &t);
    if (rc != 0) {
      return Status::Corrupt(path + ": " + ctab_strerror(rc) + " " + ctab_last_error_detail());
    }
    if (robots >= 0 && ctab_robot_count(t) != robots) {
      ctab_close(t);
      return Status::Mismatch(path + ": another robot count than the other --audit tables");
    }
    robots = ctab_robot_count(t);
    a->robots_ = robots;
    const uint64_t h = ctab_content_hash(t);
    if (!a->by_hash_.emplace(h, t).second) ctab_close(t);  // the same table twice
  }
  return a;
}

AnswerAudit::~AnswerAudit() {
  for (auto& [h, t] : by_hash_) ctab_close(t);
}

void AnswerAudit::Run(MotionQuery* q, int n) {
  inner_->Run(q, n);
  for (int i = 0; i < n; ++i) {
    if (q[i].status != CTAB_FREE && q[i].status != CTAB_COLLISION) {
      ++not_compared_;  // unknown, outside or a service error: the robots hold
      continue;
    }
    if (q[i].disagreed) {
      // Two servers answered differently (two versions live at once, or
      // one without a table yet): the client holds, which is all such an
      // answer may say; it names no single table.
      ++disagreed_;
      if (q[i].status != CTAB_COLLISION) ++differ_;
      continue;
    }
    ++versions_[{q[i].table_version, q[i].table_hash}];
    auto it = by_hash_.find(q[i].table_hash);
    if (it == by_hash_.end()) {
      ++unknown_table_;
      continue;
    }
    ++checked_;
    uint64_t pairs = 0;
    const int want = ctab_query_motion(it->second, q[i].from, q[i].to, &pairs);
    if (want != q[i].status || (want == CTAB_COLLISION && pairs != q[i].pairs)) {
      // The first few in full: enough to reproduce one.
      if (++differ_ <= kDetailed) {
        std::fprintf(stderr, "ctab-sim: audit: version %llu hash %016llx answered %d pairs %llx, "
                     "the table answers %d pairs %llx for",
                     static_cast<unsigned long long>(q[i].table_version),
                     static_cast<unsigned long long>(q[i].table_hash), q[i].status,
                     static_cast<unsigned long long>(q[i].pairs), want,
                     static_cast<unsigned long long>(pairs));
        for (int k = 0; k < 3 * robots_; ++k) std::fprintf(stderr, " %.17g", q[i].from[k]);
        std::fprintf(stderr, " ->");
        for (int k = 0; k < 3 * robots_; ++k) std::fprintf(stderr, " %.17g", q[i].to[k]);
        std::fprintf(stderr, "\n");
      }
    }
  }
}

void AnswerAudit::PrintVersions(FILE* out) const {
  for (const auto& [vh, n] : versions_) {
    std::fprintf(out, "version %llu hash %016llx answers %llu\n",
                 static_cast<unsigned long long>(vh.first),
                 static_cast<unsigned long long>(vh.second), static_cast<unsigned long long>(n));
  }
}

}  // namespace ctab::sim
