// libsodium's one-time initialisation (sodium_init), thread-safe; every
// entry point of ctab_trust that uses libsodium calls it first.
#ifndef CTAB_COMMON_TRUST_SODIUM_INIT_H_
#define CTAB_COMMON_TRUST_SODIUM_INIT_H_

#include "common/status.h"

namespace ctab::trust {

Status EnsureSodium();

}  // namespace ctab::trust

#endif  // CTAB_COMMON_TRUST_SODIUM_INIT_H_
