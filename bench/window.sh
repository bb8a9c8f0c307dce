#!/usr/bin/env bash
# The window while the view moves: `fabrica view` of bench_render's torus points (area-uniform,
# exact normals; 1M by default) at 1600 x 900 under Xvfb, dragged with a real mouse (xdotool,
# through tests/cli/window_driver.cpp: 40 moves 30 ms apart), with previews from fewer points
# (--preview-ms 100, the default) and without (--preview-ms 0); the window's own line: full
# draws and previews, each one's mean classification and drawing time. RUNS runs (default 3).
# Usage: bench/window.sh [POINTS]
set -euo pipefail
cd "$(dirname "$0")/.."
points=${1:-1000000}
runs=${RUNS:-3}
cmake --build build --target fabrica bench_render fabrica_window_driver >/dev/null
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(date -u +%Y-%m-%d)"
build/bench/bench_render "$dir" --frames 1 --unmade-only --points "$points" >/dev/null
cat >"$dir/torus.toml" <<TOML
[output]
width = 1600
height = 900
[camera]
view = "anterior"
[[object]]
name = "torus"
source = "torus_$points.ply"
shading = "halftone"
color = "#9fc8a0"
TOML
for ((r = 0; r < runs; ++r)); do
  for ms in 100 0; do
    echo -n "preview-ms $ms: "
    xvfb-run -a -s "-screen 0 1920x1080x24 -noreset" build/tests/fabrica_window_driver build/fabrica \
      "$dir/torus.toml" "$dir/shot.png" --width 1600 --height 900 --frames 100 --preview-ms "$ms"
  done
done
