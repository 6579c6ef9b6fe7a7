// `ctab serve` (and the standalone ctab-serve): command line and signals.
#include <pthread.h>
#include <signal.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "runtime/dds/realtime.h"
#include "runtime/dds/server.h"

namespace ctab::dds {

namespace {

void Usage(FILE* out) {
  std::fprintf(out,
               "usage: ctab serve --cell NAME [--table FILE] [--cache DIR] [--domain N]\n"
               "                  [--config dds.xml] [--expect-config HASH|TABLE]\n"
               "                  [--max-table-bytes N] [--max-version-jump N]\n"
               "                  [--trust FILE|DIR] [--max-clients N]\n"
               "                  [--max-clients-per-participant N] [--client-idle-ms N]\n"
               "                  [--max-query-rate N] [--max-new-client-rate N] [--quiet]\n"
               "                  [--realtime [--rt-priority N] [--cpu N]]\n"
               "Answers collision queries for cell NAME over DDS until SIGINT/SIGTERM.\n"
               "  --table FILE    initial table (version 0) if the cache has none; with\n"
               "                  --trust it needs FILE.sig and serves as the signed version\n"
               "  --cache DIR     keep accepted table versions; load the newest on start\n"
               "  --domain N      DDS domain id (default 0)\n"
               "  --config FILE   Cyclone DDS XML (e.g. configs/dds-loopback.xml)\n"
               "  --expect-config HASH|TABLE\n"
               "                  serve only this cell model: a config hash (16 hex digits,\n"
               "                  as ctab info prints it) or the model of a table file (config\n"
               "                  hash, grid, robot names and workspaces); cell YAML is not\n"
               "                  read here. Default: the model of the first table loaded\n"
               "  --realtime      SCHED_FIFO (--rt-priority, default 80), memory locked,\n"
               "                  pinned to --cpu N if given, for every thread; fails (exit 1)\n"
               "                  without the privilege (CAP_SYS_NICE, CAP_IPC_LOCK)\n"
               "  --max-table-bytes N   refuse larger versions and cache entries\n"
               "                  (default 201326592 = 192 MiB)\n"
               "  --max-version-jump N  refuse versions more than N ahead of the live one\n"
               "                  and of the clock in ms (default 86400000 = a day)\n"
               "                  unless signed (with --trust)\n"
               "  --trust FILE|DIR  accept only versions signed by these keys (a .pub file\n"
               "                  of ctab-build keygen, or every .pub in DIR: rotation); a\n"
               "                  version of another model only if signed as a model change;\n"
               "                  cache entries need their signature, --table its TABLE.sig.\n"
               "                  Without it versions are not authenticated (a warning)\n"
               "  --max-clients N   client reply instances kept registered (default 4096);\n"
               "                  beyond it the least recently heard client is unregistered\n"
               "  --max-clients-per-participant N   of which from one participant (default\n"
               "                  256): a participant inventing ids churns only its own\n"
               "  --client-idle-ms N  unregister a client unheard this long (default 10000)\n"
               "  --max-query-rate N  queries per second per participant, 0 = no limit\n"
               "                  (default 50000, burst a tenth of it); queries over it get no\n"
               "                  reply (the client holds) and count as refused in the status\n"
               "  --max-new-client-rate N  new client ids per second per participant, 0 = no\n"
               "                  limit (default 100, burst as many); queries with ids beyond\n"
               "                  it are refused the same way\n");
}

bool ParseInt(const char* s, int* out) {
  char* end = nullptr;
  long v = std::strtol(s, &end, 10);
  if (end == s || *end != '\0' || v < 0 || v > 100000) return false;
  *out = static_cast<int>(v);
  return true;
}

bool ParseU64(const char* s, uint64_t* out) {
  if (*s < '0' || *s > '9') return false;
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull(s, &end, 10);
  if (*end != '\0' || errno == ERANGE) return false;
  *out = v;
  return true;
}

}  // namespace

int RunServeCommand(int argc, char** argv) {
  ServerOptions o;
  bool realtime = false;
  RealtimeOptions rt;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&](const char* name) -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "ctab serve: %s needs a value\n", name);
        return nullptr;
      }
      return argv[++i];
    };
    const char* v = nullptr;
    if (a == "--help" || a == "-h") {
      Usage(stdout);
      return 0;
    } else if (a == "--cell") {
      if (!(v = value("--cell"))) return 2;
      o.cell = v;
    } else if (a == "--table") {
      if (!(v = value("--table"))) return 2;
      o.table_path = v;
    } else if (a == "--cache") {
      if (!(v = value("--cache"))) return 2;
      o.cache_dir = v;
    } else if (a == "--domain") {
      if (!(v = value("--domain"))) return 2;
      if (!ParseInt(v, &o.dds.domain)) {
        std::fprintf(stderr, "ctab serve: bad --domain '%s'\n", v);
        return 2;
      }
    } else if (a == "--config") {
      if (!(v = value("--config"))) return 2;
      o.dds.config_path = v;
    } else if (a == "--trust") {
      if (!(v = value("--trust"))) return 2;
      o.trust_path = v;
    } else if (a == "--expect-config") {
      if (!(v = value("--expect-config"))) return 2;
      o.expect_config = v;
    } else if (a == "--max-table-bytes" || a == "--max-version-jump") {
      if (!(v = value(a.c_str()))) return 2;
      uint64_t n = 0;
      if (!ParseU64(v, &n) || n == 0) {
        std::fprintf(stderr, "ctab serve: bad %s '%s'\n", a.c_str(), v);
        return 2;
      }
      (a == "--max-table-bytes" ? o.limits.max_table_bytes : o.limits.max_version_jump) = n;
    } else if (a == "--max-clients" || a == "--max-clients-per-participant" ||
               a == "--client-idle-ms" || a == "--max-query-rate" ||
               a == "--max-new-client-rate") {
      if (!(v = value(a.c_str()))) return 2;
      uint64_t n = 0;
      const bool zero_ok = a == "--max-query-rate" || a == "--max-new-client-rate";
      if (!ParseU64(v, &n) || (n == 0 && !zero_ok) || n > (uint64_t{1} << 40)) {
        std::fprintf(stderr, "ctab serve: bad %s '%s'\n", a.c_str(), v);
        return 2;
      }
      ClientLimitOptions& cl = o.client_limits;
      if (a == "--max-clients") {
        cl.max_clients = n;
      } else if (a == "--max-clients-per-participant") {
        cl.max_per_source = n;
      } else if (a == "--client-idle-ms") {
        cl.idle_ns = static_cast<int64_t>(n) * 1000000;
      } else if (a == "--max-query-rate") {
        cl.rate = static_cast<double>(n);
        cl.burst = std::max(1.0, cl.rate / 10);
      } else {
        cl.new_client_rate = static_cast<double>(n);
        cl.new_client_burst = std::max(1.0, cl.new_client_rate);
      }
    } else if (a == "--realtime") {
      realtime = true;
    } else if (a == "--rt-priority" || a == "--cpu") {
      if (!(v = value(a.c_str()))) return 2;
      int n = 0;
      if (!ParseInt(v, &n) || (a == "--rt-priority" && (n < 1 || n > 99))) {
        std::fprintf(stderr, "ctab serve: bad %s '%s'\n", a.c_str(), v);
        return 2;
      }
      (a == "--rt-priority" ? rt.priority : rt.cpu) = n;
    } else if (a == "--quiet") {
      o.log = false;
    } else {
      std::fprintf(stderr, "ctab serve: unknown argument '%s'\n", a.c_str());
      Usage(stderr);
      return 2;
    }
  }
  if (o.cell.empty()) {
    std::fprintf(stderr, "ctab serve: --cell is required\n");
    Usage(stderr);
    return 2;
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
      return 1;
    }
    if (o.log) std::fprintf(stderr, "ctab serve [%s]: %s\n", o.cell.c_str(), summary.c_str());
  } else if (rt.priority != RealtimeOptions{}.priority || rt.cpu != -1) {
    std::fprintf(stderr, "ctab serve: --rt-priority and --cpu need --realtime\n");
    return 2;
  }
  auto server = Server::Start(o);
  if (!server.ok()) {
    std::fprintf(stderr, "ctab serve: %s\n", server.status().ToString().c_str());
    return 1;
  }
  int sig = 0;
  sigwait(&set, &sig);
  std::fprintf(stderr, "ctab serve [%s]: stopping (signal %d), %llu queries answered\n",
               o.cell.c_str(), sig,
               static_cast<unsigned long long>((*server)->counters().queries));
  (*server)->Stop();
  return 0;
}

}  // namespace ctab::dds
