#include "builder/tools/progress.h"

#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace ctab {
namespace {

// Redraw period on a terminal: 10 per second is smooth to the eye and costs
// nothing measurable.
constexpr auto kTick = std::chrono::milliseconds(100);
// Plain lines: every 5 s or every 10 %, whichever comes first, so a log
// gets at most a dozen lines for a short build and a heartbeat for a long one.
constexpr double kPlainPeriodS = 5.0;
constexpr int kBarWidth = 24;

// 1234567 -> "1.23M". Three significant digits are enough for a rate.
std::string Human(double v) {
  static const char* const kSuffix[] = {"", "k", "M", "G", "T", "P"};
  int k = 0;
  while (std::fabs(v) >= 1000 && k < 5) {
    v /= 1000;
    ++k;
  }
  char buf[32];
  if (k == 0) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
  } else {
    std::snprintf(buf, sizeof buf, "%.3g%s", v, kSuffix[k]);
  }
  return buf;
}

// Seconds -> "42s", "3m07s", "2h05m".
std::string Duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = std::lround(s);
  char buf[32];
  if (t < 60) {
    std::snprintf(buf, sizeof buf, "%lds", t);
  } else if (t < 3600) {
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  }
  return buf;
}

}  // namespace

void TimelineMark(const std::string& event) {
  static const bool enabled = [] {
    const char* env = std::getenv("CTAB_BUILD_TIMELINE");
    return env != nullptr && std::strcmp(env, "1") == 0;
  }();
  if (!enabled) return;
  timespec now;
  clock_gettime(CLOCK_REALTIME, &now);
  std::fprintf(stderr, "timeline %d %lld.%06ld %s\n", static_cast<int>(getpid()),
               static_cast<long long>(now.tv_sec), now.tv_nsec / 1000, event.c_str());
}

ConsoleProgress::ConsoleProgress(ProgressOptions options)
    : options_(std::move(options)),
      terminal_(options_.mode == ProgressOptions::Mode::kTerminal ||
                (options_.mode == ProgressOptions::Mode::kAuto && options_.out != nullptr &&
                 isatty(fileno(options_.out)) == 1)),
      start_(Clock::now()) {
  if (!options_.quiet && options_.out != nullptr) drawer_ = std::thread([this] { DrawLoop(); });
}

ConsoleProgress::~ConsoleProgress() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  wake_.notify_all();
  if (drawer_.joinable()) drawer_.join();
}

void ConsoleProgress::SetTotal(uint64_t units) {
  if (units > 0 && work_start_ns_.load() < 0) {
    int64_t unset = -1;
    const int64_t now =
        std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start_).count();
    work_start_ns_.compare_exchange_strong(unset, now);
  }
  total_.store(units);
}

void ConsoleProgress::Add(uint64_t units) { done_.fetch_add(units); }

double ConsoleProgress::ElapsedSeconds() const {
  return std::chrono::duration<double>(Clock::now() - start_).count();
}

std::string ConsoleProgress::Format(bool final_line) const {
  const double elapsed = ElapsedSeconds();
  const uint64_t total = total_.load();
  const uint64_t done = std::min(done_.load(), total == 0 ? done_.load() : total);
  const double frac = total == 0 ? 0.0 : static_cast<double>(done) / static_cast<double>(total);
  // While running: the rate of the work phase (what the ETA needs); at the
  // end: over the whole run, planning included (what the user waited).
  const int64_t work_start_ns = work_start_ns_.load();
  const double span = final_line || work_start_ns < 0
                          ? elapsed
                          : elapsed - static_cast<double>(work_start_ns) * 1e-9;
  const double rate = span > 0 ? static_cast<double>(done) / span : 0;
  std::string rates = Human(rate) + " units/s";
  if (options_.cells_total > 0 && span > 0) {
    // Exact at the end; an estimate (work is not spread evenly) before.
    rates += std::string(final_line ? ", " : ", ~") +
             Human(options_.cells_total * (final_line ? 1.0 : frac) / span) + " 6D cells/s";
  }
  char buf[256];
  if (final_line) {
    std::snprintf(buf, sizeof buf, "ctab-build: %s done in %s (%s units, %s)",
                  options_.label.c_str(), Duration(elapsed).c_str(),
                  Human(static_cast<double>(done)).c_str(), rates.c_str());
    return buf;
  }
  if (total == 0) {
    // No total yet: the build is still planning its work.
    std::snprintf(buf, sizeof buf, "%s%s preparing, elapsed %s",
                  terminal_ ? "" : "ctab-build: ", options_.label.c_str(),
                  Duration(elapsed).c_str());
    return buf;
  }
  const double eta = rate > 0 ? static_cast<double>(total - done) / rate : NAN;
  if (terminal_) {
    const int filled = static_cast<int>(frac * kBarWidth);
    std::string bar(static_cast<size_t>(filled), '#');
    bar.resize(kBarWidth, '.');
    std::snprintf(buf, sizeof buf, "%s [%s] %5.1f%%  %s  ETA %s", options_.label.c_str(),
                  bar.c_str(), 100 * frac, rates.c_str(), Duration(eta).c_str());
  } else {
    std::snprintf(buf, sizeof buf, "ctab-build: %s %.0f%% (%s of %s units, %s), elapsed %s, ETA %s",
                  options_.label.c_str(), 100 * frac, Human(static_cast<double>(done)).c_str(),
                  Human(static_cast<double>(total)).c_str(), rates.c_str(),
                  Duration(elapsed).c_str(), Duration(eta).c_str());
  }
  return buf;
}

// REQUIRES: mu_ held.
void ConsoleProgress::Emit(const std::string& line, bool final_line) {
  if (terminal_) {
    // \r + erase-to-end-of-line redraws in place.
    std::fprintf(options_.out, "\r%s\033[K%s", line.c_str(), final_line ? "\n" : "");
  } else {
    std::fprintf(options_.out, "%s\n", line.c_str());
  }
  std::fflush(options_.out);
  shown_ = true;
}

void ConsoleProgress::DrawLoop() {
  std::unique_lock<std::mutex> lock(mu_);
  while (!stop_) {
    wake_.wait_for(lock, kTick, [this] { return stop_; });
    if (stop_) break;
    const double elapsed = ElapsedSeconds();
    if (elapsed < options_.start_after_s) continue;
    if (terminal_) {
      Emit(Format(false), false);
      continue;
    }
    const uint64_t total = total_.load();
    const int decile =
        total == 0 ? 0 : static_cast<int>(10 * std::min<uint64_t>(done_.load(), total) / total);
    if (!shown_ || elapsed - last_plain_s_ >= kPlainPeriodS || decile > last_plain_decile_) {
      Emit(Format(false), false);
      last_plain_s_ = elapsed;
      last_plain_decile_ = decile;
    }
  }
}

void ConsoleProgress::Finish(bool completed) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stop_) return;
    stop_ = true;
  }
  wake_.notify_all();
  if (drawer_.joinable()) drawer_.join();
  std::lock_guard<std::mutex> lock(mu_);
  if (!shown_) return;
  if (completed) {
    Emit(Format(true), true);
  } else if (terminal_) {
    std::fprintf(options_.out, "\n");
    std::fflush(options_.out);
  }
}

}  // namespace ctab
