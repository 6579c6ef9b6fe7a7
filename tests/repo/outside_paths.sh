#!/usr/bin/env bash
# Fails if a tracked text file names a path outside the repository: a
# relative path that climbs above the repository root (../shared/...), or an
# absolute path into the workplace around it. The repository must carry
# every spec it points to.
#
#   outside_paths.sh ROOT           check the tracked files of ROOT (git)
#   outside_paths.sh ROOT FILE...   check the given files (relative to ROOT)
# Prints each offending line as FILE:LINE: TEXT; exit 1 if there is any.
set -euo pipefail
root=$(cd "$1" && pwd -P)
shift
if [[ $# -gt 0 ]]; then
  files=("$@")
else
  mapfile -t files < <(git -C "$root" ls-files)
fi
# Spelled in pieces so that this file does not name the paths it looks for.
ws=work
absolute="(^|[^A-Za-z0-9_.])/$ws/|shared/(spec|reference)/"
bad=0
for f in "${files[@]}"; do
  path="$root/$f"
  [[ -f "$path" ]] || continue
  grep -Iq . "$path" 2>/dev/null || continue  # binary or empty
  dir=$(dirname "$path")
  # Absolute paths into the workplace outside the repository.
  while IFS= read -r hit; do
    echo "$f:$hit"
    bad=1
  done < <(grep -nE "$absolute" "$path" || true)
  # Relative paths that climb, resolved against the file's folder.
  while IFS=: read -r line rel; do
    target=$(realpath -m "$dir/$rel")
    if [[ "$target" != "$root" && "$target" != "$root"/* ]]; then
      echo "$f:$line: $rel (resolves outside the repository)"
      bad=1
    fi
  done < <(grep -noE '(\.\./)+[A-Za-z0-9_][A-Za-z0-9_./-]*' "$path" || true)
done
exit $bad
