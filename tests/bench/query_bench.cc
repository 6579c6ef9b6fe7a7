// Query benchmarks of the runtime, with the exact check in the same run for
// the ratio (issue 5, "Benchmarks"):
//   Latency/<table>/warm   every query timed alone (rdtsc), random queries
//                          back to back; p50 / p99 / p99.9 in ns;
//   Latency/<table>/cold   the same, with every cache line of the table
//                          (file sections, directory, bitmap, summary,
//                          view, the Table object) flushed (clflush)
//                          before each query: a table in DRAM;
//   Floor/<table>/<stage>  the warm latency of the kernel cut short after
//                          the query load, the mapping and index, the
//                          summary (BM_Floor): where the time goes;
//   FloorLoop/...          the same stages as a Loop;
//   Loop/<table>           a loop of independent ctab_query calls (ns each);
//   Batch/<table>          ctab_query_batch, queries per second on one core;
//   Motion{Short,Long}     ctab_query_motion over short (a few cells) and
//                          workspace-long segments;
//   Exact{Latency,Loop}    ExactChecker::Check on the same queries.
// A summary with the ratios follows the Google Benchmark output.
//
// Tables: CTAB_BENCH_TABLES="a.ctab,b.ctab" (default: every *.ctab in
// $CTAB_BENCH_TABLE_DIR, else <build>/bench-tables), e.g.
//   for l in 6d 5d 4d; do build/builder/tools/ctab-build build configs/two_delta.yaml
//     -o build/bench-tables/two_delta_$l.ctab --layout $l --quiet; done   (one line)
// Without tables it benchmarks synthetic tables of realistic size (16 cells
// per axis). The exact check uses CTAB_BENCH_CONFIG (default
// configs/two_delta.yaml); queries are uniform in each table's workspaces.
//
// Measured 2026-12-14 19:07-19:18 UTC on the shared 2-core VM, both
// binaries in one session on the same tables (ctab-build, threshold 0,
// symmetry auto), --benchmark_min_time=0.3, ns per query (loop: CPU time):
//   before (f4d089a: bucket directory + branch-free search), exact p50 533 loop 532:
//   table             warm p50/p99/p99.9   cold p50   loop  batch(M/s)  motion short/long
//   two_delta 4d         44 /  183 /  591      993      39    35.1        103 / 2621
//   two_delta 5d        100 /  621 / 1083     1282     101    25.5        161 / 2565
//   two_delta 6d        192 /  668 / 1233     1144     103    26.6        165 / 2693
//   two_delta_fine 4d    98 /  635 / 1051     1429      99    29.4        197 / 5403
//   two_delta_fine 5d   209 / 1144 / 1736     1679     146    20.0        313 / 6886
//   two_delta_fine 6d   223 / 1477 / 1911     2262     252    13.5        543 / 8001
//   after (resolved directory, two-robot SSE2 fast path per layout), exact p50 533 loop 523:
//   two_delta 4d         20 /   59 /  300      705     9.6    70.4         81 / 2161
//   two_delta 5d         51 /  365 /  645      693      31    46.6        113 / 2327
//   two_delta 6d         58 /  522 /  822      612      47    54.8        113 / 2523
//   two_delta_fine 4d    61 /  437 /  779      846      20    66.4        140 / 4851
//   two_delta_fine 5d    79 /  857 / 1362      886      47    29.8        241 / 5852
//   two_delta_fine 6d    55 / 1327 / 1896     1160      69    26.2        293 / 5560
// Against the targets: batch >= 50 M/s on fine 4d is met (66);
// p50 50x and loop 100x are NOT (two_delta 4d: 27x and 55x; fine 4d: 9x
// and 26x); p99.9 < 1 us holds on 4 of 6 tables (not fine 5d / 6d).
//
// Format v2 (4D slices row-coded, 40 B instead of 128 per 32x32 slice;
// two_delta 4d 385,792 -> 273,472 B, two_delta_fine 4d 13,269,312 ->
// 5,673,280 B), measured 2026-12-14 20:47-20:49 UTC, two alternating runs
// each (before: 5c718a5 binary on v1 tables; after: 21532e0 on v2 tables
// of the same content), --benchmark_min_time=0.3, exact p50 532-545:
//   table             warm p50/p99/p99.9   cold p50   loop  batch(M/s)  motion short/long
//   before two_delta 4d   20 / 57-59 / 267-287  592-602  9.8-10.0  69.3-70.3  81-82 / 2177-2181
//   after  two_delta 4d   22 / 35-53 / 282-284  608-622  11.3      62.4-63.0  82 / 2233-2234
//   before fine 4d        52 / 325-355 / 553-559  856-937  19.0-19.4  69.3-70.0  138 / 4846-4864
//   after  fine 4d     52-54 / 312-315 / 504-518  695-696  21.1-21.4  64.0-64.3  137-142/4854-4954
// Decoding a row field costs ~1.5-2 ns per query in the loop and ~9 % of
// batch throughput (still >= 50 M/s on fine 4d); the 2.3x smaller fine
// table answers cold queries ~20 % faster (p50 856-937 -> 695 ns).
//
// Resolved bitmap for 5D/6D pairs (runtime/src/pair_bitmap.h: one bit per
// folded cell, one load per query; two_delta_fine 6D and 5D 64 MiB each,
// two_delta 1 MiB each), measured 2026-12-14 21:06-21:23 UTC, alternating
// before (a805f75 binary), after (888e85f), before, after, on the same
// tables (ctab-build build configs/<c>.yaml -o /tmp/tails/<c>_<l>.ctab
// --layout <l> --quiet), CTAB_BENCH_TABLES=<the six> query_bench
// --benchmark_min_time=0.3; load average 2.6, 2.0, 1.7, 4.8 at the starts
// (someone else's build during the last run); exact p50 532-575:
//   table    run  warm p50/p99/p99.9  cold p50  loop  batch(M/s)  motion short/long
//   td 4d    bef  22/52/218, 22/32/288    612-635  11.4  62.6-63.0  82-84/2244-2281
//            aft  22/31/288, 22/142/313   640-643  11.3  61.2-62.6  84/2230-2250
//   td 5d    bef  53/389/672, 55/400/659  644-649  32-35 46.4-46.7  113/2279-2325
//            aft  22/164/375, 22/213/412  478-705  12.2  83.0-86.1  84-87/2175-2282
//   td 6d    bef  54/452/872, 56/452/872  545-618  48-49 53.9-56.4  109-115/2403-2499
//            aft  20/163/395, 21/195/399  567-1065 11.5  84.3       82-84/2130-2175
//   fine 4d  bef  55/342/538, 53/305/515  691-699  21-22 62.4-64.0  136-139/4807-4890
//            aft  53/307/512, 59/428/598  677-1101 22    61.8-62.0  139-154/4981-5633
//   fine 5d  bef  67/804/1285, 61/796/1295 1115-1123 49  28.3-28.7  219-224/5979-6334
//            aft  154/419/635, 159/473/695 1459-2523 17.5 82.9-83.6 148-226/6214-6465
//   fine 6d  bef  62/1312/1878, 63/1311/1951 1416-2019 90-142 22.0-25.3 206-386/5674-6360
//            aft  64/382/584, 158/419/658 1315-2109 16-17 72.9-86.6 139-143/5556-5817
// (4D rows: no change in code, so their spread is the machine's noise.)
// p99.9 < 1 us now holds on all six tables (fine 6D 1878-1951 -> 584-658,
// fine 5D 1285-1295 -> 635-695); p99 drops 2-3.4x, loop 3-8x, batch
// 1.8-3.9x on the 5D/6D tables. The warm p50 of the fine tables is noisy
// (fine 5D 154-159 in both full runs, but 64-68 against 61-126 before in a
// separate two-table run, CTAB_BENCH_TABLES=fine 5d,fine 6d
// --benchmark_filter='Latency.*warm', 21:23 UTC): a 64 MiB bitmap is one
// random line per query, so it depends on what else holds the shared L3.
// Open (ctab info, wall, 5 alternating runs) of two_delta_fine 6D: before
// 208-598 (median 218) ms, after 299-564 (median 342) ms: the 64 MiB fill.
//
// Final figures of the session, quiet machine (nothing else running, load
// average 1.0-1.4), 2026-12-14 21:36-21:40 UTC, commit 5eba3ce, tables built
// by that commit (ctab-build build configs/<c>.yaml --layout <l> --quiet),
// CTAB_BENCH_TABLE_DIR=<them> query_bench --benchmark_min_time=0.3; exact
// check p50 538 ns, loop 528 ns:
//   table             warm p50/p99/p99.9   cold p50   loop  batch(M/s)  exact/table p50, loop
//   two_delta 4d         22 /  30 /  170      606    11.3    64.5        24x, 47x
//   two_delta 5d         22 / 157 /  348      475    11.9    80.7        25x, 45x
//   two_delta 6d         20 / 161 /  361      499    11.3    81.3        27x, 47x
//   two_delta_fine 4d    52 / 325 /  526      633    20.9    65.4        10x, 25x
//   two_delta_fine 5d    61 / 370 /  522      711    16.5    85.4         9x, 32x
//   two_delta_fine 6d    62 / 383 /  579      725    16.0    87.8         9x, 33x
// Met: p99.9 < 1 us warm on all six; batch >= 50 M/s on fine 4d (65).
// NOT met: p50 >= 50x and loop >= 100x against the exact check.
//
// Specialized query kernels (runtime/src/fast_query.h: chosen at open for
// two robots / one pair; AVX2 mapping with the same IEEE operations, BMI2
// pdep index, fold as one xor; the C handle holds the kernel and its
// FastPair; 4D pairs up to 4 MiB get a bitmap), 2026-12-14 22:53-23:45 UTC,
// five alternating full runs each: before = eb35c18, after = 7c47a0d (runs
// 1-3) and 6f8e442 (runs 4-5, + per-layout batch), same tables (the 21:36
// set above), CTAB_BENCH_TABLE_DIR=<them> query_bench
// --benchmark_min_time=0.3; load average 2.0-3.7 at the starts of runs 1-4
// (others' builds and build benchmarks), 1.0-1.4 for run 5. Medians of the
// five; exact check p50 535-538, loop 541-542:
//   table        warm p50        p99          p99.9       cold p50     loop        batch M/s
//                before->after   before->after                           before->after
//   td 4d        22.3 -> 17.7    89 -> 180    360 -> 394  642 -> 281   11.8 -> 8.5  62.7 -> 67.3
//   td 5d        21.5 -> 17.7   197 -> 161    404 -> 362  652 -> 429   12.2 -> 8.4  80.5 -> 69.5
//   td 6d        20.8 -> 17.7   207 -> 164    409 -> 370  859 -> 754   11.7 -> 8.8  80.7 -> 72.3
//   fine 4d      56.9 -> 53.8   400 -> 386    659 -> 607  842 -> 721   21.6 -> 19.7 62.7 -> 59.4
//   fine 5d      60-165 both    422 -> 419    607 -> 633  2054 -> 1204 16.8 -> 12.0 84.7 -> 66.2
//   fine 6d      60-165 both    366 -> 412    565 -> 595  1966 -> 3113 17.1 -> 11.7 87.2 -> 71.8
// (fine 5D/6D warm p50 is bimodal in both binaries, 58-65 or 150-165 per
// run: the 64 MiB bitmap's lines in the shared L3; cold and p99.9 of the
// fine tables swing 2x between runs.) Ratios after: two_delta p50 30x,
// loop 61-64x; fine 4d 10x / 27x; fine 5d/6d loop 45-46x. Met: p99.9 < 1
// us on all six; batch >= 50 M/s on fine 4d (54-61). NOT met: p50 >= 50x
// (needs <= 10.8 ns) and loop >= 100x (<= 5.4 ns). Worse: two_delta 4d p99
// (its 1 MiB bitmap instead of ~400 KB of directory + slices), and, in
// these five runs, batch on the 5D/6D tables (5-20 %), fixed next:
// ctab_query_batch of a bitmap-kernel table now runs the kernel's mapping
// and index in its prefetch pipeline (FastBatchBitmap, f800773). Runs 6-7
// (23:52-00:08 UTC, load 1.0-1.9 at the starts), before eb35c18 vs
// f800773, same command, before -> after:
//   td 4d   p50 22.3-24.6 -> 17.7-18.5  loop 11.3-11.8 -> 8.6-8.8  batch 52-65 -> 164-180 M/s
//   td 5d   p50 21.5 -> 17.7-19.2       loop 12.0-12.4 -> 8.5-8.6  batch 79-81 -> 175-181 M/s
//   td 6d   p50 20.0 -> 17.7-18.5       loop 11.6 -> 8.4-8.7       batch 78-81 -> 165-174 M/s
//   fine 4d p50 52-55 -> 51-52          loop 21.5-21.9 -> 18.7-19  batch 62.6-62.8 both
//   fine 5d p50 61-65 -> 59-64          loop 16.6-16.7 -> 12.1-12.4 batch 86 -> 120-140 M/s
//   fine 6d p50 59-60 -> 61-154         loop 16.3 -> 11.7-12.4     batch 78-86 -> 129-143 M/s
// p99.9 warm 277-607 ns on all six in both; exact check p50 534-686.
// Why p50 stops near 17 ns on a 1 MiB bitmap (core clock 3.54 GHz,
// measured by a dependent imul chain; perf has no hardware counters in
// this VM): the kernel's dependent chain is tcp load 5 + subpd 4 + mulpd 4
// + cvttpd2dq 7 + clamp 1 + movq 3 + pdep 3 + add/xor/shift 3 + an L2 hit
// 16 + bit 2 = ~48 cycles = 13.6 ns, before the call and the lfence/rdtscp
// around it; 10.8 ns (38 cycles) would need the lookup in L1 (48 KiB): the
// two_delta bitmaps are 1 MiB with 38-48 % nonzero words and 1.4-10 k
// distinct words, no dictionary makes them L1-sized. The exact mapping
// (sub, then mul: no FMA; spec Section 6) fixes the first 20 cycles.
// Instructions per query (objdump of the executed path, pairs NULL):
// before 134 (ctab_query 4 + the portable 6D path 130), after 72
// (ctab_query 6 + bitmap kernel 66). Loop cycles: 8.5 ns = 30 cycles with
// the default 3 MiB query set; with CTAB_BENCH_QUERIES=8192 (23:46 UTC,
// load 1.0, after binary) the queries stay in L2 next to the bitmap and
// loop is 6.1 ns (22 cycles, 87x) on two_delta 4d/5d/6d, p50 16.9 ns (32x)
// (fine tables then touch only a warm 8192-line subset: not comparable).
//
// Block summary of bitmaps over 2 MiB and 4D bitmaps up to the 64 MiB
// budget (pair_bitmap.h), 2026-12-15 01:56-02:01 UTC on 0be9ad4, load 1.0,
// the six tables above, CTAB_BENCH_TABLE_DIR=<them> query_bench
// --benchmark_min_time=0.3; exact check p50 535, loop 565:
//   table      warm p50/p99/p99.9    cold p50  loop  batch M/s  floor p50 map/summary  loop map
//   td 4d      17.7 / 176 / 375      449       9.5   182        10.8 / 15.4            6.5
//   td 5d      17.7 / 161 / 362      489       8.5   178        10.8 / 13.8            6.2
//   td 6d      18.5 / 265 / 422      613       9.1   171        10.8 / 14.6            6.5
//   fine 4d    16.2 / 281 / 525      806       15.0  138        10.8 / 13.8            6.3
//   fine 5d    16.2 / 245 / 508      826       14.5  139        10.8 / 14.6            6.6
//   fine 6d    16.2 / 216 / 501      1142      13.2  136        10.8 / 14.6            6.6
// (fine 4d was 53.8 / 571 p50 / p99.9, loop 20.3, batch 61 through its
// directory; fine 5d/6d p50 57-62.) The floor: the query load and call 2.3
// ns, the exact mapping and index 10.8 ns, before any table access; 50x
// needs <= 10.7. In a loop the mapping alone is 6.2-6.6 ns; 100x needs
// <= 5.7 here. Cold runs now also flush the Table object and the summary
// (one more DRAM line per query than the figures above it). A run with
// CTAB_BENCH_QUERIES=8192 right after gave loops of 6.0-6.5 ns on
// two_delta, 8.8-10.3 on the fine tables, but its exact check was slow
// (p50 694, loop 772: the exact check swings 535-693 between runs of the
// same binary), so its ratios (up to 128x) are not claimed.
#include <benchmark/benchmark.h>
#include <x86intrin.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "builder/build/table_writer.h"
#include "builder/config/cell_config.h"
#include "builder/model/exact_check.h"
#include "common/table_format.h"
#include "ctab/ctab.h"
#include "runtime/src/fast_query.h"
#include "runtime/src/fast_query_ops.h"
#include "runtime/src/pair_bitmap.h"
#include "runtime/src/table.h"
#include "tests/runtime/synthetic_table.h"

