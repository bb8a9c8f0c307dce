#!/usr/bin/env bash
# The second command of the quick start: builds and runs the whole test suite.
# FABRICA_SANITIZE=1 builds with AddressSanitizer and UndefinedBehaviorSanitizer instead.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh
if [ "${FABRICA_SANITIZE:-0}" = 1 ]; then
  dir=build-asan
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFABRICA_SANITIZE=ON
else
  dir=build
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release
fi
cmake --build "$dir"
ctest --test-dir "$dir" --output-on-failure -j2
