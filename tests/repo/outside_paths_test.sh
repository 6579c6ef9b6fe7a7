#!/usr/bin/env bash
# The repository names no path outside itself (outside_paths.sh), and the
# checker itself catches such paths: fixtures with a climbing relative path
# and an absolute workplace path must fail, a relative path that stays
# inside must pass.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$1
fail() { echo "FAIL: $*" >&2; exit 1; }

"$here/outside_paths.sh" "$root" || fail "tracked files name paths outside the repository (above)"

fixture=$(mktemp -d)
trap 'rm -rf "$fixture"' EXIT
mkdir -p "$fixture/docs" "$fixture/common"
echo '// see ../common/grid.h and docs/cell-model.md' > "$fixture/docs/inside.md"
# The fixtures' paths are spelled in pieces so that this file names none.
up=..
ws=work
sh=shared
echo "the model is $up/$sh/spec/cell-model.md" > "$fixture/docs/climb.md"
echo "// /$ws/$sh/reference/paper.txt" > "$fixture/common/absolute.h"
"$here/outside_paths.sh" "$fixture" docs/inside.md > /dev/null || fail "an inside path was flagged"
if "$here/outside_paths.sh" "$fixture" docs/climb.md > /dev/null; then fail "a climbing relative path not caught"; fi
if "$here/outside_paths.sh" "$fixture" common/absolute.h > /dev/null; then fail "an absolute workplace path not caught"; fi
echo "outside_paths: repository clean, checker catches both kinds"
