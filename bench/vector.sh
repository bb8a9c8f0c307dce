#!/usr/bin/env bash
# SVG and PDF export of scenes/brain.toml on an A4 page (issue 8), with the silhouettes as disks
# and merged into lines (--merge-silhouettes): file size (and the SVG's silhouette layers alone,
# with their clip paths)
# and export time
# (the file only, as the command reports it, and the whole command's wall time including
# extraction and classification), beside `fabrica render` of the same view to PNG; medians of
# RUNS runs (default 5).
# Usage: bench/vector.sh [PAPER] [DPI]   (default A4-landscape 300)
set -euo pipefail
cd "$(dirname "$0")/.."
paper=${1:-A4-landscape}
dpi=${2:-300}
runs=${RUNS:-5}
cmake --build build --target fabrica >/dev/null
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fab=$PWD/build/fabrica
# The default scene with the paper in place of its pixel size.
sed -e '/^width = /d' -e '/^height = /d' -e "s/^\[output\]/[output]\npaper = \"$paper\"\ndpi = $dpi/" \
  -e '/^dpi = 300$/d' scenes/brain.toml >"$dir/a4.toml"
grep -q "paper" "$dir/a4.toml"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(date -u +%Y-%m-%d); cairo $(pkg-config --modversion cairo); scenes/brain.toml on $paper at $dpi dpi"
median() { sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
echo "| output | disks | hidden left out | MB | silhouette layers kB | export s (file) | command wall s | glrender wall s (PNG) |"
echo "|---|---|---|---|---|---|---|---|"
: >"$dir/gl.txt"
for ((r = 0; r < runs; ++r)); do
  /usr/bin/time -f "%e" "$fab" render "$dir/a4.toml" -q -o "$dir/a4.png" 2>>"$dir/gl.txt"
done
gl=$(median <"$dir/gl.txt")
for variant in svg pdf svg-merged pdf-merged; do
  fmt=${variant%-merged}
  extra=()
  [ "$variant" = "$fmt" ] || extra=(--merge-silhouettes)
  : >"$dir/exp.txt"; : >"$dir/wall.txt"
  for ((r = 0; r < runs; ++r)); do
    /usr/bin/time -f "%e" -o "$dir/t.txt" "$fab" export "$fmt" "$dir/a4.toml" -o "$dir/a4.$fmt" \
      "${extra[@]}" | head -1 >>"$dir/exp.txt"
    cat "$dir/t.txt" >>"$dir/wall.txt"
  done
  line=$(head -1 "$dir/exp.txt")
  ellipses=$(echo "$line" | sed -E 's/.* ([0-9]+) disks[ ,].*/\1/')
  culled=$(echo "$line" | sed -E 's/.*\(([0-9]+) hidden left out.*/\1/')
  mb=$(echo "$line" | sed -E 's/.*mm, ([0-9.]+) MB, .*/\1/')
  exp_s=$(sed -E 's/.*MB, ([0-9.]+) s\).*/\1/' "$dir/exp.txt" | median)
  wall=$(median <"$dir/wall.txt")
  sil="-"
  if [ "$fmt" = svg ]; then
    # The layers and the clip paths they are clipped by.
    sil=$(awk 'NR == FNR {
                 if (match($0, /<g [^>]*-silhouette"[^>]*clip-path="url\(#[^)]*\)/)) {
                   s = substr($0, RSTART, RLENGTH); sub(/.*url\(#/, "", s); sub(/\)$/, "", s)
                   clip[s] = 1
                 }
                 next
               }
               /<g [^>]*-silhouette"/ { on = 1 }
               /<clipPath id="/ { id = $0; sub(/.*<clipPath id="/, "", id); sub(/".*/, "", id)
                                  if (id in clip) c = 1 }
               on || c { n += length($0) + 1 }
               on && /<\/g>/ { on = 0 }
               c && /<\/clipPath>/ { c = 0 }
               END { printf "%.0f", n / 1000 }' "$dir/a4.svg" "$dir/a4.svg")
  fi
  echo "| $variant | $ellipses | $culled | $mb | $sil | $exp_s | $wall | $gl |"
done
