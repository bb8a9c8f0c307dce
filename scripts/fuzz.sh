#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz/ with clang, ASan and UBSan (build-fuzz/) and runs
# each for FUZZ_SECONDS (default 60) from its committed seed corpus, growing a working corpus in
# build-fuzz/corpus/NAME (FUZZ_SEED picks libFuzzer's seed). Prints what each tried and found;
# exits non-zero when any input crashed, hung or broke an invariant (the input is kept in
# build-fuzz/artifacts/NAME/: copy it into tests/fuzz/regressions/NAME/ once fixed).
# Usage: scripts/fuzz.sh [NAME...]
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=${FUZZ_SECONDS:-60}
# In CI the same seed every run (the same inputs tried from the committed corpus, so that CI
# passes or fails on the code alone); elsewhere libFuzzer's own (0: from the clock).
if [ "${CI:-}" = true ]; then seed=${FUZZ_SEED:-1}; else seed=${FUZZ_SEED:-0}; fi
dir=build-fuzz
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(scene ply label_table volume inr mgh dicom_seg mesh point_cloud export)

cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DFABRICA_FUZZ=ON -DFABRICA_BUILD_TESTS=OFF -DFABRICA_BUILD_BENCH=OFF >/dev/null
cmake --build "$dir" --target "${targets[@]/#/fuzz_}"

# ITK and OpenMesh keep process-wide registries alive until exit, and Mesa is not linked:
# leaks are reported by the ctest suite under ASan instead. Sanitizer reports go to files
# (build-fuzz/reports/NAME/), not stderr: Fabrica sends stderr to /dev/null while ITK reads a
# file (ITK's own chatter), and a crash inside ITK would otherwise leave no trace but the input.
# The same temporary folder everywhere: input paths end up in messages, and a path of another
# length takes other branches (the seeded run would differ between machines).
export TMPDIR=/tmp
failed=0
summary=()
for t in "${targets[@]}"; do
  corpus=$dir/corpus/$t
  artifacts=$dir/artifacts/$t/
  rm -rf "$artifacts"
  mkdir -p "$corpus" "$artifacts"
  seeds=(tests/fuzz/corpus/"$t")
  [ -d tests/fuzz/regressions/"$t" ] && seeds+=(tests/fuzz/regressions/"$t")
  [ "$t" = scene ] && seeds+=(scenes scenes/gallery)
  log=$dir/fuzz-$t.log
  reports=$dir/reports/$t
  rm -rf "$reports"
  mkdir -p "$reports"
  export ASAN_OPTIONS=detect_leaks=0:allocator_may_return_null=1:log_path=$reports/asan
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:log_path=$reports/ubsan
  echo "fuzz: $t for ${seconds} s"
  rc=0
  "$dir"/tests/fuzz/fuzz_"$t" "$corpus" "${seeds[@]}" -max_total_time="$seconds" -timeout=10 -seed="$seed" \
    -rss_limit_mb=4096 -malloc_limit_mb=4096 -max_len=65536 -print_final_stats=1 \
    -artifact_prefix="$artifacts" >"$log" 2>&1 || rc=$?
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  size=$(find "$corpus" -type f | wc -l)
  if [ "$rc" -ne 0 ]; then
    failed=1
    found=$(find "$artifacts" -type f | head -1)
    summary+=("$(printf '%-12s %10s inputs  %5s in corpus  FAILED: %s' "$t" "${runs:-?}" "$size" "$found")")
    grep -h -E "ERROR|SUMMARY|invariant|terminate|what\(\)|deadly|timeout|out-of-memory" \
      "$log" "$reports"/* 2>/dev/null | head -8 || true
  else
    summary+=("$(printf '%-12s %10s inputs  %5s in corpus  nothing found' "$t" "${runs:-?}" "$size")")
  fi
done
printf 'fuzz: %s\n' "${summary[@]}" | tee "$dir"/fuzz-summary.txt
exit $failed
