#!/usr/bin/env bash
# The install rules serve an engine: install into a temporary prefix, then build the docs'
# C example against it with pkg-config and with find_package(splitsum), and run both.
set -euo pipefail
: "${SS_BUILD_DIR:?}" "${SS_SOURCE_DIR:?}" "${SS_TEST_TMP:?}"
if [ -n "${SS_SANITIZED:-}" ]; then echo "test_install: skipped under the sanitizers"; exit 77; fi
work="$SS_TEST_TMP/install"
rm -rf "$work" && mkdir -p "$work"
cmake --install "$SS_BUILD_DIR" --prefix "$work/prefix" >/dev/null
cc=${CC:-cc}
PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" pkg-config --exists splitsum
# shellcheck disable=SC2046
$cc -std=c11 -Wall -Wextra -Werror "$SS_SOURCE_DIR/docs/example.c" \
  $(PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" pkg-config --cflags --libs --static splitsum) -o "$work/ex_pc"
"$work/ex_pc" "" "$work" | tail -1
mkdir -p "$work/consumer"
cat >"$work/consumer/CMakeLists.txt" <<CM
cmake_minimum_required(VERSION 3.20)
project(consumer C)
find_package(splitsum REQUIRED)
add_executable(ex "$SS_SOURCE_DIR/docs/example.c")
target_link_libraries(ex PRIVATE splitsum::splitsum)
CM
cmake -S "$work/consumer" -B "$work/consumer/build" -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/consumer/build" >/dev/null
"$work/consumer/build/ex" "" "$work" | tail -1
echo "test_install: pkg-config and find_package consumers built and ran"
