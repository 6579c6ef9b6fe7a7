// `ctab serve` names the topic and the policy when a peer's QoS does not
// match (DDS alone drops such a peer without a word on either side): a
// best-effort query writer (the server's reader requests reliable) and a
// transient-local reply reader (the server's writer offers volatile).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "ctab_dds.h"
#include "runtime/dds/dds_env.h"
#include "tests/dds/child_process.h"
#include "tests/dds/loopback_env.h"
#include "tests/dds/test_tables.h"

namespace ctab::dds {
namespace {

namespace fs = std::filesystem;
using testing::Bin;
using testing::ChildProcess;
using testing::ReadFile;


TEST(QosLogTest, IncompatiblePeersAreLoggedWithTopicAndPolicy) {
  testing::UseProcessTag();
  const int domain = 122;
  const std::string config = testing::LoopbackConfig();
  const fs::path dir = testing::ScratchDir("ctab_dds_qos_log", /*per_test=*/false);
  const std::string table = (dir / "t.ctab").string();
  std::ofstream(table, std::ios::binary) << testing::MakeTable({});
  const fs::path log = dir / "serve.log";
  ChildProcess server({Bin("runtime/tools/ctab"), "serve", "--cell", "test_cell", "--table", table,
                       "--domain", std::to_string(domain), "--config", config},
                      log.string());
  ASSERT_TRUE(server.running());
  ASSERT_TRUE(testing::WaitFor([&] { return ReadFile(log).find("ready on domain") != std::string::npos; }));

  auto pp = CreateParticipant({domain, config});
  ASSERT_TRUE(pp.ok());
  dds_entity_t qt = dds_create_topic(*pp, &ctab_dds_Query_desc, QueryTopicName("test_cell").c_str(),
                                     nullptr, nullptr);
  dds_entity_t rt = dds_create_topic(*pp, &ctab_dds_Reply_desc, ReplyTopicName("test_cell").c_str(),
                                     nullptr, nullptr);
  ASSERT_GT(qt, 0);
  ASSERT_GT(rt, 0);
  dds_qos_t* q = QueryWriterQos();
  dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_entity_t writer = dds_create_writer(*pp, qt, q, nullptr);
  dds_delete_qos(q);
  q = ReplyQos();
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_entity_t reader = dds_create_reader(*pp, rt, q, nullptr);
  dds_delete_qos(q);
  ASSERT_GT(writer, 0);
  ASSERT_GT(reader, 0);

  const std::string query_line =
      "incompatible QoS on ctab/test__cell/query: a remote writer is not matched with our reader, "
      "policy RELIABILITY";
  const std::string reply_line =
      "incompatible QoS on ctab/test__cell/reply: a remote reader is not matched with our writer, "
      "policy DURABILITY";
  EXPECT_TRUE(testing::WaitFor([&] {
    const std::string text = ReadFile(log);
    return text.find(query_line) != std::string::npos && text.find(reply_line) != std::string::npos;
  })) << ReadFile(log);
  // Neither endpoint matched (what the log line explains).
  dds_publication_matched_status_t pm{};
  dds_subscription_matched_status_t sm{};
  ASSERT_EQ(dds_get_publication_matched_status(writer, &pm), 0);
  ASSERT_EQ(dds_get_subscription_matched_status(reader, &sm), 0);
  EXPECT_EQ(pm.current_count, 0u);
  EXPECT_EQ(sm.current_count, 0u);
  dds_delete(*pp);
  EXPECT_EQ(server.Terminate(), 0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ctab::dds
