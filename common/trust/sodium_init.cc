#include "common/trust/sodium_init.h"

#include <sodium.h>

namespace ctab::trust {

Status EnsureSodium() {
  // sodium_init is itself safe to call concurrently and repeatedly; the
  // static keeps the result of the first call.
  static const int rc = sodium_init();
  if (rc < 0) return Status::Internal("libsodium failed to initialise");
  return Status::Ok();
}

}  // namespace ctab::trust
