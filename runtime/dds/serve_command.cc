// `ctab serve` (and the standalone ctab-serve): command line and signals.
#include <pthread.h>
#include <signal.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "runtime/dds/server.h"

namespace ctab::dds {

namespace {

void Usage(FILE* out) {
  std::fprintf(out,
               "usage: ctab serve --cell NAME [--table FILE] [--cache DIR] [--domain N]\n"
               "                  [--config dds.xml] [--quiet]\n"
               "Answers collision queries for cell NAME over DDS until SIGINT/SIGTERM.\n"
               "  --table FILE    initial table (version 0) if the cache has none\n"
               "  --cache DIR     keep accepted table versions; load the newest on start\n"
               "  --domain N      DDS domain id (default 0)\n"
               "  --config FILE   Cyclone DDS XML (e.g. configs/dds-loopback.xml)\n");
}

bool ParseInt(const char* s, int* out) {
  char* end = nullptr;
  long v = std::strtol(s, &end, 10);
  if (end == s || *end != '\0' || v < 0 || v > 100000) return false;
  *out = static_cast<int>(v);
  return true;
}

}  // namespace

int RunServeCommand(int argc, char** argv) {
  ServerOptions o;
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
