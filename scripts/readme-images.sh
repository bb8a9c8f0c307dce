#!/usr/bin/env bash
# Draws the README's pictures of single scenes and the gallery (docs/images/) from scenes/ with
# build/fabrica, trimmed and scaled with ImageMagick's convert (Debian's imagemagick). The
# comparisons (surface-vs-voxels, thick-slices, glrender-vs-*) and the window's picture are
# made as their captions in the README say.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v convert >/dev/null || { echo "readme-images.sh: needs ImageMagick's convert" >&2; exit 1; }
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
echo "wrote $out/brain.png, styles.png, container.png, liver.png, polygons.png and gallery.png"
