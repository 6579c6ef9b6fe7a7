// Busy-polling before sleeping (ClientOptions::spin, ServerOptions::spin):
// a thread that expects data within microseconds checks for it in a loop
// instead of sleeping on its waitset, which saves the wake-up (a futex
// wake and a context switch, tens of microseconds on a loaded machine).
// Each round yields the CPU (sched_yield), so a Cyclone receive thread of
// the same SCHED_FIFO priority on the same CPU still gets to deliver what
// the spinner waits for; a lower-priority one waits at most the spin.
#ifndef CTAB_RUNTIME_DDS_BUSY_POLL_H_
#define CTAB_RUNTIME_DDS_BUSY_POLL_H_

#include <sched.h>

#include <cstdint>

#include "runtime/dds/dds_env.h"

namespace ctab::dds {

// True (after yielding once) while MonotonicNs() is before until: poll
// again. False once the spin is over: sleep on the waitset.
inline bool SpinAgain(int64_t until) {
  if (MonotonicNs() >= until) return false;
  sched_yield();
  return true;
}

}  // namespace ctab::dds

#endif  // CTAB_RUNTIME_DDS_BUSY_POLL_H_
