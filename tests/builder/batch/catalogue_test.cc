// The catalogue's files: JSON that a strict RFC 8259 reader (nlohmann-json,
// Debian nlohmann-json3-dev: no NaN, no comments, no trailing commas, valid
// UTF-8 only) accepts and
// that reads back to the same catalogue whatever bytes its strings hold,
// CSV quoting, lookups by cell and variant, refusal of file names that
// leave the directory; and the batch's pieces around it: the progress
// share of one table and the verify report's figures.
#include "builder/batch/catalogue.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <string>
#include <vector>

#include "builder/batch/batch_progress.h"
#include "builder/batch/json_writer.h"
#include "builder/batch/table_verify.h"

namespace ctab {
namespace {

using nlohmann::json;

// Parses text strictly; ADD_FAILURE with the reader's message if it is not
// JSON, and a null value.
json ParseStrict(const std::string& text) {
  try {
    return json::parse(text, /*cb=*/nullptr, /*allow_exceptions=*/true, /*ignore_comments=*/false);
  } catch (const json::parse_error& e) {
    ADD_FAILURE() << e.what() << "\n" << text;
    return json();
  }
}

Catalogue Sample() {
  Catalogue c;
  c.manifest = "configs/lines/packing_line.yaml";
  c.line = "packing_line";
  CatalogueEntry e;
  e.cell = "infeed";
  e.variant = "suction";
  e.key = "00112233aabbccdd";
  e.file = "infeed-00112233aabbccdd.ctab";
  e.config = "infeed-00112233aabbccdd.yaml";
  e.source = "configs/two_delta.yaml";
  e.bytes = 273472;
  e.layout = "4d zz'";
  e.threshold = 0;
  e.symmetry = "auto";
  e.config_hash = "0123456789abcdef";
  e.build_seconds = 0.875;
  e.build_time_unix = 1;
  c.tables.push_back(e);
  e.variant = "gripper";
  e.verify = VerifyFigures{.samples = 1000,
                           .tp = 100,
                           .tn = 700,
                           .fp = 200,
                           .fn = 0,
                           .false_alarm_percent = 22.222,
                           .boundary = 100,
                           .boundary_fn = 0,
                           .motions = 10,
                           .motions_missed = 0,
                           .pass = true};
  c.tables.push_back(e);
  return c;
}

TEST(JsonWriter, EscapesEveryControlCharacterQuoteAndBackslash) {
  EXPECT_EQ(JsonQuote("a\"b\\c"), "\"a\\\"b\\\\c\"");
  EXPECT_EQ(JsonQuote("\n\r\t"), "\"\\n\\r\\t\"");
  EXPECT_EQ(JsonQuote(std::string("\x01\x1f\x7f", 3)), "\"\\u0001\\u001f\\u007f\"");
  EXPECT_EQ(JsonQuote(std::string("\0", 1)), "\"\\u0000\"");
  EXPECT_EQ(JsonQuote("\xc3\xa9\xe2\x82\xac\xf0\x9f\x98\x80"),
            "\"\xc3\xa9\xe2\x82\xac\xf0\x9f\x98\x80\"");  // valid UTF-8 kept
  // Invalid UTF-8: a lone continuation, an overlong, a surrogate, a cut sequence.
  EXPECT_EQ(JsonQuote("\x80"), "\"\\ufffd\"");
  EXPECT_EQ(JsonQuote("\xc0\xaf"), "\"\\ufffd\\ufffd\"");
  EXPECT_EQ(JsonQuote("\xed\xa0\x80"), "\"\\ufffd\\ufffd\\ufffd\"");
  EXPECT_EQ(JsonQuote("\xe2\x82"), "\"\\ufffd\\ufffd\"");
}

TEST(JsonWriter, NumbersReadBackExactlyAndNonFiniteIsNull) {
  EXPECT_EQ(JsonNumber(0.1), "0.1");
  EXPECT_EQ(JsonNumber(1e300), "1e+300");
  EXPECT_EQ(JsonNumber(1.0 / 0.0), "null");
  EXPECT_EQ(std::stod(JsonNumber(2.0 / 3.0)), 2.0 / 3.0);
}

// The reader the next tests rely on is strict: what RFC 8259 forbids fails.
TEST(Catalogue, StrictReaderRejectsWhatJsonForbids) {
  EXPECT_TRUE(json::accept("{\"a\": [1, 2.5e3, null, \"\\u00e9\"]}"));
  for (const char* bad : {"{\"a\": NaN}", "{\"a\": Infinity}", "[1, 2,]", "{\"a\": 1} // c",
                          "\"\xff\"", "\"tab\there\"", "{'a': 1}", "01"}) {
    EXPECT_FALSE(json::accept(bad)) << bad;
  }
}

TEST(Catalogue, JsonIsStrictJsonAndReadsBack) {
  const Catalogue c = Sample();
  const std::string text = CatalogueToJson(c);
  const json doc = ParseStrict(text);
  ASSERT_TRUE(doc.is_object());
  ASSERT_TRUE(doc.contains("tables"));
  const json& tables = doc["tables"];
  ASSERT_TRUE(tables.is_array());
  ASSERT_EQ(tables.size(), 2u);
  EXPECT_EQ(tables[0].at("bytes"), 273472);
  EXPECT_TRUE(tables[0].at("verify").is_null());
  EXPECT_EQ(tables[1].at("verify").at("false_negatives"), 0);
  EXPECT_EQ(tables[1].at("layout"), "4d zz'");

  Result<Catalogue> back = CatalogueFromJson(text, "c.json");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(CatalogueToJson(back.value()), text);
}

TEST(Catalogue, HostileStringsSurviveTheRoundTrip) {
  Catalogue c = Sample();
  std::string nasty = "q\"b\\s/\n\t\x01 ';,\xc3\xa9";
  c.manifest = nasty;
  c.tables[0].source = nasty;
  const std::string text = CatalogueToJson(c);
  const json doc = ParseStrict(text);
  ASSERT_TRUE(doc.is_object() && doc.contains("manifest"));
  EXPECT_EQ(doc["manifest"], nasty);
  Result<Catalogue> back = CatalogueFromJson(text, "c.json");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->manifest, nasty);
  EXPECT_EQ(back->tables[0].source, nasty);
}

TEST(Catalogue, RefusesFileNamesOutsideItsDirectoryAndBadFields) {
  Catalogue c = Sample();
  c.tables[0].file = "../etc/passwd";
  EXPECT_FALSE(CatalogueFromJson(CatalogueToJson(c), "c.json").ok());
  std::string text = CatalogueToJson(Sample());
  text.replace(text.find("273472"), 6, "-1");
  Result<Catalogue> bad = CatalogueFromJson(text, "c.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("c.json.tables[0].bytes"), std::string::npos)
      << bad.status().message();
  EXPECT_FALSE(CatalogueFromJson("{\"format\": \"x\"}", "c.json").ok());
  EXPECT_FALSE(CatalogueFromJson("{", "c.json").ok());
  EXPECT_FALSE(CatalogueFromJson("[]", "c.json").ok());
}

TEST(Catalogue, CsvQuotesWhatNeedsIt) {
  Catalogue c = Sample();
  c.tables[0].variant = "a,\"b\"";
  const std::string csv = CatalogueToCsv(c);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "cell,variant,key,file,bytes,layout,threshold,symmetry,build_seconds,"
            "build_time_unix,verify_samples,tp,tn,fp,fn,false_alarm_percent,boundary_fn,"
            "motions_missed,false_negatives,pass");
  EXPECT_NE(csv.find("infeed,\"a,\"\"b\"\"\",00112233aabbccdd"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",1000,100,700,200,0,22.222,0,0,0,true\n"), std::string::npos) << csv;
}

TEST(Catalogue, FindsByCellAndVariant) {
  const Catalogue c = Sample();
  Result<const CatalogueEntry*> e = c.Find("infeed", "gripper");
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(e.value()->variant, "gripper");
  Result<const CatalogueEntry*> ambiguous = c.Find("infeed", "");
  ASSERT_FALSE(ambiguous.ok());
  EXPECT_NE(ambiguous.status().message().find("suction, gripper"), std::string::npos);
  EXPECT_EQ(c.Find("pick", "").status().code(), StatusCode::kNotFound);
  EXPECT_EQ(c.Find("infeed", "nope").status().code(), StatusCode::kNotFound);
}

TEST(Catalogue, FormatsOneRowPerEntry) {
  const std::string text = FormatCatalogue(Sample());
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 3);
  EXPECT_NE(text.find("PASS"), std::string::npos) << text;
}

