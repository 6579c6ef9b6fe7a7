// DDS service benchmarks on configs/dds-loopback.xml, ours and ddsperf side
// by side in one run: RoundTrip/{ours,ddsperf}/{back_to_back,1kHz} (a
// ctab-serve child vs `ddsperf ping` / `pong` with our query's size, both as
// the median over seconds of per-second percentiles; ours also over all
// samples), Integrity (1e5 queries from two pipelining clients),
// VersionDelivery/MiB (spawn of a late-joining ctab-serve until the status
// topic reports the version live) and HotSwapUnderLoad (a new version every
// second for 10 s under two clients).
// Run: make bench (ci/bench), or build/tests/bench/dds_bench (needs ddsperf
// on PATH); CTAB_BENCH_KEEP=1 keeps the logs.
// Invariant: its own domain and discovery tag, one config for both sides,
// every Integrity reply compared with ctab_query in process. Targets: p50
// within 1.3x of ddsperf's, p99 within 2x, no lost or misrouted reply, no
// failed query across hot swaps.
// History and figures: docs/benchmarks.md.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <thread>

#include "ctab/ctab.h"
#include "ctab_dds.h"
#include "runtime/dds/client.h"
#include "runtime/dds/publisher.h"
#include "tests/dds/test_tables.h"

extern char** environ;

