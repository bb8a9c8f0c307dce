#!/usr/bin/env bash
# The smooth surfaces and points of all 116 AAL labels beside 3D Slicer's conversion of the same
# labels, in one run: bench_smooth (Fabrica, one process, 2 threads) and vtk_slicer_surfaces.py
# (VTK's discrete flying edges, windowed sinc and normals, one label at a time, as Slicer).
# Usage: bench/smooth.sh [REPEAT]   (after scripts/setup.sh or scripts/test.sh has built build/)
set -euo pipefail
cd "$(dirname "$0")/.."
repeat=${1:-5}
aal=/usr/share/mricron/templates/aal.nii.gz
cmake --build build --target bench_smooth >/dev/null
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(date -u +%Y-%m-%d)"
# Alternated, so that both see the same machine.
for round in 1 2; do
  read -r _ fab_s surf_s pts_s verts pts labels <<<"$(build/bench/bench_smooth "$aal" --repeat "$repeat")"
  read -r _ vtk_s vtk_points vtk_labels <<<"$(/usr/bin/python3 bench/vtk_slicer_surfaces.py "$aal" "$repeat")"
  echo "round $round: fabrica $fab_s s ($surf_s s surfaces, $pts_s s points; $verts vertices, $pts points, $labels labels)"
  echo "round $round: Slicer-like VTK $vtk_s s ($vtk_points vertices, $vtk_labels labels)"
  awk -v v="$vtk_s" -v f="$fab_s" 'BEGIN { printf "round '"$round"': fabrica / VTK = %.3f\n", f / v }'
done
