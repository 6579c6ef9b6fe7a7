#!/bin/sh
# Installs the build tree into a temporary prefix, then builds
# examples/controller (C and C++) against that prefix with CMake
# (find_package(ctab)) and with pkg-config, each linked against libctab.so and
# against libctab.a, and runs every binary on two tables:
#   - the golden 3-robot table, answers from its .answers file;
#   - configs/two_delta.yaml built by the installed ctab-build, answers from
#     the installed `ctab query`.
# Usage: package_test.sh SOURCE_DIR BUILD_DIR CC CXX
set -eu
src=$1 bin=$2 cc=$3 cxx=$4
work=$(mktemp -d "${TMPDIR:-/tmp}/ctab-package.XXXXXX")
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
fail() { echo "FAIL: $*" >&2; exit 1; }

cmake --install "$bin" --prefix "$prefix" > "$work/install.log" || {
  cat "$work/install.log"; fail "cmake --install"; }

# The layout: libraries, SONAME, headers, CMake package, pkg-config, tools.
libdir=$(cd "$prefix" && ls -d lib* | head -n 1)
for f in "$libdir/libctab.a" "$libdir/libctab.so" "$libdir/libctab.so.0" \
         include/ctab/ctab.h include/ctab/ctab.hpp \
         "$libdir/cmake/ctab/ctabConfig.cmake" "$libdir/cmake/ctab/ctabConfigVersion.cmake" \
         "$libdir/cmake/ctab/ctabTargets.cmake" "$libdir/pkgconfig/ctab.pc" \
         bin/ctab bin/ctab-build; do
  [ -e "$prefix/$f" ] || fail "not installed: $f"
done
soname=$(readelf -d "$prefix/$libdir/libctab.so" | sed -n 's/.*(SONAME).*\[\(.*\)\]/\1/p')
[ "$soname" = libctab.so.0 ] || fail "SONAME is '$soname', not libctab.so.0"
# Only the public headers: the tree's internal headers stay out.
headers=$(cd "$prefix/include" && find . -type f | sort | tr '\n' ' ')
want_headers="./ctab/ctab.h ./ctab/ctab.hpp "
# With DDS, the client library (ctab::dds) and its C header.
dds=no
if [ -e "$prefix/$libdir/libctab_dds.a" ]; then
  dds=yes
  want_headers="./ctab/ctab.h ./ctab/ctab.hpp ./ctab/ctab_dds_client.h "
  [ -e "$prefix/$libdir/cmake/ctab/ctabDdsTargets.cmake" ] || fail "not installed: ctabDdsTargets.cmake"
fi
[ "$headers" = "$want_headers" ] || fail "installed headers: $headers"

export PKG_CONFIG_PATH="$prefix/$libdir/pkgconfig"
[ "$(pkg-config --variable=prefix ctab)" = "$prefix" ] ||
  fail "ctab.pc prefix is $(pkg-config --variable=prefix ctab), not the install prefix"
pkg-config --static --libs ctab | grep -q -- -lstdc++ || fail "pkg-config --static lacks -lstdc++"

# Tables and expected answers (the controllers print free / collision MASK / outside).
golden=$src/tests/runtime/golden/v2_multi.ctab
head -n 60 "$src/tests/runtime/golden/v2_multi.answers" > "$work/golden.answers"
awk '{ NF -= 2; print }' "$work/golden.answers" > "$work/golden.q"
awk '{ print ($(NF-1) == 0 ? "free" : "collision " $NF) }' "$work/golden.answers" > "$work/golden.expected"

"$prefix/bin/ctab-build" build "$src/configs/two_delta.yaml" -o "$work/two_delta.ctab" --quiet ||
  fail "installed ctab-build build"
cat > "$work/two_delta.q" <<'Q'
0 0 -0.7  0 0 -0.7
0.35 0 -0.7  -0.35 0 -0.7
0.5 0 -0.7  0 0 -0.7
0.1 0.1 -0.6  -0.1 -0.1 -0.8
Q
"$prefix/bin/ctab" query "$work/two_delta.ctab" --input "$work/two_delta.q" > "$work/two_delta.ctab_query" ||
  fail "installed ctab query"
sed -e 's/^collision .*/collision 1/' -e 's/^outside .*/outside/' "$work/two_delta.ctab_query" > "$work/two_delta.expected"
grep -q '^collision 1$' "$work/two_delta.expected" && grep -q '^free$' "$work/two_delta.expected" ||
  fail "two_delta queries should give both answers: $(cat "$work/two_delta.ctab_query")"

