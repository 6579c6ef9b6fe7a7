// Which server a reply reader's matched writer belongs to, and how many
// servers the reader has matched: a server may answer one client over two
// writers (its broadcast and its routed reply writer, reply_router.h), so
// "servers" are participants, not writers.
//
// ServerOf looks a writer's participant up once (Cyclone allocates the
// endpoint data) and caches it in a fixed table; Count recounts only when
// the reader's matched writers changed. Nothing allocates per reply.
//
// Not thread-safe: owned by one Client.
#ifndef CTAB_RUNTIME_DDS_MATCHED_SERVERS_H_
#define CTAB_RUNTIME_DDS_MATCHED_SERVERS_H_

#include <dds/dds.h>

#include <array>
#include <cstdint>

namespace ctab::dds {

class MatchedServers {
 public:
  void set_reader(dds_entity_t reader) { reader_ = reader; }
  // The participant (a hash of its GUID prefix) of the matched writer; the
  // handle itself if it cannot be looked up (gone already).
  uint64_t ServerOf(dds_instance_handle_t writer);
  // Distinct participants among the reader's matched writers now (at most
  // kMaxWriters writers are looked at).
  int Count();

  static constexpr int kMaxWriters = 32;

 private:
  struct Entry {
    dds_instance_handle_t writer = 0;
    uint64_t server = 0;
  };
  dds_entity_t reader_ = 0;
  std::array<Entry, kMaxWriters> cache_{};  // round robin
  int next_ = 0;
  uint32_t seen_total_ = UINT32_MAX;  // matched status at the last count
  uint32_t seen_current_ = UINT32_MAX;
  int count_ = 0;
};

}  // namespace ctab::dds

#endif  // CTAB_RUNTIME_DDS_MATCHED_SERVERS_H_
