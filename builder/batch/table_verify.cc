// VerifyTable: posix_spawn of `ctab-build verify`, stdout and stderr into
// pipes drained together (poll), then ParseVerifyReport on stdout.
#include "builder/batch/table_verify.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <vector>

extern char** environ;

namespace ctab {
namespace {

// The report is a few lines; a runaway child cannot fill memory.
constexpr size_t kMaxReportBytes = size_t{1} << 20;

bool StartsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

}  // namespace

Result<VerifyFigures> ParseVerifyReport(const std::string& report) {
  VerifyFigures v;
  bool uniform = false, boundary = false, motions = false, result = false;
  std::istringstream lines(report);
  std::string line;
  while (std::getline(lines, line)) {
    unsigned long long a = 0, b = 0, c = 0, d = 0, e = 0;
    double rate = 0;
    if (StartsWith(line, "uniform:")) {
      uniform = std::sscanf(line.c_str(),
                            "uniform: %llu queries TP %llu TN %llu FP %llu FN %llu "
                            "false-alarm rate %lf%%",
                            &a, &b, &c, &d, &e, &rate) == 6;
      v.samples = a, v.tp = b, v.tn = c, v.fp = d, v.fn = e, v.false_alarm_percent = rate;
    } else if (StartsWith(line, "boundary:")) {
      double tol = 0, pct = 0;
      boundary = std::sscanf(line.c_str(),
                             "boundary: %llu colliding queries within %lf m of the collision "
                             "surface: detected %llu (%lf%%) FN %llu",
                             &a, &tol, &b, &pct, &c) == 5;
      v.boundary = a, v.boundary_fn = c;
    } else if (StartsWith(line, "motions:")) {
      motions = std::sscanf(line.c_str(),
                            "motions: %llu (exact model at %llu steps each): exact colliding "
                            "%llu table colliding %llu missed (exact collides, table free) %llu",
                            &a, &b, &c, &d, &e) == 5;
      v.motions = a, v.motions_missed = e;
    } else if (StartsWith(line, "result:")) {
      result = true;
      v.pass = line.find("PASS") != std::string::npos;
    }
  }
  if (!uniform || !boundary || !motions || !result) {
    return Status::InvalidArgument("verify report incomplete (uniform/boundary/motions/result)");
  }
  // The figures decide, not the word: a PASS with a false negative is a FAIL.
  v.pass = v.pass && v.false_negatives() == 0;
  return v;
}

Result<VerifyFigures> VerifyTable(const VerifyRequest& r) {
  const std::vector<std::string> args = {r.ctab_build, "verify",
                                         r.config,     r.table,
                                         "--samples",  std::to_string(r.samples),
                                         "--boundary", std::to_string(r.samples / 10),
                                         "--motions",  std::to_string(r.samples / 100)};
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  int out[2], err[2];
  if (::pipe2(out, O_CLOEXEC) != 0)
    return Status::IoError(std::string("pipe: ") + std::strerror(errno));
  if (::pipe2(err, O_CLOEXEC) != 0) {
    ::close(out[0]), ::close(out[1]);
    return Status::IoError(std::string("pipe: ") + std::strerror(errno));
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, out[1], 1);
  posix_spawn_file_actions_adddup2(&fa, err[1], 2);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  ::close(out[1]), ::close(err[1]);
  if (rc != 0) {
    ::close(out[0]), ::close(err[0]);
    return Status::IoError(r.ctab_build + ": cannot start verify: " + std::strerror(rc));
  }
  std::string text[2];
  pollfd fds[2] = {{out[0], POLLIN, 0}, {err[0], POLLIN, 0}};
  int open_fds = 2;
  while (open_fds > 0) {
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int k = 0; k < 2; ++k) {
      if (fds[k].fd < 0 || fds[k].revents == 0) continue;
      char buf[4096];
      const ssize_t n = ::read(fds[k].fd, buf, sizeof(buf));
      if (n > 0) {
        if (text[k].size() < kMaxReportBytes) text[k].append(buf, static_cast<size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        ::close(fds[k].fd);
        fds[k].fd = -1;
        --open_fds;
      }
    }
  }
  for (const pollfd& f : fds) {
    if (f.fd >= 0) ::close(f.fd);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFSIGNALED(status) && (WTERMSIG(status) == SIGINT || WTERMSIG(status) == SIGTERM)) {
    return Status::Cancelled("verify of " + r.table + " interrupted");
  }
  Result<VerifyFigures> figures = ParseVerifyReport(text[0]);
  if (!figures.ok()) {
    std::string detail = text[1];
    while (!detail.empty() && detail.back() == '\n') detail.pop_back();
    return Status::IoError("verify of " + r.table + " failed" +
                           (detail.empty() ? std::string() : ": " + detail));
  }
  return figures;
}

}  // namespace ctab
