#include "runtime/dds/reply_ledger.h"

namespace ctab::dds {

void ReplyLedger::GaveUp(uint64_t seq) {
  uint64_t& slot = given_up_[seq % kLateWindow];
  // An older query still awaited in this slot leaves the window: it stays
  // unanswered for good.
  if (slot == 0) {
    ++awaited_;
  } else {
    ++expired_;
  }
  slot = seq;
}

bool ReplyLedger::Reply(uint64_t seq) {
  uint64_t& slot = given_up_[seq % kLateWindow];
  if (seq == 0 || slot != seq) return false;
  slot = 0;
  --awaited_;
  ++late_;
  return true;
}

}  // namespace ctab::dds
