#!/usr/bin/env bash
# The second command of the quick start: builds and runs the whole test suite (Release, build/).
# FABRICA_SANITIZE=1 builds with AddressSanitizer and UndefinedBehaviorSanitizer instead
# (build-asan/). In CI (CI=true), or with FABRICA_ALL_CHECKS=1, it runs all three checks: the
# Release suite, the suite again under ASan and UBSan, and each libFuzzer target for
# FUZZ_SECONDS (default 60) from its seed corpus (scripts/fuzz.sh).
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh

suite() {  # suite DIR CMAKE-ARGS...
  local dir=$1
  shift
  cmake -S . -B "$dir" -G Ninja "$@"
  cmake --build "$dir"
  ctest --test-dir "$dir" --output-on-failure -j2
}

if [ "${CI:-}" = true ] || [ "${FABRICA_ALL_CHECKS:-0}" = 1 ]; then
  echo "== test: Release"
  suite build -DCMAKE_BUILD_TYPE=Release
  echo "== test: AddressSanitizer and UndefinedBehaviorSanitizer"
  suite build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFABRICA_SANITIZE=ON
  echo "== test: fuzzing"
  scripts/fuzz.sh
elif [ "${FABRICA_SANITIZE:-0}" = 1 ]; then
  suite build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFABRICA_SANITIZE=ON
else
  suite build -DCMAKE_BUILD_TYPE=Release
fi
