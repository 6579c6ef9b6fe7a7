#include "builder/sample/node_list.h"

#include <cstring>

#include "common/xxhash64.h"

namespace ctab {

uint32_t PayloadDict::Intern(const uint64_t* w) {
  bool any = false;
  for (uint32_t i = 0; i < words_; ++i) any |= w[i] != 0;
  if (!any) return kEmptyPayload;
  const size_t bytes = size_t{words_} * sizeof(uint64_t);
  // Neighbouring cells mostly repeat the last payload: check it first.
  if (last_ != kEmptyPayload && std::memcmp(Get(last_), w, bytes) == 0) return last_;
  const uint64_t h = Xxh64(w, bytes);
  auto range = index_.equal_range(h);
  for (auto it = range.first; it != range.second; ++it) {
    if (std::memcmp(Get(it->second), w, bytes) == 0) return last_ = it->second;
  }
  const uint32_t id = size();
  data_.insert(data_.end(), w, w + words_);
  index_.emplace(h, id);
  return last_ = id;
}

void NodeList::Append(const NodeList& other) {
  std::vector<uint32_t> remap(other.dict.size());
  for (uint32_t i = 0; i < remap.size(); ++i) remap[i] = dict.Intern(other.dict.Get(i));
  codes.insert(codes.end(), other.codes.begin(), other.codes.end());
  levels.insert(levels.end(), other.levels.begin(), other.levels.end());
  for (uint32_t id : other.ids) ids.push_back(remap[id]);
}

}  // namespace ctab
