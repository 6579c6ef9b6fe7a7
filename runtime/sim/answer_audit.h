// An audit of the answers the service gives the simulated cell: every
// answer over DDS names the table version and content hash that answered
// it; the audit asks the in-process table of that hash the same question
// (ctab_query_motion) and counts answers that differ, and answers naming a
// table it was not given. It wraps the backend the cell uses (queries,
// statuses and timing are the backend's; the in-process check runs after
// the batch and costs microseconds per query). An answer the client merged
// from two servers that disagreed (two versions live at once) is no single
// table's: it must be the hold (CTAB_COLLISION) and is counted apart.
//
// ctab-sim --audit FILE (repeatable): the tables a publisher may send.
// The report lists each version seen with its hash and answer count, so a
// test can check the (version, hash) pairs against what was published.
//
// Thread safety: one thread, like the backend it wraps.
#ifndef CTAB_RUNTIME_SIM_ANSWER_AUDIT_H_
#define CTAB_RUNTIME_SIM_ANSWER_AUDIT_H_

#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"
#include "ctab/ctab.h"
#include "runtime/sim/query_backend.h"

namespace ctab::sim {

class AnswerAudit : public WrappingBackend {
 public:
  // inner: not owned, outlives the audit. tables: table files, each opened
  // and verified (ctab_open) and keyed by content hash.
  static Result<std::unique_ptr<AnswerAudit>> Create(QueryBackend* inner,
                                                     const std::vector<std::string>& tables);
  ~AnswerAudit() override;

  void Run(MotionQuery* queries, int n) override;

  uint64_t checked() const { return checked_; }        // answers compared
  uint64_t differ() const { return differ_; }          // answer differs from the named table's
  uint64_t unknown_table() const { return unknown_table_; }  // hash of no given table
  uint64_t not_compared() const { return not_compared_; }    // unknown or an error: held
  // Servers' replies differed: the answer must be the hold (collision).
  uint64_t disagreed() const { return disagreed_; }
  // One line per (version, hash): "version V hash H answers N".
  void PrintVersions(FILE* out) const;

 private:
  explicit AnswerAudit(QueryBackend* inner) : WrappingBackend(inner) {}

  int robots_ = 0;
  std::map<uint64_t, ctab_table*> by_hash_;
  std::map<std::pair<uint64_t, uint64_t>, uint64_t> versions_;  // (version, hash) -> answers
  uint64_t checked_ = 0, differ_ = 0, unknown_table_ = 0, not_compared_ = 0, disagreed_ = 0;
};

}  // namespace ctab::sim

#endif  // CTAB_RUNTIME_SIM_ANSWER_AUDIT_H_
