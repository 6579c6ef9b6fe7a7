// The checks a server applies to a received table version before it goes
// live, and to its startup tables (--table, cache entries). Every check
// that fails gives a reason that names it; the server logs it and reports
// it on the status topic, and the live table keeps serving.
//
// Order: cheap checks on the sample header first (cell key, version
// number, its distance ahead, size), then the full open
// (ctab_open_memory: magic, format version, features, per-section
// checksums, bounds), then the content hash the publisher announced, the
// cell name inside the table, the robot count against what a query can
// carry, and the cell model against the one the server serves.
//
// With trusted keys (ctab serve --trust), every version must carry a
// signature that verifies under one of them (common/trust/sign_verify.h):
// its claims (key, cell, version) are checked before the size and open, the
// signature over the digest of the bytes before the open, so the table
// parser only ever sees bytes a trusted key signed. A signed version may
// then also jump beyond limits.max_version_jump, and a version of another
// model is accepted if and only if it is signed as a model change.
#ifndef CTAB_RUNTIME_DDS_VERSION_CHECK_H_
#define CTAB_RUNTIME_DDS_VERSION_CHECK_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"
#include "common/trust/trusted_keys.h"
#include "runtime/dds/live_table.h"

namespace ctab::dds {

struct VersionCandidate {
  std::string cell;  // the sample's key
  uint64_t version = 0;
  uint64_t content_hash = 0;  // as announced by the publisher
  const void* bytes = nullptr;
  size_t size = 0;
  std::string_view signature;  // the signature file's text; empty = unsigned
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
  std::string signer;         // key id that signed it (with trusted keys)
  bool model_change = false;  // accepted as a signed change of the model
};

// 192 MiB: above the largest shipped table (two_delta_fine 6D, 169.6 MB)
// with room for a finer cell, far below what a hostile sample could ask
// the server to hold.
inline constexpr uint64_t kDefaultMaxTableBytes = uint64_t{192} << 20;
// A day of milliseconds: the default numbering (ms since the epoch) moves
// that far in a day, so a version further ahead is a wrong clock or an
// attack, and would block every honest version after it.
inline constexpr uint64_t kDefaultMaxVersionJump = uint64_t{86400} * 1000;

struct VersionLimits {
  uint64_t max_table_bytes = kDefaultMaxTableBytes;
  uint64_t max_version_jump = kDefaultMaxVersionJump;
};

// The cell model a server serves: the config hash and, once known, the
// grid and the robots (names and workspace boxes, in order). A table of
// another model answers for another cell, so it must not go live.
struct CellModel {
  uint64_t config_hash = 0;
  bool full = false;  // grid and robots set (a hash alone: false)
  std::array<uint32_t, 3> grid{};
  std::vector<std::string> robot_names;
  std::vector<std::array<double, 6>> workspaces;  // min xyz, max xyz
  std::string source;  // where it came from, for reasons ("the first table", a file)
};

// The model of an opened table (full).
CellModel ModelOf(const LoadedTable& t, const std::string& source);

// What differs between t and the model ("" if nothing): the config hash,
// and for a full model the grid, robot count, names and workspaces.
std::string ModelMismatch(const LoadedTable& t, const CellModel& model);

// --expect-config's value: a config hash (16 hex digits, optionally 0x)
// pins the hash alone; a table file pins its whole model. A cell YAML is
// refused with a reason: the server does not link the YAML loader.
Result<CellModel> ParseExpectedModel(const std::string& value);

// The checks on a table whatever its origin, after it opened: the robot
// count a query can carry (ctab_dds kMaxRobots) and the model, if any.
// "" if it may serve.
std::string ServableMismatch(const LoadedTable& t, const CellModel* model);

// True if version is more than limits.max_version_jump ahead of the larger
// of the live version and now_ms (the server's clock in the default
// numbering): such a number would block every later version.
bool VersionTooFarAhead(uint64_t version, uint64_t live_version, uint64_t now_ms,
                        uint64_t max_jump);

// live and model may be nullptr (no table yet, no model pinned: any robots
// are accepted; live without a model: the robots must match the live
// table's). now_ms: ms since the epoch (DefaultVersionNumber's clock).
// trusted: nullptr = signatures are not checked (ctab serve without
// --trust); else only versions signed by one of its keys are accepted.
VersionDecision CheckVersion(const VersionCandidate& candidate, const std::string& server_cell,
                             const LoadedTable* live, const CellModel* model = nullptr,
                             const VersionLimits& limits = {}, uint64_t now_ms = 0,
                             const trust::TrustedKeys* trusted = nullptr);

// The robot count a DDS query carries; "" if t fits.
std::string RobotCountMismatch(const LoadedTable& t);

// The robots check alone: same count and names in the same order. Empty
// string if they match.
std::string RobotMismatch(const LoadedTable& next, const LoadedTable& live);

}  // namespace ctab::dds

#endif  // CTAB_RUNTIME_DDS_VERSION_CHECK_H_
