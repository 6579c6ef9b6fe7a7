// Writing a file so that readers and crashes see either the old contents or
// the new, never a partial file: a temporary file in the same directory
// (rename is atomic only within one file system), write, fsync, rename over
// the target, fsync the directory so the rename itself is durable.
//
// Not part of libctab, which writes no files; linked by the writers (table
// writer, builder, tools) as ctab_atomic_file.
#ifndef CTAB_COMMON_ATOMIC_FILE_H_
#define CTAB_COMMON_ATOMIC_FILE_H_

#include <functional>
#include <string>
#include <string_view>

#include "common/status.h"

namespace ctab {

// kDurable: fsync the file before the rename and the directory after it.
// kNoSync: only temporary file and rename, for scratch files read back at
// once whose directory does not outlive a crash (worker outputs): readers
// still never see a partial file.
enum class FileSync { kDurable, kNoSync };

// Replaces (or creates) `path` with `bytes`, mode 0644 less the umask. The
// temporary file is `path` + ".tmp.<pid>.<n>", unique per call, so
// concurrent writers in one process or several never share one. On any
// failure the temporary file is removed, `path` is left as it was (unless
// only the final directory fsync failed: then the new file is in place but
// may not survive a power cut), and the Status (kIoError) names the path and
// the step that failed with the system's reason.
Status WriteFileAtomically(const std::string& path, std::string_view bytes,
                           FileSync sync = FileSync::kDurable);

// The same with two hooks, for writers with their own rules (the DDS table
// cache): `temp_name` gives the temporary file's path (called again if that
// file exists), so a writer can name its temporary files for its own
// clean-up; `verify`, if set, runs on the written (and synced) temporary
// file before the rename, and its failure is returned as is, with the
// temporary file removed and `path` left as it was.
struct AtomicWriteHooks {
  std::function<std::string()> temp_name;
  std::function<Status(const std::string& temp_path)> verify;
};
Status WriteFileAtomically(const std::string& path, std::string_view bytes, FileSync sync,
                           const AtomicWriteHooks& hooks);

}  // namespace ctab

#endif  // CTAB_COMMON_ATOMIC_FILE_H_
