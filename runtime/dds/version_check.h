// The checks a server applies to a received table version before it goes
// live. Every check that fails gives a reason that names it; the server
// logs it and reports it on the status topic, and the live table keeps
// serving.
//
// Order: cheap checks on the sample header first (cell key, version
// number), then the full open (ctab_open_memory: magic, format version,
// features, per-section checksums, bounds), then the content hash the
// publisher announced, the cell name inside the table and the robots
// against the live table.
#ifndef CTAB_RUNTIME_DDS_VERSION_CHECK_H_
#define CTAB_RUNTIME_DDS_VERSION_CHECK_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "runtime/dds/live_table.h"

namespace ctab::dds {

struct VersionCandidate {
  std::string cell;  // the sample's key
  uint64_t version = 0;
  uint64_t content_hash = 0;  // as announced by the publisher
  const void* bytes = nullptr;
  size_t size = 0;
};

enum class Verdict {
  kAccept,      // table is set: make it live
  kAlreadyLive, // same version and hash as the live table (e.g. a cached
                // version re-delivered by the publisher): nothing to do
  kReject,      // reason says why
};

struct VersionDecision {
  Verdict verdict = Verdict::kReject;
  std::string reason;
  std::unique_ptr<LoadedTable> table;  // set iff kAccept
};

// live may be nullptr (no table yet: any robots are accepted).
VersionDecision CheckVersion(const VersionCandidate& candidate, const std::string& server_cell,
                             const LoadedTable* live);

// The robots check alone (also used when loading from the cache): same
// count and names in the same order. Empty string if they match.
std::string RobotMismatch(const LoadedTable& next, const LoadedTable& live);

}  // namespace ctab::dds

#endif  // CTAB_RUNTIME_DDS_VERSION_CHECK_H_
