// A third-party eProsima Fast DDS 2.9 client of `ctab serve`: written from
// schemas/ctab_dds.idl (a copy, compiled with fastddsgen at build time) and
// docs/dds-protocol.md alone; it includes no header of this project.
//
//   fastdds_client --domain N --cell NAME --robots R --queries FILE
//                  --out FILE [--status-out FILE] [--timeout-ms MS]
//
// The participant takes the default profile of the XML file named by
// FASTRTPS_DEFAULT_PROFILES_FILE (configs/fastdds-client-loopback.xml: UDPv4
// on 127.0.0.1 only, unicast discovery). Input and output are those of cyclone_client.c:
// one query per line (3 * R numbers), one answer line per query
// "<status> <pairs hex> <table_version> <table_hash hex>", and with
// --status-out the newest ctab/server_status sample of the cell as
// "key value" lines. Exit 0 when every query was answered (and a status
// sample was read), 1 otherwise.
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>

#include "ctab_dds.h"              // fastddsgen ctab_dds.idl
#include "ctab_ddsPubSubTypes.h"

namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;
using Clock = std::chrono::steady_clock;

constexpr int kDepth = 256;
constexpr uint64_t kMaxQueries = 100000;

// "ctab/" + escaped cell + "/" + suffix (docs/dds-protocol.md section 2).
std::string TopicName(const std::string& cell, const char* suffix) {
  static const char kHex[] = "0123456789abcdef";
  std::string out = "ctab/";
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
  return out + "/" + suffix;
}

uint64_t RandomId() {
  std::random_device rd;
  std::mt19937_64 rng((uint64_t{rd()} << 32) ^ rd() ^
                      static_cast<uint64_t>(Clock::now().time_since_epoch().count()));
  uint64_t v = 0;
  while (v == 0) v = rng();
  return v;
}

eprosima::fastrtps::Duration_t ToDuration(Clock::duration d) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(d).count();
  return eprosima::fastrtps::Duration_t(static_cast<int32_t>(ns / 1000000000),
                          static_cast<uint32_t>(ns % 1000000000));
}

// Writes q and waits up to timeout for the reply with its client_id and
// seq; true and *out. Other clients' replies and other seqs are dropped.
bool Ask(fdds::DataWriter* wr, fdds::DataReader* rd, ctab::dds::Query& q, ctab::dds::Reply* out,
         Clock::duration timeout) {
  if (!wr->write(&q)) return false;
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    ctab::dds::Reply r;
    fdds::SampleInfo info;
    while (rd->take_next_sample(&r, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || r.client_id() != q.client_id() || r.seq() != q.seq()) continue;
      *out = r;
      return true;
    }
    const auto now = Clock::now();
    if (now >= deadline) return false;
    rd->wait_for_unread_message(ToDuration(deadline - now));
  }
}

