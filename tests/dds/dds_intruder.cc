// dds_intruder: what a rogue or misbehaving process on the cell network
// does, for the security and flood tests. Plain DDS entities from
// schemas/ctab_dds.idl with the project's QoS, on whatever config and
// identity it is started with (configs/dds-loopback.xml: no credentials;
// configs/dds-secure.xml with CTAB_DDS_IDENTITY: someone else's role).
//
//   dds_intruder DOMAIN CONFIG CELL publish TABLE VERSION SECONDS
//       writes TABLE as VERSION of CELL, keeps the writer SECONDS
//   dds_intruder DOMAIN CONFIG CELL replies CLIENT_ID STATUS SECONDS
//       for SECONDS, reads the query topic and answers each query of
//       CLIENT_ID at once with a forged reply: status STATUS (0 = free),
//       pairs 0
//   dds_intruder DOMAIN CONFIG CELL query SECONDS
//       probes the cell's server for SECONDS; exit 0 if a probe was
//       answered, 3 if none was
//   dds_intruder DOMAIN CONFIG CELL flood-ids COUNT
//       writes COUNT queries, each with a new client id (probes)
//   dds_intruder DOMAIN CONFIG CELL flood SECONDS
//       writes point queries (two robots) from one client id as fast as it
//       can for SECONDS
//
// Prints one line "intruder: ..." with what it did; exit 2 on bad use, 1
// if its DDS entities cannot be created (for instance: permissions deny).
#include <dds/dds.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>

#include "ctab_dds.h"
#include "runtime/dds/dds_env.h"
#include "runtime/dds/publisher.h"

