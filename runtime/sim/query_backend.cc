#include "runtime/sim/query_backend.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>

#include "ctab/ctab.h"
#include "runtime/dds/client.h"
#include "runtime/dds/ctab_dds_client.h"
#include "runtime/dds/dds_env.h"

namespace ctab::sim {

namespace {

// "two-valued table" or "three-valued table" from the format version (byte
// 8, little endian) of a file ctab_open already verified: version 3 is
// three-valued (schemas/table_format.md), 1 and 2 two-valued.
std::string CellsKind(const std::string& path) {
  unsigned char h[12] = {};
  std::ifstream in(path, std::ios::binary);
  in.read(reinterpret_cast<char*>(h), sizeof h);
  const uint32_t version = h[8] | h[9] << 8 | h[10] << 16 | static_cast<uint32_t>(h[11]) << 24;
  return version >= 3 ? "three-valued table" : "two-valued table";
}

class LocalBackend : public QueryBackend {
 public:
  LocalBackend(ctab_table* t, std::string kind) : t_(t), kind_(std::move(kind)) {
    latencies_.reserve(1 << 20);
  }
  ~LocalBackend() override { ctab_close(t_); }
  void Run(MotionQuery* q, int n) override {
    for (int i = 0; i < n; ++i) {
      int64_t t0 = dds::MonotonicNs();
      q[i].status = ctab_query_motion(t_, q[i].from, q[i].to, &q[i].pairs);
      latencies_.push_back(dds::MonotonicNs() - t0);
    }
  }
  std::string Describe() const override { return "in process (C API), " + kind_; }

 private:
  ctab_table* t_;
  std::string kind_;
};

class DdsBackend : public QueryBackend {
 public:
  DdsBackend(std::unique_ptr<dds::Client> c, const DdsBackendOptions& o)
      : client_(std::move(c)),
        robots_(o.robots),
        domain_(o.domain),
        budget_ns_(o.cycle_budget.count()),
        spin_us_(std::chrono::duration_cast<std::chrono::microseconds>(o.spin).count()) {
    latencies_.reserve(1 << 20);
    to_server_.reserve(1 << 20);
    from_server_.reserve(1 << 20);
    BeginCycle();
  }
  void BeginCycle() override { cycle_end_ns_ = dds::MonotonicNs() + budget_ns_; }
  void Run(MotionQuery* q, int n) override {
    uint64_t seqs[16];
    // Batches are small (a few queries per robot); larger ones go in chunks.
    for (int base = 0; base < n; base += 16) {
      int m = std::min(16, n - base);
      for (int i = 0; i < m; ++i) {
        auto s = client_->Send(q[base + i].from, robots_, q[base + i].to);
        seqs[i] = s.ok() ? *s : 0;
        if (!s.ok() && first_failure_.empty()) {
          first_failure_ = "a query could not be sent: " + s.status().ToString();
        }
      }
      for (int i = 0; i < m; ++i) {
        MotionQuery& mq = q[base + i];
        if (seqs[i] == 0) {
          mq.status = CTAB_E_INVALID;
          ++failures_;
          continue;
        }
        // What is left of the cycle's budget (0: only what has arrived).
        const int64_t start = dds::MonotonicNs();
        const int64_t left = std::max<int64_t>(0, cycle_end_ns_ - start);
        auto r = client_->Collect(seqs[i], std::chrono::nanoseconds(left));
        if (!r.ok()) {
          mq.status = CTAB_E_INVALID;
          ++failures_;
          if (first_failure_.empty()) {
            first_failure_ = "query " + std::to_string(seqs[i]) + ": " + r.status().ToString();
          }
          continue;
        }
        mq.status = r->status;
        mq.pairs = r->pairs;
        mq.table_version = r->table_version;
        mq.table_hash = r->table_hash;
        mq.disagreed = r->disagreed;
        if (r->status == CTAB_DDS_UNKNOWN) {
          ++failures_;
          NoteUnknown(seqs[i], start, left);
          continue;
        }
        latencies_.push_back(r->receive_ns - r->send_ns);
        to_server_.push_back(r->server_receive_ns - r->send_ns);
        from_server_.push_back(r->receive_ns - r->server_send_ns);
      }
    }
  }
  std::string Describe() const override {
    std::string d = "over DDS (domain " + std::to_string(domain_) + ", cell " + client_->cell();
    if (!client_->realtime_summary().empty()) d += "; " + client_->realtime_summary();
    if (spin_us_ > 0) d += "; busy-poll " + std::to_string(spin_us_) + " us";
    return d + ")";
  }
  uint64_t deadline_misses() const override { return client_->deadline_misses(); }
  uint64_t lost_events() const override { return client_->lost_events(); }
  double seconds_lost() const override {
    return std::chrono::duration<double>(client_->time_lost()).count();
  }
  bool service_lost() const override { return client_->service_lost(); }
  std::optional<dds::ReplyCounts> SettleReplies(std::chrono::nanoseconds grace) override {
    auto n = client_->Settle(grace);
    if (!n.ok()) return std::nullopt;
    return *n;
  }

