// The build's intermediate form of one pair's table: sorted, disjoint key
// space nodes, each with a payload id into a dictionary of distinct payload
// bit arrays (pair_space.h gives the bit order). Equal payloads have equal
// ids within one NodeList, so condensation compares ids.
//
// Ids are assigned in order of first interning; every stage interns in
// Morton order, so the ids of a list are its payloads' order of first
// occurrence and do not depend on threads or shards.
// Thread safety: none (one list per thread).
#ifndef CTAB_BUILDER_SAMPLE_NODE_LIST_H_
#define CTAB_BUILDER_SAMPLE_NODE_LIST_H_

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace ctab {

// Marks a node whose payload is all zero (free): such nodes are never stored.
inline constexpr uint32_t kEmptyPayload = 0xFFFFFFFFu;

class PayloadDict {
 public:
  explicit PayloadDict(uint32_t words = 1) : words_(words) {}

  uint32_t words() const { return words_; }
  uint32_t size() const { return static_cast<uint32_t>(data_.size() / (words_ ? words_ : 1)); }
  const uint64_t* Get(uint32_t id) const { return &data_[uint64_t{id} * words_]; }
  const std::vector<uint64_t>& data() const { return data_; }

  // The id of payload `w` (words() words), adding it if new; kEmptyPayload
  // if every word is zero.
  uint32_t Intern(const uint64_t* w);

 private:
  uint32_t words_;
  std::vector<uint64_t> data_;
  std::unordered_multimap<uint64_t, uint32_t> index_;  // hash -> ids
  uint32_t last_ = kEmptyPayload;                      // id Intern returned last
};

struct NodeList {
  std::vector<uint64_t> codes;   // smallest key cell code of the node, sorted
  std::vector<uint8_t> levels;   // quadtree level (0 = one key cell)
  std::vector<uint32_t> ids;     // payload id, never kEmptyPayload
  PayloadDict dict;

  explicit NodeList(uint32_t words = 1) : dict(words) {}
  size_t size() const { return codes.size(); }
  void Push(uint64_t code, uint8_t level, uint32_t id) {
    codes.push_back(code);
    levels.push_back(level);
    ids.push_back(id);
  }
  void Pop(size_t n) {
    codes.resize(codes.size() - n);
    levels.resize(levels.size() - n);
    ids.resize(ids.size() - n);
  }
  // Appends `other`'s nodes (sorted after ours), re-interning its payloads.
  void Append(const NodeList& other);
};

}  // namespace ctab

#endif  // CTAB_BUILDER_SAMPLE_NODE_LIST_H_
