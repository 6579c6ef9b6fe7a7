#include "runtime/dds/server.h"

#include <cstdio>
#include <cstring>
#include <filesystem>

#include "ctab_dds.h"  // generated from schemas/ctab_dds.idl
#include "runtime/dds/busy_poll.h"
#include "runtime/dds/publisher.h"
#include "runtime/dds/qos_events.h"
#include "runtime/dds/signed_tables.h"
#include "runtime/dds/version_check.h"

namespace ctab::dds {

namespace {

// Queries taken per dds_take: a burst from many pipelining clients is
// drained in few calls; 64 x ~420 bytes of preallocated samples.
constexpr int kTakeBatch = 64;

// Versions handled between two status checks: a flood of versions keeps
// the status (and its rejection counters) current.
constexpr int kVersionsPerRound = 16;

// The version reader's filter: only this server's cell.
bool OwnCellVersion(const void* sample, void* arg) {
  const auto* v = static_cast<const ctab_dds_TableVersion*>(sample);
  return std::strncmp(v->cell, static_cast<const char*>(arg), sizeof v->cell) == 0;
}

// The live table's robots, workspaces and pairs into a zeroed status (left
// zero without a table or beyond the IDL's bounds: a served table has at
// most kMaxRobots robots).
void FillLayout(const LoadedTable* lt, ctab_dds_ServerStatus& s) {
  if (lt == nullptr) return;
  const int robots = lt->robot_count();
  const int pairs = ctab_pair_count(lt->table);
  if (robots > static_cast<int>(ctab_dds_kMaxRobots) || pairs < 0 ||
      pairs > static_cast<int>(ctab_dds_kMaxPairs) ||
      lt->workspaces.size() != static_cast<size_t>(robots)) {
    return;
  }
  s.robot_count = static_cast<uint16_t>(robots);
  for (int r = 0; r < robots; ++r) {
    CopyBounded(lt->robot_names[r], s.robot_names[r].name, sizeof s.robot_names[r].name);  // "" if too long
    for (int a = 0; a < 3; ++a) {
      s.workspace_min[3 * r + a] = lt->workspaces[r][a];
      s.workspace_max[3 * r + a] = lt->workspaces[r][3 + a];
    }
  }
  s.pair_count = static_cast<uint16_t>(pairs);
  for (int k = 0; k < pairs; ++k) {
    int a = 0, b = 0;
    ctab_pair_robots(lt->table, k, &a, &b);
    s.pair_robot_a[k] = static_cast<uint8_t>(a);
    s.pair_robot_b[k] = static_cast<uint8_t>(b);
  }
}

}  // namespace

Server::Server(const ServerOptions& options)
    : options_(options), server_id_(RandomId()), heap_trim_(options.heap_trim_interval.count()) {}

Server::~Server() {
  Stop();
  router_.reset();  // its writers, before the participant goes
  if (participant_ > 0) dds_delete(participant_);
}

Result<std::unique_ptr<Server>> Server::Start(const ServerOptions& options) {
  if (options.cell.empty() || options.cell.size() > ctab_dds_kMaxCellName) {
    return Status::InvalidArgument("cell name must have 1.." +
                                   std::to_string(ctab_dds_kMaxCellName) + " characters");
  }
  std::unique_ptr<Server> s(new Server(options));
  Status st = s->Init();
  if (!st.ok()) return st;
  return s;
}

void Server::Log(const std::string& line) const {
  if (options_.log) std::fprintf(stderr, "ctab serve [%s]: %s\n", options_.cell.c_str(), line.c_str());
}

void Server::PinModelOf(const LoadedTable& t, const std::string& source) {
  if (has_model_ && model_.full) return;
  model_ = ModelOf(t, source);
  has_model_ = true;
  char h[24];
  std::snprintf(h, sizeof h, "%016llx", static_cast<unsigned long long>(model_.config_hash));
  Log("serving the model of " + source + " (config hash " + h + ", " +
      std::to_string(model_.robot_names.size()) + " robots)");
}

Status Server::Init() {
  // 0. The model to serve, if given.
  if (!options_.expect_config.empty()) {
    auto m = ParseExpectedModel(options_.expect_config);
    if (!m.ok()) return m.status();
    model_ = std::move(*m);
    has_model_ = true;
  }
  // The keys versions must be signed by, if given.
  if (!options_.trust_path.empty()) {
    auto keys = trust::TrustedKeys::Load(options_.trust_path);
    if (!keys.ok()) return keys.status();
    trust_ = std::make_unique<trust::TrustedKeys>(std::move(*keys));
    Log("accepting only versions signed by " + trust_->Describe());
  } else {
    Log("WARNING: no --trust: table versions are not authenticated, any process on the "
        "network can publish one");
  }
  const uint64_t now_ms = DefaultVersionNumber();
  // 1. Startup table: cache first, then --table; both get a version's checks.
  if (!options_.cache_dir.empty()) OpenCache(now_ms);
  if (live_.Current() == nullptr && !options_.table_path.empty()) {
    std::error_code ec;
    const uintmax_t bytes = std::filesystem::file_size(options_.table_path, ec);
    if (!ec && bytes > options_.limits.max_table_bytes) {
      return Status::InvalidArgument(options_.table_path + ": " + std::to_string(bytes) +
                                     " bytes, more than --max-table-bytes " +
                                     std::to_string(options_.limits.max_table_bytes));
    }
    std::unique_ptr<LoadedTable> lt;
    if (trust_) {
      // Needs TABLE.sig; serves as the version it was signed for.
      std::string signer;
      auto signed_table = OpenSignedTable(*trust_, options_.table_path, options_.cell,
                                          options_.limits.max_table_bytes, &signer);
      if (!signed_table.ok()) return signed_table.status();
      lt = std::move(*signed_table);
      Log(options_.table_path + ": signed by key " + signer);
    } else {
      ctab_table* t = nullptr;
      int rc = ctab_open(options_.table_path.c_str(), &t);
      if (rc != 0) {
        return Status::Corrupt(options_.table_path + ": " + ctab_strerror(rc) + " " +
                               ctab_last_error_detail());
      }
      lt = MakeLoadedTable(t, 0, ec ? 0 : static_cast<size_t>(bytes));
    }
    if (lt->cell != options_.cell) {
      return Status::Mismatch(options_.table_path + ": table is for cell '" + lt->cell +
                              "', not '" + options_.cell + "'");
    }
    const std::string m = ServableMismatch(*lt, has_model_ ? &model_ : nullptr);
    if (!m.empty()) return Status::Mismatch(options_.table_path + ": " + m);
    Log("loaded " + options_.table_path + " as version " + std::to_string(lt->version));
    PinModelOf(*lt, options_.table_path);
    live_.Swap(std::move(lt));
    // The file is its own store: a restart with the same --table serves it.
    cache_health_.SetLiveStored(true);
  }
  if (const LoadedTable* lt = live_.Current()) {
    has_table_ = true;
    live_version_ = lt->version;
    live_hash_ = lt->content_hash;
  }

  // 2. DDS entities.
  auto pp = CreateParticipant(options_.dds);
  if (!pp.ok()) return pp.status();
  participant_ = *pp;
  auto fail = [](const char* what, dds_return_t rc) { return Status::IoError(DdsError(what, rc)); };

  dds_entity_t qt = dds_create_topic(participant_, &ctab_dds_Query_desc,
                                     QueryTopicName(options_.cell).c_str(), nullptr, nullptr);
  if (qt < 0) return fail("create query topic", qt);
  dds_entity_t rt = dds_create_topic(participant_, &ctab_dds_Reply_desc,
                                     ReplyTopicName(options_.cell).c_str(), nullptr, nullptr);
  if (rt < 0) return fail("create reply topic", rt);
  dds_entity_t vt = dds_create_topic(participant_, &ctab_dds_TableVersion_desc, kTableVersionTopic,
                                     nullptr, nullptr);
  if (vt < 0) return fail("create version topic", vt);
  // Other cells' versions never enter the reader's bounded history, so
  // they cannot use it up (the filter is per topic entity: this
  // participant's only version endpoint is this reader).
  CopyBounded(options_.cell, cell_key_, sizeof cell_key_);
  dds_return_t frc = dds_set_topic_filter_and_arg(vt, OwnCellVersion, cell_key_);
  if (frc != 0) return fail("dds_set_topic_filter_and_arg", frc);
  dds_entity_t st = dds_create_topic(participant_, &ctab_dds_ServerStatus_desc, kServerStatusTopic,
                                     nullptr, nullptr);
  if (st < 0) return fail("create status topic", st);

  // Peers whose QoS does not match ours are logged (DDS drops them silently).
  qos_log_ = std::make_unique<QosEventLog>([this](const std::string& line) { Log(line); });
  dds_qos_t* q = QueryReaderQos();
  query_reader_ =
      dds_create_reader(participant_, qt, q, qos_log_->ForReader(QueryTopicName(options_.cell)));
  dds_delete_qos(q);
  if (query_reader_ < 0) return fail("create query reader", query_reader_);
  q = ReplyQos();
  reply_writer_ =
      dds_create_writer(participant_, rt, q, qos_log_->ForWriter(ReplyTopicName(options_.cell)));
  dds_delete_qos(q);
  if (reply_writer_ < 0) return fail("create reply writer", reply_writer_);
  q = VersionReaderQos();
  version_reader_ = dds_create_reader(participant_, vt, q, qos_log_->ForReader(kTableVersionTopic));
  dds_delete_qos(q);
  if (version_reader_ < 0) return fail("create version reader", version_reader_);
  q = StatusQos();
  status_writer_ = dds_create_writer(participant_, st, q, qos_log_->ForWriter(kServerStatusTopic));
  dds_delete_qos(q);
  if (status_writer_ < 0) return fail("create status writer", status_writer_);

  query_ws_ = dds_create_waitset(participant_);
  version_ws_ = dds_create_waitset(participant_);
  stop_guard_ = dds_create_guardcondition(participant_);
  dds_entity_t stop_guard2 = dds_create_guardcondition(participant_);
  if (query_ws_ < 0 || version_ws_ < 0 || stop_guard_ < 0 || stop_guard2 < 0) {
    return Status::IoError("cannot create waitsets / guard conditions");
  }
  dds_entity_t qrc = dds_create_readcondition(query_reader_, DDS_ANY_STATE);
  dds_entity_t vrc = dds_create_readcondition(version_reader_, DDS_ANY_STATE);
  if (qrc < 0 || vrc < 0) return Status::IoError("cannot create read conditions");
  dds_return_t rc = dds_waitset_attach(query_ws_, qrc, 0);
  if (rc == 0) rc = dds_waitset_attach(query_ws_, stop_guard_, 1);
  if (rc == 0) rc = dds_waitset_attach(version_ws_, vrc, 0);
  if (rc == 0) rc = dds_waitset_attach(version_ws_, stop_guard2, 1);
  if (rc != 0) return fail("dds_waitset_attach", rc);
  stop_guard2_ = stop_guard2;

  router_ = std::make_unique<ReplyRouter>(participant_, rt, reply_writer_, options_.routing);
  admission_ = std::make_unique<QueryAdmission>(query_reader_, router_.get(),
                                                options_.client_limits);
  PublishStatus();
  query_thread_ = std::thread([this] { QueryLoop(); });
  version_thread_ = std::thread([this] { VersionLoop(); });
  Log("ready on domain " + std::to_string(options_.dds.domain) +
      (has_table_ ? " with version " + std::to_string(live_version_.load()) : " without a table"));
  return Status::Ok();
}

void Server::CacheFailure(const std::string& what) {
  cache_health_.Failure(what);
  Log("cache: " + what);
}

void Server::OpenCache(uint64_t now_ms) {
  cache_ = std::make_unique<TableCache>(options_.cache_dir, options_.cell);
  Status init = cache_->Init();
  if (!init.ok()) {
    CacheFailure(init.message());
    return;
  }
  cache_->set_max_entry_bytes(options_.limits.max_table_bytes);
  std::vector<std::string> notes;
  cache_->RemoveStaleTemps(&notes);
  for (const std::string& n : notes) Log("cache: " + n);
  notes.clear();
  // Under --trust an entry needs its stored signature, checked before the
  // entry is parsed (signed_tables.h); a signed jump or model change passes.
  std::string signer;
  auto cached =
      trust_ ? LoadNewestSignedEntry(*trust_, *cache_, options_.cell,
                                     options_.limits.max_table_bytes,
                                     has_model_ ? &model_ : nullptr, &notes, &signer)
             : cache_->LoadNewest(&notes, [&](const LoadedTable& t) -> std::string {
                 if (VersionTooFarAhead(t.version, 0, now_ms, options_.limits.max_version_jump)) {
                   return "version more than " +
                          std::to_string(options_.limits.max_version_jump) +
                          " ahead of the clock (ms since the epoch)";
                 }
                 return ServableMismatch(t, has_model_ ? &model_ : nullptr);
               });
  if (cached.ok() && trust_) {
    Log("cached version " + std::to_string((*cached)->version) + " signed by key " + signer);
  }
  // A skipped entry is newer than the one served (or there is none).
  const std::string serving =
      cached.ok() ? "serving cached version " + std::to_string((*cached)->version)
                  : std::string("no cached version served");
  for (const std::string& n : notes) CacheFailure(n + "; " + serving);
  Status writable = cache_->CheckWritable();
  if (!writable.ok()) {
    CacheFailure(writable.message() + "; " + serving +
                 ", a version live before this start that was not stored is lost");
  }
  if (cached.ok()) {
    Log("loaded cached version " + std::to_string((*cached)->version));
    PinModelOf(**cached, "cached version " + std::to_string((*cached)->version));
    cache_->set_live_version((*cached)->version);
    live_.Swap(std::move(*cached));
    cache_health_.SetLiveStored(true);
  }
}

void Server::Stop() {
  if (stop_.exchange(true)) return;
  if (stop_guard_ > 0) dds_set_guardcondition(stop_guard_, true);
  if (stop_guard2_ > 0) dds_set_guardcondition(stop_guard2_, true);
  if (query_thread_.joinable()) query_thread_.join();
  if (version_thread_.joinable()) version_thread_.join();
}

void Server::QueryLoop() {
  ctab_dds_Query samples[kTakeBatch];
  void* ptrs[kTakeBatch];
  dds_sample_info_t infos[kTakeBatch];
  for (int i = 0; i < kTakeBatch; ++i) ptrs[i] = &samples[i];  // never loans
  char cell[sizeof(samples[0].cell)] = {};
  CopyBounded(options_.cell, cell, sizeof cell);
  ctab_dds_Reply reply;

  while (!stop_.load(std::memory_order_acquire)) {
    // 1 s timeout: idle clients are released even when no query comes.
    dds_return_t w = dds_waitset_wait(query_ws_, nullptr, 0, DDS_SECS(1));
    if (w < 0) break;
    if (w == 0) admission_->AfterBatch(MonotonicNs());
    int64_t spin_until = MonotonicNs() + options_.spin.count();
    for (;;) {
      dds_return_t n = dds_take(query_reader_, ptrs, infos, kTakeBatch, kTakeBatch);
      // Busy-poll (ServerOptions::spin) for the next query before sleeping.
      if (n == 0 && w > 0 && SpinAgain(spin_until)) continue;
      if (n <= 0) break;
      const int64_t t_recv = MonotonicNs();
      const LoadedTable* lt = live_.Acquire(0);
      for (int i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        const ctab_dds_Query& qu = samples[i];
        if (!admission_->Admit(infos[i], qu.client_id, t_recv)) continue;  // no reply
        std::memset(&reply, 0, sizeof reply);
        reply.client_id = qu.client_id;
        reply.seq = qu.seq;
        reply.server_receive_ns = t_recv;
        int status;
        uint64_t pairs = 0;
        if (qu.robot_count == 0) {
          status = ctab_dds_kStatusProbe;  // Client::WaitForService
        } else if (lt == nullptr) {
          status = ctab_dds_kStatusNoTable;
        } else if (std::strncmp(qu.cell, cell, sizeof cell) != 0) {
          status = ctab_dds_kStatusWrongCell;
        } else if (qu.robot_count != lt->robot_count()) {
          status = ctab_dds_kStatusBadRobots;
        } else if (qu.has_target) {
          status = ctab_query_motion(lt->table, qu.tcp, qu.target, &pairs);
        } else {
          status = ctab_query(lt->table, qu.tcp, &pairs);
        }
        if (lt != nullptr) {
          reply.table_version = lt->version;
          reply.table_hash = lt->content_hash;
        }
        reply.status = status;
        reply.pairs = status == CTAB_COLLISION ? pairs : 0;
        reply.server_send_ns = MonotonicNs();
        const bool written = router_->Write(reply, reply.server_send_ns) == 0;
        if (status == ctab_dds_kStatusProbe) continue;
        if (!written) reply_write_failures_.fetch_add(1, std::memory_order_relaxed);
        queries_.fetch_add(1, std::memory_order_relaxed);
        if (status < 0) query_errors_.fetch_add(1, std::memory_order_relaxed);
      }
      live_.Release(0);
      admission_->AfterBatch(t_recv);
      spin_until = MonotonicNs() + options_.spin.count();
    }
  }
}

void Server::VersionLoop() {
  int64_t last_status = MonotonicNs();
  while (!stop_.load(std::memory_order_acquire)) {
    // 1 s timeout: the status (with counters) is republished at least once
    // a second even when no version arrives.
    dds_return_t w = dds_waitset_wait(version_ws_, nullptr, 0, DDS_SECS(1));
    if (w < 0) break;
    bool changed = false;
    for (int k = 0; k < kVersionsPerRound; ++k) {
      void* ptrs[1] = {nullptr};  // loan: Cyclone owns the (large) bytes buffer
      dds_sample_info_t info;
      dds_return_t n = dds_take(version_reader_, ptrs, &info, 1, 1);
      if (n <= 0) break;
      if (info.valid_data) {
        HandleVersion(ptrs[0]);
        changed = true;
      }
      dds_return_loan(version_reader_, ptrs, n);
    }
    int64_t now = MonotonicNs();
    if (changed || now - last_status >= 1000000000) {
      PublishStatus();
      last_status = now;
    }
    // Here, not on the query thread (heap_trim.h).
    heap_trim_.Maybe(now, admission_->released());
  }
}

void Server::HandleVersion(const void* sample) {
  const auto* v = static_cast<const ctab_dds_TableVersion*>(sample);
  VersionCandidate c;
  c.cell.assign(v->cell, strnlen(v->cell, sizeof v->cell));
  if (c.cell != options_.cell) return;  // another cell's version: not for us
  c.version = v->version;
  c.content_hash = v->content_hash;
  c.bytes = v->bytes._buffer;
  c.size = v->bytes._length;
  c.signature = std::string_view(reinterpret_cast<const char*>(v->signature._buffer),
                                 v->signature._buffer != nullptr ? v->signature._length : 0);
  VersionDecision d = CheckVersion(c, options_.cell, live_.Current(), has_model_ ? &model_ : nullptr,
                                   options_.limits, DefaultVersionNumber(), trust_.get());
  if (d.verdict == Verdict::kAlreadyLive) {
    Log(d.reason);
    return;
  }
  if (d.verdict == Verdict::kReject) {
    Reject(c.version, d.reason);
    return;
  }
  if (d.model_change) {
    model_ = ModelOf(*d.table, "version " + std::to_string(d.table->version));
    has_model_ = true;
    Log("version " + std::to_string(d.table->version) + ": model change signed by key " +
        d.signer + ", now serving its model");
  }
  PinModelOf(*d.table, "version " + std::to_string(d.table->version));
  uint64_t version = d.table->version, hash = d.table->content_hash;
  // Stored before it goes live: a kill at any point after the swap restarts
  // with this version. A version that cannot be stored still goes live
  // (the old one is not safer) and the status says so.
  bool stored = false;
  if (cache_) {
    // Under --trust the signature first: an entry never lacks it.
    Status s = trust_ ? StoreEntrySignature(*cache_, version, c.signature) : Status::Ok();
    if (s.ok()) s = cache_->Store(version, c.bytes, c.size);
    stored = s.ok();
    if (!stored) {
      CacheFailure("version " + std::to_string(version) + " live but not stored: " + s.message());
    }
  }
  live_.Swap(std::move(d.table));
  if (cache_) cache_->set_live_version(version);
  cache_health_.SetLiveStored(stored);
  live_version_ = version;
  live_hash_ = hash;
  has_table_ = true;
  accepted_.fetch_add(1, std::memory_order_relaxed);
  char h[24];
  std::snprintf(h, sizeof h, "%016llx", static_cast<unsigned long long>(hash));
  Log("version " + std::to_string(version) + " live (" + std::to_string(c.size) + " bytes, hash " +
      h + (stored ? ", stored" : cache_ ? ", NOT stored" : "") +
      (d.signer.empty() ? "" : ", signed by key " + d.signer) + ")");
}

void Server::Reject(uint64_t version, const std::string& reason) {
  rejected_.fetch_add(1, std::memory_order_relaxed);
  {
    std::lock_guard<std::mutex> lock(rejection_mu_);
    last_rejection_ = reason;
    rejected_version_ = version;
  }
  Log("rejected " + reason);
}

void Server::PublishStatus() {
  ctab_dds_ServerStatus s;
  std::memset(&s, 0, sizeof s);
  CopyBounded(options_.cell, s.cell, sizeof s.cell);
  s.server_id = server_id_;
  s.has_table = has_table_.load();
  s.live_version = live_version_.load();
  s.live_hash = live_hash_.load();
  s.versions_accepted = accepted_.load();
  s.versions_rejected = rejected_.load();
  {
    std::lock_guard<std::mutex> lock(rejection_mu_);
    s.rejected_version = rejected_version_;
    std::snprintf(s.last_rejection, sizeof s.last_rejection, "%s", last_rejection_.c_str());
  }
  s.queries = queries_.load();
  s.query_errors = query_errors_.load();
  const CacheHealth::Snapshot ch = cache_health_.Get();
  s.live_stored = ch.live_stored;
  s.cache_failures = ch.failures;
  std::snprintf(s.last_cache_failure, sizeof s.last_cache_failure, "%s", ch.last_failure.c_str());
  s.queries_refused = admission_->refused();
  s.clients = admission_->clients();
  s.clients_released = admission_->released();
  FillLayout(live_.Current(), s);
  s.update_time_ns = RealtimeNs();
  dds_write(status_writer_, &s);
}

bool Server::has_table() const { return has_table_.load(); }
uint64_t Server::live_version() const { return live_version_.load(); }
uint64_t Server::live_hash() const { return live_hash_.load(); }
ServerCounters Server::counters() const {
  ServerCounters c{queries_.load(), query_errors_.load(), accepted_.load(), rejected_.load()};
  c.reply_write_failures = reply_write_failures_.load();
  if (admission_) {
    c.queries_refused = admission_->refused();
    c.clients = admission_->clients();
    c.clients_released = admission_->released();
  }
  if (router_) {
    c.routed_clients = router_->routed();
    c.routed_created = router_->created();
    c.routed_switched = router_->switched();
    c.routed_create_failures = router_->create_failures();
    c.routed_longest_create_ns = router_->longest_create_ns();
  }
  c.heap_trims = heap_trim_.trims();
  c.heap_trim_longest_ns = heap_trim_.longest_ns();
  return c;
}
std::string Server::last_rejection() const {
  std::lock_guard<std::mutex> lock(rejection_mu_);
  return last_rejection_;
}

}  // namespace ctab::dds
