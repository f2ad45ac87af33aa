#!/usr/bin/env bash
# Set up (scripts/setup.sh test), build warning-free, run every test through ctest (the browser
# tests of the dashboard included, on the machine's node and on Debian 12's Node.js 18), run the
# unit tests again under ASan and UBSan (preset asan), then check the C++ format, that every
# dashboard module parses, and run clang-tidy over the sources.
# Each step prints how long it took.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh test
start=$SECONDS
echo "test: ctest ..."
(cd build && ctest --output-on-failure -j "$(nproc)")
echo "test: ctest: $((SECONDS - start)) s"
# The unit tests again, built with AddressSanitizer and UndefinedBehaviorSanitizer in build-asan/
# (CMakePresets.json, preset asan): only those tests and what they link are built.
start=$SECONDS
echo "asan: the unit tests under ASan and UBSan ..."
cmake --preset asan > build/asan-configure.log 2>&1 || { cat build/asan-configure.log; exit 1; }
cmake --build --preset asan -j "$(nproc)" > build/asan-build.log 2>&1 || {
  grep -E -A5 "error|Error" build/asan-build.log | head -60
  echo "asan: the build failed (build/asan-build.log)"
  exit 1
}
ctest --preset asan -j "$(nproc)"
echo "asan: $((SECONDS - start)) s"
start=$SECONDS
echo "clang-format: every C++ source follows .clang-format"
git ls-files '*.cpp' '*.hpp' | xargs clang-format --dry-run --Werror
echo "clang-format: clean ($((SECONDS - start)) s)"
echo "dashboard: every JavaScript module parses (node --check)"
git ls-files 'server/dashboard/src/*.js' 'tests/dashboard/*.mjs' | xargs -r -n1 node --check
echo "dashboard: clean"
start=$SECONDS
echo "clang-tidy: core, proto, client, server, drivers"
# The static analyzer runs in its shallow mode (small callees inlined, 75,000 nodes a function):
# the deep mode's inlining into Beast's and Asio's templates was two thirds of this step, 42 of
# http_server.cpp's 59 CPU-seconds, against 1.7 s shallow.
analyzer_mode=(-extra-arg=-Xclang -extra-arg=-analyzer-config -extra-arg=-Xclang
               -extra-arg=mode=shallow)
run-clang-tidy -p build -quiet -j "$(nproc)" "${analyzer_mode[@]}" 'core/src/.*\.cpp$' 'proto/src/.*\.cpp$' \
  'client/src/.*\.cpp$' 'server/src/.*\.cpp$' 'drivers/.*/.*\.cpp$' > build/clang-tidy.log 2>&1 || {
  grep -E "error:|warning:" build/clang-tidy.log | sort -u | head -50
  echo "clang-tidy found problems (build/clang-tidy.log)"
  exit 1
}
echo "clang-tidy: clean ($((SECONDS - start)) s)"
