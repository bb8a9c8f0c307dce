#!/usr/bin/env bash
# Frame time side by side: Fabrica's offscreen renderer (bench_render) and VTK's
# vtkPointGaussianMapper (vtk_splats.py, under xvfb-run: Debian's VTK needs an X server) drawing
# the same torus points at the same splat radius, 1920 x 1080, orthographic along +y.
# Usage: bench/render.sh [FRAMES] [POINTS...]   (default 5 frames; 100000 1000000 4000000)
set -euo pipefail
cd "$(dirname "$0")/.."
frames=${1:-5}
shift || true
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(100000 1000000 4000000)
cmake --build build --target bench_render >/dev/null
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(date -u +%Y-%m-%d)"
args=()
for n in "${sizes[@]}"; do args+=(--points "$n"); done
build/bench/bench_render "$dir" --frames "$frames" --tilt 0 "${args[@]}" | tee "$dir/fabrica.txt"
echo "| points | classes ms | Fabrica frame ms | unmade frame ms | culled frame ms | VTK frame ms | VTK / Fabrica | VTK / unmade | VTK / culled | Fabrica peak MB | VTK peak MB |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for n in "${sizes[@]}"; do
  line=$(grep "^points $n " "$dir/fabrica.txt")
  fab_ms=$(sed -E 's/.*\| frame ([0-9.]+) ms \(.*/\1/' <<<"$line")
  cls_ms=$(sed -E 's/.*\| classes ([0-9.]+) ms.*/\1/' <<<"$line")
  unm_ms=$(sed -E 's/.*, unmade ([0-9.]+) ms.*/\1/' <<<"$line")
  cul_ms=$(sed -E 's/.*culled: disks [0-9]+, frame ([0-9.]+) ms.*/\1/' <<<"$line")
  fab_mb=$(sed -E 's/.*peak RSS ([0-9.]+) MB.*/\1/' <<<"$line")
  radius=$(sed -E 's/.*splat radius ([0-9.]+) mm.*/\1/' <<<"$line")
  vtk=$(xvfb-run -a -s "-screen 0 1920x1080x24" /usr/bin/python3 bench/vtk_splats.py \
    "$dir/torus_$n.ply" --radius "$radius" --width 1920 --height 1080 --frames "$frames" \
    --height-mm 336 2>/dev/null)
  vtk_ms=$(/usr/bin/python3 -c 'import json,sys; print(json.loads(sys.argv[1])["median_ms"])' "$vtk")
  vtk_mb=$(/usr/bin/python3 -c 'import json,sys; print(json.loads(sys.argv[1])["peak_rss_mb"])' "$vtk")
  ratio=$(awk -v v="$vtk_ms" -v f="$fab_ms" 'BEGIN { printf "%.2f", v / f }')
  uratio=$(awk -v v="$vtk_ms" -v f="$unm_ms" 'BEGIN { printf "%.2f", v / f }')
  cratio=$(awk -v v="$vtk_ms" -v f="$cul_ms" 'BEGIN { printf "%.2f", v / f }')
  echo "| $n | $cls_ms | $fab_ms | $unm_ms | $cul_ms | $vtk_ms | $ratio | $uratio | $cratio | $fab_mb | $vtk_mb |"
done
