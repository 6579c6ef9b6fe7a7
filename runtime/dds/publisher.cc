#include "runtime/dds/publisher.h"

#include <cstring>

#include "ctab/ctab.h"
#include "ctab_dds.h"  // generated from schemas/ctab_dds.idl

namespace ctab::dds {

Result<std::unique_ptr<TablePublisher>> TablePublisher::Create(const DdsOptions& options,
                                                              dds_entity_t participant) {
  std::unique_ptr<TablePublisher> p(new TablePublisher());
  if (participant > 0) {
    p->participant_ = participant;
  } else {
    auto pp = CreateParticipant(options);
    if (!pp.ok()) return pp.status();
    p->participant_ = *pp;
    p->own_participant_ = true;
  }
  p->topic_ = dds_create_topic(p->participant_, &ctab_dds_TableVersion_desc, kTableVersionTopic,
                               nullptr, nullptr);
  if (p->topic_ < 0) return Status::IoError(DdsError("create version topic", p->topic_));
  dds_qos_t* q = VersionQos();
  p->writer_ = dds_create_writer(p->participant_, p->topic_, q, nullptr);
  dds_delete_qos(q);
  if (p->writer_ < 0) return Status::IoError(DdsError("create version writer", p->writer_));
  return p;
}

TablePublisher::~TablePublisher() {
  if (own_participant_) {
    dds_delete(participant_);
  } else if (writer_ > 0) {
    dds_delete(writer_);
  }
}

Status TablePublisher::PublishRaw(const std::string& cell, uint64_t version, uint64_t content_hash,
                                  const void* bytes, size_t size, std::string_view signature) {
  if (size > UINT32_MAX) return Status::InvalidArgument("table larger than 4 GiB");
  if (signature.size() > ctab_dds_kMaxSignatureBytes) {
    return Status::InvalidArgument("signature of " + std::to_string(signature.size()) +
                                   " bytes, more than " +
                                   std::to_string(ctab_dds_kMaxSignatureBytes));
  }
  ctab_dds_TableVersion v;
  std::memset(&v, 0, sizeof v);
  if (!CopyBounded(cell, v.cell, sizeof v.cell)) {
    return Status::InvalidArgument("cell name too long: " + cell);
  }
  v.version = version;
  v.content_hash = content_hash;
  v.publish_time_ns = static_cast<uint64_t>(RealtimeNs());
  // Borrowed buffer: _release = false, Cyclone serializes from it.
  v.bytes._buffer = static_cast<uint8_t*>(const_cast<void*>(bytes));
  v.bytes._length = v.bytes._maximum = static_cast<uint32_t>(size);
  v.bytes._release = false;
  v.signature._buffer = reinterpret_cast<uint8_t*>(const_cast<char*>(signature.data()));
  v.signature._length = v.signature._maximum = static_cast<uint32_t>(signature.size());
  v.signature._release = false;
  dds_return_t rc = dds_write(writer_, &v);
  if (rc != 0) return Status::IoError(DdsError("dds_write table version", rc));
  return Status::Ok();
}

Result<PublishedVersion> TablePublisher::Publish(const std::string& cell, uint64_t version,
                                                 const void* bytes, size_t size,
                                                 bool allow_mismatch, std::string_view signature) {
  ctab_table* t = nullptr;
  int rc = ctab_open_memory(bytes, size, &t);
  if (rc != 0) {
    return Status::Corrupt(std::string("table does not open: ") + ctab_strerror(rc) + " " +
                           ctab_last_error_detail());
  }
  PublishedVersion out;
  out.cell = cell;
  out.version = version;
  out.size = size;
  out.content_hash = ctab_content_hash(t);
  std::string table_cell = ctab_cell_name(t) != nullptr ? ctab_cell_name(t) : "";
  ctab_close(t);
  if (!allow_mismatch && table_cell != cell) {
    return Status::Mismatch("table is for cell '" + table_cell + "', not '" + cell + "'");
  }
  CTAB_RETURN_IF_ERROR(PublishRaw(cell, version, out.content_hash, bytes, size, signature));
  return out;
}

int TablePublisher::matched_readers() const {
  dds_publication_matched_status_t pm;
  if (dds_get_publication_matched_status(writer_, &pm) != 0) return 0;
  return static_cast<int>(pm.current_count);
}

Status TablePublisher::WaitForAcks(std::chrono::nanoseconds timeout) {
  dds_return_t rc = dds_wait_for_acks(writer_, timeout.count());
  if (rc != 0) return Status::Cancelled(DdsError("dds_wait_for_acks", rc));
  return Status::Ok();
}

uint64_t DefaultVersionNumber() { return static_cast<uint64_t>(RealtimeNs() / 1000000); }

}  // namespace ctab::dds
