// The client's count of what became of its queries: sent, answered in
// time (a reply taken before the query's Collect returned), answered late
// (the first reply taken after Collect had given up and answered unknown)
// and never answered. A late reply is no lost reply: the controller held
// for that query, but the service did answer it.
//
// Queries given up are remembered in a fixed window of kLateWindow
// sequence numbers (allocated once): a reply to a query older than that
// window when it was given up counts as never answered. At 1 kHz with a
// few queries per cycle that is seconds, far beyond any deadline.
//
// Not thread-safe: owned by one Client.
#ifndef CTAB_RUNTIME_DDS_REPLY_LEDGER_H_
#define CTAB_RUNTIME_DDS_REPLY_LEDGER_H_

#include <cstddef>
#include <cstdint>
#include <vector>

namespace ctab::dds {

struct ReplyCounts {
  uint64_t sent = 0;        // queries written (WaitForService's probes not counted)
  uint64_t on_time = 0;     // a reply taken before the query's Collect returned
  uint64_t late = 0;        // the first reply taken after Collect gave up
  uint64_t unanswered = 0;  // sent - on_time - late: no reply (yet)
};

class ReplyLedger {
 public:
  static constexpr size_t kLateWindow = 16384;  // a power of two

  ReplyLedger() : given_up_(kLateWindow, 0) {}

  void Sent() { ++sent_; }
  void OnTime() { ++on_time_; }
  // Collect returned without a reply for seq (>= 1): a reply may still come.
  void GaveUp(uint64_t seq);
  // A reply to seq, which is no longer in flight. True (and counted late)
  // if it is the first reply to a query given up; false for a second
  // server's reply, a duplicate, or a query beyond the window.
  bool Reply(uint64_t seq);
  // Queries given up whose reply may still come (within the window).
  size_t awaited() const { return awaited_; }
  // Queries given up that left the window unanswered (counted unanswered
  // even if a reply comes later).
  uint64_t expired() const { return expired_; }
  ReplyCounts counts() const { return {sent_, on_time_, late_, sent_ - on_time_ - late_}; }

 private:
  std::vector<uint64_t> given_up_;  // slot seq % kLateWindow: seq, or 0
  uint64_t sent_ = 0, on_time_ = 0, late_ = 0;
  size_t awaited_ = 0;
  uint64_t expired_ = 0;
};

}  // namespace ctab::dds

#endif  // CTAB_RUNTIME_DDS_REPLY_LEDGER_H_
