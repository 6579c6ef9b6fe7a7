// ctab ask --cell NAME [--input FILE]: `ctab query` answered by a running
// `ctab serve` over DDS instead of a local table file. Same input lines and
// the same answer tokens (common/query_text.h); a query the service does
// not answer prints "unknown REASON (hold)". Compiled into ctab only when
// ctab_dds is built (runtime/dds/CMakeLists.txt adds this file to the ctab
// target).
//
// The client has no table, so the names in "collision a-b" and "outside
// name" come from the server's status (ServerStatus: robot names,
// workspace boxes and pairs of the live table, docs/dds-protocol.md
// section 8), matched to each reply by its table hash.
#include <dds/dds.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/cli/cli.h"
#include "common/query_text.h"
#include "ctab/ctab.h"
#include "ctab_dds.h"  // generated from schemas/ctab_dds.idl
#include "runtime/dds/client.h"
#include "runtime/dds/ctab_dds_client.h"
#include "runtime/dds/dds_env.h"
#include "runtime/tools/commands.h"

namespace ctab::cli {

namespace {

using ::ctab::dds::Client;
using ::ctab::dds::ClientOptions;

// What a reply's pair mask and an outside answer mean: one live table's
// layout as a server announces it.
struct Layout {
  int robots = 0;
  std::vector<std::string> robot_names;
  std::vector<double> lo, hi;           // 3 per robot
  std::vector<std::string> pair_names;  // "a-b", bit k of the pair mask
};

Layout LayoutOf(const ctab_dds_ServerStatus& s) {
  Layout l;
  l.robots = s.robot_count;
  for (int r = 0; r < l.robots; ++r) {
    const char* n = s.robot_names[r].name;
    std::string name(n, strnlen(n, sizeof s.robot_names[r].name));
    // A name longer than the IDL's bound comes as "": name it by index.
    l.robot_names.push_back(name.empty() ? "robot" + std::to_string(r) : name);
  }
  l.lo.assign(s.workspace_min, s.workspace_min + 3 * l.robots);
  l.hi.assign(s.workspace_max, s.workspace_max + 3 * l.robots);
  for (int k = 0; k < s.pair_count; ++k) {
    const int a = s.pair_robot_a[k], b = s.pair_robot_b[k];
    if (a >= l.robots || b >= l.robots) return Layout{};  // inconsistent: unusable
    l.pair_names.push_back(l.robot_names[a] + "-" + l.robot_names[b]);
  }
  return l;
}

// The layouts of the cell's live tables by content hash, read from the
// status topic (transient-local: a new reader gets every server's newest).
class Layouts {
 public:
  Layouts(dds_entity_t reader, std::string cell) : reader_(reader), cell_(std::move(cell)) {}

  // Takes every status sample available.
  void Poll() {
    constexpr int kBatch = 8;
    ctab_dds_ServerStatus samples[kBatch];
    void* ptrs[kBatch];
    dds_sample_info_t infos[kBatch];
    for (int i = 0; i < kBatch; ++i) ptrs[i] = &samples[i];
    for (;;) {
      const dds_return_t n = dds_take(reader_, ptrs, infos, kBatch, kBatch);
      if (n <= 0) return;
      for (int i = 0; i < n; ++i) {
        const ctab_dds_ServerStatus& s = samples[i];
        if (!infos[i].valid_data || !s.has_table || s.robot_count == 0) continue;
        if (std::string(s.cell, strnlen(s.cell, sizeof s.cell)) != cell_) continue;
        Layout l = LayoutOf(s);
        if (l.robots == 0) continue;
        newest_hash_ = s.live_hash;
        by_hash_[s.live_hash] = std::move(l);
      }
    }
  }

  // The layout of the table with this hash, polling the topic until
  // `deadline` if it is not known yet (a swap the status has not shown).
  const Layout* Find(uint64_t hash, std::chrono::steady_clock::time_point deadline) {
    for (;;) {
      Poll();
      auto it = by_hash_.find(hash);
      if (it != by_hash_.end()) return &it->second;
      if (std::chrono::steady_clock::now() >= deadline) return nullptr;
      dds_sleepfor(DDS_MSECS(20));
    }
  }

