#!/usr/bin/env bash
# The first command of the quick start: installs the dependencies, builds Fabrica in
# Release, and runs the main job on the default data.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build --target fabrica

# The main job: render the default illustration, scenes/brain.toml (the two hippocampi of
# the AAL atlas from Debian's mricron-data, seen from the left), and show the structures
# it is made of.
mkdir -p out
build/fabrica render scenes/brain.toml -o out/brain.png
aal=/usr/share/mricron/templates/aal.nii.gz
build/fabrica extract "$aal" --label Hippocampus_L --label Hippocampus_R -o out/hippocampus.ply
echo "wrote out/brain.png and out/hippocampus.ply (PLY: MeshLab, CloudCompare or Blender read it)"