 private:
  // Only the first: a run held by a lost service misses thousands.
  void NoteUnknown(uint64_t seq, int64_t start_ns, int64_t budget_ns) {
    if (!first_failure_.empty()) return;
    const int64_t now = dds::MonotonicNs();
    char text[256];
    std::snprintf(text, sizeof text,
                  "query %llu: unknown after %.3f ms of a %.3f ms budget, %.3f s into the run "
                  "(%s)",
                  static_cast<unsigned long long>(seq), static_cast<double>(now - start_ns) * 1e-6,
                  static_cast<double>(budget_ns) * 1e-6,
                  static_cast<double>(now - created_ns_) * 1e-9,
                  client_->service_lost() ? "service lost" : "deadline missed");
    first_failure_ = text;
  }

  std::unique_ptr<dds::Client> client_;
  int robots_;
  int domain_;
  int64_t budget_ns_;
  int64_t spin_us_;
  int64_t cycle_end_ns_ = 0;
  int64_t created_ns_ = dds::MonotonicNs();
};

}  // namespace

Status CheckTableMatchesConfig(const std::string& table_path, const CellConfig& config) {
  ctab_table* t = nullptr;
  int rc = ctab_open(table_path.c_str(), &t);
  if (rc != 0) {
    return Status::Corrupt(table_path + ": " + ctab_strerror(rc) + " " + ctab_last_error_detail());
  }
  std::string diff;
  auto note = [&diff](const std::string& what) {
    if (!diff.empty()) diff += "; ";
    diff += what;
  };
  const uint64_t have = ctab_config_hash(t), want_hash = ConfigHash(config);
  if (have != want_hash) {
    char buf[80];
    std::snprintf(buf, sizeof buf, "config hash %016llx (config: %016llx)",
                  static_cast<unsigned long long>(have), static_cast<unsigned long long>(want_hash));
    note(buf);
  }
  if (config.cell != ctab_cell_name(t)) {
    note(std::string("cell '") + ctab_cell_name(t) + "' (config: '" + config.cell + "')");
  }
  uint32_t g[3] = {};
  if (ctab_grid(t, g) == 0 && (g[0] != config.grid[0] || g[1] != config.grid[1] || g[2] != config.grid[2])) {
    note("grid " + std::to_string(g[0]) + "x" + std::to_string(g[1]) + "x" + std::to_string(g[2]) +
         " (config: " + std::to_string(config.grid[0]) + "x" + std::to_string(config.grid[1]) + "x" +
         std::to_string(config.grid[2]) + ")");
  }
  const int n = ctab_robot_count(t);
  std::string names, want;
  for (int r = 0; r < n; ++r) {
    if (r > 0) names += ',';
    names += ctab_robot_name(t, r);
  }
  for (size_t r = 0; r < config.robots.size(); ++r) {
    if (r > 0) want += ',';
    want += config.robots[r].name;
  }
  if (names != want) note("robots " + names + " (config: " + want + ")");
  ctab_close(t);
  if (diff.empty()) return Status::Ok();
  return Status::Mismatch(table_path + " was built from another model than the config: " + diff);
}

Result<std::unique_ptr<QueryBackend>> MakeLocalBackend(const std::string& table_path,
                                                       int robots) {
  ctab_table* t = nullptr;
  int rc = ctab_open(table_path.c_str(), &t);
  if (rc != 0) {
    return Status::Corrupt(table_path + ": " + ctab_strerror(rc) + " " + ctab_last_error_detail());
  }
  if (ctab_robot_count(t) != robots) {
    ctab_close(t);
    return Status::Mismatch(table_path + ": table has a different robot count than the config");
  }
  return std::unique_ptr<QueryBackend>(new LocalBackend(t, CellsKind(table_path)));
}

Result<std::unique_ptr<QueryBackend>> MakeDdsBackend(const DdsBackendOptions& options,
                                                     bool* found_server) {
  dds::ClientOptions o;
  o.cell = options.cell;
  o.dds.domain = options.domain;
  o.dds.config_path = options.config;
  o.deadline = options.cycle_budget;
  o.lost_after_misses = options.lost_after_misses;
  o.log = options.log;
  o.realtime = options.realtime;
  o.spin = options.spin;
  auto c = dds::Client::Connect(o);
  if (!c.ok()) return c.status();
  // No server in time is no error: the client starts lost and the cell runs held.
  Status s = (*c)->WaitForService(options.connect_timeout);
  if (found_server != nullptr) *found_server = s.ok();
  return std::unique_ptr<QueryBackend>(new DdsBackend(std::move(*c), options));
}

}  // namespace ctab::sim