namespace {

using ctab::testing::SplitMix;

struct BenchTable {
  std::string name;
  std::string bytes;  // synthetic tables only
  ctab_table* t = nullptr;
  std::unique_ptr<ctab::rt::Table> rt;  // for flushing its memory (cold runs)
  int robots = 0;
  std::vector<double> queries;  // g_queries x 3 * robots, uniform in the workspaces
  std::vector<double> lo, hi;
};

// Queries per table: 2^16 by default, 3 MiB of two-robot queries. That is
// MORE than a core's 2 MiB L2 (an earlier comment here said it fit), so
// the query stream competes with the table for L2: part of what Loop and
// the warm p99 measure (see the figures above). CTAB_BENCH_QUERIES=N (a
// power of two, at least 1024; others are rounded down) changes it, e.g.
// 8192 = 384 KiB, which fits L2 next to a 1 MiB two_delta bitmap.
size_t g_queries = 1 << 16;
std::vector<std::unique_ptr<BenchTable>> g_tables;
std::unique_ptr<ctab::ExactChecker> g_exact;
std::vector<double> g_exact_queries;
std::map<std::string, double> g_summary;
double g_ns_per_tick = 0;
volatile int g_sink = 0;

double CalibrateTsc() {
  const auto t0 = std::chrono::steady_clock::now();
  const uint64_t c0 = __rdtsc();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(200)) {
  }
  const uint64_t c1 = __rdtsc();
  const auto t1 = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::nano>(t1 - t0).count() / static_cast<double>(c1 - c0);
}

