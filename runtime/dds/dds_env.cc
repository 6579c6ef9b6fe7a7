#include "runtime/dds/dds_env.h"

#include <time.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <random>
#include <set>

#include "runtime/dds/realtime.h"

namespace ctab::dds {

Result<dds_entity_t> CreateParticipant(const DdsOptions& options) {
  if (options.domain < 0 || options.domain > 232) {
    return Status::InvalidArgument("DDS domain " + std::to_string(options.domain) +
                                   " out of range 0..232 (default port mapping)");
  }
  static std::mutex mu;
  static std::set<int> created;  // domains this process created itself
  {
    std::lock_guard<std::mutex> lock(mu);
    if (!options.config_path.empty() && created.count(options.domain) == 0) {
      std::error_code ec;
      std::filesystem::path p = std::filesystem::absolute(options.config_path, ec);
      if (ec || !std::filesystem::exists(p, ec)) {
        return Status::NotFound("DDS config not found: " + options.config_path);
      }
      // Cyclone aborts the process on a thread it may not schedule as told.
      if (Status s = CheckConfigScheduling(options.config_path); !s.ok()) return s;
      std::string uri = "file://" + p.string();
      dds_entity_t d = dds_create_domain(static_cast<dds_domainid_t>(options.domain), uri.c_str());
      // PRECONDITION_NOT_MET: the domain exists already (created implicitly
      // by an earlier participant of this process): keep its config.
      if (d < 0 && d != DDS_RETCODE_PRECONDITION_NOT_MET) {
        return Status::InvalidArgument(DdsError("dds_create_domain", d) + " with " + uri);
      }
      created.insert(options.domain);
    }
  }
  dds_entity_t pp = dds_create_participant(static_cast<dds_domainid_t>(options.domain), nullptr,
                                           nullptr);
  if (pp < 0) return Status::IoError(DdsError("dds_create_participant", pp));
  // Domains live until the process exits, and Cyclone's receive threads
  // with them. With DDS Security those threads call OpenSSL, whose own
  // exit handler frees its locks: a message decrypted during exit then
  // crashes the process (SIGSEGV in EVP_CipherInit_ex, seen on one SIGTERM
  // of ctab serve in ten). So delete every DDS entity at exit, before
  // OpenSSL's handler: exit handlers run in reverse order of registration,
  // and OpenSSL registered its own while this first participant was made.
  static std::once_flag at_exit;
  std::call_once(at_exit, [] { std::atexit([] { dds_delete(DDS_CYCLONEDDS_HANDLE); }); });
  return pp;
}

namespace {

std::string EncodeCell(const std::string& cell) {
  static const char kHex[] = "0123456789abcdef";
  std::string out;
  for (unsigned char c : cell) {
    if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9')) {
      out += static_cast<char>(c);
    } else if (c == '_') {
      out += "__";
    } else {
      out += '_';
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  return out;
}

dds_qos_t* Reliable(dds_duration_t max_blocking) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, max_blocking);
  // Every type is @final: writers write XCDR1 (the first entry), which
  // XCDR1-only stacks read; readers also accept XCDR2 from other stacks.
  // Cyclone derives the same list from the types; saying it here keeps
  // it from depending on that derivation.
  static const dds_data_representation_id_t kReprs[] = {DDS_DATA_REPRESENTATION_XCDR1,
                                                         DDS_DATA_REPRESENTATION_XCDR2};
  dds_qset_data_representation(q, 2, kReprs);
  return q;
}

}  // namespace

std::string QueryTopicName(const std::string& cell) { return "ctab/" + EncodeCell(cell) + "/query"; }
std::string ReplyTopicName(const std::string& cell) { return "ctab/" + EncodeCell(cell) + "/reply"; }

std::string RoutedReplyPartition(uint64_t client_id) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(client_id));
  return std::string(kRoutedReplyPrefix) + hex;
}

dds_qos_t* QueryWriterQos() {
  // 100 ms: a write blocks only if kMaxInFlight queries are unacknowledged,
  // which means the server is gone; fail fast rather than stall a 1 ms cycle.
  dds_qos_t* q = Reliable(DDS_MSECS(100));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, kMaxInFlight);
  return q;
}

dds_qos_t* QueryReaderQos() {
  dds_qos_t* q = Reliable(DDS_MSECS(100));
  // Bounded: a server that falls behind (overload, a flood) keeps the
  // newest kQueryReaderDepth queries and drops the oldest, whose deadlines
  // have passed anyway (their clients hold); KEEP_ALL grew without bound.
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, kQueryReaderDepth);
  return q;
}

dds_qos_t* ReplyQos() {
  dds_qos_t* q = Reliable(DDS_MSECS(100));
  // Volatile: a reader gets only replies written after it matched, never
  // other (or earlier) clients' retained ones. The probes of
  // Client::WaitForService cover the start: a probe answered before the
  // server's writer matched our reader is lost and the next one is sent.
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, kReplyDepth);
  // Bounds how long unacknowledged replies to a reader that stopped
  // acknowledging stay in the writer's history (every client timeout is
  // shorter).
  dds_qset_lifespan(q, DDS_SECS(10));
  return q;
}

dds_qos_t* VersionQos() {
  dds_qos_t* q = Reliable(DDS_SECS(60));
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  return q;
}

dds_qos_t* VersionReaderQos() {
  dds_qos_t* q = VersionQos();
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  // Each sample may hold a whole table: a few at a time bound the memory.
  dds_qset_resource_limits(q, kVersionReaderDepth, DDS_LENGTH_UNLIMITED, kVersionReaderDepth);
  return q;
}

dds_qos_t* StatusQos() {
  dds_qos_t* q = Reliable(DDS_SECS(1));
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  return q;
}

int64_t MonotonicNs() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t{ts.tv_sec} * 1000000000 + ts.tv_nsec;
}

int64_t RealtimeNs() {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return int64_t{ts.tv_sec} * 1000000000 + ts.tv_nsec;
}

uint64_t RandomId() {
  static std::mutex mu;
  // 64 random bits per id: the generator is seeded from 256 bits of
  // random_device plus the clocks and the pid, so two processes (or one
  // restarted) never share a seed, and a 64-bit id collides with another
  // live one with odds of about n^2 / 2^65.
  static std::mt19937_64 rng = [] {
    std::random_device rd;
    const uint64_t t1 = static_cast<uint64_t>(MonotonicNs()), t2 = static_cast<uint64_t>(RealtimeNs());
    std::seed_seq seq{rd(), rd(), rd(), rd(), rd(), rd(), rd(), rd(),
                      static_cast<unsigned>(t1), static_cast<unsigned>(t1 >> 32),
                      static_cast<unsigned>(t2), static_cast<unsigned>(t2 >> 32),
                      static_cast<unsigned>(getpid())};
    return std::mt19937_64(seq);
  }();
  std::lock_guard<std::mutex> lock(mu);
  uint64_t v = 0;
  while (v == 0) v = rng();
  return v;
}

std::string DdsError(const char* what, dds_return_t rc) {
  return std::string(what) + ": " + dds_strretcode(rc) + " (" + std::to_string(rc) + ")";
}

bool CopyBounded(const std::string& s, char* dst, size_t capacity) {
  if (s.size() + 1 > capacity) return false;
  std::memcpy(dst, s.c_str(), s.size() + 1);
  return true;
}

}  // namespace ctab::dds