namespace ctab::dds {
namespace {

int Fail(const std::string& what) {
  std::printf("intruder: %s\n", what.c_str());
  return 1;
}

dds_entity_t Writer(dds_entity_t pp, const dds_topic_descriptor_t* desc, const std::string& name,
                    dds_qos_t* q) {
  dds_entity_t t = dds_create_topic(pp, desc, name.c_str(), nullptr, nullptr);
  if (t < 0) {
    dds_delete_qos(q);
    return t;
  }
  dds_entity_t w = dds_create_writer(pp, t, q, nullptr);
  dds_delete_qos(q);
  return w;
}

int Run(int argc, char** argv) {
  if (argc < 6) return 2;
  DdsOptions o;
  o.domain = std::atoi(argv[1]);
  o.config_path = argv[2];
  const std::string cell = argv[3], mode = argv[4];
  auto seconds = [](const char* s) { return std::chrono::milliseconds(std::atol(s) * 1000); };

  if (mode == "publish") {
    if (argc < 8) return 2;
    std::ifstream in(argv[5], std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    auto pub = TablePublisher::Create(o);
    if (!pub.ok()) return Fail("no publisher: " + pub.status().ToString());
    auto v = (*pub)->Publish(cell, std::strtoull(argv[6], nullptr, 10), bytes.data(), bytes.size());
    if (!v.ok()) return Fail("publish: " + v.status().ToString());
    std::printf("intruder: published version %llu, %d readers matched\n",
                static_cast<unsigned long long>(v->version), (*pub)->matched_readers());
    std::fflush(stdout);
    std::this_thread::sleep_for(seconds(argv[7]));
    std::printf("intruder: %d readers matched at the end\n", (*pub)->matched_readers());
    return 0;
  }

  auto pp = CreateParticipant(o);
  if (!pp.ok()) return Fail("no participant: " + pp.status().ToString());

  if (mode == "replies") {
    if (argc < 8) return 2;
    dds_entity_t w = Writer(*pp, &ctab_dds_Reply_desc, ReplyTopicName(cell), ReplyQos());
    if (w < 0) return Fail(DdsError("reply writer", w));
    // Reads the victim's queries (the query topic is readable by anyone on
    // an unsecured domain) and answers each at once.
    dds_entity_t qt = dds_create_topic(*pp, &ctab_dds_Query_desc, QueryTopicName(cell).c_str(),
                                       nullptr, nullptr);
    dds_qos_t* qq = QueryReaderQos();
    dds_entity_t qr = qt < 0 ? qt : dds_create_reader(*pp, qt, qq, nullptr);
    dds_delete_qos(qq);
    if (qr < 0) return Fail(DdsError("query reader", qr));
    dds_entity_t ws = dds_create_waitset(*pp);
    dds_waitset_attach(ws, dds_create_readcondition(qr, DDS_ANY_STATE), 0);
    const uint64_t victim = std::strtoull(argv[5], nullptr, 0);
    ctab_dds_Reply r;
    std::memset(&r, 0, sizeof r);
    r.client_id = victim;
    r.status = std::atoi(argv[6]);
    const auto end = std::chrono::steady_clock::now() + seconds(argv[7]);
    uint64_t written = 0, failed = 0, seen = 0;
    while (std::chrono::steady_clock::now() < end) {
      dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(100));
      ctab_dds_Query q[32];
      void* ptrs[32];
      dds_sample_info_t infos[32];
      for (int i = 0; i < 32; ++i) ptrs[i] = &q[i];
      const int n = dds_take(qr, ptrs, infos, 32, 32);
      for (int i = 0; i < n; ++i) {
        if (!infos[i].valid_data || q[i].client_id != victim) continue;
        ++seen;
        r.seq = q[i].seq;
        if (dds_write(w, &r) == 0) ++written; else ++failed;
      }
    }
    dds_publication_matched_status_t pm;
    dds_get_publication_matched_status(w, &pm);
    std::printf("intruder: saw %llu of the victim's queries, wrote %llu forged replies (%llu "
                "failed), %u readers matched\n",
                static_cast<unsigned long long>(seen), static_cast<unsigned long long>(written),
                static_cast<unsigned long long>(failed), pm.current_count);
    return 0;
  }

  dds_entity_t qw = Writer(*pp, &ctab_dds_Query_desc, QueryTopicName(cell), QueryWriterQos());
  if (qw < 0) return Fail(DdsError("query writer", qw));
  ctab_dds_Query q;
  std::memset(&q, 0, sizeof q);
  CopyBounded(cell, q.cell, sizeof q.cell);
  q.client_id = RandomId();

  if (mode == "query") {
    dds_entity_t rt = dds_create_topic(*pp, &ctab_dds_Reply_desc, ReplyTopicName(cell).c_str(),
                                       nullptr, nullptr);
    dds_qos_t* rq = ReplyQos();
    dds_entity_t rd = rt < 0 ? rt : dds_create_reader(*pp, rt, rq, nullptr);
    dds_delete_qos(rq);
    if (rd < 0) return Fail(DdsError("reply reader", rd));
    const auto end = std::chrono::steady_clock::now() + seconds(argv[5]);
    while (std::chrono::steady_clock::now() < end) {
      ++q.seq;
      dds_write(qw, &q);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      ctab_dds_Reply r[16];
      void* ptrs[16];
      dds_sample_info_t infos[16];
      for (int i = 0; i < 16; ++i) ptrs[i] = &r[i];
      const int n = dds_take(rd, ptrs, infos, 16, 16);
      for (int i = 0; i < n; ++i) {
        if (infos[i].valid_data && r[i].client_id == q.client_id) {
          std::printf("intruder: answered (status %d) after %llu probes\n", r[i].status,
                      static_cast<unsigned long long>(q.seq));
          return 0;
        }
      }
    }
    std::printf("intruder: no answer to %llu probes\n", static_cast<unsigned long long>(q.seq));
    return 3;
  }

  // Floods need the server matched first, or everything goes nowhere.
  for (int i = 0; i < 2000; ++i) {
    dds_publication_matched_status_t pm;
    if (dds_get_publication_matched_status(qw, &pm) == 0 && pm.current_count > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  uint64_t written = 0;
  if (mode == "flood-ids") {
    if (argc < 6) return 2;
    const uint64_t count = std::strtoull(argv[5], nullptr, 10);
    for (uint64_t i = 0; i < count; ++i) {
      q.client_id = RandomId();
      q.seq = 1;
      if (dds_write(qw, &q) == 0) ++written;
    }
  } else if (mode == "flood") {
    // Real point queries (two robots, inside the test tables' workspaces),
    // so the server's query counter shows what it answered.
    q.robot_count = 2;
    q.tcp[2] = q.tcp[5] = -0.7;
    const auto end = std::chrono::steady_clock::now() + seconds(argv[5]);
    while (std::chrono::steady_clock::now() < end) {
      for (int k = 0; k < 256; ++k) {
        ++q.seq;
        if (dds_write(qw, &q) == 0) ++written;
      }
    }
  } else {
    return 2;
  }
  std::printf("intruder: %s wrote %llu queries\n", mode.c_str(),
              static_cast<unsigned long long>(written));
  return 0;
}

}  // namespace
}  // namespace ctab::dds

int main(int argc, char** argv) {
  const int rc = ctab::dds::Run(argc, argv);
  if (rc == 2) std::fprintf(stderr, "usage: see tests/dds/dds_intruder.cc\n");
  return rc;
}
