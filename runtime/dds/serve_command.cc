// `ctab serve` (and the standalone ctab-serve): command line and signals.
#include <pthread.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "common/cli/cli.h"
#include "runtime/dds/heap_trim.h"
#include "runtime/dds/realtime.h"
#include "runtime/dds/server.h"

namespace ctab::dds {

namespace {

constexpr uint64_t kMaxClientLimit = uint64_t{1} << 40;  // client counts, rates, idle ms
constexpr int64_t kMaxCpu = 100000;

}  // namespace

int RunServeCommand(int argc, char** argv) {
  using namespace ::ctab::cli;
  ServerOptions o;
  bool realtime = false, quiet = false;
  RealtimeOptions rt;
  auto app = MakeApp("ctab serve", "Answers collision queries for cell NAME over DDS until SIGINT/SIGTERM.");
  AddCell(*app, &o.cell)->required();
  app->add_option("--table", o.table_path,
                  "initial table (version 0) if the cache has none; with --trust it needs "
                  "FILE.sig and serves as the signed version")
      ->type_name("FILE");
  app->add_option("--cache", o.cache_dir, "keep accepted table versions; load the newest on start")
      ->type_name("DIR");
  AddDomain(*app, &o.dds.domain);
  AddDdsConfig(*app, &o.dds.config_path);
  app->add_option("--expect-config", o.expect_config,
                  "serve only this cell model: a config hash (16 hex digits, as ctab info "
                  "prints it) or the model of a table file (config hash, grid, robot names "
                  "and workspaces); cell YAML is not read here. Default: the model of the "
                  "first table loaded")
      ->type_name("HASH|TABLE");
  app->add_option("--max-table-bytes", o.limits.max_table_bytes,
                  "refuse larger versions and cache entries (default 201326592 = 192 MiB)")
      ->check(UintRange(1, UINT64_MAX))
      ->type_name("N");
  app->add_option("--max-version-jump", o.limits.max_version_jump,
                  "refuse versions more than N ahead of the live one and of the clock in ms "
                  "(default 86400000 = a day) unless signed (with --trust)")
      ->check(UintRange(1, UINT64_MAX))
      ->type_name("N");
  app->add_option("--trust", o.trust_path,
                  "accept only versions signed by these keys (a .pub file of ctab-build "
                  "keygen, or every .pub in DIR: rotation); a version of another model only "
                  "if signed as a model change; cache entries need their signature, --table "
                  "its TABLE.sig. Without it versions are not authenticated (a warning)")
      ->type_name("FILE|DIR");
  ClientLimitOptions& cl = o.client_limits;
  uint64_t idle_ms = 0, query_rate = 0, new_client_rate = 0;
  app->add_option("--max-clients", cl.max_clients,
                  "client reply instances kept registered (default 4096); beyond it the least "
                  "recently heard client is unregistered")
      ->check(UintRange(1, kMaxClientLimit))
      ->type_name("N");
  app->add_option("--max-clients-per-participant", cl.max_per_source,
                  "of which from one participant (default 256): a participant inventing ids "
                  "churns only its own")
      ->check(UintRange(1, kMaxClientLimit))
      ->type_name("N");
  CLI::Option* idle =
      app->add_option("--client-idle-ms", idle_ms, "unregister a client unheard this long (default 10000)")
          ->check(UintRange(1, kMaxClientLimit))
          ->type_name("N");
  CLI::Option* rate =
      app->add_option("--max-query-rate", query_rate,
                      "queries per second per participant, 0 = no limit (default 50000, burst a "
                      "tenth of it); queries over it get no reply (the client holds) and count as "
                      "refused in the status")
          ->check(UintRange(0, kMaxClientLimit))
          ->type_name("N");
  CLI::Option* new_rate =
      app->add_option("--max-new-client-rate", new_client_rate,
                      "new client ids per second per participant, 0 = no limit (default 100, "
                      "burst as many); queries with ids beyond it are refused the same way")
          ->check(UintRange(0, kMaxClientLimit))
          ->type_name("N");
  ReplyRouterOptions& ro = o.routing;
  uint64_t overlap_ms = ro.overlap_ns / 1'000'000;
  app->add_option("--max-routed-clients", ro.max_routed,
                  "clients answered over a reply writer of their own (default 64), so that a "
                  "client receives only its own replies; 0 = every reply to every client, as "
                  "before; clients beyond it and legacy clients get the broadcast replies")
      ->check(UintRange(0, 4096))
      ->type_name("N");
  app->add_option("--routed-overlap-ms", overlap_ms,
                  "replies go to both writers this long after a client's routed writer matched "
                  "its reader (default 1000): none is lost while the client discovers it")
      ->check(UintRange(0, 60000))
      ->type_name("N");
  CLI::Option* rt_flag =
      app->add_flag("--realtime", realtime,
                    "SCHED_FIFO (--rt-priority), memory locked, pinned to --cpu N if given, for "
                    "every thread; fails (exit 1) without the privilege (CAP_SYS_NICE, "
                    "CAP_IPC_LOCK)");
  app->add_option("--rt-priority", rt.priority, "SCHED_FIFO priority with --realtime (default 80)")
      ->check(IntRange(1, 99))
      ->type_name("N")
      ->needs(rt_flag);
  app->add_option("--cpu", rt.cpu, "with --realtime, pin every thread to CPU N")
      ->check(IntRange(0, kMaxCpu))
      ->type_name("N")
      ->needs(rt_flag);
  int64_t spin_us = 0;
  app->add_option("--spin-us", spin_us,
                  "busy-poll for the next query this long after each batch before sleeping "
                  "(default 0: sleep at once); costs CPU, saves a wake-up per query")
      ->check(IntRange(0, 1000000))
      ->type_name("N");
  uint64_t heap_trim_s = 10;
  app->add_option("--heap-trim-s", heap_trim_s,
                  "give freed heap memory back to the system at most every N s, after clients "
                  "left (default 10; glibc's malloc_trim, on the version thread); 0 = never")
      ->check(UintRange(0, 86400))
      ->type_name("N");
  int malloc_arenas = 1;
  app->add_option("--malloc-arenas", malloc_arenas,
                  "at most N glibc malloc arenas for all threads (default 1: less memory kept "
                  "in per-thread arenas); 0 = glibc's default (8 per core)")
      ->check(IntRange(0, 1024))
      ->type_name("N");
  AddQuiet(*app, &quiet);
  if (auto rc = Parse(*app, argc, argv)) return *rc;
  ro.overlap_ns = static_cast<int64_t>(overlap_ms) * 1'000'000;
  o.spin = std::chrono::microseconds(spin_us);
  o.heap_trim_interval = std::chrono::seconds(heap_trim_s);
  o.log = !quiet;
  // Before any thread allocates (Cyclone's and ours start in Server::Start).
  if (!LimitMallocArenas(malloc_arenas) && o.log) {
    std::fprintf(stderr, "ctab serve [%s]: --malloc-arenas %d not applied (not glibc's malloc)\n",
                 o.cell.c_str(), malloc_arenas);
  }
  if (idle->count() > 0) cl.idle_ns = static_cast<int64_t>(idle_ms) * 1000000;
  if (rate->count() > 0) {
    cl.rate = static_cast<double>(query_rate);
    cl.burst = std::max(1.0, cl.rate / 10);
  }
  if (new_rate->count() > 0) {
    cl.new_client_rate = static_cast<double>(new_client_rate);
    cl.new_client_burst = std::max(1.0, cl.new_client_rate);
  }
  // Block the signals before any thread exists (DDS threads inherit the
  // mask), then wait for them here: no async-signal-safety concerns.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  // Before Server::Start: the DDS and server threads inherit it.
  if (realtime) {
    std::string summary;
    Status s = EnterRealtime(rt, &summary);
    if (!s.ok()) {
      std::fprintf(stderr, "ctab serve: --realtime: %s\n", s.message().c_str());
      return kExitFailure;
    }
    if (o.log) std::fprintf(stderr, "ctab serve [%s]: %s\n", o.cell.c_str(), summary.c_str());
  }
  const std::vector<int> threads_before = ThreadIds();
  auto server = Server::Start(o);
  if (!server.ok()) {
    std::fprintf(stderr, "ctab serve: %s\n", server.status().ToString().c_str());
    return kExitFailure;
  }
  if (realtime) {
    // Cyclone's threads exist now: each must have inherited the policy
    // (or been given one by the DDS config, configs/dds-realtime.xml).
    int threads = 0;
    Status s = CheckCycloneThreadsRealtime(threads_before, &threads);
    if (!s.ok()) {
      std::fprintf(stderr, "ctab serve: --realtime: %s\n", s.message().c_str());
      return kExitFailure;
    }
    if (o.log) {
      std::fprintf(stderr, "ctab serve [%s]: %d DDS and server threads SCHED_FIFO\n",
                   o.cell.c_str(), threads);
    }
  }
  int sig = 0;
  sigwait(&set, &sig);
  // Replies written = answered - write failures (refused queries get none).
  const ServerCounters n = (*server)->counters();
  std::fprintf(stderr,
               "ctab serve [%s]: stopping (signal %d), %llu queries answered (%llu reply writes "
               "failed), %llu refused over their rate, %llu routed reply writers created "
               "(%llu failed, the longest in %.0f us; %llu clients switched to theirs alone), "
               "%llu heap trims (the longest in %.0f us)\n",
               o.cell.c_str(), sig, static_cast<unsigned long long>(n.queries),
               static_cast<unsigned long long>(n.reply_write_failures),
               static_cast<unsigned long long>(n.queries_refused),
               static_cast<unsigned long long>(n.routed_created),
               static_cast<unsigned long long>(n.routed_create_failures),
               static_cast<double>(n.routed_longest_create_ns) * 1e-3,
               static_cast<unsigned long long>(n.routed_switched),
               static_cast<unsigned long long>(n.heap_trims),
               static_cast<double>(n.heap_trim_longest_ns) * 1e-3);
  (*server)->Stop();
  return kExitOk;
}

}  // namespace ctab::dds