namespace ctab::dds {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kCell = "test_cell";
int g_domain = 0;
std::string g_config;
fs::path g_dir;

// A child process, killed (SIGTERM) and reaped on destruction.
class Child {
 public:
  Child(const std::vector<std::string>& args, const std::string& out_file) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    if (posix_spawnp(&pid_, argv[0], &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~Child() { Stop(); }
  void Stop() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    int st;
    waitpid(pid_, &st, 0);
    pid_ = -1;
  }
  // Waits for the child to exit by itself.
  void Wait() {
    if (pid_ <= 0) return;
    int st;
    waitpid(pid_, &st, 0);
    pid_ = -1;
  }
  bool ok() const { return pid_ > 0; }

 private:
  pid_t pid_ = -1;
};

std::string ServeBinary() { return std::string(CTAB_BINARY_DIR) + "/runtime/dds/ctab-serve"; }

std::string WriteTable(const std::string& name, const std::string& bytes) {
  std::string p = (g_dir / name).string();
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

double Pct(std::vector<int64_t> v, double p) {
  if (v.empty()) return 0;
  size_t k = static_cast<size_t>(p * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return static_cast<double>(v[k]) / 1000.0;
}

std::unique_ptr<Client> Connect() {
  ClientOptions o;
  o.cell = kCell;
  o.dds.domain = g_domain;
  o.dds.config_path = g_config;
  auto c = Client::Connect(o);
  if (!c.ok() || !(*c)->WaitForService(20s).ok()) return nullptr;
  return std::move(*c);
}

// Reference results of our measurements, for the summary.
std::map<std::string, double> g_results;

void RoundTripOurs(benchmark::State& state) {
  const bool paced = state.range(0) != 0;
  const std::string table = WriteTable("rt.ctab", testing::MakeTable({.cell = kCell}));
  Child server({ServeBinary(), "--cell", kCell, "--table", table, "--domain",
                std::to_string(g_domain), "--config", g_config, "--quiet"},
               (g_dir / "serve_rt.log").string());
  auto client = Connect();
  if (!client) {
    state.SkipWithError("no service");
    return;
  }
  uint64_t seed = 5;
  std::vector<double> tcp = testing::RandomTcp(2, &seed);
  for (int i = 0; i < 2000; ++i) (void)client->Query(tcp.data(), 2, nullptr, 1s);  // warm up
  // Back to back: 60000 queries (several seconds, for per-second bins).
  const int n = paced ? 6000 : 60000;
  std::vector<int64_t> rtt, sent;
  rtt.reserve(n);
  sent.reserve(n);
  int lost = 0;
  for (auto _ : state) {
    auto next = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) {
      if (paced) {
        next += 1ms;
        std::this_thread::sleep_until(next);
      }
      auto r = client->Query(tcp.data(), 2, nullptr, 1s);
      if (!r.ok()) {
        ++lost;
        continue;
      }
      rtt.push_back(r->receive_ns - r->send_ns);
      sent.push_back(r->send_ns);
    }
  }
  // Like for like with ddsperf: percentiles per second of sending, then the
  // median over the seconds (ddsperf's statistic); also over all samples.
  std::vector<double> p50s, p99s;
  for (size_t i = 0; i < rtt.size();) {
    size_t j = i;
    while (j < rtt.size() && sent[j] - sent[i] < 1000000000) ++j;
    if (j - i >= 100) {  // a second with enough samples for a p99
      std::vector<int64_t> bin(rtt.begin() + static_cast<long>(i), rtt.begin() + static_cast<long>(j));
      p50s.push_back(Pct(bin, 0.5));
      p99s.push_back(Pct(bin, 0.99));
    }
    i = j;
  }
  std::sort(p50s.begin(), p50s.end());
  std::sort(p99s.begin(), p99s.end());
  double m50 = p50s.empty() ? Pct(rtt, 0.5) : p50s[p50s.size() / 2];
  double m99 = p99s.empty() ? Pct(rtt, 0.99) : p99s[p99s.size() / 2];
  state.counters["p50_us"] = m50;
  state.counters["p99_us"] = m99;
  state.counters["all_p50_us"] = Pct(rtt, 0.5);
  state.counters["all_p99_us"] = Pct(rtt, 0.99);
  state.counters["all_p999_us"] = Pct(rtt, 0.999);
  state.counters["lost"] = lost;
  state.counters["n"] = static_cast<double>(rtt.size());
  std::string key = paced ? "1kHz" : "back_to_back";
  g_results["ours_p50_" + key] = m50;
  g_results["ours_p99_" + key] = m99;
  g_results["ours_all_p999_us_" + key] = Pct(rtt, 0.999);
}

// ddsperf's per-second lines: "... 50% 18.400us 90% 38.391us 99% 80.183us ...".
double ParseUs(const std::string& num, const std::string& unit) {
  double v = std::stod(num);
  if (unit == "ms") return v * 1000;
  if (unit == "ns") return v / 1000;
  if (unit == "s") return v * 1e6;
  return v;
}

void RoundTripDdsperf(benchmark::State& state) {
  const bool paced = state.range(0) != 0;
  const int seconds = paced ? 6 : 6;
  // Payload: our Query sample's size (the KS topic's total, >= 12).
  const std::string size = std::to_string(sizeof(ctab_dds_Query));
  const std::string dom = std::to_string(g_domain);
  const std::string pong_log = (g_dir / "pong.log").string(), ping_log = (g_dir / "ping.log").string();
  std::vector<double> p50, p99;
  for (auto _ : state) {
    Child pong({"ddsperf", "-D", std::to_string(seconds + 3), "-i", dom, "pong", "waitset"}, pong_log);
    std::this_thread::sleep_for(300ms);
    std::vector<std::string> ping = {"ddsperf", "-D", std::to_string(seconds), "-i", dom, "ping"};
    if (paced) ping.push_back("1kHz");
    for (const char* a : {"size", size.c_str(), "waitset"}) ping.push_back(a);
    Child pinger(ping, ping_log);
    if (!pong.ok() || !pinger.ok()) {
      state.SkipWithError("cannot run ddsperf (cyclonedds-tools)");
      return;
    }
    pinger.Wait();
  }
  std::ifstream in(ping_log);
  std::string line;
  std::regex re(R"(50% ([0-9.]+)(us|ms|ns|s) 90% [0-9.]+\w+ 99% ([0-9.]+)(us|ms|ns|s))");
  int lines = 0;
  while (std::getline(in, line)) {
    std::smatch m;
    // Skip the first second (discovery, warm-up).
    if (std::regex_search(line, m, re) && lines++ > 0) {
      p50.push_back(2 * ParseUs(m[1], m[2]));  // ddsperf prints RTT / 2
      p99.push_back(2 * ParseUs(m[3], m[4]));
    }
  }
  if (p50.empty()) {
    state.SkipWithError(("no ddsperf latency lines in " + ping_log).c_str());
    return;
  }
  std::sort(p50.begin(), p50.end());
  std::sort(p99.begin(), p99.end());
  state.counters["p50_us"] = p50[p50.size() / 2];
  state.counters["p99_us"] = p99[p99.size() / 2];
  state.counters["seconds"] = static_cast<double>(p50.size());
  std::string key = paced ? "1kHz" : "back_to_back";
  g_results["ddsperf_p50_" + key] = p50[p50.size() / 2];
  g_results["ddsperf_p99_" + key] = p99[p99.size() / 2];
}

void Integrity(benchmark::State& state) {
  const std::string bytes = testing::MakeTable({.cell = kCell});
  ctab_table* ref = nullptr;
  ctab_open_memory(bytes.data(), bytes.size(), &ref);
  const std::string table = WriteTable("int.ctab", bytes);
  // Two pipelining clients of one participant go faster than the default
  // per-participant query rate: no rate limit here (flood_test has its own).
  Child server({ServeBinary(), "--cell", kCell, "--table", table, "--domain",
                std::to_string(g_domain), "--config", g_config, "--max-query-rate", "0", "--quiet"},
               (g_dir / "serve_int.log").string());
  std::atomic<uint64_t> lost{0}, wrong{0}, misrouted{0}, answered{0};
  for (auto _ : state) {
    std::vector<std::thread> threads;
    for (int c = 0; c < 2; ++c) {
      threads.emplace_back([&, c] {
        auto client = Connect();
        if (!client) {
          lost += 50000;
          return;
        }
        uint64_t seed = 100 + c;
        const int kDepth = 16;
        for (int done = 0; done < 50000; done += kDepth) {
          std::vector<double> tcps[kDepth];
          uint64_t seqs[kDepth];
          for (int k = 0; k < kDepth; ++k) {
            tcps[k] = testing::RandomTcp(2, &seed);
            if (k % 3 == 0) {  // into the test table's colliding band
              tcps[k][0] = 0.39;
              tcps[k][3] = -0.39;
              tcps[k][4] = tcps[k][1];
            }
            auto s = client->Send(tcps[k].data(), 2, nullptr);
            seqs[k] = s.ok() ? *s : 0;
          }
          for (int k = 0; k < kDepth; ++k) {
            auto r = client->Collect(seqs[k], 2s);
            if (!r.ok()) {
              ++lost;
              continue;
            }
            ++answered;
            uint64_t pairs = 0;
            int expect = ctab_query(ref, tcps[k].data(), &pairs);
            if (expect != CTAB_COLLISION) pairs = 0;
            if (r->status != expect || r->pairs != pairs || r->seq != seqs[k]) ++wrong;
          }
        }
        misrouted += client->misrouted();
      });
    }
    for (auto& t : threads) t.join();
  }
  ctab_close(ref);
  state.counters["answered"] = static_cast<double>(answered.load());
  state.counters["lost"] = static_cast<double>(lost.load());
  state.counters["wrong"] = static_cast<double>(wrong.load());
  state.counters["misrouted"] = static_cast<double>(misrouted.load());
  g_results["integrity_lost"] = static_cast<double>(lost.load());
  g_results["integrity_wrong"] = static_cast<double>(wrong.load() + misrouted.load());
}

// Waits until some server of kCell reports `version` live on the status
// topic; returns seconds since t0, or -1 after the timeout.
double WaitLive(dds_entity_t reader, uint64_t version, std::chrono::steady_clock::time_point t0,
                std::chrono::seconds timeout) {
  while (std::chrono::steady_clock::now() - t0 < timeout) {
    void* ptrs[8] = {nullptr};
    dds_sample_info_t infos[8];
    dds_return_t n = dds_take(reader, ptrs, infos, 8, 8);
    bool live = false;
    for (int i = 0; i < n; ++i) {
      auto* s = static_cast<ctab_dds_ServerStatus*>(ptrs[i]);
      if (infos[i].valid_data && s->live_version == version) live = true;
    }
    if (n > 0) dds_return_loan(reader, ptrs, n);
    if (live) return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::this_thread::sleep_for(1ms);
  }
  return -1;
}

void VersionDelivery(benchmark::State& state) {
  const int mib = static_cast<int>(state.range(0));
  // ~9 bytes per code (8 code + 1 level); 0 MiB = the tiny pattern table.
  testing::TestTableSpec spec{.cell = kCell, .grid_cells = 1024,
                              .fill_codes = static_cast<uint64_t>(mib) * 1048576 / 9};
  if (mib == 0) spec = {.cell = kCell};
  const std::string bytes = testing::MakeTable(spec);
  DdsOptions o{g_domain, g_config};
  auto pp = CreateParticipant(o);
  auto pub = TablePublisher::Create(o, *pp);
  dds_entity_t t = dds_create_topic(*pp, &ctab_dds_ServerStatus_desc, kServerStatusTopic, nullptr, nullptr);
  dds_qos_t* q = StatusQos();
  dds_entity_t reader = dds_create_reader(*pp, t, q, nullptr);
  dds_delete_qos(q);
  uint64_t version = 1000 + mib;
  if (!pub.ok() || !(*pub)->Publish(kCell, version, bytes.data(), bytes.size()).ok()) {
    state.SkipWithError("publish failed");
    return;
  }
  double secs = -1;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    Child server({ServeBinary(), "--cell", kCell, "--domain", std::to_string(g_domain),
                  "--config", g_config, "--quiet"},
                 (g_dir / "serve_delivery.log").string());
    secs = WaitLive(reader, version, t0, 120s);
  }
  pub->reset();
  dds_delete(*pp);
  state.counters["bytes"] = static_cast<double>(bytes.size());
  state.counters["seconds"] = secs;
  state.counters["MiB_per_s"] = secs > 0 ? bytes.size() / 1048576.0 / secs : 0;
  g_results["delivery_" + std::to_string(mib) + "MiB_s"] = secs;
}

void HotSwapUnderLoad(benchmark::State& state) {
  std::vector<std::string> tables;
  std::vector<ctab_table*> refs;
  for (int v = 0; v < 4; ++v) {
    tables.push_back(testing::MakeTable({.cell = kCell, .variant = v}));
    ctab_table* t = nullptr;
    ctab_open_memory(tables.back().data(), tables.back().size(), &t);
    refs.push_back(t);
  }
  DdsOptions o{g_domain, g_config};
  auto pub = TablePublisher::Create(o);
  (void)(*pub)->Publish(kCell, 1, tables[1].data(), tables[1].size());
  Child server({ServeBinary(), "--cell", kCell, "--domain", std::to_string(g_domain), "--config",
                g_config, "--max-query-rate", "0", "--quiet"},  // as Integrity
               (g_dir / "serve_swap.log").string());
  std::atomic<bool> stop{false};
  std::atomic<uint64_t> failed{0}, answered{0}, versions_seen{0};
  for (auto _ : state) {
    std::vector<std::thread> threads;
    for (int c = 0; c < 2; ++c) {
      threads.emplace_back([&, c] {
        auto client = Connect();
        if (!client) {
          ++failed;
          return;
        }
        uint64_t seed = 300 + c, last_version = 0;
        // Until the server has its first version, replies say "no table":
        // wait for that before counting (the failures that matter are
        // those across swaps).
        for (;;) {
          std::vector<double> tcp = testing::RandomTcp(2, &seed);
          auto r = client->Query(tcp.data(), 2, nullptr, 2s);
          if (r.ok() && r->status >= 0) break;
          std::this_thread::sleep_for(10ms);
        }
        while (!stop.load()) {
          const int kDepth = 8;
          std::vector<double> tcps[kDepth];
          uint64_t seqs[kDepth];
          for (int k = 0; k < kDepth; ++k) {
            tcps[k] = testing::RandomTcp(2, &seed);
            if (k % 2 == 0) {
              tcps[k][0] = 0.39;
              tcps[k][3] = -0.39;
              tcps[k][4] = tcps[k][1];
            }
            auto s = client->Send(tcps[k].data(), 2, nullptr);
            seqs[k] = s.ok() ? *s : 0;
          }
          for (int k = 0; k < kDepth; ++k) {
            auto r = client->Collect(seqs[k], 2s);
            if (!r.ok() || r->status < 0) {
              ++failed;  // includes "no table yet" at the very start
              continue;
            }
            ++answered;
            uint64_t pairs = 0;
            int expect = ctab_query(refs[r->table_version % 4], tcps[k].data(), &pairs);
            if (expect != CTAB_COLLISION) pairs = 0;
            if (expect != r->status || pairs != r->pairs) ++failed;
            if (r->table_version != last_version) {
              last_version = r->table_version;
              ++versions_seen;
            }
          }
        }
      });
    }
    std::this_thread::sleep_for(1500ms);  // clients connected and querying
    for (uint64_t v = 2; v <= 11; ++v) {
      (void)(*pub)->Publish(kCell, v, tables[v % 4].data(), tables[v % 4].size());
      std::this_thread::sleep_for(1s);
    }
    stop = true;
    for (auto& t : threads) t.join();
  }
  for (ctab_table* t : refs) ctab_close(t);
  state.counters["answered"] = static_cast<double>(answered.load());
  state.counters["failed"] = static_cast<double>(failed.load());
  state.counters["versions_seen_per_client"] = versions_seen.load() / 2.0;
  g_results["hotswap_failed"] = static_cast<double>(failed.load());
  g_results["hotswap_answered"] = static_cast<double>(answered.load());
}

// DDS Security (configs/dds-secure.xml, a PKI from ci/make-dds-pki):
// back-to-back round trips of our client and ctab-serve, kind 0 = the plain
// loopback config, 1 = authentication + access control only
// (governance-auth), 2 = also signed messages (governance, the default),
// 3 = also encrypted (governance-encrypt). Each secured kind on its own
// domain (a process has one config per domain). Median and p99 over all
// samples of 20000 queries after 2000 to warm up.
const char* const kSecureKinds[] = {"plain", "auth", "sign", "encrypt"};

void RoundTripSecure(benchmark::State& state) {
  const int kind = static_cast<int>(state.range(0));
  static const std::string pki = [] {
    const std::string d = (g_dir / "pki").string();
    const std::string cmd = std::string(CTAB_SOURCE_DIR) + "/ci/make-dds-pki '" + d + "' > '" +
                            d + ".log' 2>&1";
    return std::system(cmd.c_str()) == 0 ? d : std::string();
  }();
  int domain = g_domain;
  std::string config = g_config;
  if (kind > 0) {
    if (pki.empty()) {
      state.SkipWithError("ci/make-dds-pki failed (openssl)");
      return;
    }
    static const char* const kGovernance[] = {"", "governance-auth", "governance",
                                              "governance-encrypt"};
    domain = 200 + (getpid() + kind) % 30;  // <= 230: the governance's domain range
    config = std::string(CTAB_SOURCE_DIR) + "/configs/dds-secure.xml";
    setenv("CTAB_PKI", pki.c_str(), 1);
    setenv("CTAB_DDS_GOVERNANCE", kGovernance[kind], 1);
    setenv("CTAB_DDS_IDENTITY", "server", 1);  // for the child
  }
  const std::string table = WriteTable("sec.ctab", testing::MakeTable({.cell = kCell}));
  Child server({ServeBinary(), "--cell", kCell, "--table", table, "--domain",
                std::to_string(domain), "--config", config, "--quiet"},
               (g_dir / ("serve_sec_" + std::string(kSecureKinds[kind]) + ".log")).string());
  if (kind > 0) setenv("CTAB_DDS_IDENTITY", "client", 1);  // this process's domain
  ClientOptions o;
  o.cell = kCell;
  o.dds = {domain, config};
  auto c = Client::Connect(o);
  if (!c.ok() || !(*c)->WaitForService(20s).ok()) {
    state.SkipWithError("no service");
    return;
  }
  uint64_t seed = 5;
  std::vector<double> tcp = testing::RandomTcp(2, &seed);
  for (int i = 0; i < 2000; ++i) (void)(*c)->Query(tcp.data(), 2, nullptr, 1s);
  std::vector<int64_t> rtt;
  rtt.reserve(20000);
  int lost = 0;
  for (auto _ : state) {
    for (int i = 0; i < 20000; ++i) {
      auto r = (*c)->Query(tcp.data(), 2, nullptr, 1s);
      if (!r.ok() || r->status < 0) {
        ++lost;
        continue;
      }
      rtt.push_back(r->receive_ns - r->send_ns);
    }
  }
  const std::string k = kSecureKinds[kind];
  state.counters["p50_us"] = Pct(rtt, 0.5);
  state.counters["p99_us"] = Pct(rtt, 0.99);
  state.counters["lost"] = lost;
  // Plain runs first and last: the summary compares with their mean.
  const double n = ++g_results["secure_runs_" + k];
  g_results["secure_p50_" + k] += (Pct(rtt, 0.5) - g_results["secure_p50_" + k]) / n;
  g_results["secure_p99_" + k] += (Pct(rtt, 0.99) - g_results["secure_p99_" + k]) / n;
}

BENCHMARK(RoundTripOurs)->Name("RoundTrip/ours/back_to_back")->Arg(0)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(RoundTripDdsperf)->Name("RoundTrip/ddsperf/back_to_back")->Arg(0)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(RoundTripOurs)->Name("RoundTrip/ours/1kHz")->Arg(1)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(RoundTripDdsperf)->Name("RoundTrip/ddsperf/1kHz")->Arg(1)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(Integrity)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(VersionDelivery)->Name("VersionDelivery/MiB")->Arg(0)->Arg(1)->Arg(16)->Arg(64)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(HotSwapUnderLoad)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(RoundTripSecure)->Name("RoundTrip/secure")->Arg(0)->Arg(1)->Arg(2)->Arg(3)->Arg(0)
    ->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace ctab::dds

int main(int argc, char** argv) {
  using ctab::dds::g_results;
  // Own domain and discovery tag (children inherit the environment).
  ctab::dds::g_domain = 200 + getpid() % 30;
  ctab::dds::testing::UseProcessTag();
  ctab::dds::g_config = ctab::dds::testing::LoopbackConfig();
  // ddsperf reads its config from CYCLONEDDS_URI: the same file.
  setenv("CYCLONEDDS_URI", ("file://" + ctab::dds::g_config).c_str(), 1);
  ctab::dds::g_dir = std::filesystem::temp_directory_path() / ("ctab_dds_bench_" + std::to_string(getpid()));
  std::filesystem::create_directories(ctab::dds::g_dir);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::printf("\nsummary (domain %d, %s):\n", ctab::dds::g_domain, ctab::dds::g_config.c_str());
  for (const char* mode : {"back_to_back", "1kHz"}) {
    std::string m = mode;
    if (g_results.count("ours_p50_" + m) && g_results.count("ddsperf_p50_" + m)) {
      double r50 = g_results["ours_p50_" + m] / g_results["ddsperf_p50_" + m];
      double r99 = g_results["ours_p99_" + m] / g_results["ddsperf_p99_" + m];
      std::printf("  %-12s RTT p50 ours %.1f us / ddsperf %.1f us = %.2fx (target <= 1.3x)  "
                  "p99 ours %.1f / ddsperf %.1f = %.2fx (target <= 2x)\n",
                  mode, g_results["ours_p50_" + m], g_results["ddsperf_p50_" + m], r50,
                  g_results["ours_p99_" + m], g_results["ddsperf_p99_" + m], r99);
    }
  }
  if (g_results.count("secure_p50_plain")) {
    for (const char* kind : {"auth", "sign", "encrypt"}) {
      const std::string k = kind;
      if (!g_results.count("secure_p50_" + k)) continue;
      std::printf("  secure %-8s RTT p50 %.1f us / plain (mean of runs) %.1f us = %.2fx "
                  "(target <= 1.5x)  p99 %.1f / %.1f us\n",
                  kind, g_results["secure_p50_" + k], g_results["secure_p50_plain"],
                  g_results["secure_p50_" + k] / g_results["secure_p50_plain"],
                  g_results["secure_p99_" + k], g_results["secure_p99_plain"]);
    }
  }
  for (auto& [k, v] : g_results) {
    if (k.rfind("secure_", 0) == 0) continue;
    if (k.rfind("ours_p", 0) != 0 && k.rfind("ddsperf_", 0) != 0) std::printf("  %s = %g\n", k.c_str(), v);
  }
  if (getenv("CTAB_BENCH_KEEP") == nullptr) std::filesystem::remove_all(ctab::dds::g_dir);
  else std::printf("  logs kept in %s\n", ctab::dds::g_dir.c_str());
  return 0;
}