class Counter final : public ProgressSink {
 public:
  void SetTotal(uint64_t) override {}
  void Add(uint64_t units) override { done += units; }
  bool Cancelled() const override { return false; }
  uint64_t done = 0;
};

TEST(TableShare, ReportsItsWeightOnceWhateverTheBuildEstimates) {
  Counter batch;
  TableShare share(&batch, 1000);
  share.Add(5);  // before any total: nothing to scale by
  EXPECT_EQ(batch.done, 0u);
  share.SetTotal(10);
  EXPECT_EQ(batch.done, 500u);
  share.SetTotal(100);  // a re-estimate never takes back what was shown
  EXPECT_EQ(batch.done, 500u);
  share.Add(200);  // beyond the total: capped at the weight
  EXPECT_EQ(batch.done, 1000u);
  share.Complete();
  EXPECT_EQ(batch.done, 1000u);
}

TEST(VerifyReport, ReadsTheFiguresOfCtabBuildVerify) {
  const std::string report =
      "verify: t.ctab against the exact model of c.yaml (cell two_delta, 1 pair(s)), seed 1\n"
      "uniform:  200000 queries  TP 21199  TN 142328  FP 36473  FN 0  false-alarm rate 20.399%\n"
      "  pair 0 left-right:  TP 21199  TN 142328  FP 36473  FN 0  false-alarm rate 20.399%\n"
      "boundary: 10000 colliding queries within 1e-09 m of the collision surface: detected "
      "10000 (100.000%)  FN 0\n"
      "          their free sides (exactly free, within 1e-09 m): FP 9000  false-alarm rate "
      "along the boundary 90.000%\n"
      "motions:  1000 (exact model at 1000 steps each): exact colliding 164  table colliding "
      "412  missed (exact collides, table free) 0\n"
      "result:   PASS (no false negatives)\n";
  Result<VerifyFigures> v = ParseVerifyReport(report);
  ASSERT_TRUE(v.ok()) << v.status().ToString();
  EXPECT_EQ(v->samples, 200000u);
  EXPECT_EQ(v->fp, 36473u);
  EXPECT_DOUBLE_EQ(v->false_alarm_percent, 20.399);
  EXPECT_EQ(v->boundary, 10000u);
  EXPECT_EQ(v->motions, 1000u);
  EXPECT_TRUE(v->pass);
  // A false negative fails, whatever the last line says.
  std::string with_fn = report;
  with_fn.replace(with_fn.find("FN 0  false"), 4, "FN 3");
  Result<VerifyFigures> fn = ParseVerifyReport(with_fn);
  ASSERT_TRUE(fn.ok());
  EXPECT_EQ(fn->false_negatives(), 3u);
  EXPECT_FALSE(fn->pass);
  EXPECT_FALSE(ParseVerifyReport("uniform: garbage\n").ok());
}

}  // namespace
}  // namespace ctab