bool WaitMatched(fdds::DataWriter* wr, fdds::DataReader* rd, Clock::duration timeout) {
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    fdds::PublicationMatchedStatus pm;
    fdds::SubscriptionMatchedStatus sm;
    if (wr->get_publication_matched_status(pm) == ReturnCode_t::RETCODE_OK &&
        rd->get_subscription_matched_status(sm) == ReturnCode_t::RETCODE_OK &&
        pm.current_count > 0 && sm.current_count > 0) {
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

void WriteStatus(std::FILE* f, const ctab::dds::ServerStatus& s) {
  std::fprintf(f, "cell %s\nserver_id %" PRIx64 "\nhas_table %d\nlive_version %" PRIu64
               "\nlive_hash %" PRIx64 "\n",
               s.cell().c_str(), s.server_id(), s.has_table() ? 1 : 0, s.live_version(),
               s.live_hash());
  std::fprintf(f, "versions_accepted %" PRIu64 "\nversions_rejected %" PRIu64 "\nqueries %" PRIu64
               "\nquery_errors %" PRIu64 "\n",
               s.versions_accepted(), s.versions_rejected(), s.queries(), s.query_errors());
  std::fprintf(f, "queries_refused %" PRIu64 "\nclients %" PRIu64 "\nlast_rejection %s\n",
               s.queries_refused(), s.clients(), s.last_rejection().c_str());
  // The live table's layout: robots, their workspaces, the pairs (bit k of
  // Reply.pairs). Counts beyond the arrays are reported, not followed.
  const unsigned robots = s.robot_count(), pairs = s.pair_count();
  std::fprintf(f, "robot_count %u\npair_count %u\n", robots, pairs);
  if (robots > ctab::dds::kMaxRobots || pairs > ctab::dds::kMaxPairs) return;
  std::fprintf(f, "robots");
  for (unsigned r = 0; r < robots; ++r) std::fprintf(f, " %s", s.robot_names()[r].name().c_str());
  std::fprintf(f, "\n");
  for (unsigned r = 0; r < robots; ++r) {
    std::fprintf(f, "workspace %u", r);
    for (unsigned a = 0; a < 3; ++a) {
      std::fprintf(f, " %.17g %.17g", s.workspace_min()[3 * r + a], s.workspace_max()[3 * r + a]);
    }
    std::fprintf(f, "\n");
  }
  std::fprintf(f, "pairs");
  for (unsigned k = 0; k < pairs; ++k) {
    const unsigned a = s.pair_robot_a()[k], b = s.pair_robot_b()[k];
    if (a < robots && b < robots) {
      std::fprintf(f, " %s-%s", s.robot_names()[a].name().c_str(), s.robot_names()[b].name().c_str());
    } else {
      std::fprintf(f, " bad-index-%u-%u", a, b);
    }
  }
  std::fprintf(f, "\n");
}

// Takes status samples of `cell` until one counts at least `queries`
// answers or the deadline passes; true and *out (the newest seen).
bool ReadStatus(fdds::DataReader* rd, const std::string& cell, uint64_t queries,
                ctab::dds::ServerStatus* out, Clock::duration timeout) {
  const auto deadline = Clock::now() + timeout;
  bool seen = false;
  for (;;) {
    ctab::dds::ServerStatus s;
    fdds::SampleInfo info;
    while (rd->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || cell != s.cell().c_str()) continue;
      *out = s;
      seen = true;
    }
    if (seen && out->queries() >= queries) return true;
    const auto now = Clock::now();
    if (now >= deadline) return seen;
    rd->wait_for_unread_message(ToDuration(deadline - now));
  }
}

// Reads one query line of 3 * robots numbers into q.tcp(); 1 read, 0 end, -1 bad.
int ReadQuery(std::istream& in, int robots, ctab::dds::Query* q) {
  std::string line;
  if (!std::getline(in, line)) return 0;
  const char* p = line.c_str();
  q->tcp().fill(0.0);
  for (int i = 0; i < 3 * robots; ++i) {
    char* end = nullptr;
    q->tcp()[i] = std::strtod(p, &end);
    if (end == p) return -1;
    p = end;
  }
  return 1;
}

struct Options {
  int domain = -1;
  int robots = 0;
  int timeout_ms = 2000;
  std::string cell, queries, out, status_out;
};

class Client {
 public:
  ~Client() {
    if (participant_ != nullptr) {
      participant_->delete_contained_entities();
      fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    }
  }

  bool Init(const Options& o) {
    participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant(
        o.domain, fdds::PARTICIPANT_QOS_DEFAULT);  // the XML default profile
    if (participant_ == nullptr) return Fail("create_participant");
    if (query_type_.register_type(participant_) != ReturnCode_t::RETCODE_OK ||
        reply_type_.register_type(participant_) != ReturnCode_t::RETCODE_OK ||
        status_type_.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      return Fail("register_type");
    }
    fdds::Topic* qt = participant_->create_topic(TopicName(o.cell, "query"),
                                                 query_type_.get_type_name(),
                                                 fdds::TOPIC_QOS_DEFAULT);
    fdds::Topic* rt = participant_->create_topic(TopicName(o.cell, "reply"),
                                                 reply_type_.get_type_name(),
                                                 fdds::TOPIC_QOS_DEFAULT);
    fdds::Topic* st = participant_->create_topic("ctab/server_status",
                                                 status_type_.get_type_name(),
                                                 fdds::TOPIC_QOS_DEFAULT);
    fdds::Publisher* pub = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    fdds::Subscriber* sub = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (qt == nullptr || rt == nullptr || st == nullptr || pub == nullptr || sub == nullptr) {
      return Fail("create_topic / publisher / subscriber");
    }
    // QoS of docs/dds-protocol.md section 4. The data representation is
    // left at Fast DDS 2.9's default, XCDR1 (plain CDR).
    fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
    wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    wq.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(0, 100000000);
    wq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
    wq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    wq.history().depth = kDepth;
    writer_ = pub->create_datawriter(qt, wq);
    // Volatile reply reader: a reply written before it matched is lost,
    // which the probes cover.
    fdds::DataReaderQos rq = fdds::DATAREADER_QOS_DEFAULT;
    rq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    rq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
    rq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    rq.history().depth = kDepth;
    reader_ = sub->create_datareader(rt, rq);
    // The status topic is transient-local: the current sample at once.
    rq.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
    rq.history().depth = 1;
    status_reader_ = sub->create_datareader(st, rq);
    if (writer_ == nullptr || reader_ == nullptr || status_reader_ == nullptr) {
      return Fail("create_datawriter / create_datareader");
    }
    return true;
  }

  int Run(const Options& o) {
    std::ifstream in(o.queries);
    std::FILE* out = std::fopen(o.out.c_str(), "w");
    if (!in || out == nullptr) {
      std::fprintf(stderr, "fastdds_client: cannot open %s or %s\n", o.queries.c_str(),
                   o.out.c_str());
      if (out != nullptr) std::fclose(out);
      return 1;
    }
    int rc = Queries(o, in, out);
    if (std::fclose(out) != 0) rc = 1;
    return rc;
  }

 private:
  int Queries(const Options& o, std::istream& in, std::FILE* out) {
    if (!WaitMatched(writer_, reader_, std::chrono::seconds(20))) {
      std::fprintf(stderr, "fastdds_client: no server matched %s within 20 s\n",
                   TopicName(o.cell, "query").c_str());
      return 1;
    }
    ctab::dds::Query q;
    q.client_id(RandomId());
    q.cell(o.cell);
    q.seq(0);
    ctab::dds::Reply r;
    // Probes (robot_count 0) until one is answered: both directions matched.
    for (int tries = 0;; ++tries) {
      if (tries == 100) {
        std::fprintf(stderr, "fastdds_client: no probe answered\n");
        return 1;
      }
      q.seq(q.seq() + 1);
      if (Ask(writer_, reader_, q, &r, std::chrono::milliseconds(100)) &&
          r.status() == ctab::dds::kStatusProbe) {
        break;
      }
    }
    uint64_t sent = 0;
    for (;;) {
      const int got = ReadQuery(in, o.robots, &q);
      if (got == 0) break;
      if (got < 0 || sent == kMaxQueries) {
        std::fprintf(stderr, "fastdds_client: bad query line %" PRIu64 "\n", sent + 1);
        return 1;
      }
      q.robot_count(static_cast<uint16_t>(o.robots));
      q.has_target(false);
      q.seq(q.seq() + 1);
      if (!Ask(writer_, reader_, q, &r, std::chrono::milliseconds(o.timeout_ms))) {
        std::fprintf(stderr,
                     "fastdds_client: query %" PRIu64 " (seq %" PRIu64
                     ") not answered within %d ms\n",
                     sent + 1, q.seq(), o.timeout_ms);
        return 1;
      }
      std::fprintf(out, "%d %" PRIx64 " %" PRIu64 " %" PRIx64 "\n", static_cast<int>(r.status()),
                   r.pairs(), r.table_version(), r.table_hash());
      ++sent;
    }
    std::fprintf(stderr, "fastdds_client: %" PRIu64 " queries answered\n", sent);
    if (o.status_out.empty()) return 0;
    ctab::dds::ServerStatus s;
    if (!ReadStatus(status_reader_, o.cell, sent, &s, std::chrono::seconds(15))) {
      fdds::SubscriptionMatchedStatus sm;
      status_reader_->get_subscription_matched_status(sm);
      fdds::RequestedIncompatibleQosStatus iq;
      status_reader_->get_requested_incompatible_qos_status(iq);
      std::fprintf(stderr,
                   "fastdds_client: no status sample of %s on ctab/server_status (status "
                   "writers matched: %d, incompatible QoS offers: %d, last policy id %d)\n",
                   o.cell.c_str(), sm.current_count, iq.total_count, iq.last_policy_id);
      return 1;
    }
    std::FILE* sf = std::fopen(o.status_out.c_str(), "w");
    if (sf == nullptr) return 1;
    WriteStatus(sf, s);
    return std::fclose(sf) == 0 ? 0 : 1;
  }

  bool Fail(const char* what) {
    std::fprintf(stderr, "fastdds_client: %s failed\n", what);
    return false;
  }

  fdds::TypeSupport query_type_{new ctab::dds::QueryPubSubType()};
  fdds::TypeSupport reply_type_{new ctab::dds::ReplyPubSubType()};
  fdds::TypeSupport status_type_{new ctab::dds::ServerStatusPubSubType()};
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::DataWriter* writer_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
  fdds::DataReader* status_reader_ = nullptr;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    const char* v = argv[i + 1];
    if (a == "--domain") o.domain = std::atoi(v);
    else if (a == "--cell") o.cell = v;
    else if (a == "--robots") o.robots = std::atoi(v);
    else if (a == "--queries") o.queries = v;
    else if (a == "--out") o.out = v;
    else if (a == "--status-out") o.status_out = v;
    else if (a == "--timeout-ms") o.timeout_ms = std::atoi(v);
    else {
      std::fprintf(stderr, "fastdds_client: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  if (o.domain < 0 || o.cell.empty() || o.cell.size() > ctab::dds::kMaxCellName || o.robots < 1 ||
      o.robots > static_cast<int>(ctab::dds::kMaxRobots) || o.queries.empty() || o.out.empty() ||
      o.timeout_ms < 1) {
    std::fprintf(stderr,
                 "usage: fastdds_client --domain N --cell NAME --robots R --queries FILE --out "
                 "FILE [--status-out FILE] [--timeout-ms MS]\n");
    return 2;
  }
  Client client;
  if (!client.Init(o)) return 1;
  return client.Run(o);
}
