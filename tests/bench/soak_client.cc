// A light 1 kHz controller for the soak (soak_bench.sh with
// SOAK_CLIENT=light): every cycle it asks --queries point queries at seeded
// uniform TCPs in CONFIG's workspaces, with what is left of the cycle's
// budget as each one's deadline, then sleeps to the next 1 ms tick. No
// simulated cell and no exact model, so the machine's load is the DDS
// client's own and the soak measures the server, not the clients.
//
//   soak_client CONFIG --domain N --config FILE --seconds S [--seed K]
//               [--queries Q] [--budget-us B] [--reply-grace-ms G]
//
// Prints the lines soak_bench.sh reads from ctab-sim (same wording): the
// service line (missed deadlines), the replies line (the client library's
// counts after a settle of G ms) and the query latency line.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "builder/config/cell_config.h"
#include "common/cli/cli.h"
#include "runtime/dds/client.h"
#include "runtime/dds/ctab_dds_client.h"

namespace {

double Percentile(std::vector<int64_t>& v, double p) {
  if (v.empty()) return 0;
  const size_t k = static_cast<size_t>(p * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return static_cast<double>(v[k]) / 1000.0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ::ctab::cli;
  std::string config_path, dds_config;
  int domain = 0, queries = 2, grace_ms = 100;
  uint64_t seed = 1;
  double seconds = 10, budget_us = 500;
  auto app = MakeApp("soak_client", "a light 1 kHz DDS client for the soak benchmark");
  app->add_option("CONFIG", config_path, "cell config (YAML)")->required();
  AddDomain(*app, &domain);
  AddDdsConfig(*app, &dds_config);
  AddSeed(*app, &seed, "1");
  app->add_option("--seconds", seconds, "run length (default 10)")
      ->check(NumberRange(0, 1e6, true));
  app->add_option("--queries", queries, "point queries per cycle (default 2)")
      ->check(IntRange(1, 64));
  app->add_option("--budget-us", budget_us, "the cycle's budget for its queries (default 500)")
      ->check(NumberRange(1, 1e6));
  app->add_option("--reply-grace-ms", grace_ms, "wait for replies at the end (default 100)")
      ->check(IntRange(0, 60000));
  if (auto rc = Parse(*app, argc, argv)) return *rc;

  auto config = ctab::LoadCellConfig(config_path);
  if (!config.ok()) {
    std::fprintf(stderr, "soak_client: %s\n", config.status().ToString().c_str());
    return 2;
  }
  const int robots = static_cast<int>(config->robots.size());
  ctab::dds::ClientOptions o;
  o.cell = config->cell;
  o.dds.domain = domain;
  o.dds.config_path = dds_config;
  auto client = ctab::dds::Client::Connect(o);
  if (!client.ok()) {
    std::fprintf(stderr, "soak_client: %s\n", client.status().ToString().c_str());
    return 1;
  }
  ctab::dds::Client& c = **client;
  if (!c.WaitForService(std::chrono::seconds(10)).ok()) {
    std::fprintf(stderr, "soak_client: no server for cell '%s' within 10 s\n", o.cell.c_str());
  }

  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<double> tcp(3 * robots);
  std::vector<int64_t> latencies;
  const uint64_t cycles = static_cast<uint64_t>(seconds * 1000.0);
  latencies.reserve(cycles * static_cast<uint64_t>(queries));
  const auto budget = std::chrono::nanoseconds(static_cast<int64_t>(budget_us * 1000.0));
  timespec tick;
  clock_gettime(CLOCK_MONOTONIC, &tick);
  for (uint64_t k = 0; k < cycles; ++k) {
    const auto cycle_end = std::chrono::steady_clock::now() + budget;
    for (int q = 0; q < queries; ++q) {
      for (int r = 0; r < robots; ++r) {
        for (int a = 0; a < 3; ++a) {
          const double lo = config->robots[r].workspace.min[a];
          const double hi = config->robots[r].workspace.max[a];
          tcp[3 * r + a] = lo + (hi - lo) * unit(rng);
        }
      }
      const auto left = std::max(std::chrono::nanoseconds(0),
                                 std::chrono::duration_cast<std::chrono::nanoseconds>(
                                     cycle_end - std::chrono::steady_clock::now()));
      auto res = c.Query(tcp.data(), robots, nullptr, left);
      if (res.ok() && res->status != CTAB_DDS_UNKNOWN) {
        latencies.push_back(res->receive_ns - res->send_ns);
      }
    }
    tick.tv_nsec += 1000000;
    if (tick.tv_nsec >= 1000000000) {
      tick.tv_nsec -= 1000000000;
      ++tick.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &tick, nullptr);
  }
  std::printf("soak_client: cell %s, %llu cycles at 1 kHz, %d queries per cycle\n",
              o.cell.c_str(), static_cast<unsigned long long>(cycles), queries);
  std::printf("  service: %llu missed deadlines (budget %.0f us per cycle), lost %llu times\n",
              static_cast<unsigned long long>(c.deadline_misses()), budget_us,
              static_cast<unsigned long long>(c.lost_events()));
  auto n = c.Settle(std::chrono::milliseconds(grace_ms));
  if (n.ok()) {
    std::printf("  replies: %llu queries sent, %llu answered in time, %llu late (after the "
                "deadline), %llu lost (no reply %d ms after the run)\n",
                static_cast<unsigned long long>(n->sent),
                static_cast<unsigned long long>(n->on_time),
                static_cast<unsigned long long>(n->late),
                static_cast<unsigned long long>(n->unanswered), grace_ms);
  }
  if (latencies.empty()) {
    // No figure rather than zeros: a run with no answer in time has no latency.
    std::printf("  query latency: none (no answer in time)\n");
    return 0;
  }
  const double p50 = Percentile(latencies, 0.5), p99 = Percentile(latencies, 0.99),
               p999 = Percentile(latencies, 0.999);
  const double mx = *std::max_element(latencies.begin(), latencies.end()) / 1000.0;
  std::printf("  query latency: p50 %.1f us, p99 %.1f us, p99.9 %.1f us, max %.1f us\n", p50, p99,
              p999, mx);
  return 0;
}
