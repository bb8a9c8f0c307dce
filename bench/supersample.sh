#!/usr/bin/env bash
# The cost of glrender's print supersampling: `fabrica render scenes/brain.toml` at its own size
# (2400 x 1800) and at A4 landscape, 300 dpi (3508 x 2480), with --supersample 1 (4x
# multisampling alone), 2 (the default, 16 samples a pixel) and 3; wall time (reading the
# volume, extracting and classifying included) and peak memory, medians of RUNS runs (default 5).
# Usage: bench/supersample.sh
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${RUNS:-5}
cmake --build build --target fabrica >/dev/null
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(date -u +%Y-%m-%d)"
median() { sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
echo "| size | supersample | samples a pixel | wall s | peak MB | wall / supersample 1 |"
echo "|---|---|---|---|---|---|"
for size in "2400 1800" "3508 2480"; do
  set -- $size
  base=""
  for k in 1 2 3; do
    : >"$dir/t.txt"
    for ((r = 0; r < runs; ++r)); do
      /usr/bin/time -f "%e %M" -o "$dir/one.txt" build/fabrica render scenes/brain.toml -q \
        --width "$1" --height "$2" --supersample "$k" -o "$dir/b.png"
      cat "$dir/one.txt" >>"$dir/t.txt"
    done
    wall=$(cut -d' ' -f1 "$dir/t.txt" | median)
    peak=$(cut -d' ' -f2 "$dir/t.txt" | median)
    [ -n "$base" ] || base=$wall
    echo "| $1 x $2 | $k | $((4 * k * k)) | $wall | $((peak / 1024)) | $(awk -v a="$wall" -v b="$base" 'BEGIN { printf "%.2f", a / b }') |"
  done
done
