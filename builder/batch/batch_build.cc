// RunBatch (batch_build.h): plan (keys, sharing, what is unchanged), write
// the resolved configs, then build the rest, one key at a time or (by
// default, in process) as many side by side as there are cores, rewriting
// the catalogue after each.
//
// A table is "unchanged" when the previous catalogue has its key, its file
// is there with the recorded size and its resolved config is there: files
// are only ever renamed into place complete, so size and name are enough,
// and a second run stays a few stat() calls per table.
#include "builder/batch/batch_build.h"

#include "builder/shard/three_valued.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "builder/batch/batch_progress.h"
#include "builder/batch/table_key.h"
#include "builder/batch/table_verify.h"
#include "builder/distribute/interrupt.h"
#include "builder/distribute/local_build.h"
#include "builder/sample/pair_space.h"
#include "builder/swept/pair_plan.h"
#include "builder/tools/build_flags.h"
#include "common/format/table_writer.h"

namespace ctab {
namespace {

namespace fs = std::filesystem;

// One distinct key of the batch and the manifest entries that share it.
struct Job {
  uint64_t key = 0;
  std::vector<size_t> entries;  // indices into manifest.tables, first builds
  BuildOptions options;
  uint64_t weight = 0;
  std::string file, config_file;
  std::optional<CatalogueEntry> done;  // the first entry's record once complete
};

std::string LayoutText(const TableOptions& t) {
  const std::string dims = std::to_string(LayoutDims(t.layout)) + "d";
  if (t.layout == Layout::k6D) return dims;
  Result<std::vector<int>> split = ResolveSplitAxes(t.layout, t.split);
  return dims + " " + (split.ok() ? SplitAxesName(split.value()) : "?");
}

std::string HashText(uint64_t h) { return KeyText(h); }

bool SameFile(const std::string& path, const std::string& bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str() == bytes;
}

int ResolvedThreads(const BatchOptions& o) {
  if (o.threads >= 0) return o.threads;
  if (o.processes <= 1) return 0;
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return std::max(1, cores / o.processes);
}

// The build routes of `ctab-build build` (cmd_build.cc), same bytes each.
Result<TableContent> BuildOne(const ManifestTable& entry, const Job& job, const BatchOptions& o,
                              ProgressSink* progress) {
  if (o.builder != nullptr) return o.builder->Build(entry, job.options, progress);
  const CellConfig& config = entry.config;
  if (o.processes > 1) {
    ProcessBuildOptions p;
    // The workers load the resolved config, wherever they run from.
    p.config_path = (fs::path(o.out_dir) / job.config_file).string();
    p.processes = o.processes;
    p.shards = o.shards > 0 ? o.shards : kShardsPerWorker * static_cast<uint32_t>(o.processes);
    p.worker_flags = TableOptionsToArgs(job.options.table);
    return BuildInProcesses(config, job.options, p, progress);
  }
  if (o.shards > 0) return BuildInProcessShards(config, job.options, o.shards, "", progress);
  return BuildTable(config, job.options, progress);
}

// How many tables a batch builds at once. Small tables leave cores idle
// when built one after another (their serial phases, few blocks to share
// out), so by default, in process, the tables are built side by side, one
// thread each, as many as there are cores; the bytes do not depend on the
// threads. One at a time as before when the user chose the parallelism
// (--threads, --processes, --shards), for an MPI builder (MPI calls from
// main's thread only), or when there is at most one table to build.
int SideBySide(const BatchOptions& o, size_t tables_to_build) {
  if (o.builder != nullptr || o.processes > 1 || o.shards > 0 || o.threads >= 0) return 1;
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return static_cast<int>(
      std::min<size_t>(std::max(1, cores), std::max<size_t>(1, tables_to_build)));
}

// A table's share of the progress that also stops the build when the
// batch stops on an error; Mark() goes through only for one build at a
// time (the timeline's phases mean nothing interleaved).
class RunningSink final : public ProgressSink {
 public:
  RunningSink(TableShare* share, const std::atomic<bool>* stop, bool side_by_side)
      : share_(share), stop_(stop), side_by_side_(side_by_side) {}
  void SetTotal(uint64_t units) override { share_->SetTotal(units); }
  void Add(uint64_t units) override { share_->Add(units); }
  bool Cancelled() const override { return stop_->load() || share_->Cancelled(); }
  void Mark(const std::string& event) override {
    if (!side_by_side_) share_->Mark(event);
  }

