#!/bin/sh
# Builds the Debian packages of the build tree with CPack (runtime, dev and
# tools components) into a temporary directory and checks what each holds
# (dpkg-deb -c), that libctab-dev depends on the runtime package (and
# libctab-dds-dev, with DDS, on libctab-dev and Cyclone) and that the
# packaged ctab.pc names /usr.
# Usage: deb_test.sh BUILD_DIR
set -eu
bin=$1
work=$(mktemp -d "${TMPDIR:-/tmp}/ctab-deb.XXXXXX")
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

cpack --config "$bin/CPackConfig.cmake" -G DEB -B "$work" > "$work/cpack.log" 2>&1 || {
  cat "$work/cpack.log"; fail "cpack"; }

# files NAME: the package's regular files and links, one path a line, sorted.
files() {
  deb=$(ls "$work"/"$1"_*.deb 2> /dev/null | head -n 1)
  [ -n "$deb" ] || fail "no package $1 in: $(ls "$work")"
  dpkg-deb -c "$deb" | awk '$1 !~ /^d/ { print $6 }' | sort
}
# expect NAME PATH...: the package holds exactly these files.
expect() {
  name=$1; shift
  printf '%s\n' "$@" | sort > "$work/want"
  files "$name" > "$work/got"
  diff "$work/want" "$work/got" > "$work/diff" || { cat "$work/diff"; fail "files of $name"; }
  echo "ok: $name"
}

expect libctab0 ./usr/lib/libctab.so.0 ./usr/lib/libctab.so.0.1.0
expect libctab-dev ./usr/include/ctab/ctab.h ./usr/include/ctab/ctab.hpp \
  ./usr/lib/libctab.a ./usr/lib/libctab.so ./usr/lib/pkgconfig/ctab.pc \
  ./usr/lib/cmake/ctab/ctabConfig.cmake ./usr/lib/cmake/ctab/ctabConfigVersion.cmake \
  ./usr/lib/cmake/ctab/ctabTargets.cmake ./usr/lib/cmake/ctab/ctabTargets-release.cmake
# With DDS: the client library in its own package.
if [ -e "$bin/runtime/dds/client/libctab_dds.a" ]; then
  expect libctab-dds-dev ./usr/include/ctab/ctab_dds_client.h ./usr/lib/libctab_dds.a \
    ./usr/lib/cmake/ctab/ctabDdsTargets.cmake ./usr/lib/cmake/ctab/ctabDdsTargets-release.cmake
  dds=$(ls "$work"/libctab-dds-dev_*.deb)
  dpkg-deb -f "$dds" Depends | grep -q 'cyclonedds-dev' || fail "libctab-dds-dev does not depend on cyclonedds-dev"
  dpkg-deb -f "$dds" Depends | grep -q 'libctab-dev' || fail "libctab-dds-dev does not depend on libctab-dev"
fi
tools="./usr/bin/ctab ./usr/bin/ctab-build"
[ -x "$bin/runtime/sim/ctab-sim" ] && tools="$tools ./usr/bin/ctab-sim"
[ -x "$bin/runtime/dds/ctab-serve" ] && tools="$tools ./usr/bin/ctab-serve"
# shellcheck disable=SC2086
expect ctab-tools $tools

dev=$(ls "$work"/libctab-dev_*.deb)
dpkg-deb -f "$dev" Depends | grep -q 'libctab0' || fail "libctab-dev does not depend on libctab0"
dpkg-deb --fsys-tarfile "$dev" | tar -xO ./usr/lib/pkgconfig/ctab.pc | grep -qx 'prefix=/usr' ||
  fail "packaged ctab.pc does not name /usr"
echo "deb test passed"
