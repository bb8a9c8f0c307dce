#!/usr/bin/env bash
# Polygon-style frame time side by side (issue 4): Fabrica (bench_polygons) and VTK
# (vtk_polygons.py, under xvfb-run) drawing the isosurfaces of all 116 AAL labels, the same
# triangles from the same camera, at 1920 x 1080.
# Usage: bench/polygons.sh [FRAMES]   (default 5)
set -euo pipefail
cd "$(dirname "$0")/.."
frames=${1:-5}
aal=/usr/share/mricron/templates/aal.nii.gz
cmake --build build --target bench_polygons >/dev/null
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(date -u +%Y-%m-%d)"
line=$(build/bench/bench_polygons "$aal" "$dir/aal.ply" --frames "$frames")
echo "$line"
read -r -a eye <<<"$(sed -E 's/.*\| eye ([^|]*) \|.*/\1/' <<<"$line")"
read -r -a target <<<"$(sed -E 's/.*\| target ([^|]*) \|.*/\1/' <<<"$line")"
read -r -a up <<<"$(sed -E 's/.*\| up ([^|]*) \|.*/\1/' <<<"$line")"
fov=$(sed -E 's/.*\| fov ([0-9.]+).*/\1/' <<<"$line")
line2=$(build/bench/bench_polygons "$aal" "$dir/aal2.ply" --frames "$frames" --no-halftone)
echo "$line2"
for extra in "" --silhouettes; do
  xvfb-run -a -s "-screen 0 1920x1080x24" /usr/bin/python3 bench/vtk_polygons.py "$dir/aal.ply" \
    --eye "${eye[@]}" --target "${target[@]}" --up "${up[@]}" --fov "$fov" --frames "$frames" $extra 2>/dev/null
done
