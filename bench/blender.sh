#!/usr/bin/env bash
# Blender export side by side with POV-Ray and glrender (issue 7): the torus points of
# bench_render as a one-object scene, 800 x 800, orthographic, halftone on. For each size:
# Fabrica's bundle (write time, MB), the add-on's import in headless Blender (its own time and
# Blender's wall time from start to exit), `fabrica export blender --render` (Cycles on the CPU,
# SAMPLES samples, default 32: wall time, start to PNG), `fabrica export pov --render` and
# `fabrica render` (glrender offscreen) at the same size; medians of RUNS runs (default 3).
# Usage: bench/blender.sh [POINTS...]   (default 100000 1000000)
set -euo pipefail
cd "$(dirname "$0")/.."
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(100000 1000000)
runs=${RUNS:-3}
samples=${SAMPLES:-32}
cmake --build build --target fabrica bench_render fabrica_blender_addon >/dev/null
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fab=$PWD/build/fabrica
script=$PWD/build/blender/fabrica_blender/render.py
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(date -u +%Y-%m-%d); $(blender --version 2>/dev/null | head -1); $(povray --version 2>&1 | grep -m1 '^POV-Ray')"
args=()
for n in "${sizes[@]}"; do args+=(--points "$n"); done
build/bench/bench_render "$dir" --frames 1 --tilt 0 "${args[@]}" >/dev/null
median() { sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
wall() { /usr/bin/time -f "%e" "$@" 2>&1 >/dev/null | tail -1; }
echo "| points | disks | bundle s | bundle MB | import s (add-on) | import wall s (Blender) | Cycles wall s | POV-Ray wall s | glrender wall s | Cycles / POV-Ray | Cycles / glrender |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for n in "${sizes[@]}"; do
  cat >"$dir/s$n.toml" <<TOML
[output]
width = 800
height = 800
[camera]
view = "anterior"
projection = "orthographic"
[[object]]
name = "torus"
source = "torus_$n.ply"
color = "#7f9fc8"
TOML
  : >"$dir/export.txt"; : >"$dir/import.txt"; : >"$dir/iwall.txt"
  : >"$dir/cycles.txt"; : >"$dir/pov.txt"; : >"$dir/gl.txt"
  for ((r = 0; r < runs; ++r)); do
    "$fab" export blender "$dir/s$n.toml" -o "$dir/b$n" | head -1 >>"$dir/export.txt"
    /usr/bin/time -f "wall %e" blender -b --factory-startup -noaudio --python "$script" -- \
      "$dir/b$n" - --import-only >"$dir/one.txt" 2>&1
    sed -nE 's/^fabrica: imported .*\(([0-9.]+) s\)$/\1/p' "$dir/one.txt" >>"$dir/import.txt"
    sed -nE 's/^wall ([0-9.]+)$/\1/p' "$dir/one.txt" >>"$dir/iwall.txt"
    wall "$fab" export blender "$dir/s$n.toml" -q -o "$dir/c$n" --render "$dir/c.png" \
      --samples "$samples" >>"$dir/cycles.txt"
    wall "$fab" export pov "$dir/s$n.toml" -q -o "$dir/p$n" --render "$dir/p.png" >>"$dir/pov.txt"
    wall "$fab" render "$dir/s$n.toml" -q -o "$dir/gl.png" >>"$dir/gl.txt"
  done
  disks=$(sed -E 's/.* ([0-9]+) disks .*/\1/' "$dir/export.txt" | head -1)
  mb=$(sed -E 's/.*, ([0-9.]+) MB, .*/\1/' "$dir/export.txt" | head -1)
  exp_s=$(sed -E 's/.*MB, ([0-9.]+) s\).*/\1/' "$dir/export.txt" | median)
  imp=$(median <"$dir/import.txt"); iwall=$(median <"$dir/iwall.txt")
  cy=$(median <"$dir/cycles.txt"); pv=$(median <"$dir/pov.txt"); gl=$(median <"$dir/gl.txt")
  awk -v n="$n" -v d="$disks" -v e="$exp_s" -v mb="$mb" -v i="$imp" -v iw="$iwall" -v c="$cy" \
    -v p="$pv" -v g="$gl" 'BEGIN {
      printf "| %d | %d | %.2f | %.0f | %.2f | %.2f | %.1f | %.1f | %.2f | %.2f | %.1f |\n",
        n, d, e, mb, i, iw, c, p, g, c / p, c / g }'
done
