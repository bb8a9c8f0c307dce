#!/usr/bin/env bash
# The first command of the quick start: installs the dependencies, builds Fabrica in
# Release, and runs the main job on the default data.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build --target fabrica

# The main job. Until the renderer lands, it extracts the structures of the default
# scene (scenes/brain.toml: the hippocampi in the AAL atlas) and prints what it found.
aal=/usr/share/mricron/templates/aal.nii.gz
mkdir -p out
info=$(build/fabrica info "$aal")
printf '%s\n' "$info" | sed -n '1,12p'  # the first lines; the label list follows
build/fabrica extract "$aal" --label Hippocampus_L --label Hippocampus_R -o out/hippocampus.ply
build/fabrica extract "$aal" --label Hippocampus_L -o out/hippocampus_l.ply
build/fabrica extract "$aal" --all-labels -o out/aal
echo "point sets written to out/ (PLY: open them in MeshLab, CloudCompare or Blender)"
