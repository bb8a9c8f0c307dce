#!/usr/bin/env bash
# POV-Ray export side by side with glrender (issue 6): the torus points of bench_render as a
# scene, 800 x 800, orthographic, halftone on. For each size: Fabrica's export (write time,
# bytes per disc), POV-Ray (parse, bounding and trace time as it reports them, wall time, peak
# memory) and `fabrica render` offscreen at the same size (wall time, peak memory); medians of
# RUNS runs (default 3).
# Usage: bench/pov.sh [POINTS...]   (default 100000 1000000)
set -euo pipefail
cd "$(dirname "$0")/.."
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(100000 1000000)
runs=${RUNS:-3}
cmake --build build --target fabrica bench_render >/dev/null
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fab=$PWD/build/fabrica
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(date -u +%Y-%m-%d); $(povray --version 2>&1 | grep -m1 '^POV-Ray')"
args=()
for n in "${sizes[@]}"; do args+=(--points "$n"); done
build/bench/bench_render "$dir" --frames 1 --tilt 0 "${args[@]}" >/dev/null
median() { sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
echo "| points | discs | export s | bytes/disc | POV-Ray parse s | bounding s | trace s | POV-Ray wall s | POV-Ray peak MB | bytes/disc in POV-Ray | glrender wall s | glrender peak MB | POV-Ray / glrender wall |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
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
  : >"$dir/export.txt"; : >"$dir/pov.txt"; : >"$dir/gl.txt"
  for ((r = 0; r < runs; ++r)); do
    "$fab" export pov "$dir/s$n.toml" -o "$dir/p$n" | head -1 >>"$dir/export.txt"
    (cd "$dir/p$n" && /usr/bin/time -f "wall %e peak %M" povray scene.ini +Oo.png 2>&1 | tr '\r' '\n' |
      grep -E "Parse Time|Bounding Time|Trace Time|^wall" | tr '\n' ' ' && echo) >>"$dir/pov.txt"
    /usr/bin/time -f "wall %e peak %M" "$fab" render "$dir/s$n.toml" -q -o "$dir/gl.png" 2>>"$dir/gl.txt"
  done
  discs=$(sed -E 's/.* ([0-9]+) discs .*/\1/' "$dir/export.txt" | head -1)
  mb=$(sed -E 's/.*, ([0-9.]+) MB, .*/\1/' "$dir/export.txt" | head -1)
  exp_s=$(sed -E 's/.*MB, ([0-9.]+) s\).*/\1/' "$dir/export.txt" | median)
  parse=$(sed -E 's/.*Parse Time:[^(]*\(([0-9.]+) seconds.*/\1/' "$dir/pov.txt" | median)
  bound=$(sed -E 's/.*Bounding Time:[^(]*\(([0-9.]+) seconds.*/\1/' "$dir/pov.txt" | median)
  trace=$(sed -E 's/.*Trace Time:[^(]*\(([0-9.]+) seconds.*/\1/' "$dir/pov.txt" | median)
  pwall=$(sed -E 's/.*wall ([0-9.]+) peak.*/\1/' "$dir/pov.txt" | median)
  ppeak=$(sed -E 's/.*peak ([0-9]+).*/\1/' "$dir/pov.txt" | median)
  gwall=$(sed -E 's/.*wall ([0-9.]+) peak.*/\1/' "$dir/gl.txt" | median)
  gpeak=$(sed -E 's/.*peak ([0-9]+).*/\1/' "$dir/gl.txt" | median)
  awk -v n="$n" -v d="$discs" -v mb="$mb" -v e="$exp_s" -v p="$parse" -v b="$bound" -v t="$trace" \
    -v pw="$pwall" -v pp="$ppeak" -v gw="$gwall" -v gp="$gpeak" 'BEGIN {
      printf "| %d | %d | %.2f | %.0f | %.2f | %.2f | %.2f | %.2f | %.0f | %.0f | %.2f | %.0f | %.1f |\n",
        n, d, e, mb * 1e6 / d, p, b, t, pw, pp / 1024, pp * 1024 / d, gw, gp / 1024, pw / gw }'
done
