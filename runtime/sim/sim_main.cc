// ctab-sim CONFIG [--table FILE] [--local | --exact-predictor] [--seconds S]
//                 [--domain N] [--config dds.xml] [--seed N]
//                 [--realtime [--rt-priority N [--cpu N]]] [--spin-us N]
//                 [--budget-us N] [--connect-timeout S]
//
// Runs the simulated cell (cell_sim.h) and prints its report; the first
// line names what answered the queries (over DDS, a two- or three-valued
// table in process, or the exact predictor, exact_predictor.h). Exit status:
// 0 ok, 1 the exact model found an actual collision, or the service never
// answered a query (the robots held the whole run), 2 usage or setup error
// (a --table built from another model than CONFIG included). Queries that
// missed their deadline held the robots for that cycle: safe, and reported,
// not a failure of the run.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "builder/config/cell_config.h"
#include "common/cli/cli.h"
#include "runtime/sim/answer_audit.h"
#include "runtime/sim/cell_sim.h"
#include "runtime/sim/exact_comparison.h"
#include "runtime/sim/exact_predictor.h"
#include "runtime/sim/query_backend.h"
#include "ctab/ctab.h"
#include "ctab_dds.h"
#include "runtime/dds/ctab_dds_client.h"

namespace {

double Percentile(std::vector<int64_t>& v, double p) {
  if (v.empty()) return 0;
  size_t k = static_cast<size_t>(p * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return static_cast<double>(v[k]) / 1000.0;  // us
}

// Over DDS: where the time of the slowest queries went. For the queries
// above p99.9 (and the slowest one), the median time from send to the
// server's receive, in the server, and from the server's send to the reply.
void PrintTailSplit(const ctab::sim::QueryBackend& b, double p999_us) {
  const std::vector<int64_t>& lat = b.latencies_ns();
  const std::vector<int64_t>& up = b.to_server_ns();
  const std::vector<int64_t>& down = b.from_server_ns();
  if (lat.empty() || up.size() != lat.size() || down.size() != lat.size()) return;
  std::vector<int64_t> u, s, d;
  size_t worst = 0;
  for (size_t i = 0; i < lat.size(); ++i) {
    if (lat[i] > lat[worst]) worst = i;
    if (static_cast<double>(lat[i]) / 1000.0 <= p999_us) continue;
    u.push_back(up[i]);
    d.push_back(down[i]);
    s.push_back(lat[i] - up[i] - down[i]);
  }
  const size_t n = u.size();
  std::printf("  tail split (%zu queries above p99.9): to server %.1f us, in server %.1f us, back "
              "%.1f us (medians); slowest query: %.1f / %.1f / %.1f us\n",
              n, Percentile(u, 0.5), Percentile(s, 0.5), Percentile(d, 0.5), up[worst] / 1000.0,
              (lat[worst] - up[worst] - down[worst]) / 1000.0, down[worst] / 1000.0);
}

// A paced run: the cycles' wall-clock periods (start to next start), all
// of them and those in the safe state, against the 1.1 ms a 1 kHz loop may
// take.
void PrintCyclePeriods(const ctab::sim::CycleTiming& t) {
  constexpr int64_t kLimitNs = 1100000;
  std::printf("  cycle periods: p50 %.0f us, p99 %.0f us, p99.9 %.0f us, max %.1f us, %llu of %llu "
              "over 1.1 ms",
              t.all.QuantileUs(0.5), t.all.QuantileUs(0.99), t.all.QuantileUs(0.999),
              static_cast<double>(t.all.max_ns()) / 1000.0,
              static_cast<unsigned long long>(t.all.Over(kLimitNs)),
              static_cast<unsigned long long>(t.all.count()));
  if (t.safe.count() > 0) {
    std::printf("; in the safe state: max %.1f us, %llu of %llu over 1.1 ms",
                static_cast<double>(t.safe.max_ns()) / 1000.0,
                static_cast<unsigned long long>(t.safe.Over(kLimitNs)),
                static_cast<unsigned long long>(t.safe.count()));
  }
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ::ctab::cli;
  std::string config_path, table, dds_config, audit_versions;
  std::vector<std::string> audit_tables;
  bool local = false, exact = false, compare_exact = false;
  int domain = 0;
  ctab::sim::SimOptions o;
  ctab::sim::DdsBackendOptions dds;
  int64_t budget_us = std::chrono::duration_cast<std::chrono::microseconds>(dds.cycle_budget).count();
  double connect_timeout_s = std::chrono::duration<double>(dds.connect_timeout).count();
  auto app = MakeApp(
      "ctab-sim",
      "Simulates the cell's robots doing pick-and-place at 1 kHz, asking the\n"
      "collision table every cycle (over DDS, or in process with --local, which\n"
      "needs --table), and checks every cycle with the exact model. A --table\n"
      "must have been built from CONFIG (config hash, cell, grid, robots).\n"
      "Exit status: 0 ok; 1 the exact model found an actual collision, an audited\n"
      "answer differed, or the service never answered; 2 usage or setup error.");
  app->add_option("CONFIG", config_path, "the cell's YAML config")->required();
  CLI::Option* table_opt = app->add_option("--table", table, "the table (.ctab)")->type_name("FILE");
  CLI::Option* local_opt =
      app->add_flag("--local", local, "query the --table in process instead of over DDS")
          ->needs(table_opt);
  CLI::Option* compare_opt = app->add_flag(
      "--compare-exact", compare_exact,
      "also put every answered query to the exact predictor and count the table's "
      "false alarms and its free answers where the predictor finds a collision (the "
      "cell runs on the table's answers)");
  app->add_flag("--exact-predictor", exact,
                "no table; every motion is decided by the exact model every 1 mm of TCP "
                "travel, an idealised reference (not rigorous between steps) for the picks "
                "per minute a table loses to its false alarms")
      ->excludes(local_opt)
      ->excludes(table_opt)
      ->excludes(compare_opt);
  app->add_option("--seconds", o.seconds, "simulated seconds (default 10)")
      ->check(NumberRange(0, 1e6, /*lo_open=*/true))
      ->type_name("S");
  AddDomain(*app, &domain);
  AddDdsConfig(*app, &dds_config);
  CLI::Option* realtime_opt =
      app->add_flag("--realtime", o.realtime, "pace the cycles at 1 kHz in real time");
  int rt_priority = 80, rt_cpu = -1;
  int64_t spin_us = 0;
  CLI::Option* rt_opt =
      app->add_option("--rt-priority", rt_priority,
                      "with --realtime, over DDS: the client's real-time mode, SCHED_FIFO at N "
                      "for the sim's thread and Cyclone's, memory locked; refused (exit 2) "
                      "without the privilege (CAP_SYS_NICE, CAP_IPC_LOCK)")
          ->check(IntRange(1, 99))
          ->type_name("N")
          ->needs(realtime_opt);
  app->add_option("--cpu", rt_cpu, "with --rt-priority, pin those threads to CPU N")
      ->check(IntRange(0, 100000))
      ->type_name("N")
      ->needs(rt_opt);
  app->add_option("--spin-us", spin_us,
                  "over DDS, busy-poll for a reply this long before sleeping (default 0)")
      ->check(IntRange(0, 1000000))
      ->type_name("N");
  int reply_grace_ms = 100;
  app->add_option("--reply-grace-ms", reply_grace_ms,
                  "over DDS, how long the replies still on their way at the end may take "
                  "before they count as lost (default 100)")
      ->check(IntRange(0, 60000))
      ->type_name("MS");
  AddSeed(*app, &o.seed, "1");
  app->add_flag("--shared-zone", o.shared_zone_picks,
                "stress mode, every pick near the neighbours' ranges");
  app->add_option("--starvation-s", o.starvation_seconds,
                  "a robot this long without a pick decides before those that have not, the "
                  "longest waiting first, until it picks (default 0.5; 0: config order always)")
      ->check(NumberRange(0, 1e6))
      ->type_name("S");
  app->add_option("--audit", audit_tables,
                  "(repeatable, over DDS) compare every answer with the answer of the table it "
                  "names (by content hash) among these files; an answer that differs or names "
                  "another table fails the run (exit 1)")
      ->type_name("FILE")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app->add_option("--audit-versions", audit_versions, "with --audit, write the (version, hash, answers) seen")
      ->type_name("OUT");
  app->add_option("--budget-us", budget_us,
                  "over DDS, the queries of a cycle are answered within this (default 500); "
                  "later answers are unknown and the robots hold")
      ->check(IntRange(1, 10000000))
      ->type_name("N");
  app->add_option("--connect-timeout", connect_timeout_s,
                  "seconds to wait for a server at start (default 1); without one the cell "
                  "runs held until a server answers")
      ->check(NumberRange(0, 3600))
      ->type_name("S");
  if (auto rc = Parse(*app, argc, argv)) return *rc;
  dds.cycle_budget = std::chrono::microseconds(budget_us);
  dds.spin = std::chrono::microseconds(spin_us);
  if (rt_opt->count() > 0) {
    if (local || exact) {
      std::fprintf(stderr, "ctab-sim: --rt-priority is the DDS client's real-time mode (not with "
                           "--local or --exact-predictor)\n");
      return 2;
    }
    dds.realtime = ctab::dds::RealtimeOptions{.priority = rt_priority, .cpu = rt_cpu};
  }
  dds.connect_timeout = std::chrono::nanoseconds(static_cast<int64_t>(connect_timeout_s * 1e9));
  auto config = ctab::LoadCellConfig(config_path);
  if (!config.ok()) {
    std::fprintf(stderr, "ctab-sim: %s\n", config.status().ToString().c_str());
    return 2;
  }
  const int robots = static_cast<int>(config->robots.size());
  if (!table.empty()) {
    ctab::Status m = ctab::sim::CheckTableMatchesConfig(table, *config);
    if (!m.ok()) {
      std::fprintf(stderr, "ctab-sim: %s\n", m.ToString().c_str());
      return 2;
    }
  }
  bool found_server = true;
  std::unique_ptr<ctab::sim::QueryBackend> backend;
  if (exact) {
    backend = ctab::sim::MakeExactPredictor(*config);
  } else if (local) {
    auto b = ctab::sim::MakeLocalBackend(table, robots);
    if (!b.ok()) {
      std::fprintf(stderr, "ctab-sim: %s\n", b.status().ToString().c_str());
      return 2;
    }
    backend = std::move(*b);
  } else {
    dds.cell = config->cell;
    dds.robots = robots;
    dds.domain = domain;
    dds.config = dds_config;
    auto b = ctab::sim::MakeDdsBackend(dds, &found_server);
    if (!b.ok()) {
      std::fprintf(stderr, "ctab-sim: %s\n", b.status().ToString().c_str());
      return 2;
    }
    backend = std::move(*b);
    if (!found_server) {
      std::fprintf(stderr,
                   "ctab-sim: no server for cell '%s' within %.1f s: running held (every query "
                   "answers unknown) until a server answers\n",
                   config->cell.c_str(),
                   std::chrono::duration<double>(dds.connect_timeout).count());
    }
  }
  const bool over_dds = !local && !exact;
  if (over_dds && found_server) {
    // Wait (up to the connect timeout) until the server has a table: a
    // probe at the centres of the workspaces. Without one the cell starts
    // held and goes on asking.
    std::vector<double> probe(3 * robots);
    for (int r = 0; r < robots; ++r) {
      for (int i = 0; i < 3; ++i) {
        probe[3 * r + i] =
            0.5 * (config->robots[r].workspace.min[i] + config->robots[r].workspace.max[i]);
      }
    }
    int status = ctab_dds_kStatusNoTable;
    const auto until = std::chrono::steady_clock::now() + dds.connect_timeout;
    while (status == ctab_dds_kStatusNoTable && std::chrono::steady_clock::now() < until) {
      ctab::sim::MotionQuery q{probe.data(), probe.data()};
      backend->BeginCycle();
      backend->Run(&q, 1);
      status = q.status;
      if (status == ctab_dds_kStatusNoTable) {
        struct timespec ts{0, 20000000};
        nanosleep(&ts, nullptr);
      }
    }
    if (status == ctab_dds_kStatusNoTable) {
      std::fprintf(stderr, "ctab-sim: the server has no table yet: running held until it has\n");
    } else if (status < 0 && status != CTAB_DDS_UNKNOWN) {
      std::fprintf(stderr, "ctab-sim: server has no usable table (status %d)\n", status);
      return 2;
    }
  }
  const uint64_t startup_failures = backend->failures();
  std::unique_ptr<ctab::sim::AnswerAudit> audit;
  if (!audit_tables.empty()) {
    if (local || exact) {
      std::fprintf(stderr, "ctab-sim: --audit checks answers over DDS\n");
      return 2;
    }
    auto a = ctab::sim::AnswerAudit::Create(backend.get(), audit_tables);
    if (!a.ok()) {
      std::fprintf(stderr, "ctab-sim: --audit: %s\n", a.status().ToString().c_str());
      return 2;
    }
    audit = std::move(*a);
  }
  ctab::sim::QueryBackend* asked =
      audit ? static_cast<ctab::sim::QueryBackend*>(audit.get()) : backend.get();
  std::unique_ptr<ctab::sim::ExactComparison> comparison;
  if (compare_exact) {
    comparison = std::make_unique<ctab::sim::ExactComparison>(asked, *config);
    asked = comparison.get();
  }
  ctab::sim::SimReport r = ctab::sim::RunCellSim(*config, asked, o);
  // Without a server every home "conflicts" (unknown answers): no warning.
  if (r.home_conflicts > 0 && found_server) {
    std::fprintf(stderr,
                 "ctab-sim: warning: %d home conflicts: some lower-priority robot's home is not\n"
                 "  clear of a higher robot's work area in this table, so a lower robot cannot\n"
                 "  always get out of the way (holds of higher robots, possible starvation)\n",
                 r.home_conflicts);
  }

  std::printf("ctab-sim: cell %s, %d robots, %.1f s simulated at 1 kHz (%llu cycles, %.1f s wall), "
              "queries %s\n",
              config->cell.c_str(), robots, r.seconds, static_cast<unsigned long long>(r.cycles),
              r.wall_seconds, r.backend.c_str());
  double minutes = r.seconds / 60.0;
  for (const auto& s : r.robots) {
    std::printf("  robot %-8s %4d picks (%5.1f per minute), %d boxes, %d missed, held %llu cycles "
                "in %llu holds (%llu unanswered), retreated %llu cycles (%llu escape steps), "
                "priority inversions %llu, promoted %llu\n",
                s.name.c_str(), s.picks, s.picks / minutes, s.boxes, s.missed,
                static_cast<unsigned long long>(s.hold_cycles),
                static_cast<unsigned long long>(s.hold_events),
                static_cast<unsigned long long>(s.unanswered_holds),
                static_cast<unsigned long long>(s.retreat_cycles),
                static_cast<unsigned long long>(s.escape_steps),
                static_cast<unsigned long long>(s.priority_inversions),
                static_cast<unsigned long long>(s.promotions));
  }
  int picks = 0;
  for (const auto& s : r.robots) picks += s.picks;
  std::printf("  picks: %d in total, %.1f per minute\n", picks, picks / minutes);
  std::printf("  conveyor: %d items, %d passed unpicked\n", r.items_spawned, r.items_lost);
  std::vector<int64_t> lat = backend->latencies_ns();
  std::printf("  queries: %llu (%llu predicted collisions, %llu errors, %llu unanswered), "
              "fallback holds %llu, home conflicts %d\n",
              static_cast<unsigned long long>(r.queries),
              static_cast<unsigned long long>(r.predicted_collisions),
              static_cast<unsigned long long>(r.query_errors),
              static_cast<unsigned long long>(backend->failures() - startup_failures),
              static_cast<unsigned long long>(r.fallback_holds), r.home_conflicts);
  if (over_dds) {
    // Missed deadlines: queries that waited their cycle's budget in vain.
    // Lost: spells of the safe state (queries answer unknown at once) and
    // their total time; a cycle counts in the safe state if the service
    // was lost at any time in it, so short spells within a cycle count too.
    std::printf("  service: %llu missed deadlines (budget %.0f us per cycle), lost %llu times, "
                "%.3f s in the safe state; %llu cycles (%.1f%% of the run) had the service lost "
                "at some time in them%s\n",
                static_cast<unsigned long long>(backend->deadline_misses()),
                std::chrono::duration<double, std::micro>(dds.cycle_budget).count(),
                static_cast<unsigned long long>(backend->lost_events()), backend->seconds_lost(),
                static_cast<unsigned long long>(r.safe_state_cycles),
                r.cycles ? 100.0 * static_cast<double>(r.safe_state_cycles) / r.cycles : 0.0,
                backend->service_lost() ? ", lost at the end" : "");
    // Replies still on their way get the grace; what is left then is lost.
    if (auto n = asked->SettleReplies(std::chrono::milliseconds(reply_grace_ms))) {
      std::printf("  replies: %llu queries sent, %llu answered in time, %llu late (after the "
                  "deadline), %llu lost (no reply %d ms after the run)\n",
                  static_cast<unsigned long long>(n->sent),
                  static_cast<unsigned long long>(n->on_time),
                  static_cast<unsigned long long>(n->late),
                  static_cast<unsigned long long>(n->unanswered), reply_grace_ms);
    }
  }
  if (over_dds && r.timing.detections > 0) {
    std::printf("  lost reported %llu times, at most %llu cycles after the first missed deadline "
                "of its spell\n",
                static_cast<unsigned long long>(r.timing.detections),
                static_cast<unsigned long long>(r.timing.detect_cycles_max));
  }
  if (r.timing.all.count() > 0) PrintCyclePeriods(r.timing);
  double p50 = Percentile(lat, 0.5), p99 = Percentile(lat, 0.99), p999 = Percentile(lat, 0.999);
  double mx = lat.empty() ? 0 : *std::max_element(lat.begin(), lat.end()) / 1000.0;
  std::printf("  query latency: p50 %.1f us, p99 %.1f us, p99.9 %.1f us, max %.1f us\n", p50, p99,
              p999, mx);
  PrintTailSplit(*backend, p999);
  std::printf("  exact check: %llu cycles, actual collisions: %llu%s%s\n",
              static_cast<unsigned long long>(r.cycles),
              static_cast<unsigned long long>(r.actual_collisions),
              r.first_collision.empty() ? "" : ", first at ", r.first_collision.c_str());
  if (comparison) {
    const uint64_t c = comparison->compared(), f = comparison->exact_free();
    std::printf("  against the exact predictor: %llu answers compared, %llu false alarms (%.2f%% of "
                "the %llu it finds free), %llu free where it finds a collision\n",
                static_cast<unsigned long long>(c),
                static_cast<unsigned long long>(comparison->false_alarms()),
                f ? 100.0 * static_cast<double>(comparison->false_alarms()) / f : 0.0,
                static_cast<unsigned long long>(f),
                static_cast<unsigned long long>(comparison->free_but_exact_collides()));
  }
  if (audit) {
    std::printf("  audit: %llu answers compared with the table they name, %llu differ, %llu name "
                "a table not given, %llu held as two servers disagreed, %llu held (unknown or "
                "error, not compared)\n",
                static_cast<unsigned long long>(audit->checked()),
                static_cast<unsigned long long>(audit->differ()),
                static_cast<unsigned long long>(audit->unknown_table()),
                static_cast<unsigned long long>(audit->disagreed()),
                static_cast<unsigned long long>(audit->not_compared()));
    if (!audit_versions.empty()) {
      FILE* f = std::fopen(audit_versions.c_str(), "w");
      if (f == nullptr) {
        std::fprintf(stderr, "ctab-sim: cannot write %s\n", audit_versions.c_str());
        return 2;
      }
      audit->PrintVersions(f);
      std::fclose(f);
    }
  }
  if (r.actual_collisions > 0) return 1;
  if (audit && (audit->differ() > 0 || audit->unknown_table() > 0)) return 1;
  if (backend->failures() > startup_failures && lat.empty()) return 1;
  return 0;
}