# check DIR MODE: both controllers in DIR answer right and link libctab as MODE says.
check() {
  for exe in "$1/controller-c" "$1/controller-cpp"; do
    if readelf -d "$exe" | grep -q 'NEEDED.*libctab\.so'; then linked=shared; else linked=static; fi
    [ "$linked" = "$2" ] || fail "$exe: linked $linked, want $2"
    LD_LIBRARY_PATH="$prefix/$libdir" "$exe" "$golden" "$work/golden.q" > "$work/out" 2> "$work/err" ||
      fail "$exe on golden: $(cat "$work/err")"
    cmp -s "$work/out" "$work/golden.expected" || fail "$exe on golden: wrong answers"
    LD_LIBRARY_PATH="$prefix/$libdir" "$exe" "$work/two_delta.ctab" < "$work/two_delta.q" > "$work/out" 2> "$work/err" ||
      fail "$exe on two_delta: $(cat "$work/err")"
    cmp -s "$work/out" "$work/two_delta.expected" || fail "$exe on two_delta: $(cat "$work/out")"
  done
  echo "ok: $1 ($2)"
}

for mode in shared static; do
  static=OFF; [ $mode = static ] && static=ON
  b=$work/cmake-$mode
  cmake -S "$src/examples/controller" -B "$b" -DCMAKE_PREFIX_PATH="$prefix" -DCTAB_STATIC=$static \
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_C_COMPILER="$cc" -DCMAKE_CXX_COMPILER="$cxx" > "$b.log" 2>&1 &&
    cmake --build "$b" >> "$b.log" 2>&1 || { cat "$b.log"; fail "CMake build ($mode)"; }
  check "$b" $mode

  p=$work/pkgconfig-$mode
  mkdir -p "$p" && cp "$src/examples/controller/main.c" "$src/examples/controller/main.cpp" \
    "$src/examples/controller/Makefile" "$p/"
  s=0; [ $mode = static ] && s=1
  make -C "$p" CC="$cc" CXX="$cxx" STATIC=$s > "$p.log" 2>&1 || { cat "$p.log"; fail "pkg-config build ($mode)"; }
  check "$p" $mode
done
# ctab::dds: examples/controller's controller-dds (C, linked with CMake
# against the installed libctab_dds.a) asks the installed `ctab serve` on
# loopback the golden queries.
if [ $dds = yes ]; then
  exe=$work/cmake-shared/controller-dds
  [ -x "$exe" ] || fail "controller-dds not built although ctab::dds is installed"
  export CTAB_DDS_TAG="ctab-package-$$"
  domain=127
  "$prefix/bin/ctab" serve --cell synthetic --table "$golden" --domain $domain \
    --config "$src/configs/dds-loopback.xml" > "$work/serve.log" 2>&1 &
  server=$!
  "$exe" synthetic 3 $domain "$src/configs/dds-client-cyclone.xml" "$work/golden.q" > "$work/out" 2> "$work/err" ||
    { kill $server; fail "controller-dds: $(cat "$work/err") $(cat "$work/serve.log")"; }
  kill $server; wait $server || true
  cmp -s "$work/out" "$work/golden.expected" || fail "controller-dds on golden: wrong answers"
  echo "ok: $exe (ctab::dds against ctab serve)"
fi

# A C-only project (no C++ compiler enabled) links ctab::ctab_static too.
c=$work/cmake-c-only
mkdir -p "$c/src" && cp "$src/examples/controller/main.c" "$c/src/"
cat > "$c/src/CMakeLists.txt" <<'C'
cmake_minimum_required(VERSION 3.18)
project(c_only LANGUAGES C)
find_package(ctab REQUIRED)
add_executable(controller-c main.c)
target_link_libraries(controller-c PRIVATE ctab::ctab_static)
C
cmake -S "$c/src" -B "$c" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_C_COMPILER="$cc" > "$c.log" 2>&1 &&
  cmake --build "$c" >> "$c.log" 2>&1 || { cat "$c.log"; fail "C-only CMake build (static)"; }
"$c/controller-c" "$golden" "$work/golden.q" 2> /dev/null | cmp -s - "$work/golden.expected" ||
  fail "C-only static controller: wrong answers"
echo "ok: $c (static, C only)"
echo "package test passed"