  // Any live table's layout (the newest seen): how many robots a query has.
  const Layout* Newest() const {
    auto it = by_hash_.find(newest_hash_);
    return it == by_hash_.end() ? nullptr : &it->second;
  }

 private:
  dds_entity_t reader_;
  std::string cell_;
  std::map<uint64_t, Layout> by_hash_;
  uint64_t newest_hash_ = 0;
};

// The answer line of one reply, as `ctab query` prints it for the same
// answer; "unknown ..." where the service gave none.
std::string AnswerLine(const dds::QueryResult& r, const std::vector<double>& tcp,
                       Layouts& layouts, int deadline_ms) {
  std::vector<std::string> names;
  const auto layout_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  switch (r.status) {
    case CTAB_FREE:
      return FormatAnswer(AnswerKind::kFree, names);
    case CTAB_COLLISION: {
      const Layout* l = layouts.Find(r.table_hash, layout_deadline);
      for (int k = 0; k < 64; ++k) {
        if (!((r.pairs >> k) & 1)) continue;
        names.push_back(l != nullptr && k < static_cast<int>(l->pair_names.size())
                            ? l->pair_names[k]
                            : "pair" + std::to_string(k));
      }
      return FormatAnswer(AnswerKind::kCollision, names);
    }
    case CTAB_E_OUTSIDE: {
      if (const Layout* l = layouts.Find(r.table_hash, layout_deadline)) {
        for (int rb = 0; rb < l->robots; ++rb) {
          for (int a = 0; a < 3; ++a) {
            const double v = tcp[3 * rb + a];
            if (!(v >= l->lo[3 * rb + a] && v <= l->hi[3 * rb + a])) {
              names.push_back(l->robot_names[rb]);
              break;
            }
          }
        }
      }
      return FormatAnswer(AnswerKind::kOutside, names);
    }
    case CTAB_DDS_UNKNOWN:
      return "unknown no reply within " + std::to_string(deadline_ms) + " ms (hold)";
    case ctab_dds_kStatusNoTable:
      return "unknown the server has no table (hold)";
    case ctab_dds_kStatusWrongCell:
      return "unknown the server serves another cell (hold)";
    case ctab_dds_kStatusBadRobots:
      return "unknown the live table has another robot count (hold)";
    default:
      return FormatAnswer(AnswerKind::kInvalid, names, ctab_strerror(r.status));
  }
}

}  // namespace

int RunAsk(int argc, char** argv) {
  std::string cell, input_path, config;
  int domain = 0, deadline_ms = 1000, wait_ms = 5000;
  auto app = MakeApp(
      "ctab ask",
      "Asks a running `ctab serve --cell NAME` the collision queries of ctab query:\n"
      "the same input lines (3 numbers per robot, TCP x y z in that robot's base\n"
      "frame, config order; '#' starts a comment line) and the same answers:\n"
      "  free | collision a-b [c-d ...] | outside name [...] | invalid reason\n"
      "A query the service does not answer by --deadline prints\n"
      "  unknown REASON (hold)\n"
      "and the exit code is then 1. Reads standard input unless --input FILE.");
  AddCell(*app, &cell)->required();
  app->add_option("--input", input_path, "read the queries from FILE (default: standard input)")
      ->type_name("FILE");
  AddDomain(*app, &domain);
  AddDdsConfig(*app, &config);
  app->add_option("--deadline", deadline_ms,
                  "wait at most MS for each answer, then print unknown (default 1000)")
      ->check(IntRange(1, 3600000))
      ->type_name("MS");
  app->add_option("--wait", wait_ms,
                  "wait at most MS for a server of the cell with a table (default 5000)")
      ->check(IntRange(1, 3600000))
      ->type_name("MS");
  if (auto rc = Parse(*app, argc, argv)) return *rc;
  if (cell.empty() || cell.size() > ctab_dds_kMaxCellName) {
    std::fprintf(stderr, "ctab ask: --cell must have 1..%u characters\n",
                 static_cast<unsigned>(ctab_dds_kMaxCellName));
    return kExitUsage;
  }

  std::ifstream file;
  std::istream* in = &std::cin;
  if (!input_path.empty()) {
    file.open(input_path);
    if (!file) {
      std::fprintf(stderr, "ctab ask: cannot read %s: %s\n", input_path.c_str(), std::strerror(errno));
      return kExitFailure;
    }
    in = &file;
  }

  const dds::DdsOptions dds_options{domain, config};
  auto pp = dds::CreateParticipant(dds_options);
  if (!pp.ok()) {
    std::fprintf(stderr, "ctab ask: %s\n", pp.status().message().c_str());
    return kExitFailure;
  }
  const dds_entity_t participant = *pp;
  struct Deleter {
    dds_entity_t e;
    ~Deleter() { dds_delete(e); }
  } delete_participant{participant};

  dds_entity_t st = dds_create_topic(participant, &ctab_dds_ServerStatus_desc,
                                     dds::kServerStatusTopic, nullptr, nullptr);
  dds_qos_t* q = dds::StatusQos();
  dds_entity_t status_reader = st < 0 ? st : dds_create_reader(participant, st, q, nullptr);
  dds_delete_qos(q);
  if (status_reader < 0) {
    std::fprintf(stderr, "ctab ask: %s\n", dds::DdsError("create status reader", status_reader).c_str());
    return kExitFailure;
  }
  Layouts layouts(status_reader, cell);

  ClientOptions co;
  co.cell = cell;
  co.dds = dds_options;
  co.participant = participant;
  co.deadline = std::chrono::milliseconds(deadline_ms);
  // A command line tool: every query waits its deadline, even after misses.
  co.lost_after_misses = 1 << 30;
  co.log = false;
  auto client = Client::Connect(co);
  if (!client.ok()) {
    std::fprintf(stderr, "ctab ask: %s\n", client.status().message().c_str());
    return kExitFailure;
  }
  const auto wait_end = std::chrono::steady_clock::now() + std::chrono::milliseconds(wait_ms);
  if (!(*client)->WaitForService(std::chrono::milliseconds(wait_ms)).ok()) {
    std::fprintf(stderr, "ctab ask: no server of cell '%s' answers on domain %d within %d ms\n",
                 cell.c_str(), domain, wait_ms);
    return kExitFailure;
  }
  const Layout* first = nullptr;
  for (;;) {
    layouts.Poll();
    first = layouts.Newest();
    if (first != nullptr || std::chrono::steady_clock::now() >= wait_end) break;
    dds_sleepfor(DDS_MSECS(20));
  }
  if (first == nullptr) {
    std::fprintf(stderr, "ctab ask: the server of cell '%s' has no table (no status with one "
                 "within %d ms)\n", cell.c_str(), wait_ms);
    return kExitFailure;
  }
  const int robots = first->robots;

  std::string line, out;
  std::vector<std::string> none;
  uint64_t asked = 0, unknown = 0;
  while (std::getline(*in, line)) {
    ParsedLine p = ParseQueryLine(line, robots);
    if (p.kind == LineKind::kSkip) continue;
    if (p.kind == LineKind::kInvalid) {
      out = FormatAnswer(AnswerKind::kInvalid, none, p.reason);
    } else {
      ++asked;
      auto r = (*client)->Query(p.values.data(), robots, nullptr);
      if (!r.ok()) {
        std::fprintf(stderr, "ctab ask: %s\n", r.status().message().c_str());
        return kExitFailure;
      }
      out = AnswerLine(*r, p.values, layouts, deadline_ms);
      if (out.rfind("unknown", 0) == 0) ++unknown;
    }
    out += '\n';
    std::fwrite(out.data(), 1, out.size(), stdout);
  }
  if (std::fflush(stdout) != 0) return kExitFailure;
  if (unknown > 0) {
    std::fprintf(stderr, "ctab ask: %llu of %llu queries unanswered (unknown: hold)\n",
                 static_cast<unsigned long long>(unknown), static_cast<unsigned long long>(asked));
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace ctab::cli
