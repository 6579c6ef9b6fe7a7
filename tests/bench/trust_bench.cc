// What signature checking adds to accepting a table version
// (common/trust, runtime/dds/version_check.h), side by side in one run:
//   Verify           VerifyWithDigest: parse the signature file, the claims,
//                    Ed25519 over the statement (the digest given): the cost
//                    beyond the digest, target < 1 ms
//   Digest/<MiB>     BLAKE2b-256 of a table of that size (the digest itself)
//   Xxh64/<MiB>      the XXH64 content hash every open already computes,
//                    for scale
//   CheckVersion/<MiB>/{unsigned,signed}
//                    a whole version check (open with every checksum, model)
//                    without and with trusted keys, on the same table
// Run: tests/bench/trust_bench --benchmark_min_time=0.5 (figures:
// docs/benchmarks.md).
#include <benchmark/benchmark.h>

#include <string>

#include "common/trust/sign_verify.h"
#include "common/xxhash64.h"
#include "runtime/dds/version_check.h"
#include "tests/dds/test_tables.h"

namespace ctab {
namespace {

struct Fixture {
  trust::SecretKey key;
  trust::TrustedKeys trusted;
  Fixture() {
    key = *trust::GenerateKey("bench");
    trusted = trust::TrustedKeys::Of({key.pub});
  }
};

Fixture& F() {
  static Fixture f;
  return f;
}

std::string Blob(size_t mib) {
  std::string b(mib << 20, '\0');
  for (size_t i = 0; i < b.size(); i += 61) b[i] = static_cast<char>(i);
  return b;
}

void BM_Verify(benchmark::State& state) {
  const std::string table = Blob(1);
  auto sig = trust::SignTable(F().key, table.data(), table.size(), "line1", 1700000000000, 7, false);
  const std::string text = trust::FormatSignature(*sig);
  const trust::Digest digest = trust::TableDigest(table.data(), table.size());
  const trust::Expected e{"line1", 1700000000000, 7};
  for (auto _ : state) {
    trust::SignatureCheck c = trust::VerifyWithDigest(F().trusted, text, digest, e);
    if (!c.valid()) state.SkipWithError(c.reason.c_str());
    benchmark::DoNotOptimize(c);
  }
}
BENCHMARK(BM_Verify)->Unit(benchmark::kMicrosecond);

void BM_Digest(benchmark::State& state) {
  const std::string table = Blob(static_cast<size_t>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(trust::TableDigest(table.data(), table.size()));
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(table.size()));
}
BENCHMARK(BM_Digest)->Arg(1)->Arg(16)->Arg(64)->Unit(benchmark::kMillisecond);

void BM_Xxh64(benchmark::State& state) {
  const std::string table = Blob(static_cast<size_t>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(Xxh64(table.data(), table.size()));
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(table.size()));
}
BENCHMARK(BM_Xxh64)->Arg(1)->Arg(16)->Arg(64)->Unit(benchmark::kMillisecond);

// A valid table of about `mib` MiB (test_tables.h fill_codes: ~9 bytes a code).
const std::string& Table(int mib) {
  static std::string t1, t16;
  std::string& t = mib == 1 ? t1 : t16;
  if (t.empty()) {
    dds::testing::TestTableSpec s;
    s.cell = "line1";
    s.grid_cells = mib == 1 ? 64 : 256;
    s.fill_codes = (static_cast<uint64_t>(mib) << 20) / 9;
    s.config_hash = 7;
    t = dds::testing::MakeTable(s);
  }
  return t;
}

void BM_CheckVersion(benchmark::State& state) {
  const std::string& table = Table(static_cast<int>(state.range(0)));
  const bool signed_version = state.range(1) != 0;
  auto sig = trust::SignTable(F().key, table.data(), table.size(), "line1", 11, 7, false);
  const std::string text = trust::FormatSignature(*sig);
  ctab_table* t = nullptr;
  ctab_open_memory(table.data(), table.size(), &t);
  const uint64_t hash = ctab_content_hash(t);
  ctab_close(t);
  dds::VersionLimits limits;
  for (auto _ : state) {
    dds::VersionCandidate c{"line1", 11, hash, table.data(), table.size(),
                            signed_version ? std::string_view(text) : std::string_view()};
    dds::VersionDecision d = dds::CheckVersion(c, "line1", nullptr, nullptr, limits, 0,
                                               signed_version ? &F().trusted : nullptr);
    if (d.verdict != dds::Verdict::kAccept) state.SkipWithError(d.reason.c_str());
    benchmark::DoNotOptimize(d);
  }
  state.SetLabel(std::to_string(table.size()) + " bytes");
}
BENCHMARK(BM_CheckVersion)
    ->ArgsProduct({{1, 16}, {0, 1}})
    ->ArgNames({"MiB", "signed"})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace ctab

BENCHMARK_MAIN();
