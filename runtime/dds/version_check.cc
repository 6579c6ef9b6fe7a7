#include "runtime/dds/version_check.h"

namespace ctab::dds {

std::string RobotMismatch(const LoadedTable& next, const LoadedTable& live) {
  if (next.robot_count() != live.robot_count()) {
    return "robot count " + std::to_string(next.robot_count()) + " != live table's " +
           std::to_string(live.robot_count());
  }
  for (int r = 0; r < next.robot_count(); ++r) {
    if (next.robot_names[r] != live.robot_names[r]) {
      return "robot " + std::to_string(r) + " is '" + next.robot_names[r] +
             "', live table has '" + live.robot_names[r] + "'";
    }
  }
  return "";
}

VersionDecision CheckVersion(const VersionCandidate& c, const std::string& server_cell,
                             const LoadedTable* live) {
  VersionDecision d;
  std::string v = "version " + std::to_string(c.version) + ": ";
  if (c.cell != server_cell) {
    d.reason = v + "for cell '" + c.cell + "', this server serves '" + server_cell + "'";
    return d;
  }
  if (live != nullptr) {
    if (c.version == live->version && c.content_hash == live->content_hash) {
      d.verdict = Verdict::kAlreadyLive;
      d.reason = v + "already live";
      return d;
    }
    if (c.version <= live->version) {
      d.reason = v + "not newer than live version " + std::to_string(live->version);
      return d;
    }
  }
  if (c.bytes == nullptr || c.size == 0) {
    d.reason = v + "empty table bytes";
    return d;
  }
  ctab_table* t = nullptr;
  int rc = ctab_open_memory(c.bytes, c.size, &t);
  if (rc != 0) {
    const char* detail = ctab_last_error_detail();
    d.reason = v + "open failed: " + ctab_strerror(rc) +
               (detail != nullptr && detail[0] != '\0' ? std::string(" (") + detail + ")" : "");
    return d;
  }
  std::unique_ptr<LoadedTable> next = MakeLoadedTable(t, c.version, c.size);
  if (next->content_hash != c.content_hash) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "content hash %016llx != announced %016llx",
                  static_cast<unsigned long long>(next->content_hash),
                  static_cast<unsigned long long>(c.content_hash));
    d.reason = v + buf;
    return d;
  }
  if (next->cell != server_cell) {
    d.reason = v + "table is for cell '" + next->cell + "', this server serves '" + server_cell + "'";
    return d;
  }
  if (live != nullptr) {
    std::string m = RobotMismatch(*next, *live);
    if (!m.empty()) {
      d.reason = v + m;
      return d;
    }
  }
  d.verdict = Verdict::kAccept;
  d.table = std::move(next);
  return d;
}

}  // namespace ctab::dds
