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
# The same extraction as a user runs it: a fresh process each time (cold memory), with
# reading and writing the 116 PLY files.
out=$(mktemp -d)
cold=()
for _ in $(seq "$repeat"); do
  cold+=("$(build/fabrica extract "$aal" --all-labels -v -o "$out/aal" 2>&1 >/dev/null | awk '/^read/ {print $2, $5} /^total/ {print $2}' | xargs)")
done
rm -rf "$out"
med() { sort -n | awk '{v[NR] = $1} END {print v[int((NR + 1) / 2)]}'; }
read_s=$(printf '%s\n' "${cold[@]}" | awk '{print $1}' | med)
surf_s=$(printf '%s\n' "${cold[@]}" | awk '{print $2}' | med)
total_s=$(printf '%s\n' "${cold[@]}" | awk '{print $3}' | med)
echo
echo "fabrica extract --all-labels as a command, a fresh process each time (median of $repeat):"
echo "  read $read_s s, surface points $surf_s s, total with 116 PLY files written $total_s s"
echo
echo "| all $vtk_labels labels | VTK vtkDiscreteFlyingEdges3D + vtkPolyDataNormals | $vtk_s | $vtk_points |"
awk -v v="$vtk_s" -v f="$fab_s" 'BEGIN { printf "ratio: VTK / fabrica = %.1fx (all labels)\n", v / f }'