 private:
  TableShare* const share_;
  const std::atomic<bool>* const stop_;
  const bool side_by_side_;
};

// One build started and not yet written.
struct Running {
  Running(ProgressSink* batch, uint64_t weight, const std::atomic<bool>* stop, bool side_by_side)
      : share(batch, weight), sink(&share, stop, side_by_side) {}
  size_t job = 0;
  TableShare share;
  RunningSink sink;
  std::thread thread;  // side by side only
  bool over = false;   // the thread's build returned (guarded by RunBatch's mutex)
  Result<TableContent> table = Status::Internal("not built");
  double seconds = 0;
};

CatalogueEntry EntryFor(const ManifestTable& t, const Job& job, const CatalogueEntry& first) {
  CatalogueEntry e = first;
  e.cell = t.cell;
  e.variant = t.variant;
  e.source = t.config_source;
  return e;
}

Catalogue CurrentCatalogue(const Manifest& m, const std::vector<Job>& jobs) {
  Catalogue c;
  c.manifest = m.path;
  c.line = m.line;
  std::vector<std::optional<CatalogueEntry>> by_entry(m.tables.size());
  for (const Job& job : jobs) {
    if (!job.done) continue;
    for (size_t i : job.entries) by_entry[i] = EntryFor(m.tables[i], job, *job.done);
  }
  for (auto& e : by_entry) {
    if (e) c.tables.push_back(std::move(*e));
  }
  return c;
}

std::vector<std::string> SharedNames(const Manifest& m, const Job& job) {
  std::vector<std::string> names;
  for (size_t k = 1; k < job.entries.size(); ++k) {
    const ManifestTable& t = m.tables[job.entries[k]];
    names.push_back(t.cell + "/" + t.variant);
  }
  return names;
}

}  // namespace

Result<BatchSummary> RunBatch(const Manifest& manifest, const BatchOptions& o,
                              ProgressSink* progress,
                              const std::function<void(const BatchEvent&)>& log) {
  const fs::path dir(o.out_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Status::IoError(o.out_dir + ": cannot create directory: " + ec.message());

  // Plan: one job per distinct key, in manifest order of first use.
  std::vector<Job> jobs;
  std::map<uint64_t, size_t> job_of_key;
  for (size_t i = 0; i < manifest.tables.size(); ++i) {
    const ManifestTable& t = manifest.tables[i];
    BuildOptions options;
    options.table = t.config.table;
    options.threads = ResolvedThreads(o);
    Result<uint64_t> key = TableKey(t.config, options, o.three_valued);
    if (!key.ok()) return Status::InvalidArgument(t.where + ": " + key.status().message());
    if (const auto it = job_of_key.find(key.value()); it != job_of_key.end()) {
      jobs[it->second].entries.push_back(i);
      continue;
    }
    const uint64_t weight = TableWeight(t.config);
    if (weight == 0) {
      return Status::InvalidArgument(
          t.where + ": cell '" + t.cell + "' variant '" + t.variant +
          "': no two robots can ever collide (pairs: auto found no pair), so there is no "
          "table to build; list a pair under 'pairs:' in its config");
    }
    Job job;
    job.key = key.value();
    job.entries = {i};
    job.options = options;
    job.weight = weight;
    job.file = TableFileName(t.cell, job.key);
    job.config_file = job.file.substr(0, job.file.size() - 5) + ".yaml";
    job_of_key[job.key] = jobs.size();
    jobs.push_back(std::move(job));
  }

  // What the directory already holds. A catalogue that cannot be read is
  // as good as none: everything is rebuilt, nothing is trusted.
  std::map<std::string, CatalogueEntry> previous;
  if (Result<Catalogue> old = ReadCatalogue(o.out_dir); old.ok()) {
    for (CatalogueEntry& e : old->tables) previous.emplace(e.key, std::move(e));
  }
  BatchSummary summary;
  summary.entries = manifest.tables.size();
  summary.distinct = jobs.size();
  uint64_t weight_to_build = 0;
  std::vector<bool> build(jobs.size(), true);
  for (size_t j = 0; j < jobs.size(); ++j) {
    Job& job = jobs[j];
    const ManifestTable& first = manifest.tables[job.entries[0]];
    // The resolved config first: the workers of a build read it, and it
    // documents the table. Rewritten only when it differs.
    const std::string config_path = (dir / job.config_file).string();
    if (!SameFile(config_path, first.resolved_yaml)) {
      CTAB_RETURN_IF_ERROR(WriteFileAtomically(config_path, first.resolved_yaml));
    }
    const auto prev = previous.find(KeyText(job.key));
    if (!o.force && prev != previous.end() && prev->second.file == job.file) {
      const uint64_t size = fs::file_size(dir / job.file, ec);
      if (!ec && size == prev->second.bytes) {
        job.done = prev->second;
        job.done->config = job.config_file;
        if (o.verify_samples > 0 &&
            (!job.done->verify || job.done->verify->samples != o.verify_samples)) {
          job.done->verify.reset();  // measured again below, without a rebuild
        }
        build[j] = false;
        continue;
      }
    }
    weight_to_build += job.weight;
  }
  CTAB_RETURN_IF_ERROR(WriteCatalogue(CurrentCatalogue(manifest, jobs), o.out_dir));
  progress->SetTotal(weight_to_build);

  auto emit = [&](BatchEvent::Kind kind, size_t j, const std::string& error) {
    if (!log) return;
    BatchEvent ev;
    ev.kind = kind;
    ev.index = j + 1;
    ev.count = jobs.size();
    CatalogueEntry shown;
    if (jobs[j].done) {
      shown = *jobs[j].done;
    } else {
      const ManifestTable& t = manifest.tables[jobs[j].entries[0]];
      shown.cell = t.cell, shown.variant = t.variant, shown.key = KeyText(jobs[j].key);
      shown.file = jobs[j].file;
    }
    ev.entry = &shown;
    ev.also = SharedNames(manifest, jobs[j]);
    ev.error = error;
    log(ev);
  };
  auto verify = [&](Job& job) -> Status {
    if (o.verify_samples == 0 || job.done->verify) return Status::Ok();
    VerifyRequest r;
    r.ctab_build = o.ctab_build;
    r.config = (dir / job.config_file).string();
    r.table = (dir / job.file).string();
    r.samples = o.verify_samples;
    Result<VerifyFigures> v = VerifyTable(r);
    if (!v.ok()) return v.status();
    job.done->verify = v.value();
    return WriteCatalogue(CurrentCatalogue(manifest, jobs), o.out_dir);
  };

  // Tables side by side (SideBySide says when): each build runs on a
  // thread of its own, while this thread writes the finished tables, the
  // catalogue and the log, in the order the builds finish.
  const int slots = SideBySide(o, std::count(build.begin(), build.end(), true));
  std::mutex mu;
  std::condition_variable finished_cv;
  std::deque<std::unique_ptr<Running>> finished;  // one at a time: the build just run here
  std::vector<std::unique_ptr<Running>> running;  // started, not yet written
  std::atomic<bool> stop{false};                  // an error here: stop the builds
  // Joins every build still running on any return: they stop early.
  struct JoinAll {
    std::vector<std::unique_ptr<Running>>* running;
    std::atomic<bool>* stop;
    ~JoinAll() {
      stop->store(true);
      for (auto& r : *running) {
        if (r->thread.joinable()) r->thread.join();
      }
    }
  } join_all{&running, &stop};

  auto start = [&](size_t j, int threads) {
    auto r = std::make_unique<Running>(progress, jobs[j].weight, &stop, slots > 1);
    r->job = j;
    Running* raw = r.get();
    // A copy: this thread goes on updating the other jobs meanwhile.
    Job copy = jobs[j];
    if (threads > 0) copy.options.threads = threads;
    auto run = [&, raw, copy]() {
      const auto begin = std::chrono::steady_clock::now();
      raw->table = BuildOne(manifest.tables[copy.entries[0]], copy, o, &raw->sink);
      raw->seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    };
    if (slots == 1) {
      run();  // here: an MPI builder must be called from this thread
      finished.push_back(std::move(r));
      return;
    }
    running.push_back(std::move(r));
    raw->thread = std::thread([&, raw, run]() {
      run();
      std::lock_guard<std::mutex> lock(mu);
      raw->over = true;
      finished_cv.notify_one();
    });
  };
  // The next build to have finished, joined and out of `running`.
  auto next_finished = [&]() -> std::unique_ptr<Running> {
    if (slots == 1) {
      std::unique_ptr<Running> r = std::move(finished.front());
      finished.pop_front();
      return r;
    }
    std::unique_lock<std::mutex> lock(mu);
    Running* done = nullptr;
    finished_cv.wait(lock, [&] {
      for (auto& r : running) {
        if (r->over) done = r.get();
      }
      return done != nullptr;
    });
    lock.unlock();
    done->thread.join();
    auto it = std::find_if(running.begin(), running.end(),
                           [done](const std::unique_ptr<Running>& r) { return r.get() == done; });
    std::unique_ptr<Running> r = std::move(*it);
    running.erase(it);
    return r;
  };
  auto in_flight = [&]() { return slots == 1 ? finished.size() : running.size(); };

  size_t next = 0;
  bool cancelled = false;
  const size_t to_build = std::count(build.begin(), build.end(), true);
  size_t started = 0;
  for (;;) {
    // Start builds while there is a free slot, passing unchanged tables.
    while (!cancelled && next < jobs.size() && in_flight() < static_cast<size_t>(slots)) {
      if (InterruptRequested() || progress->Cancelled()) {
        cancelled = true;
        break;
      }
      const size_t j = next++;
      Job& job = jobs[j];
      const ManifestTable& first = manifest.tables[job.entries[0]];
      if (!build[j]) {
        ++summary.unchanged;
        const bool measure = o.verify_samples > 0 && !job.done->verify;
        if (Status s = verify(job); !s.ok()) {
          if (s.code() == StatusCode::kCancelled) return s;
          return Status(s.code(), first.where + ": " + s.message());
        }
        emit(measure ? BatchEvent::Kind::kVerified : BatchEvent::Kind::kUnchanged, j, "");
        continue;
      }
      // The cores left over by the builds running, shared by the tables
      // still to start: the last table of a batch gets every free core.
      int threads = 0;
      if (slots > 1) {
        const int free = slots - static_cast<int>(running.size());
        threads = std::max<int>(1, free / static_cast<int>(to_build - started));
      }
      ++started;
      start(j, threads);
    }
    if (in_flight() == 0) break;
    std::unique_ptr<Running> r = next_finished();
    Job& job = jobs[r->job];
    const ManifestTable& first = manifest.tables[job.entries[0]];
    Result<TableContent>& table = r->table;
    if (!table.ok()) {
      if (table.status().code() == StatusCode::kCancelled || InterruptRequested()) {
        cancelled = true;  // the other builds stop too; their tables are kept if finished
        continue;
      }
      if (o.builder != nullptr && !o.builder->CanContinue()) {
        return Status(table.status().code(), first.where + ": " + table.status().message());
      }
      ++summary.failed;
      r->share.Complete();  // its share of the bar is over either way
      emit(BatchEvent::Kind::kFailed, r->job, table.status().ToString());
      continue;
    }
    if (o.three_valued) {
      // After the merge, as `ctab-build build` does: same bytes.
      CTAB_RETURN_IF_ERROR(
          MakeThreeValued(first.config, job.options.threads, &table.value()));
    }
    Result<int64_t> when = BuildTimeUnix();
    if (!when.ok()) return when.status();
    table->build_time_unix = when.value();
    CTAB_RETURN_IF_ERROR(WriteTable(table.value(), (dir / job.file).string()));
    r->share.Complete();
    CatalogueEntry e;
    e.cell = first.cell;
    e.variant = first.variant;
    e.key = KeyText(job.key);
    e.file = job.file;
    e.config = job.config_file;
    e.source = first.config_source;
    e.bytes = fs::file_size(dir / job.file, ec);
    e.layout = LayoutText(job.options.table);
    e.threshold = job.options.table.threshold;
    e.symmetry = job.options.table.symmetry == SymmetryMode::kOff ? "off" : "auto";
    e.config_hash = HashText(ConfigHash(first.config));
    e.build_seconds = std::round(r->seconds * 1000) / 1000;  // ms: steadier files
    e.build_time_unix = when.value();
    job.done = e;
    CTAB_RETURN_IF_ERROR(WriteCatalogue(CurrentCatalogue(manifest, jobs), o.out_dir));
    ++summary.built;
    if (Status s = verify(job); !s.ok()) {
      if (s.code() == StatusCode::kCancelled) return s;
      return Status(s.code(), first.where + ": " + s.message());
    }
    emit(BatchEvent::Kind::kBuilt, r->job, "");
  }
  if (cancelled) return Status::Cancelled("batch interrupted");
  summary.catalogue = CurrentCatalogue(manifest, jobs);
  for (const Job& job : jobs) {
    if (job.done && job.done->verify && !job.done->verify->pass) ++summary.verify_failures;
  }
  return summary;
}

}  // namespace ctab
