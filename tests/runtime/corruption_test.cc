// Bad table files are refused with the specific error, and none crashes
// (LevelDB corruption_test style): truncation at every section boundary and
// at random lengths, a flipped byte in every section, wrong magic, version
// and features, lying sizes and offsets (resealed so the bounds check, not
// a checksum, must catch them), unsorted codes, out-of-range ids, and a
// random-mutation sweep.
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "common/format/table_writer.h"
#include "ctab/ctab.h"
#include "tests/runtime/synthetic_table.h"
#include "tests/runtime/table_bytes.h"

namespace ctab::testing {
namespace {

namespace fmt = format;

const std::string& GoodTable() {
  static const std::string bytes = [] {
    SyntheticTable t = MakeSyntheticTable(3, {8, 4, 4},
                                          {{0, 1, Layout::k6D, {2, 5}, false, true},
                                           {0, 2, Layout::k5D, {2, 0}, true, true},
                                           {1, 2, Layout::k4D, {2, 5}, false, true,
                                            SliceMark::kCombHalf}},
                                          5);
    return *SerializeTable(t.content);
  }();
  return bytes;
}

int Open(const std::string& b) {
  ctab_table* t = nullptr;
  const int rc = ctab_open_memory(b.data(), b.size(), &t);
  if (rc == 0) {
    // A file that opens must also answer without crashing.
    double tcp[9] = {0, 0, -0.7, 0, 0, -0.7, 0, 0, -0.7};
    const int q = ctab_query(t, tcp, nullptr);
    EXPECT_TRUE(q == CTAB_FREE || q == CTAB_COLLISION || q == CTAB_E_OUTSIDE);
    ctab_close(t);
  } else {
    EXPECT_EQ(t, nullptr);
    EXPECT_STRNE(ctab_last_error_detail(), "");
  }
  return rc;
}

TEST(CorruptionTest, GoodTableOpens) { EXPECT_EQ(Open(GoodTable()), 0); }

// The 4D mutations below need both slice kinds in pair 2 (4 x 4 slices:
// 2-bit ends, 4-bit row fields, 16 fields per word).
TEST(CorruptionTest, GoodTableHasBothSliceKinds) {
  const std::string& b = GoodTable();
  const size_t r = PairRecordAt(b, 2);
  const uint64_t slices = LoadU64(b.data() + r + 64), rows = LoadU64(b.data() + r + 88);
  EXPECT_GT(rows, 0u);
  EXPECT_LT(rows, slices);
}

TEST(CorruptionTest, TruncatedAtEverySectionBoundaryAndRandomLengths) {
  const std::string& good = GoodTable();
  std::vector<size_t> lengths = {0, 1, 8, 63, 64, 128, 191, 192, good.size() - 64,
                                 good.size() - 1};
  for (const RawSection& s : RawSections(good)) {
    lengths.push_back(s.offset);
    lengths.push_back(s.offset + s.size);
    lengths.push_back(s.offset + s.size / 2);
  }
  SplitMix rng(3);
  for (int i = 0; i < 200; ++i) lengths.push_back(rng.Below(static_cast<uint32_t>(good.size())));
  for (size_t len : lengths) {
    if (len >= good.size()) continue;
    EXPECT_EQ(Open(good.substr(0, len)), CTAB_E_FORMAT) << "truncated to " << len;
  }
  // Extended: garbage or a copy appended.
  EXPECT_EQ(Open(good + std::string(64, '\0')), CTAB_E_FORMAT);
  EXPECT_EQ(Open(good + good), CTAB_E_FORMAT);
}

TEST(CorruptionTest, FlippedByteInEverySectionFailsItsChecksum) {
  const std::string& good = GoodTable();
  int flipped = 0;
  for (const RawSection& s : RawSections(good)) {
    if (s.size == 0) continue;
    for (uint64_t at : {s.offset, s.offset + s.size / 2, s.offset + s.size - 1}) {
      for (int bit : {0, 7}) {
        std::string b = good;
        b[at] ^= static_cast<char>(1 << bit);
        EXPECT_EQ(Open(b), CTAB_E_CHECKSUM) << "kind " << s.kind << " pair " << s.pair << " at "
                                            << at;
        ++flipped;
      }
    }
  }
  EXPECT_GE(flipped, 60);
}

TEST(CorruptionTest, FlippedBytesEverywhereAreRefused) {
  // Every byte of the file, one bit each: refused (the code depends on where).
  const std::string& good = GoodTable();
  std::string b = good;
  for (size_t i = 0; i < good.size(); ++i) {
    b[i] ^= 0x10;
    const int rc = Open(b);
    EXPECT_LT(rc, 0) << "byte " << i;
    if (i >= 8 && i < 12) {
      EXPECT_EQ(rc, CTAB_E_VERSION) << i;
    } else if (i < 8) {
      EXPECT_EQ(rc, CTAB_E_FORMAT) << i;
    } else if (i < fmt::kHeaderSize) {
      EXPECT_EQ(rc, CTAB_E_CHECKSUM) << i;
    }
    b[i] = good[i];
  }
}

struct Mutation {
  std::string name;
  std::function<void(std::string*)> edit;
  bool reseal;
  int expect;
};

std::vector<Mutation> Mutations() {
  auto sec = [](const std::string& b, uint32_t kind, uint32_t pair) {
    return *FindSection(RawSections(b), kind, pair);
  };
  auto u64 = [](std::string* b, size_t at, uint64_t v) { StoreU64At(b, at, v); };
  auto u32 = [](std::string* b, size_t at, uint32_t v) { StoreU32At(b, at, v); };
  const uint32_t g = fmt::kGlobalSection;
  return {
      {"wrong_magic", [](std::string* b) { (*b)[0] = 'X'; }, true, CTAB_E_FORMAT},
      {"wrong_footer_magic", [](std::string* b) { (*b)[b->size() - 1] = 'X'; }, false, CTAB_E_FORMAT},
      {"version_4", [=](std::string* b) { u32(b, fmt::kHdrVersion, 4); }, true, CTAB_E_VERSION},
      // A version 2 (two-valued) file relabelled version 3: version 3
      // requires THREE_VALUED (and its MODEL and BOUNDARY_CELLS sections).
      {"version_3_label_on_two_valued", [=](std::string* b) { u32(b, fmt::kHdrVersion, 3); }, true,
       CTAB_E_CORRUPT},
      // A version 2 file relabelled version 1: its row_slice_count bytes
      // are reserved (zero) in version 1.
      {"version_1_label_on_v2_slices", [=](std::string* b) { u32(b, fmt::kHdrVersion, 1); }, true,
       CTAB_E_CORRUPT},
      {"version_0", [=](std::string* b) { u32(b, fmt::kHdrVersion, 0); }, true, CTAB_E_VERSION},
      // THREE_VALUED is known from version 3 on; on a version 2 file it is
      // still an unknown feature.
      {"unknown_required_feature_three_valued",
       [=](std::string* b) {
         u64(b, fmt::kHdrRequiredFeatures, LoadU64(b->data() + 16) | fmt::kReqThreeValued);
       },
       true, CTAB_E_FEATURE},
      {"unknown_required_feature_bit63",
       [=](std::string* b) { u64(b, fmt::kHdrRequiredFeatures, LoadU64(b->data() + 16) | 1ull << 63); },
       true, CTAB_E_FEATURE},
      {"unknown_optional_feature_is_fine",
       [=](std::string* b) { u64(b, fmt::kHdrOptionalFeatures, fmt::kOptSignature | 1ull << 40); },
       true, 0},
      {"feature_bits_do_not_match_layouts",
       [=](std::string* b) {
         u64(b, fmt::kHdrRequiredFeatures, LoadU64(b->data() + 16) & ~fmt::kReqLayout5D);
       },
       true, CTAB_E_CORRUPT},
      {"header_checksum_only",
       [](std::string* b) { (*b)[fmt::kHdrChecksum] ^= 1; }, false, CTAB_E_CHECKSUM},
      {"footer_file_size_lies",
       [=](std::string* b) { u64(b, FooterAt(*b) + fmt::kFtrFileSize, b->size() + 64); }, true,
       CTAB_E_FORMAT},
      {"directory_offset_misaligned",
       [=](std::string* b) {
         u64(b, FooterAt(*b), LoadU64(b->data() + FooterAt(*b)) + 8);
       },
       true, CTAB_E_CORRUPT},
      {"directory_offset_past_end",
       [=](std::string* b) { u64(b, FooterAt(*b), uint64_t{1} << 40); }, true, CTAB_E_CORRUPT},
      {"section_count_huge",
       [=](std::string* b) { u32(b, FooterAt(*b) + fmt::kFtrSectionCount, 0xFFFFFFFFu); }, true,
       CTAB_E_CORRUPT},
      {"codes_size_lies_plus_8",
       [=](std::string* b) {
         RawSection s = sec(*b, fmt::kSecCodes, 0);
         u64(b, s.entry + 16, s.size + 8);
       },
       true, CTAB_E_CORRUPT},
      {"codes_size_lies_minus_8",
       [=](std::string* b) {
         RawSection s = sec(*b, fmt::kSecCodes, 0);
         u64(b, s.entry + 16, s.size - 8);
       },
       true, CTAB_E_CORRUPT},
      {"section_size_huge_overflow",
       [=](std::string* b) {
         RawSection s = sec(*b, fmt::kSecSlices, 2);
         u64(b, s.entry + 16, ~uint64_t{0} - 10);
       },
       true, CTAB_E_CORRUPT},
      {"section_offset_misaligned",
       [=](std::string* b) {
         RawSection s = sec(*b, fmt::kSecLevels, 1);
         u64(b, s.entry + 8, s.offset + 1);
       },
       true, CTAB_E_CORRUPT},
      {"section_offset_overlaps_previous",
       [=](std::string* b) {
         RawSection s = sec(*b, fmt::kSecLevels, 1);
         u64(b, s.entry + 8, s.offset - 64);
       },
       true, CTAB_E_CORRUPT},
      {"section_offset_into_directory",
       [=](std::string* b) {
         RawSection s = sec(*b, fmt::kSecBuildInfo, g);
         u64(b, s.entry + 8, LoadU64(b->data() + FooterAt(*b)));
       },
       true, CTAB_E_CORRUPT},
      {"content_end_lies",
       [=](std::string* b) {
         u64(b, FooterAt(*b) + fmt::kFtrContentEnd, LoadU64(b->data() + FooterAt(*b) + 24) - 64);
       },
       true, CTAB_E_CORRUPT},
      {"content_hash_wrong",
       [=](std::string* b) { (*b)[FooterAt(*b) + fmt::kFtrContentHash] ^= 1; }, false,
       CTAB_E_CHECKSUM},
      {"missing_meta_kind_renamed",
       [=](std::string* b) { u32(b, sec(*b, fmt::kSecMeta, g).entry, 77); }, true, CTAB_E_CORRUPT},
      {"duplicate_codes_kind",
       [=](std::string* b) { u32(b, sec(*b, fmt::kSecLevels, 0).entry, fmt::kSecCodes); }, true,
       CTAB_E_CORRUPT},
      {"section_for_missing_pair",
       [=](std::string* b) { u32(b, sec(*b, fmt::kSecLevels, 0).entry + 4, 9); }, true,
       CTAB_E_CORRUPT},
      {"node_count_lies",
       [=](std::string* b) {
         const size_t r = PairRecordAt(*b, 0);
         u64(b, r + 48, LoadU64(b->data() + r + 48) + 1);
       },
       true, CTAB_E_CORRUPT},
      {"node_count_huge",
       [=](std::string* b) { u64(b, PairRecordAt(*b, 0) + 48, uint64_t{1} << 62); }, true,
       CTAB_E_FEATURE},
      {"interval_count_huge_overflow",
       [=](std::string* b) { u64(b, PairRecordAt(*b, 1) + 56, uint64_t{1} << 62); }, true,
       CTAB_E_CORRUPT},
      {"slice_count_huge_overflow",
       [=](std::string* b) { u64(b, PairRecordAt(*b, 2) + 64, uint64_t{1} << 61); }, true,
       CTAB_E_CORRUPT},
      {"unsorted_codes",
       [=](std::string* b) {
         RawSection s = sec(*b, fmt::kSecCodes, 0);
         const uint64_t c0 = LoadU64(b->data() + s.offset), c1 = LoadU64(b->data() + s.offset + 8);
         u64(b, s.offset, c1);
         u64(b, s.offset + 8, c0);
       },
       true, CTAB_E_CORRUPT},
      {"overlapping_nodes_level_raised",
       [=](std::string* b) {
         RawSection s = sec(*b, fmt::kSecLevels, 0);
         (*b)[s.offset] = 3;  // node 0 now spans its successors (or is misaligned)
       },
       true, CTAB_E_CORRUPT},
      {"level_above_max",
       [=](std::string* b) { (*b)[sec(*b, fmt::kSecLevels, 2).offset] = 11; }, true,
       CTAB_E_CORRUPT},
      {"code_outside_key_space",
       [=](std::string* b) {
         RawSection s = sec(*b, fmt::kSecCodes, 0);
         u64(b, s.offset + s.size - 8, uint64_t{1} << 40);
       },
       true, CTAB_E_CORRUPT},
      {"slice_id_out_of_range",
       [=](std::string* b) { (*b)[sec(*b, fmt::kSecSliceIds, 2).offset] = static_cast<char>(0xFF); },
       true, CTAB_E_CORRUPT},
      {"row_slice_count_exceeds_slice_count",
       [=](std::string* b) {
         const size_t r = PairRecordAt(*b, 2);
         u64(b, r + 88, LoadU64(b->data() + r + 64) + 1);
       },
       true, CTAB_E_CORRUPT},
      {"row_slice_count_lies_plus_1",
       [=](std::string* b) {
         const size_t r = PairRecordAt(*b, 2);
         u64(b, r + 88, LoadU64(b->data() + r + 88) + 1);
       },
       true, CTAB_E_CORRUPT},
      {"row_slice_count_lies_minus_1",
       [=](std::string* b) {
         const size_t r = PairRecordAt(*b, 2);
         u64(b, r + 88, LoadU64(b->data() + r + 88) - 1);
       },
       true, CTAB_E_CORRUPT},
      {"row_and_slice_count_huge",
       [=](std::string* b) {
         // slice_count and row_slice_count both raised by 2^60: the bitmap
         // count stays right, the row words would overflow (refused first
         // by the slice id section's size: ids would need 4 bytes).
         const size_t r = PairRecordAt(*b, 2);
         u64(b, r + 64, LoadU64(b->data() + r + 64) + (uint64_t{1} << 60));
         u64(b, r + 88, LoadU64(b->data() + r + 88) + (uint64_t{1} << 60));
         (*b)[r + 13] = 4;  // the slice id width such a count needs
       },
       true, CTAB_E_CORRUPT},
      {"row_slice_count_on_a_5d_pair",
       [=](std::string* b) { u64(b, PairRecordAt(*b, 1) + 88, 1); }, true, CTAB_E_CORRUPT},
      {"row_slices_section_missing",
       [=](std::string* b) { u32(b, sec(*b, fmt::kSecRowSlices, 2).entry, 77); }, true,
       CTAB_E_CORRUPT},
      {"row_slices_section_moved_to_the_6d_pair",
       [=](std::string* b) { u32(b, sec(*b, fmt::kSecRowSlices, 2).entry + 4, 0); }, true,
       CTAB_E_CORRUPT},
      {"row_slices_size_lies_minus_8",
       [=](std::string* b) {
         RawSection s = sec(*b, fmt::kSecRowSlices, 2);
         u64(b, s.entry + 16, s.size - 8);
       },
       true, CTAB_E_CORRUPT},
      {"row_field_reversed",
       [=](std::string* b) {
         // Field 0 (bits 0..3: lo in 0..1, hi in 2..3) = lo 3, hi 2.
         RawSection s = sec(*b, fmt::kSecRowSlices, 2);
         (*b)[s.offset] = static_cast<char>(((*b)[s.offset] & 0xF0) | 0x3 | (0x2 << 2));
       },
       true, CTAB_E_CORRUPT},
      {"row_field_second_empty_code",
       [=](std::string* b) {
         // Field 1 (bits 4..7) = lo 2, hi 0: empty, but not the one code (1, 0).
         RawSection s = sec(*b, fmt::kSecRowSlices, 2);
         (*b)[s.offset] = static_cast<char>(((*b)[s.offset] & 0x0F) | (0x2 << 4));
       },
       true, CTAB_E_CORRUPT},
      {"row_slices_guard_word_not_zero",
       [=](std::string* b) {
         RawSection s = sec(*b, fmt::kSecRowSlices, 2);
         (*b)[s.offset + s.size - 1] = 1;
       },
       true, CTAB_E_CORRUPT},
      {"row_slices_bit_past_last_field_set",
       [=](std::string* b) {
         // The bit right after the last field (it lies before the guard word).
         const size_t r = PairRecordAt(*b, 2);
         const uint64_t end = LoadU64(b->data() + r + 88) * 4 * 4;  // fields * 4 bits
         RawSection s = sec(*b, fmt::kSecRowSlices, 2);
         (*b)[s.offset + end / 8] |= static_cast<char>(1 << (end % 8));
       },
       true, CTAB_E_CORRUPT},
      {"bitmap_slice_with_interval_rows_not_canonical",
       [=](std::string* b) {
         // Bitmap slice 0 emptied: all its rows are (empty) intervals.
         RawSection s = sec(*b, fmt::kSecSlices, 2);
         u64(b, s.offset, 0);
       },
       true, CTAB_E_CORRUPT},
      {"slice_padding_bits_set",
       [=](std::string* b) {
         RawSection s = sec(*b, fmt::kSecSlices, 2);
         (*b)[s.offset + 7] |= static_cast<char>(0x80);
       },
       true, CTAB_E_CORRUPT},
      {"interval_out_of_range",
       [=](std::string* b) { (*b)[sec(*b, fmt::kSecIntervals, 1).offset + 1] = 4; }, true,
       CTAB_E_CORRUPT},
      {"interval_reversed",
       [=](std::string* b) {
         RawSection s = sec(*b, fmt::kSecIntervals, 1);
         (*b)[s.offset] = 3;
         (*b)[s.offset + 1] = 1;
       },
       true, CTAB_E_CORRUPT},
      {"interval_offsets_not_monotone",
       [=](std::string* b) {
         RawSection s = sec(*b, fmt::kSecIntervalOffsets, 1);
         u32(b, s.offset + 4, 0xFFFFFF);
       },
       true, CTAB_E_CORRUPT},
      {"interval_offsets_do_not_start_at_zero",
       [=](std::string* b) { u32(b, sec(*b, fmt::kSecIntervalOffsets, 1).offset, 1); }, true,
       CTAB_E_CORRUPT},
      {"axis_cells_inconsistent_with_fold",
       [=](std::string* b) { u32(b, PairRecordAt(*b, 1) + 16 + 4, 4); }, true, CTAB_E_CORRUPT},
      {"fold_flag_cleared",
       [=](std::string* b) { (*b)[PairRecordAt(*b, 1) + 11] = 0; }, true, CTAB_E_CORRUPT},
      {"layout_unknown",
       [=](std::string* b) { (*b)[PairRecordAt(*b, 0) + 8] = 3; }, true, CTAB_E_CORRUPT},
      {"split_axis_out_of_range",
       [=](std::string* b) { (*b)[PairRecordAt(*b, 1) + 9] = 6; }, true, CTAB_E_CORRUPT},
      {"split_axes_equal",
       [=](std::string* b) { (*b)[PairRecordAt(*b, 2) + 10] = 2; }, true, CTAB_E_CORRUPT},
      {"interval_width_not_narrowest",
       [=](std::string* b) { (*b)[PairRecordAt(*b, 1) + 12] = 2; }, true, CTAB_E_CORRUPT},
      {"pair_robots_out_of_range",
       [=](std::string* b) { u32(b, PairRecordAt(*b, 2) + 4, 3); }, true, CTAB_E_CORRUPT},
      {"pair_robots_unordered",
       [=](std::string* b) { u32(b, PairRecordAt(*b, 0), 1); }, true, CTAB_E_CORRUPT},
      {"grid_not_power_of_two",
       [=](std::string* b) { u32(b, sec(*b, fmt::kSecMeta, g).offset + 8, 6); }, true,
       CTAB_E_CORRUPT},
      {"pair_count_65",
       [=](std::string* b) { u32(b, sec(*b, fmt::kSecMeta, g).offset + 4, 65); }, true,
       CTAB_E_FEATURE},
      {"robot_count_huge",
       [=](std::string* b) { u32(b, sec(*b, fmt::kSecMeta, g).offset, 1u << 30); }, true,
       CTAB_E_CORRUPT},
      {"string_out_of_bounds",
       [=](std::string* b) { u32(b, sec(*b, fmt::kSecMeta, g).offset + 36, 1u << 20); }, true,
       CTAB_E_CORRUPT},
      {"workspace_nan",
       [=](std::string* b) {
         u64(b, sec(*b, fmt::kSecMeta, g).offset + fmt::kMetaFixedSize, 0x7ff8000000000000ull);
       },
       true, CTAB_E_CORRUPT},
      {"workspace_empty",
       [=](std::string* b) {
         const size_t r = sec(*b, fmt::kSecMeta, g).offset + fmt::kMetaFixedSize;
         u64(b, r, LoadU64(b->data() + r + 24));  // min x = max x
       },
       true, CTAB_E_CORRUPT},
      {"padding_not_zero",
       [=](std::string* b) {
         for (const RawSection& s : RawSections(*b)) {
           if (s.size % 64 != 0) {  // padding follows this section
             (*b)[s.offset + s.size] = 1;
             return;
           }
         }
         ADD_FAILURE() << "no section with padding";
       },
       true, CTAB_E_CORRUPT},
  };
}

class MutationTest : public ::testing::TestWithParam<Mutation> {};

TEST_P(MutationTest, RefusedWithTheSpecificCode) {
  std::string b = GoodTable();
  GetParam().edit(&b);
  if (GetParam().reseal) Reseal(&b);
  EXPECT_EQ(Open(b), GetParam().expect) << ctab_last_error_detail();
}

void PrintTo(const Mutation& m, std::ostream* os) { *os << m.name; }

INSTANTIATE_TEST_SUITE_P(Named, MutationTest, ::testing::ValuesIn(Mutations()),
                         [](const auto& info) { return info.param.name; });

// Random multi-byte mutations, resealed half of the time so they get past
// the checksums: whatever happens, no crash, and a file that opens answers.
TEST(CorruptionTest, RandomMutationsNeverCrash) {
  const std::string& good = GoodTable();
  SplitMix rng(99);
  int refused = 0, opened = 0;
  for (int i = 0; i < 4000; ++i) {
    std::string b = good;
    const int edits = 1 + rng.Below(4);
    for (int e = 0; e < edits; ++e) {
      const size_t at = rng.Below(static_cast<uint32_t>(b.size()));
      switch (rng.Below(3)) {
        case 0: b[at] = static_cast<char>(rng.Below(256)); break;
        case 1: b[at] ^= static_cast<char>(1 << rng.Below(8)); break;
        default: StoreU32At(&b, at & ~size_t{3}, rng.Below(1u << rng.Below(32))); break;
      }
    }
    if (i % 2 == 0) Reseal(&b);
    (Open(b) == 0 ? opened : refused)++;
  }
  EXPECT_GT(refused, 3000);
}

TEST(CorruptionTest, OpenFileErrors) {
  ctab_table* t = nullptr;
  EXPECT_EQ(ctab_open("/nonexistent/dir/x.ctab", &t), CTAB_E_IO);
  EXPECT_NE(std::string(ctab_last_error_detail()).find("/nonexistent/dir/x.ctab"),
            std::string::npos);
  EXPECT_EQ(ctab_open("/", &t), CTAB_E_IO);
  EXPECT_EQ(ctab_open(nullptr, &t), CTAB_E_INVALID);
  EXPECT_EQ(ctab_open_memory(GoodTable().data(), GoodTable().size(), nullptr), CTAB_E_INVALID);
  EXPECT_EQ(ctab_open_memory(nullptr, 0, &t), CTAB_E_FORMAT);
  for (int e = CTAB_E_RANGE; e <= CTAB_COLLISION; ++e) EXPECT_STRNE(ctab_strerror(e), "");
}

}  // namespace
}  // namespace ctab::testing
