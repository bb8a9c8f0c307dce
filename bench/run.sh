#!/usr/bin/env bash
# Runs the extraction benchmarks side by side in one go:
#   fabrica extract, the 2005 paper's ITK chain (bench_extract), and VTK's discrete flying
#   edges with normals (vtk_flying_edges.py, what 3D Slicer uses).
# Usage: bench/run.sh [REPEAT]   (after scripts/setup.sh or scripts/test.sh has built build/)
set -euo pipefail
cd "$(dirname "$0")/.."
repeat=${1:-7}
aal=/usr/share/mricron/templates/aal.nii.gz
cmake --build build --target bench_extract >/dev/null

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(date -u +%Y-%m-%d)"
vtk=$(/usr/bin/python3 bench/vtk_flying_edges.py "$aal" "$repeat")
build/bench/bench_extract "$aal" --repeat "$repeat" | tee /tmp/fabrica_bench.$$
read -r _ vtk_s vtk_points vtk_labels <<<"$vtk"
fab_s=$(awk -F'|' '/all 116 labels \| fabrica extract \(2 threads\)/ {gsub(/ /,"",$4); print $4}' /tmp/fabrica_bench.$$)
rm -f /tmp/fabrica_bench.$$
echo
echo "| all $vtk_labels labels | VTK vtkDiscreteFlyingEdges3D + vtkPolyDataNormals | $vtk_s | $vtk_points |"
awk -v v="$vtk_s" -v f="$fab_s" 'BEGIN { printf "ratio: VTK / fabrica = %.1fx (all labels)\n", v / f }'