inline uint64_t TickStart() {
  _mm_lfence();
  const uint64_t t = __rdtsc();
  _mm_lfence();
  return t;
}
inline uint64_t TickEnd() {
  unsigned aux;
  const uint64_t t = __rdtscp(&aux);
  _mm_lfence();
  return t;
}

// Cost of an empty timed region, subtracted from every sample.
uint64_t TimerOverhead() {
  std::vector<uint64_t> d(10001);
  for (auto& x : d) {
    const uint64_t a = TickStart();
    x = TickEnd() - a;
  }
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

void FlushRange(const void* p, size_t n) {
  const char* c = static_cast<const char*>(p);
  for (size_t i = 0; i < n; i += 64) _mm_clflush(c + i);
}

void FlushTable(const ctab::rt::Table& t) {
  const ctab::rt::TableView& v = t.view();
  for (const ctab::rt::PairView& p : v.pairs) {
    FlushRange(p.codes, p.n * 8ull);
    FlushRange(p.levels, p.n);
    FlushRange(p.dir.data(), p.dir.size() * 4);
    FlushRange(p.bitmap.data(), p.bitmap.size() * 8);
    FlushRange(p.summary.data(), p.summary.size() * 8);
    if (p.interval_offsets) FlushRange(p.interval_offsets, (p.n + 1ull) * 4);
    if (p.intervals) FlushRange(p.intervals, p.interval_count * 2 * p.interval_width);
    if (p.slice_ids) FlushRange(p.slice_ids, uint64_t{p.n} * p.slice_id_width);
    if (p.slices) {
      FlushRange(p.slices, (p.slice_count - p.row_slice_count) * p.words_per_slice * 8);
    }
    if (p.row_slices) {
      FlushRange(p.row_slices,
                 ctab::format::RowSliceWords(p.row_slice_count, p.slice_rows, p.slice_cols) * 8);
    }
    FlushRange(&p, sizeof p);
  }
  FlushRange(v.pairs.data(), v.pairs.size() * sizeof(v.pairs[0]));
  FlushRange(v.robots.data(), v.robots.size() * sizeof(v.robots[0]));
  FlushRange(&v, sizeof v);
  FlushRange(&t, sizeof t);  // the Table itself: its kernel's FastPair
  _mm_mfence();
}

struct Percentiles {
  double p50, p99, p999, max;
};

Percentiles Summarize(std::vector<uint64_t>* ticks) {
  std::sort(ticks->begin(), ticks->end());
  auto at = [&](double q) {
    const size_t i = std::min(ticks->size() - 1, static_cast<size_t>(q * ticks->size()));
    return (*ticks)[i] * g_ns_per_tick;
  };
  return {at(0.5), at(0.99), at(0.999), ticks->back() * g_ns_per_tick};
}

void Report(benchmark::State& state, const std::string& key, const Percentiles& p) {
  state.counters["p50_ns"] = p.p50;
  state.counters["p99_ns"] = p.p99;
  state.counters["p99.9_ns"] = p.p999;
  state.counters["max_ns"] = p.max;
  g_summary[key + " p50"] = p.p50;
  g_summary[key + " p99"] = p.p99;
  g_summary[key + " p99.9"] = p.p999;
}

void BM_Latency(benchmark::State& state, BenchTable* bt, bool cold) {
  const uint64_t overhead = TimerOverhead();
  // Cold: flushing costs about a nanosecond per cache line of the table, so
  // big tables get fewer samples (at least 1000; p99.9 is then the maximum).
  uint64_t bytes = 0;
  for (const auto& s : bt->rt->view().sections) bytes += s.size;
  const size_t n = cold ? std::clamp<size_t>(static_cast<size_t>(4e8 / (bytes + 1)), 1000, 20000)
                        : 500000;
  const size_t stride = 3 * bt->robots;
  std::vector<uint64_t> ticks(n);
  for (auto _ : state) {
    int acc = 0;
    for (size_t i = 0; i < n; ++i) {
      const double* q = &bt->queries[(i % g_queries) * stride];
      if (cold) FlushTable(*bt->rt);
      const uint64_t a = TickStart();
      acc += bt->rt->Query(q, nullptr);  // what ctab_query forwards to
      const uint64_t b = TickEnd();
      ticks[i] = b - a > overhead ? b - a - overhead : 0;
    }
    g_sink = acc;
  }
  Report(state, bt->name + (cold ? " cold" : " warm"), Summarize(&ticks));
}

// Kernels cut short (built from the kernels' own steps, fast_query_ops.h):
// where a single query's time goes. They answer nothing useful; each
// returns a value that depends on all its work. Stage 0 reads the query's
// first coordinate and compares it with the box; 1 maps all six cells and
// forms the folded bitmap index (no table access); 2 also reads the
// index's block state from the summary; 3 is the whole kernel.
CTAB_FAST_TARGET int FloorLoad(const void* ctx, const double* tcp, uint64_t*) noexcept {
  return tcp[0] >= static_cast<const ctab::rt::FastPair*>(ctx)->min[0];
}
CTAB_FAST_TARGET int FloorMap(const void* ctx, const double* tcp, uint64_t*) noexcept {
  const auto& f = *static_cast<const ctab::rt::FastPair*>(ctx);
  uint64_t q[3];
  const bool ok = ctab::rt::MapCells(f, tcp, q);
  return static_cast<int>(ctab::rt::FoldedIndex(f, q) & 1) + ok;
}
CTAB_FAST_TARGET int FloorSummary(const void* ctx, const double* tcp, uint64_t*) noexcept {
  const auto& f = *static_cast<const ctab::rt::FastPair*>(ctx);
  uint64_t q[3];
  const bool ok = ctab::rt::MapCells(f, tcp, q);
  const uint64_t i = ctab::rt::FoldedIndex(f, q);
  return static_cast<int>(ctab::rt::SummaryState(f.summary, i >> f.summary_shift)) + ok;
}

constexpr const char* kFloorStage[] = {"load", "map", "summary", "kernel"};

// The kernel of stage (above) for bt's table with its summary, in *f;
// nullptr if the table has no bitmap kernel with a summary.
ctab::rt::QueryFn FloorKernel(const BenchTable& bt, int stage, ctab::rt::FastPair* f) {
  const ctab::rt::QueryFn full = ctab::rt::SelectFastQuery(
      bt.rt->view(), f, ctab::rt::FastIsa::kBest, ctab::rt::FastSummary::kOn);
  if (full == nullptr || f->summary == nullptr) return nullptr;
  static constexpr ctab::rt::QueryFn kStages[] = {&FloorLoad, &FloorMap, &FloorSummary};
  return stage < 3 ? kStages[stage] : full;
}

// The latency floor: the same timed region
// as Latency/warm around the same kind of call (a kernel through a
// function pointer, ctx a FastPair) that stops after reading the query
// (load), after the mapping and index (map), after the summary's block
// state (summary), or is the whole kernel with the summary (kernel).
// Bitmap tables on a CPU that runs the kernels only.
void BM_Floor(benchmark::State& state, BenchTable* bt, int stage) {
  ctab::rt::FastPair f;
  const ctab::rt::QueryFn fn = FloorKernel(*bt, stage, &f);
  if (fn == nullptr) {
    state.SkipWithError("no bitmap kernel with a summary for this table");
    return;
  }
  ctab::rt::QueryFn volatile call = fn;  // an indirect call, as Table::Query's
  const uint64_t overhead = TimerOverhead();
  const size_t n = 500000, stride = 3 * bt->robots;
  std::vector<uint64_t> ticks(n);
  for (auto _ : state) {
    int acc = 0;
    for (size_t i = 0; i < n; ++i) {
      const double* q = &bt->queries[(i % g_queries) * stride];
      const ctab::rt::QueryFn k = call;
      const uint64_t a = TickStart();
      acc += k(&f, q, nullptr);
      const uint64_t b = TickEnd();
      ticks[i] = b - a > overhead ? b - a - overhead : 0;
    }
    g_sink = acc;
  }
  Report(state, bt->name + " floor " + kFloorStage[stage], Summarize(&ticks));
}

// Loop's floor: Loop's independent queries through the same call as
// BM_Floor, stopping at the same stages.
void BM_FloorLoop(benchmark::State& state, BenchTable* bt, int stage) {
  ctab::rt::FastPair f;
  const ctab::rt::QueryFn fn = FloorKernel(*bt, stage, &f);
  if (fn == nullptr) {
    state.SkipWithError("no bitmap kernel with a summary for this table");
    return;
  }
  ctab::rt::QueryFn volatile call = fn;
  const ctab::rt::QueryFn k = call;
  const size_t stride = 3 * bt->robots;
  size_t i = 0;
  int acc = 0;
  for (auto _ : state) acc += k(&f, &bt->queries[(i++ & (g_queries - 1)) * stride], nullptr);
  g_sink = acc;
  state.SetItemsProcessed(state.iterations());
}

void BM_Loop(benchmark::State& state, BenchTable* bt) {
  const size_t stride = 3 * bt->robots;
  size_t i = 0;
  int acc = 0;
  for (auto _ : state) {
    acc += ctab_query(bt->t, &bt->queries[(i++ & (g_queries - 1)) * stride], nullptr);
  }
  g_sink = acc;
  state.SetItemsProcessed(state.iterations());
}

void BM_Batch(benchmark::State& state, BenchTable* bt) {
  std::vector<int> results(g_queries);
  for (auto _ : state) {
    ctab_query_batch(bt->t, g_queries, bt->queries.data(), results.data(), nullptr);
    benchmark::DoNotOptimize(results.data());
  }
  state.SetItemsProcessed(state.iterations() * g_queries);
}

void BM_Motion(benchmark::State& state, BenchTable* bt, bool shortm) {
  const size_t stride = 3 * bt->robots;
  // Short: each coordinate moves up to 2 % of its workspace axis (a cell or
  // two at 16-32 cells); long: query i to query i + 1.
  std::vector<double> to(bt->queries.size());
  for (size_t i = 0; i < g_queries; ++i) {
    for (size_t j = 0; j < stride; ++j) {
      const double f = bt->queries[i * stride + j];
      const double other = bt->queries[((i + 1) % g_queries) * stride + j];
      to[i * stride + j] =
          shortm ? std::clamp(f + 0.02 * (other - f), bt->lo[j], bt->hi[j]) : other;
    }
  }
  size_t i = 0;
  int acc = 0;
  for (auto _ : state) {
    const size_t k = (i++ & (g_queries - 1)) * stride;
    acc += ctab_query_motion(bt->t, &bt->queries[k], &to[k], nullptr);
  }
  g_sink = acc;
  state.SetItemsProcessed(state.iterations());
}

void BM_ExactLatency(benchmark::State& state) {
  const uint64_t overhead = TimerOverhead();
  const size_t n = 100000, stride = 3 * g_exact->robot_count();
  std::vector<uint64_t> ticks(n);
  for (auto _ : state) {
    int acc = 0;
    for (size_t i = 0; i < n; ++i) {
      const uint64_t a = TickStart();
      acc += static_cast<int>(g_exact->Check(&g_exact_queries[(i % g_queries) * stride]).kind);
      const uint64_t b = TickEnd();
      ticks[i] = b - a > overhead ? b - a - overhead : 0;
    }
    g_sink = acc;
  }
  Report(state, "exact", Summarize(&ticks));
}

void BM_ExactLoop(benchmark::State& state) {
  const size_t stride = 3 * g_exact->robot_count();
  size_t i = 0;
  int acc = 0;
  for (auto _ : state) {
    acc += static_cast<int>(g_exact->Check(&g_exact_queries[(i++ & (g_queries - 1)) * stride]).kind);
  }
  g_sink = acc;
  state.SetItemsProcessed(state.iterations());
}

void FillQueries(BenchTable* bt) {
  bt->robots = ctab_robot_count(bt->t);
  bt->lo.resize(3 * bt->robots);
  bt->hi.resize(3 * bt->robots);
  for (int r = 0; r < bt->robots; ++r) ctab_robot_workspace(bt->t, r, &bt->lo[3 * r], &bt->hi[3 * r]);
  SplitMix rng(12345);
  bt->queries.resize(g_queries * 3 * bt->robots);
  for (size_t i = 0; i < bt->queries.size(); ++i) {
    const size_t j = i % (3 * bt->robots);
    bt->queries[i] = bt->lo[j] + (bt->hi[j] - bt->lo[j]) * rng.Uniform();
  }
}

bool AddFile(const std::string& path) {
  auto bt = std::make_unique<BenchTable>();
  bt->name = std::filesystem::path(path).stem().string();
  std::string detail;
  if (ctab_open(path.c_str(), &bt->t) != 0 ||
      ctab::rt::Table::OpenFile(path, &bt->rt, &detail) != 0) {
    std::fprintf(stderr, "query_bench: cannot open %s: %s\n", path.c_str(), ctab_last_error_detail());
    return false;
  }
  FillQueries(bt.get());
  g_tables.push_back(std::move(bt));
  return true;
}

void AddSynthetic() {
  using ctab::Layout;
  const std::vector<std::pair<std::string, ctab::testing::PairSpec>> specs = {
      {"synthetic16_6d", {0, 1, Layout::k6D, {2, 5}, true, true}},
      {"synthetic16_5d", {0, 1, Layout::k5D, {5, 0}, true, true}},
      {"synthetic16_4d", {0, 1, Layout::k4D, {2, 5}, true, true}},
  };
  for (const auto& [name, spec] : specs) {
    auto bt = std::make_unique<BenchTable>();
    bt->name = name;
    auto s = ctab::testing::MakeSyntheticTable(2, {16, 16, 16}, {spec}, 7, 12, 20000);
    bt->bytes = *ctab::SerializeTable(s.content);
    std::string detail;
    ctab_open_memory(bt->bytes.data(), bt->bytes.size(), &bt->t);
    ctab::rt::Table::OpenMemory(bt->bytes.data(), bt->bytes.size(), &bt->rt, &detail);
    FillQueries(bt.get());
    g_tables.push_back(std::move(bt));
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (const char* n = std::getenv("CTAB_BENCH_QUERIES")) {
    const size_t want = std::max<size_t>(std::strtoull(n, nullptr, 10), 1024);
    g_queries = size_t{1} << (63 - __builtin_clzll(want));  // power of two: the loops mask
  }
  g_ns_per_tick = CalibrateTsc();
  std::vector<std::string> paths;
  if (const char* list = std::getenv("CTAB_BENCH_TABLES")) {
    std::string s = list;
    for (size_t b = 0, e; b <= s.size(); b = e + 1) {
      e = s.find(',', b);
      if (e == std::string::npos) e = s.size();
      if (e > b) paths.push_back(s.substr(b, e - b));
    }
  } else {
    const char* d = std::getenv("CTAB_BENCH_TABLE_DIR");
    const std::filesystem::path dir = d ? d : std::string(CTAB_BINARY_DIR) + "/bench-tables";
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
      if (e.path().extension() == ".ctab") paths.push_back(e.path().string());
    }
    std::sort(paths.begin(), paths.end());
  }
  for (const auto& p : paths) AddFile(p);
  if (g_tables.empty()) {
    std::fprintf(stderr, "query_bench: no tables given; using synthetic 16^3 tables\n");
    AddSynthetic();
  }
  const char* cfg = std::getenv("CTAB_BENCH_CONFIG");
  const std::string config_path = cfg ? cfg : std::string(CTAB_SOURCE_DIR) + "/configs/two_delta.yaml";
  ctab::Result<ctab::CellConfig> config = ctab::LoadCellConfig(config_path);
  if (config.ok()) {
    g_exact = std::make_unique<ctab::ExactChecker>(*config);
    SplitMix rng(12345);
    const int robots = g_exact->robot_count();
    g_exact_queries.resize(g_queries * 3 * robots);
    for (size_t i = 0; i < g_exact_queries.size(); ++i) {
      const int r = static_cast<int>((i % (3 * robots)) / 3), a = static_cast<int>(i % 3);
      const double lo = config->robots[r].workspace.min[a], hi = config->robots[r].workspace.max[a];
      g_exact_queries[i] = lo + (hi - lo) * rng.Uniform();
    }
    benchmark::RegisterBenchmark("ExactLatency", BM_ExactLatency)->Iterations(1)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark("ExactLoop", BM_ExactLoop);
  } else {
    std::fprintf(stderr, "query_bench: no exact check: %s\n", config.status().ToString().c_str());
  }
  for (auto& t : g_tables) {
    BenchTable* bt = t.get();
    benchmark::RegisterBenchmark(("Latency/" + bt->name + "/warm").c_str(), BM_Latency, bt, false)
        ->Iterations(1)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("Latency/" + bt->name + "/cold").c_str(), BM_Latency, bt, true)
        ->Iterations(1)->Unit(benchmark::kMillisecond);
    if (ctab::rt::CpuRunsFastQuery() && !bt->rt->view().pairs.empty() &&
        !bt->rt->view().pairs[0].summary.empty()) {
      for (int stage = 0; stage < 4; ++stage) {
        benchmark::RegisterBenchmark(("Floor/" + bt->name + "/" + kFloorStage[stage]).c_str(), BM_Floor,
                                     bt, stage)
            ->Iterations(1)->Unit(benchmark::kMillisecond);
        benchmark::RegisterBenchmark(("FloorLoop/" + bt->name + "/" + kFloorStage[stage]).c_str(),
                                     BM_FloorLoop, bt, stage);
      }
    }
    benchmark::RegisterBenchmark(("Loop/" + bt->name).c_str(), BM_Loop, bt);
    benchmark::RegisterBenchmark(("Batch/" + bt->name).c_str(), BM_Batch, bt);
    benchmark::RegisterBenchmark(("MotionShort/" + bt->name).c_str(), BM_Motion, bt, true);
    benchmark::RegisterBenchmark(("MotionLong/" + bt->name).c_str(), BM_Motion, bt, false);
  }
  // Loop/Batch per-query cost for the summary, from a reporter hook.
  class Collector : public benchmark::ConsoleReporter {
   public:
    void ReportRuns(const std::vector<Run>& runs) override {
      for (const Run& r : runs) {
        const std::string n = r.benchmark_name();
        if (r.iterations > 0 && (n.rfind("Loop", 0) == 0 || n.rfind("ExactLoop", 0) == 0 ||
                                 n.rfind("FloorLoop", 0) == 0 ||
                                 n.rfind("Batch", 0) == 0 || n.rfind("Motion", 0) == 0)) {
          auto it = r.counters.find("items_per_second");
          if (it != r.counters.end() && it->second.value > 0) g_summary[n + " ns"] = 1e9 / it->second.value;
        }
      }
      ConsoleReporter::ReportRuns(runs);
    }
  } reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);

  std::printf("\nsummary (ns per query; ratios against the exact check in this run)\n");
  const double ex50 = g_summary.count("exact p50") ? g_summary["exact p50"] : 0;
  const double exloop = g_summary.count("ExactLoop ns") ? g_summary["ExactLoop ns"] : 0;
  if (ex50 > 0) {
    std::printf("  exact check: p50 %.0f  p99 %.0f  p99.9 %.0f  loop %.0f\n", ex50,
                g_summary["exact p99"], g_summary["exact p99.9"], exloop);
  }
  for (auto& t : g_tables) {
    const std::string& n = t->name;
    const double w50 = g_summary[n + " warm p50"], loop = g_summary["Loop/" + n + " ns"];
    const double batch = g_summary["Batch/" + n + " ns"];
    std::printf("  %-22s warm p50 %5.1f p99 %6.1f p99.9 %6.1f | cold p50 %6.1f p99 %6.1f p99.9 %6.1f |"
                " loop %5.1f  batch %5.1f (%.1f M/s) | motion short %.0f long %.0f",
                n.c_str(), w50, g_summary[n + " warm p99"], g_summary[n + " warm p99.9"],
                g_summary[n + " cold p50"], g_summary[n + " cold p99"], g_summary[n + " cold p99.9"],
                loop, batch, batch > 0 ? 1e3 / batch : 0, g_summary["MotionShort/" + n + " ns"],
                g_summary["MotionLong/" + n + " ns"]);
    if (ex50 > 0 && w50 > 0 && loop > 0) {
      std::printf(" | exact/table: p50 %.0fx loop %.0fx", ex50 / w50, exloop / loop);
    }
    std::printf("\n");
    if (g_summary.count(n + " floor load p50")) {
      std::printf("  %-22s floor p50: load %.1f  map %.1f  summary %.1f  kernel %.1f"
                  " (p50 %.0fx needs %.1f)\n",
                  "", g_summary[n + " floor load p50"], g_summary[n + " floor map p50"],
                  g_summary[n + " floor summary p50"], g_summary[n + " floor kernel p50"],
                  50.0, ex50 / 50);
      const std::string fl = "FloorLoop/" + n + "/";
      std::printf("  %-22s floor loop: load %.1f  map %.1f  summary %.1f  kernel %.1f"
                  " (loop 100x needs %.1f)\n",
                  "", g_summary[fl + "load ns"], g_summary[fl + "map ns"],
                  g_summary[fl + "summary ns"], g_summary[fl + "kernel ns"], exloop / 100);
    }
  }
  for (auto& t : g_tables) ctab_close(t->t);
  return 0;
}
