#include "builder/shard/merge.h"

#include <algorithm>
#include <cstdio>
#include <functional>
#include <string>
#include <utility>

#include "builder/shard/build_api.h"
#include "builder/encode/condense.h"
#include "builder/encode/layout_encode.h"

namespace ctab {

namespace {

std::string Hex(uint64_t v) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string ShardName(uint32_t index, uint32_t count) {
  return std::to_string(index) + "/" + std::to_string(count);
}

}  // namespace

ShardConcatenator::ShardConcatenator(const ShardFile& head, ProgressSink* progress)
    : progress_(progress) {
  out_.cell = head.cell;
  out_.robots = head.robots;
  out_.grid = head.grid;
  out_.config_hash = head.config_hash;
  out_.builder_version = head.builder_version;
  out_.threshold = head.layout == Layout::k4D ? head.threshold : 0;
  for (const ShardPair& p : head.pairs) {
    spaces_.push_back(p.space);
    all_.emplace_back(p.space.payload_words());
  }
}

Status ShardConcatenator::Append(ShardFile* s) {
  for (size_t p = 0; p < spaces_.size(); ++p) {
    const PairSpace& space = spaces_[p];
    NodeList& all = all_[p];
    NodeList& part = s->pairs[p].nodes;
    if (all.size() > 0 && part.size() > 0) {
      const uint64_t end =
          all.codes.back() + (uint64_t{1} << space.key.span_bits(all.levels.back()));
      if (part.codes.front() < end) {
        return Status::Corrupt("shard " + ShardName(s->shard_index, s->shard_count) + ": pair " +
                               std::to_string(p) + " overlaps the shard before it");
      }
    }
    if (all.size() == 0 && all.dict.size() == 0) {
      // Taking the first part whole is what Append into an empty list
      // gives (its dictionary entries are distinct, so they keep their
      // ids), without holding the part twice: with one shard, the
      // merge's peak would otherwise include every node twice.
      all = std::move(part);
    } else {
      all.Append(part);
    }
    part = NodeList(1);  // free as we go
  }
  return Status::Ok();
}

Result<TableContent> ShardConcatenator::Finish() && {
  if (progress_) progress_->Mark("merge: concatenated");
  for (size_t p = 0; p < spaces_.size(); ++p) {
    CondenseSorted(spaces_[p].key, &all_[p]);
    if (progress_) progress_->Mark("merge: condensed");
    PairTable table;
    CTAB_RETURN_IF_ERROR(EncodePairTable(spaces_[p], all_[p], out_.threshold, &table));
    if (progress_) progress_->Mark("merge: encoded");
    all_[p] = NodeList(1);  // free as we go
    out_.pairs.push_back(std::move(table));
  }
  return std::move(out_);
}

Result<TableContent> MergeParsedShards(std::vector<ShardFile> shards, ProgressSink* progress) {
  ShardConcatenator concatenator(shards.front(), progress);
  for (ShardFile& s : shards) CTAB_RETURN_IF_ERROR(concatenator.Append(&s));
  return std::move(concatenator).Finish();
}

Status CheckSameBuild(const ShardFile& f, const std::string& f_name, const ShardFile& ref,
                      const std::string& ref_name) {
  if (f.config_hash != ref.config_hash) {
    return Status::Mismatch(f_name + ": foreign shard: built from another config (hash " +
                            Hex(f.config_hash) + ", " + ref_name + " has " + Hex(ref.config_hash) +
                            ")");
  }
  if (f.options_fingerprint != ref.options_fingerprint) {
    return Status::Mismatch(f_name +
                            ": foreign shard: built with other options (layout, "
                            "split, threshold, symmetry, swept options or builder version) "
                            "than " +
                            ref_name);
  }
  if (f.shard_count != ref.shard_count) {
    return Status::Mismatch(f_name + ": foreign shard: part of a " + std::to_string(f.shard_count) +
                            "-shard build, " + ref_name + " of a " +
                            std::to_string(ref.shard_count) + "-shard build");
  }
  bool same_pairs = f.pairs.size() == ref.pairs.size() && f.robots.size() == ref.robots.size();
  for (size_t p = 0; same_pairs && p < f.pairs.size(); ++p) {
    same_pairs = f.pairs[p].space.robot_a == ref.pairs[p].space.robot_a &&
                 f.pairs[p].space.robot_b == ref.pairs[p].space.robot_b &&
                 f.pairs[p].space.folded == ref.pairs[p].space.folded;
  }
  if (!same_pairs) {
    return Status::Mismatch(f_name + ": foreign shard: its robot pairs differ from " + ref_name);
  }
  return Status::Ok();
}

namespace {

// The checks and the merge of MergeShards, for `count` files that
// `parse(i)` parses (and may free).
Result<TableContent> CheckAndMerge(size_t file_count,
                                   const std::function<Result<ShardFile>(size_t)>& parse,
                                   const std::vector<std::string>& names,
                                   ProgressSink* progress) {
  if (file_count == 0) return Status::InvalidArgument("merge: no shard files given");
  auto name_of = [&names](size_t i) {
    return i < names.size() ? names[i] : "shard file #" + std::to_string(i + 1);
  };
  std::vector<ShardFile> parsed;
  for (size_t i = 0; i < file_count; ++i) {
    Result<ShardFile> f = parse(i);
    if (!f.ok()) return f.status();
    parsed.push_back(std::move(f).value());
  }
  const ShardFile& ref = parsed.front();
  const std::string ref_name = name_of(0);
  for (size_t i = 1; i < parsed.size(); ++i) {
    CTAB_RETURN_IF_ERROR(CheckSameBuild(parsed[i], name_of(i), ref, ref_name));
  }
  // Every index exactly once.
  std::vector<size_t> slot(ref.shard_count, SIZE_MAX);
  for (size_t i = 0; i < parsed.size(); ++i) {
    const uint32_t k = parsed[i].shard_index;
    if (slot[k] != SIZE_MAX) {
      return Status::Mismatch("duplicate shard " + ShardName(k, ref.shard_count) + ": " +
                              name_of(slot[k]) + " and " + name_of(i));
    }
    slot[k] = i;
  }
  std::string missing;
  uint32_t missing_count = 0;
  for (uint32_t k = 0; k < ref.shard_count; ++k) {
    if (slot[k] != SIZE_MAX) continue;
    if (missing_count++ < 10)
      missing += (missing.empty() ? "" : ", ") + ShardName(k, ref.shard_count);
  }
  if (missing_count > 0) {
    return Status::NotFound("missing " + std::to_string(missing_count) + " of " +
                            std::to_string(ref.shard_count) + " shards: " + missing +
                            (missing_count > 10 ? ", ..." : ""));
  }
  if (progress) progress->Mark("merge: shards parsed");
  const uint32_t count = ref.shard_count;
  std::vector<ShardFile> ordered;
  ordered.reserve(parsed.size());
  for (uint32_t k = 0; k < count; ++k) ordered.push_back(std::move(parsed[slot[k]]));
  parsed.clear();
  return MergeParsedShards(std::move(ordered), progress);
}

std::string NameOf(const std::vector<std::string>& names, size_t i) {
  return i < names.size() ? names[i] : "shard file #" + std::to_string(i + 1);
}

}  // namespace

Result<TableContent> MergeShards(const std::vector<std::string>& shard_files,
                                 const std::vector<std::string>& names, ProgressSink* progress) {
  return CheckAndMerge(
      shard_files.size(), [&](size_t i) { return ParseShard(shard_files[i], NameOf(names, i)); },
      names, progress);
}

Result<TableContent> MergeShards(std::vector<std::string>&& shard_files,
                                 const std::vector<std::string>& names, ProgressSink* progress) {
  return CheckAndMerge(
      shard_files.size(),
      [&](size_t i) {
        Result<ShardFile> f = ParseShard(shard_files[i], NameOf(names, i));
        std::string().swap(shard_files[i]);  // its bytes are parsed: free them now
        return f;
      },
      names, progress);
}

}  // namespace ctab
