// Serializes TableContent into the table file format of
// schemas/table_format.md (constants in common/format/table_format.h), version 2
// (two-valued) or 3 (three-valued: MODEL and per-pair colliding sets): 4D slices whose rows are all intervals are written row-coded, the others
// as bitmaps (the file's slice ids are renumbered for that; answers are the
// content's).
#ifndef CTAB_COMMON_FORMAT_TABLE_WRITER_H_
#define CTAB_COMMON_FORMAT_TABLE_WRITER_H_

#include <string>

#include "common/atomic_file.h"
#include "common/status.h"
#include "common/format/table_content.h"

namespace ctab {

// The file's bytes. Deterministic: the same content gives the same bytes.
// REQUIRES: content internally consistent (sorted codes, ids in range).
Result<std::string> SerializeTable(const TableContent& content);

// Writes to `path` with WriteFileAtomically (common/atomic_file.h, included
// here for the callers that write shard files or raw table bytes), so an
// interrupted write never leaves a partial table.
Status WriteTable(const TableContent& content, const std::string& path);

}  // namespace ctab

#endif  // CTAB_COMMON_FORMAT_TABLE_WRITER_H_
