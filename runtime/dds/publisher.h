// Publishes table versions on the TableVersion topic (reliable,
// transient-local, KEEP_LAST 1 per cell). While the TablePublisher lives,
// its writer keeps the newest version of each cell it published and DDS
// delivers it to every server that joins later.
//
// Publish() verifies the bytes first (ctab_open_memory) and takes the
// content hash from the opened table, so a publisher never announces a
// table it could not open itself. The bytes are referenced, not copied,
// during the write; Cyclone keeps its own serialized copy for late joiners.
//
// Thread safety: not thread-safe; one thread publishes.
#ifndef CTAB_RUNTIME_DDS_PUBLISHER_H_
#define CTAB_RUNTIME_DDS_PUBLISHER_H_

#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "common/status.h"
#include "runtime/dds/dds_env.h"

namespace ctab::dds {

struct PublishedVersion {
  std::string cell;
  uint64_t version = 0;
  uint64_t content_hash = 0;
  size_t size = 0;
};

class TablePublisher {
 public:
  // participant: 0 = create one (owned); else an existing one (not owned).
  static Result<std::unique_ptr<TablePublisher>> Create(const DdsOptions& options,
                                                        dds_entity_t participant = 0);
  ~TablePublisher();
  TablePublisher(const TablePublisher&) = delete;
  TablePublisher& operator=(const TablePublisher&) = delete;

  // Verifies and publishes. cell: the key (must match the table's own cell
  // name unless allow_mismatch, which tests use to publish bad versions).
  // signature: the text of a detached signature file (common/trust/
  // signature_file.h) sent with the version, empty = unsigned; at most
  // kMaxSignatureBytes.
  Result<PublishedVersion> Publish(const std::string& cell, uint64_t version, const void* bytes,
                                   size_t size, bool allow_mismatch = false,
                                   std::string_view signature = {});
  // Publishes bytes as they are, with the given announced hash: for tests
  // of the server's rejection path (corrupt bytes, wrong hash).
  Status PublishRaw(const std::string& cell, uint64_t version, uint64_t content_hash,
                    const void* bytes, size_t size, std::string_view signature = {});

  // Readers of the version topic currently matched (servers).
  int matched_readers() const;
  // Waits until every matched reader acknowledged everything written.
  Status WaitForAcks(std::chrono::nanoseconds timeout);

 private:
  TablePublisher() = default;
  bool own_participant_ = false;
  dds_entity_t participant_ = 0, topic_ = 0, writer_ = 0;
};

// A default version number: milliseconds since the UNIX epoch, so versions
// published later (ms apart) from any host with a sane clock are newer.
uint64_t DefaultVersionNumber();

}  // namespace ctab::dds

#endif  // CTAB_RUNTIME_DDS_PUBLISHER_H_
