#include "runtime/sim/query_backend.h"

#include <chrono>

#include "ctab/ctab.h"
#include "runtime/dds/client.h"
#include "runtime/dds/dds_env.h"

namespace ctab::sim {

namespace {

class LocalBackend : public QueryBackend {
 public:
  explicit LocalBackend(ctab_table* t) : t_(t) { latencies_.reserve(1 << 20); }
  ~LocalBackend() override { ctab_close(t_); }
  void Run(MotionQuery* q, int n) override {
    for (int i = 0; i < n; ++i) {
      int64_t t0 = dds::MonotonicNs();
      q[i].status = ctab_query_motion(t_, q[i].from, q[i].to, &q[i].pairs);
      latencies_.push_back(dds::MonotonicNs() - t0);
    }
  }
  std::string Describe() const override { return "in process (C API)"; }

 private:
  ctab_table* t_;
};

class DdsBackend : public QueryBackend {
 public:
  DdsBackend(std::unique_ptr<dds::Client> c, int robots, int domain, int timeout_ms)
      : client_(std::move(c)), robots_(robots), domain_(domain), timeout_ms_(timeout_ms) {
    latencies_.reserve(1 << 20);
  }
  void Run(MotionQuery* q, int n) override {
    uint64_t seqs[16];
    // Batches are small (a few queries per robot); larger ones go in chunks.
    for (int base = 0; base < n; base += 16) {
      int m = std::min(16, n - base);
      for (int i = 0; i < m; ++i) {
        auto s = client_->Send(q[base + i].from, robots_, q[base + i].to);
        seqs[i] = s.ok() ? *s : 0;
      }
      for (int i = 0; i < m; ++i) {
        MotionQuery& mq = q[base + i];
        if (seqs[i] == 0) {
          mq.status = CTAB_E_INVALID;
          ++failures_;
          continue;
        }
        // A miss means the server is gone or stalled: the cycle treats it
        // as a collision.
        auto r = client_->Collect(seqs[i], std::chrono::milliseconds(timeout_ms_));
        if (!r.ok()) {
          mq.status = CTAB_E_INVALID;
          ++failures_;
          continue;
        }
        mq.status = r->status;
        mq.pairs = r->pairs;
        latencies_.push_back(r->receive_ns - r->send_ns);
      }
    }
  }
  std::string Describe() const override {
    return "over DDS (domain " + std::to_string(domain_) + ", cell " + client_->cell() + ")";
  }

 private:
  std::unique_ptr<dds::Client> client_;
  int robots_;
  int domain_;
  int timeout_ms_;
};

}  // namespace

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
  return std::unique_ptr<QueryBackend>(new LocalBackend(t));
}

Result<std::unique_ptr<QueryBackend>> MakeDdsBackend(const std::string& cell, int robots,
                                                     int domain, const std::string& config,
                                                     int reply_timeout_ms) {
  dds::ClientOptions o;
  o.cell = cell;
  o.dds.domain = domain;
  o.dds.config_path = config;
  auto c = dds::Client::Connect(o);
  if (!c.ok()) return c.status();
  Status s = (*c)->WaitForService(std::chrono::seconds(20));
  if (!s.ok()) return s;
  return std::unique_ptr<QueryBackend>(new DdsBackend(std::move(*c), robots, domain, reply_timeout_ms));
}

}  // namespace ctab::sim
