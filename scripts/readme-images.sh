#!/usr/bin/env bash
# Draws the README's pictures of single scenes, the gallery and the renderers side by side
# (docs/images/) from scenes/ with build/fabrica, POV-Ray and Blender, trimmed and scaled with
# ImageMagick's convert (Debian's imagemagick). `--no-exports` leaves out the POV-Ray and Blender
# renders (a minute or two). The comparisons of surfaces (surface-vs-voxels, thick-slices) are
# made as their captions in the README say.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v convert >/dev/null || { echo "readme-images.sh: needs ImageMagick's convert" >&2; exit 1; }
command -v xvfb-run >/dev/null || { echo "readme-images.sh: needs xvfb-run (Debian's xvfb)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
out=docs/images

build/fabrica render scenes/brain.toml -o "$out/brain.png" --width 1200 --height 900 -q
# The others at their scenes' size, trimmed to the subject and scaled to 560 pixels high.
for scene in styles container liver polygons; do
  build/fabrica render "scenes/$scene.toml" -o "$tmp/$scene.png" -q
  convert "$tmp/$scene.png" -trim +repage -resize x560 -strip "$out/$scene.png"
done
# The gallery: one scene a style, three a row, each trimmed and centred in 380 x 317.
row=()
rows=()
for style in halftone standard cool-warm toon discrete-cool-warm noise; do
  build/fabrica render "scenes/gallery/$style.toml" -o "$tmp/$style.png" -q
  convert "$tmp/$style.png" -trim +repage -resize 364x301 -background white -gravity center \
    -extent 380x317 "$tmp/t-$style.png"
  row+=("$tmp/t-$style.png")
  if [ ${#row[@]} -eq 3 ]; then
    convert "${row[@]}" +append "$tmp/row${#rows[@]}.png"
    rows+=("$tmp/row${#rows[@]}.png")
    row=()
  fi
done
convert "${rows[@]}" -append -strip "$out/gallery.png"
# The window (fabrica view) on scenes/container.toml, in a virtual X display (Debian's xvfb).
xvfb-run -a -s "-screen 0 1400x900x24" build/fabrica view scenes/container.toml \
  --width 1280 --height 800 --screenshot "$tmp/view.png" -q
convert "$tmp/view.png" -strip "$out/view.png"
echo "wrote $out/brain.png, styles.png, container.png, liver.png, polygons.png, gallery.png" \
  "and view.png"

[ "${1:-}" = --no-exports ] && exit 0
# scenes/brain.toml at 1200 x 900 by glrender and by each exporter's renderer, the same crop of
# each (glrender's subject trimmed), side by side at 560 pixels high.
build/fabrica render scenes/brain.toml -o "$tmp/glrender.png" --width 1200 --height 900 -q
build/fabrica export pov scenes/brain.toml -o "$tmp/pov" --width 1200 --height 900 \
  --render "$tmp/povray.png" -q
build/fabrica export blender scenes/brain.toml -o "$tmp/blender" --width 1200 --height 900 \
  --render "$tmp/cycles.png" -q
crop=$(convert "$tmp/glrender.png" -trim -format '%wx%h%O' info:)
for r in glrender povray cycles; do
  convert "$tmp/$r.png" -background white -flatten -crop "$crop" +repage -resize x560 \
    -bordercolor white -border 10 "$tmp/c-$r.png"
done
convert "$tmp/c-glrender.png" "$tmp/c-povray.png" +append -strip "$out/glrender-vs-povray.png"
convert "$tmp/c-glrender.png" "$tmp/c-cycles.png" +append -strip "$out/glrender-vs-blender.png"
echo "wrote $out/glrender-vs-povray.png and glrender-vs-blender.png"
