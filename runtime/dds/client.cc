#include "runtime/dds/client.h"

#include <algorithm>
#include <cstdio>
#include <cstring>

#include "ctab/ctab.h"
#include "ctab_dds.h"  // generated from schemas/ctab_dds.idl
#include "runtime/dds/busy_poll.h"
#include "runtime/dds/ctab_dds_client.h"

namespace ctab::dds {

namespace {

// Replies taken per dds_take.
constexpr int kTakeBatch = 32;

// Reader-side filter: only this client's replies enter the reader history.
bool OwnReply(const void* sample, void* arg) {
  return static_cast<const ctab_dds_Reply*>(sample)->client_id == *static_cast<uint64_t*>(arg);
}

}  // namespace

struct Client::Buffers {
  ctab_dds_Query query;
  ctab_dds_Reply replies[kTakeBatch];
  void* ptrs[kTakeBatch];
  dds_sample_info_t infos[kTakeBatch];
};

Client::Client(const ClientOptions& options)
    : options_(options), client_id_(RandomId()), ring_(kMaxInFlight), bufs_(new Buffers) {
  std::memset(&bufs_->query, 0, sizeof bufs_->query);
  for (int i = 0; i < kTakeBatch; ++i) bufs_->ptrs[i] = &bufs_->replies[i];
}

Client::~Client() {
  if (own_participant_ && participant_ > 0) {
    dds_delete(participant_);
  } else {
    // Shared participant: delete only what we created.
    if (waitset_ > 0) dds_delete(waitset_);
    if (query_writer_ > 0) dds_delete(query_writer_);
    if (reply_reader_ > 0) dds_delete(reply_reader_);
    if (subscriber_ > 0) dds_delete(subscriber_);
    if (reply_topic_ > 0) dds_delete(reply_topic_);
  }
}

Result<std::unique_ptr<Client>> Client::Connect(const ClientOptions& options) {
  if (options.cell.empty() || options.cell.size() > ctab_dds_kMaxCellName) {
    return Status::InvalidArgument("cell name must have 1.." +
                                   std::to_string(ctab_dds_kMaxCellName) + " characters");
  }
  if (options.realtime && options.participant > 0) {
    return Status::InvalidArgument(
        "real-time mode needs the client's own participant (a shared one's Cyclone threads "
        "exist already): enter real-time mode before creating it (realtime.h)");
  }
  RealtimePrevious previous;
  std::string summary;
  if (options.realtime) {
    Status s = EnterRealtime(*options.realtime, &summary, &previous);
    if (s.code() == StatusCode::kInvalidArgument) return s;
    if (!s.ok()) return Status::Unsupported("real-time mode refused: " + s.message());
  }
  const std::vector<int> threads_before = options.realtime ? ThreadIds() : std::vector<int>{};
  std::unique_ptr<Client> c(new Client(options));
  Status s = c->Init();
  if (s.ok() && options.realtime) {
    int threads = 0;
    s = CheckCycloneThreadsRealtime(threads_before, &threads);
    if (!s.ok()) s = Status::Unsupported("real-time mode refused: " + s.message());
    summary += "; " + std::to_string(threads) + " Cyclone threads SCHED_FIFO";
  }
  if (!s.ok()) {
    c.reset();  // its participant first: Cyclone's threads end with the domain's last one
    LeaveRealtime(previous);
    return s;
  }
  c->realtime_summary_ = summary;
  return c;
}

Status Client::Init() {
  if (options_.participant > 0) {
    participant_ = options_.participant;
  } else {
    auto pp = CreateParticipant(options_.dds);
    if (!pp.ok()) return pp.status();
    participant_ = *pp;
    own_participant_ = true;
  }
  CopyBounded(options_.cell, bufs_->query.cell, sizeof bufs_->query.cell);
  bufs_->query.client_id = client_id_;

  dds_entity_t qt = dds_create_topic(participant_, &ctab_dds_Query_desc,
                                     QueryTopicName(options_.cell).c_str(), nullptr, nullptr);
  if (qt < 0) return Status::IoError(DdsError("create query topic", qt));
  // A topic entity of our own for the reply reader: Cyclone's filters are
  // per topic entity (set before the reader is created).
  reply_topic_ = dds_create_topic(participant_, &ctab_dds_Reply_desc,
                                  ReplyTopicName(options_.cell).c_str(), nullptr, nullptr);
  if (reply_topic_ < 0) return Status::IoError(DdsError("create reply topic", reply_topic_));
  dds_return_t rc = dds_set_topic_filter_and_arg(reply_topic_, OwnReply, &client_id_);
  if (rc != 0) return Status::IoError(DdsError("dds_set_topic_filter_and_arg", rc));

  dds_qos_t* q = QueryWriterQos();
  query_writer_ = dds_create_writer(participant_, qt, q, nullptr);
  dds_delete_qos(q);
  if (query_writer_ < 0) return Status::IoError(DdsError("create query writer", query_writer_));
  // Routed replies: the default partition ("", where every server's
  // broadcast writer and every legacy writer is) and our own, where a
  // server of this version writes our replies alone.
  dds_entity_t reply_parent = participant_;
  if (options_.routed_replies) {
    const std::string own = RoutedReplyPartition(client_id_);
    const char* names[2] = {"", own.c_str()};
    dds_qos_t* sq = dds_create_qos();
    dds_qset_partition(sq, 2, names);
    subscriber_ = dds_create_subscriber(participant_, sq, nullptr);
    dds_delete_qos(sq);
    if (subscriber_ < 0) return Status::IoError(DdsError("create reply subscriber", subscriber_));
    reply_parent = subscriber_;
  }
  q = ReplyQos();
  reply_reader_ = dds_create_reader(reply_parent, reply_topic_, q, nullptr);
  dds_delete_qos(q);
  if (reply_reader_ < 0) return Status::IoError(DdsError("create reply reader", reply_reader_));
  servers_.set_reader(reply_reader_);

  waitset_ = dds_create_waitset(participant_);
  if (waitset_ < 0) return Status::IoError(DdsError("create waitset", waitset_));
  read_cond_ = dds_create_readcondition(reply_reader_, DDS_ANY_STATE);
  if (read_cond_ < 0) return Status::IoError(DdsError("create readcondition", read_cond_));
  rc = dds_waitset_attach(waitset_, read_cond_, 0);
  if (rc != 0) return Status::IoError(DdsError("dds_waitset_attach", rc));
  return Status::Ok();
}

void Client::SetDeadline(std::chrono::nanoseconds deadline, int lost_after_misses) {
  options_.deadline = deadline;
  options_.lost_after_misses = lost_after_misses;
}

std::chrono::nanoseconds Client::time_lost() const {
  return std::chrono::nanoseconds(lost_total_ns_ + (lost_ ? MonotonicNs() - lost_since_ns_ : 0));
}

// A server slower than the deadline makes the client go lost and back
// every few queries. The first loss is logged at once; a loss within a
// second of the last line is logged once it has lasted kQuietSpellNs (short
// spells are only counted, in the next line), so a server that really is
// gone is still reported within a few cycles.
constexpr int64_t kLogPeriodNs = 1000000000;
constexpr int64_t kQuietSpellNs = 10000000;

void Client::SetLost(const char* why) {
  if (lost_) return;
  lost_ = true;
  ++lost_events_;
  lost_since_ns_ = MonotonicNs();
  lost_from_seq_ = next_seq_;
  lost_why_ = why;
  logged_spell_ = false;
  if (options_.log && (lost_events_ == 1 || lost_since_ns_ - last_log_ns_ >= kLogPeriodNs)) {
    LogLost(lost_since_ns_);
  }
}

void Client::LogLost(int64_t now) {
  logged_spell_ = true;
  last_log_ns_ = now;
  const uint64_t unlogged = lost_events_ - 1 - logged_events_;
  logged_events_ = lost_events_;
  const double for_s = static_cast<double>(now - lost_since_ns_) * 1e-9;
  if (unlogged > 0) {
    std::fprintf(stderr,
                 "ctab client [%s]: service lost (%s) %.3f s ago, after %llu short losses since "
                 "the last line; queries answer unknown (hold) at once until a server answers\n",
                 options_.cell.c_str(), lost_why_, for_s, static_cast<unsigned long long>(unlogged));
  } else {
    std::fprintf(stderr,
                 "ctab client [%s]: service lost (%s); queries answer unknown (hold) at once "
                 "until a server answers\n",
                 options_.cell.c_str(), lost_why_);
  }
}

void Client::SetBack() {
  misses_in_row_ = 0;
  if (!lost_) return;
  lost_ = false;
  const int64_t spell = MonotonicNs() - lost_since_ns_;
  lost_total_ns_ += spell;
  if (logged_spell_) {
    std::fprintf(stderr, "ctab client [%s]: service back after %.3f s lost\n",
                 options_.cell.c_str(), static_cast<double>(spell) * 1e-9);
  }
}

bool Client::ServiceAvailable() const {
  dds_publication_matched_status_t pm;
  dds_subscription_matched_status_t sm;
  if (dds_get_publication_matched_status(query_writer_, &pm) != 0) return false;
  if (dds_get_subscription_matched_status(reply_reader_, &sm) != 0) return false;
  return pm.current_count > 0 && sm.current_count > 0;
}

Status Client::WaitForService(std::chrono::nanoseconds timeout) {
  const int64_t deadline = MonotonicNs() + timeout.count();
  auto timed_out = [&] {
    return Status::Cancelled("timeout: no server for cell '" + options_.cell + "'");
  };
  // Polling: matching is a one-off at startup; 5 ms steps cost nothing.
  while (!ServiceAvailable()) {
    if (MonotonicNs() >= deadline) {
      SetLost("no server matched");
      return timed_out();
    }
    dds_sleepfor(DDS_MSECS(5));
  }
  // Matched here does not mean the server's reader has matched our writer
  // yet (what we write before that is not delivered to a volatile reader):
  // probe until a probe is answered.
  const double zeros[3 * ctab_dds_kMaxRobots] = {};
  // A probe lost here is no missed deadline of the controller's, and the
  // probes wait even while the service is lost.
  probing_ = true;
  for (;;) {
    int64_t left = deadline - MonotonicNs();
    if (left <= 0) {
      probing_ = false;
      SetLost("no server answered a probe");
      return timed_out();
    }
    probing_allowed_ = true;
    auto seq = Send(zeros, 0, nullptr);
    probing_allowed_ = false;
    if (!seq.ok()) {
      probing_ = false;
      return seq.status();
    }
    probe_floor_ = *seq;
    // 100 ms per probe: discovery on loopback completes within a few ms.
    auto r = Collect(*seq, std::chrono::nanoseconds(std::min<int64_t>(left, 100000000)));
    if (!r.ok()) {
      probing_ = false;
      return r.status();
    }
    if (r->status == ctab_dds_kStatusProbe) {
      probing_ = false;
      SetBack();
      return Status::Ok();
    }
  }
}

Result<uint64_t> Client::Send(const double* tcp, int robots, const double* target) {
  const bool probing = tcp != nullptr && robots == 0 && target == nullptr && probing_allowed_;
  // robots == 0 only for WaitForService's probes (tcp is then all zeros).
  if (tcp == nullptr || robots < (probing ? 0 : 1) ||
      robots > static_cast<int>(ctab_dds_kMaxRobots)) {
    return Status::InvalidArgument("robots must be 1..8 and tcp non-null");
  }
  const uint64_t seq = next_seq_;
  Slot& slot = ring_[seq % ring_.size()];
  if (slot.seq != 0) {
    return Status::InvalidArgument("too many queries in flight (max " +
                                   std::to_string(kMaxInFlight) + "): collect some first");
  }
  // Unmatched (a server that left cleanly, or none yet): lost at once,
  // without waiting for deadlines. The query is still written, so the
  // first server to match and answer brings the client back.
  if (!lost_ && !probing && !ServiceAvailable()) SetLost("no server matched");
  ctab_dds_Query& q = bufs_->query;
  q.seq = seq;
  q.robot_count = static_cast<uint16_t>(robots);
  std::memcpy(q.tcp, tcp, sizeof(double) * 3 * robots);
  q.has_target = target != nullptr;
  if (target != nullptr) std::memcpy(q.target, target, sizeof(double) * 3 * robots);
  slot.seq = seq;
  slot.done = false;
  slot.heard = {};
  slot.servers_wanted = 1;
  if (options_.all_servers) slot.servers_wanted = std::clamp(servers_.Count(), 1, kMaxServers);
  slot.result.send_ns = MonotonicNs();
  dds_return_t rc = dds_write(query_writer_, &q);
  if (rc != 0) {
    slot.seq = 0;
    return Status::IoError(DdsError("dds_write query", rc));
  }
  ++next_seq_;
  ++in_flight_;
  if (!probing) ledger_.Sent();
  return seq;
}

bool Client::Drain() {
  for (;;) {
    dds_return_t n = dds_take(reply_reader_, bufs_->ptrs, bufs_->infos, kTakeBatch, kTakeBatch);
    if (n < 0) return false;
    if (n == 0) return true;
    const int64_t now = MonotonicNs();
    for (int i = 0; i < n; ++i) {
      if (!bufs_->infos[i].valid_data) continue;
      const ctab_dds_Reply& r = bufs_->replies[i];
      if (r.client_id != client_id_) {
        ++misrouted_;
        continue;
      }
      // A reply of ours to a query sent since the loss, late or not,
      // proves a server is there.
      if (lost_ && r.seq >= lost_from_seq_) SetBack();
      Slot& slot = ring_[r.seq % ring_.size()];
      // The server (participant) of the writer: a server answers over two
      // writers for a while when it starts routing our replies
      // (reply_router.h), and its second copy is neither late nor another
      // server's answer.
      const uint64_t server = servers_.ServerOf(bufs_->infos[i].publication_handle);
      if (slot.seq != r.seq) {
        if (slot.collected_seq == r.seq && r.seq != 0) {
          if (slot.collected_heard.Has(server)) continue;
          // Collected already: a second server's answer to it, compared
          // (and remembered, so that its own second copy is not).
          if (r.status != slot.collected_status || r.pairs != slot.collected_pairs) {
            NoteLateDisagreement();
          }
          slot.collected_heard.Add(server);
        }
        // A probe answered after its own wait ended is expected, not late.
        if (r.seq > probe_floor_ || r.status != ctab_dds_kStatusProbe) ++late_;
        ledger_.Reply(r.seq);
        continue;  // timed out earlier, or a duplicate after collection
      }
      if (slot.heard.count == 0) {
        QueryResult& out = slot.result;
        out.seq = r.seq;
        out.table_version = r.table_version;
        out.table_hash = r.table_hash;
        out.server_receive_ns = r.server_receive_ns;
        out.server_send_ns = r.server_send_ns;
        out.receive_ns = now;
        out.disagreed = false;
      }
      if (slot.heard.Has(server)) continue;  // the same server's second copy
      Merge(slot, r.status, r.pairs, server);
    }
    if (n < kTakeBatch) return true;
  }
}

void Client::Merge(Slot& slot, int status, uint64_t pairs, uint64_t server) {
  if (slot.heard.count == 0) {
    slot.first_status = status;
    slot.first_pairs = pairs;
    slot.result.status = status;
    slot.result.pairs = pairs;
  } else if (status != slot.first_status || pairs != slot.first_pairs) {
    // Two answers to one query: hold. Collision with every pair either
    // named (a free answer names none).
    ++disagreements_;
    slot.result.status = CTAB_COLLISION;
    slot.result.pairs |= pairs;
    slot.result.disagreed = true;
  }
  slot.heard.Add(server);
  slot.done = slot.heard.count >= slot.servers_wanted;
}

void Client::NoteLateDisagreement() {
  ++late_disagreements_;
  const int64_t now = MonotonicNs();
  if (options_.log && now - last_disagreement_log_ns_ >= kLogPeriodNs) {
    last_disagreement_log_ns_ = now;
    std::fprintf(stderr,
                 "ctab client [%s]: servers disagree: a reply contradicts an answer already "
                 "returned (%llu so far); is a rogue or stale server on the domain?\n",
                 options_.cell.c_str(), static_cast<unsigned long long>(late_disagreements_));
  }
}

Result<QueryResult> Client::Collect(uint64_t seq) { return Collect(seq, options_.deadline); }

Result<QueryResult> Client::Collect(uint64_t seq, std::chrono::nanoseconds deadline) {
  Slot& slot = ring_[seq % ring_.size()];
  if (seq == 0 || slot.seq != seq) {
    return Status::InvalidArgument("query " + std::to_string(seq) + " is not in flight");
  }
  const int64_t start = MonotonicNs();
  const int64_t until = start + deadline.count();
  const int64_t spin_until = std::min(until, start + options_.spin.count());
  for (;;) {
    if (!Drain()) return Status::IoError("dds_take replies failed");
    if (slot.done) break;
    if (!lost_ && SpinAgain(spin_until)) continue;
    int64_t left = until - MonotonicNs();
    // Lost: no wait at all (a reply already taken above still counts).
    if (left <= 0 || (lost_ && !probing_)) {
      if (lost_ && !logged_spell_ && options_.log) {
        const int64_t now = MonotonicNs();
        if (now - lost_since_ns_ >= kQuietSpellNs) LogLost(now);
      }
      // Unknown, without allocating: a reply arriving later is dropped as late.
      QueryResult r = slot.result;
      r.seq = seq;
      r.status = CTAB_DDS_UNKNOWN;
      r.pairs = 0;
      r.receive_ns = MonotonicNs();
      slot.seq = 0;
      --in_flight_;
      if (!probing_) {
        ++unknowns_;
        // all_servers: some server replied in time, so it is no lost reply.
        if (slot.heard.count > 0) {
          ledger_.OnTime();
        } else {
          ledger_.GaveUp(seq);
        }
      }
      // A query given no time at all (its batch's budget already spent)
      // cannot tell a dead server from a busy cycle: only waits count.
      if (!lost_ && !probing_ && deadline.count() > 0) {
        ++misses_;
        if (++misses_in_row_ >= options_.lost_after_misses) SetLost("deadlines missed in a row");
      }
      return r;
    }
    dds_waitset_wait(waitset_, nullptr, 0, left);
  }
  QueryResult r = slot.result;
  slot.seq = 0;
  slot.collected_seq = seq;
  slot.collected_status = r.status;
  slot.collected_pairs = r.pairs;
  slot.collected_heard = slot.heard;
  --in_flight_;
  misses_in_row_ = 0;
  if (!probing_) ledger_.OnTime();
  return r;
}

Result<ReplyCounts> Client::Settle(std::chrono::nanoseconds grace) {
  if (!Drain()) return Status::IoError("dds_take replies failed");
  for (Slot& slot : ring_) {
    if (slot.seq == 0) continue;
    if (slot.heard.count > 0) {
      ledger_.OnTime();
    } else {
      ledger_.GaveUp(slot.seq);
    }
    slot.seq = 0;
    --in_flight_;
  }
  const int64_t until = MonotonicNs() + grace.count();
  while (ledger_.awaited() > 0) {
    const int64_t left = until - MonotonicNs();
    if (left <= 0) break;
    dds_waitset_wait(waitset_, nullptr, 0, left);
    if (!Drain()) return Status::IoError("dds_take replies failed");
  }
  return ledger_.counts();
}

Result<QueryResult> Client::Query(const double* tcp, int robots, const double* target) {
  return Query(tcp, robots, target, options_.deadline);
}

Result<QueryResult> Client::Query(const double* tcp, int robots, const double* target,
                                  std::chrono::nanoseconds deadline) {
  auto seq = Send(tcp, robots, target);
  if (!seq.ok()) return seq.status();
  return Collect(*seq, deadline);
}

}  // namespace ctab::dds

