// What a server's status topic says about its cache (--cache DIR): whether
// the live version is stored, i.e. a restart serves it again, the number
// of cache failures since start (a read-only or full directory, a store
// that failed, an entry skipped at start as damaged or refused) and the
// last one, with its reason. A failure never stops the service: the live
// table keeps serving and the status says what would be lost.
//
// Thread safety: all members from any thread.
#ifndef CTAB_RUNTIME_DDS_CACHE_HEALTH_H_
#define CTAB_RUNTIME_DDS_CACHE_HEALTH_H_

#include <cstdint>
#include <mutex>
#include <string>

namespace ctab::dds {

class CacheHealth {
 public:
  struct Snapshot {
    bool live_stored = false;
    uint64_t failures = 0;
    std::string last_failure;  // "" if none so far
  };

  void Failure(const std::string& what) {
    std::lock_guard<std::mutex> lock(mu_);
    ++state_.failures;
    state_.last_failure = what;
  }
  void SetLiveStored(bool stored) {
    std::lock_guard<std::mutex> lock(mu_);
    state_.live_stored = stored;
  }
  Snapshot Get() const {
    std::lock_guard<std::mutex> lock(mu_);
    return state_;
  }

 private:
  mutable std::mutex mu_;
  Snapshot state_;
};

}  // namespace ctab::dds

#endif  // CTAB_RUNTIME_DDS_CACHE_HEALTH_H_
