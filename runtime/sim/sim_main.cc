// ctab-sim CONFIG [--table FILE] [--local] [--seconds S] [--domain N]
//                 [--config dds.xml] [--realtime] [--seed N]
//
// Runs the simulated cell (cell_sim.h) and prints its report. Exit status:
// 0 ok, 1 the exact model found an actual collision (or queries failed),
// 2 usage or setup error.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "builder/config/cell_config.h"
#include "runtime/sim/cell_sim.h"
#include "runtime/sim/query_backend.h"
#include "ctab/ctab.h"
#include "ctab_dds.h"

namespace {

void Usage(FILE* out) {
  std::fprintf(out,
               "usage: ctab-sim CONFIG [--table FILE] [--local] [--seconds S] [--domain N]\n"
               "                [--config dds.xml] [--realtime] [--seed N] [--shared-zone]\n"
               "Simulates the cell's robots doing pick-and-place at 1 kHz, asking the\n"
               "collision table every cycle (over DDS, or in process with --local, which\n"
               "needs --table), and checks every cycle with the exact model.\n"
               "--shared-zone: stress mode, every pick near the neighbours' ranges.\n");
}

double Percentile(std::vector<int64_t>& v, double p) {
  if (v.empty()) return 0;
  size_t k = static_cast<size_t>(p * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return static_cast<double>(v[k]) / 1000.0;  // us
}

}  // namespace

int main(int argc, char** argv) {
  std::string config_path, table, dds_config;
  bool local = false;
  int domain = 0;
  ctab::sim::SimOptions o;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    bool v = i + 1 < argc;
    char* end = nullptr;
    if (a == "--help" || a == "-h") {
      Usage(stdout);
      return 0;
    } else if (a == "--table" && v) {
      table = argv[++i];
    } else if (a == "--local") {
      local = true;
    } else if (a == "--realtime") {
      o.realtime = true;
    } else if (a == "--shared-zone") {
      o.shared_zone_picks = true;
    } else if (a == "--seconds" && v) {
      o.seconds = std::strtod(argv[++i], &end);
      if (*end != '\0' || !(o.seconds > 0) || o.seconds > 1e6) {
        std::fprintf(stderr, "ctab-sim: bad --seconds\n");
        return 2;
      }
    } else if (a == "--domain" && v) {
      domain = static_cast<int>(std::strtol(argv[++i], &end, 10));
      if (*end != '\0' || domain < 0 || domain > 232) {
        std::fprintf(stderr, "ctab-sim: bad --domain (0..232)\n");
        return 2;
      }
    } else if (a == "--seed" && v) {
      o.seed = std::strtoull(argv[++i], &end, 10);
      if (*end != '\0') {
        std::fprintf(stderr, "ctab-sim: bad --seed\n");
        return 2;
      }
    } else if (a == "--config" && v) {
      dds_config = argv[++i];
    } else if (!a.empty() && a[0] != '-' && config_path.empty()) {
      config_path = a;
    } else {
      std::fprintf(stderr, "ctab-sim: unexpected argument '%s'\n", a.c_str());
      Usage(stderr);
      return 2;
    }
  }
  if (config_path.empty() || (local && table.empty())) {
    Usage(stderr);
    return 2;
  }
  auto config = ctab::LoadCellConfig(config_path);
  if (!config.ok()) {
    std::fprintf(stderr, "ctab-sim: %s\n", config.status().ToString().c_str());
    return 2;
  }
  const int robots = static_cast<int>(config->robots.size());
  auto backend = local ? ctab::sim::MakeLocalBackend(table, robots)
                       : ctab::sim::MakeDdsBackend(config->cell, robots, domain, dds_config);
  if (!backend.ok()) {
    std::fprintf(stderr, "ctab-sim: %s\n", backend.status().ToString().c_str());
    return 2;
  }
  if (!local) {
    // Wait (up to 20 s) until the server has a table: a probe at the
    // centres of the workspaces.
    std::vector<double> probe(3 * robots);
    for (int r = 0; r < robots; ++r) {
      for (int i = 0; i < 3; ++i) {
        probe[3 * r + i] =
            0.5 * (config->robots[r].workspace.min[i] + config->robots[r].workspace.max[i]);
      }
    }
    int status = ctab_dds_kStatusNoTable;
    for (int tries = 0; tries < 200 && (status == ctab_dds_kStatusNoTable || status < -150); ++tries) {
      ctab::sim::MotionQuery q{probe.data(), probe.data()};
      (*backend)->Run(&q, 1);
      status = q.status;
      if (status == ctab_dds_kStatusNoTable) {
        struct timespec ts{0, 100000000};
        nanosleep(&ts, nullptr);
      }
    }
    if (status < 0) {
      std::fprintf(stderr, "ctab-sim: server has no usable table (status %d)\n", status);
      return 2;
    }
  }
  ctab::sim::SimReport r = ctab::sim::RunCellSim(*config, backend->get(), o);
  if (r.home_conflicts > 0) {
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
                "in %llu holds, retreated %llu cycles (%llu escape steps), priority inversions %llu\n",
                s.name.c_str(), s.picks, s.picks / minutes, s.boxes, s.missed,
                static_cast<unsigned long long>(s.hold_cycles),
                static_cast<unsigned long long>(s.hold_events),
                static_cast<unsigned long long>(s.retreat_cycles),
                static_cast<unsigned long long>(s.escape_steps),
                static_cast<unsigned long long>(s.priority_inversions));
  }
  std::printf("  conveyor: %d items, %d passed unpicked\n", r.items_spawned, r.items_lost);
  std::vector<int64_t> lat = (*backend)->latencies_ns();
  std::printf("  queries: %llu (%llu predicted collisions, %llu errors, %llu unanswered), "
              "fallback holds %llu, home conflicts %d\n",
              static_cast<unsigned long long>(r.queries),
              static_cast<unsigned long long>(r.predicted_collisions),
              static_cast<unsigned long long>(r.query_errors),
              static_cast<unsigned long long>((*backend)->failures()),
              static_cast<unsigned long long>(r.fallback_holds), r.home_conflicts);
  double p50 = Percentile(lat, 0.5), p99 = Percentile(lat, 0.99), p999 = Percentile(lat, 0.999);
  double mx = lat.empty() ? 0 : *std::max_element(lat.begin(), lat.end()) / 1000.0;
  std::printf("  query latency: p50 %.1f us, p99 %.1f us, p99.9 %.1f us, max %.1f us\n", p50, p99,
              p999, mx);
  std::printf("  exact check: %llu cycles, actual collisions: %llu%s%s\n",
              static_cast<unsigned long long>(r.cycles),
              static_cast<unsigned long long>(r.actual_collisions),
              r.first_collision.empty() ? "" : ", first at ", r.first_collision.c_str());
  if (r.actual_collisions > 0) return 1;
  if ((*backend)->failures() > 0) return 1;
  return 0;
}