// ---- C API ---------------------------------------------------------------

struct ctab_dds_client {
  std::unique_ptr<ctab::dds::Client> client;
};

extern "C" {

namespace {

void CopyWhy(const std::string& text, char* why, size_t why_size) {
  if (why == nullptr || why_size == 0) return;
  const size_t n = std::min(text.size(), why_size - 1);
  std::memcpy(why, text.data(), n);
  why[n] = '\0';
}

int Open(const char* cell, int domain, const char* config_path,
         const ctab::dds::RealtimeOptions* realtime, ctab_dds_client** out, char* why,
         size_t why_size) {
  if (cell == nullptr || out == nullptr) return CTAB_DDS_E_ARG;
  *out = nullptr;
  try {
    ctab::dds::ClientOptions o;
    o.cell = cell;
    o.dds.domain = domain;
    if (config_path != nullptr) o.dds.config_path = config_path;
    if (realtime != nullptr) o.realtime = *realtime;
    auto c = ctab::dds::Client::Connect(o);
    if (!c.ok()) {
      CopyWhy(c.status().message(), why, why_size);
      switch (c.status().code()) {
        case ctab::StatusCode::kInvalidArgument: return CTAB_DDS_E_ARG;
        case ctab::StatusCode::kUnsupported: return CTAB_DDS_E_REALTIME;
        default: return CTAB_DDS_E_DDS;
      }
    }
    CopyWhy((*c)->realtime_summary(), why, why_size);
    *out = new ctab_dds_client{std::move(*c)};
    return 0;
  } catch (...) {
    return CTAB_E_NOMEM;
  }
}

}  // namespace

int ctab_dds_client_open(const char* cell, int domain, const char* config_path,
                         ctab_dds_client** out) {
  return Open(cell, domain, config_path, nullptr, out, nullptr, 0);
}

int ctab_dds_client_open_realtime(const char* cell, int domain, const char* config_path,
                                  int priority, int cpu, ctab_dds_client** out, char* why,
                                  size_t why_size) {
  const ctab::dds::RealtimeOptions rt{.priority = priority, .cpu = cpu};
  return Open(cell, domain, config_path, &rt, out, why, why_size);
}

void ctab_dds_client_close(ctab_dds_client* c) { delete c; }

int ctab_dds_client_wait(ctab_dds_client* c, int timeout_ms) {
  if (c == nullptr || timeout_ms < 0) return CTAB_DDS_E_ARG;
  try {
    return c->client->WaitForService(std::chrono::milliseconds(timeout_ms)).ok()
               ? 0
               : CTAB_DDS_E_TIMEOUT;
  } catch (...) {
    return CTAB_E_NOMEM;
  }
}

int ctab_dds_client_set_deadline(ctab_dds_client* c, int deadline_us, int lost_after_misses) {
  if (c == nullptr || deadline_us < 0 || lost_after_misses < 1) return CTAB_DDS_E_ARG;
  c->client->SetDeadline(std::chrono::microseconds(deadline_us), lost_after_misses);
  return 0;
}

int ctab_dds_client_set_spin(ctab_dds_client* c, int spin_us) {
  if (c == nullptr || spin_us < 0) return CTAB_DDS_E_ARG;
  c->client->SetSpin(std::chrono::microseconds(spin_us));
  return 0;
}

int ctab_dds_client_lost(const ctab_dds_client* c) {
  return c != nullptr && c->client->service_lost() ? 1 : 0;
}

namespace {

void CopyCounts(const ctab::dds::ReplyCounts& n, ctab_dds_reply_counts* out) {
  out->sent = n.sent;
  out->on_time = n.on_time;
  out->late = n.late;
  out->unanswered = n.unanswered;
}

}  // namespace

int ctab_dds_client_reply_counts(const ctab_dds_client* c, ctab_dds_reply_counts* out) {
  if (c == nullptr || out == nullptr) return CTAB_DDS_E_ARG;
  CopyCounts(c->client->reply_counts(), out);
  return 0;
}

int ctab_dds_client_settle(ctab_dds_client* c, int grace_ms, ctab_dds_reply_counts* out) {
  if (c == nullptr || out == nullptr || grace_ms < 0) return CTAB_DDS_E_ARG;
  auto n = c->client->Settle(std::chrono::milliseconds(grace_ms));
  if (!n.ok()) return CTAB_DDS_E_DDS;
  CopyCounts(*n, out);
  return 0;
}

int ctab_dds_query(ctab_dds_client* c, const double* tcp, int robots, const double* target,
                   int timeout_ms, uint64_t* pairs, uint64_t* version) {
  if (c == nullptr || tcp == nullptr || timeout_ms < -1) return CTAB_DDS_E_ARG;
  try {
    auto r = timeout_ms < 0
                 ? c->client->Query(tcp, robots, target)
                 : c->client->Query(tcp, robots, target, std::chrono::milliseconds(timeout_ms));
    if (!r.ok()) {
      switch (r.status().code()) {
        case ctab::StatusCode::kInvalidArgument: return CTAB_DDS_E_ARG;
        default: return CTAB_DDS_E_DDS;
      }
    }
    if (pairs != nullptr) *pairs = r->pairs;
    if (version != nullptr) *version = r->table_version;
    return r->status;
  } catch (...) {
    return CTAB_E_NOMEM;
  }
}

}  // extern "C"
