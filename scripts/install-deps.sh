#!/usr/bin/env bash
# Installs everything Fabrica needs from Debian 12's packages. Idempotent: when every
# package is already installed it touches nothing (and needs no root).
set -euo pipefail

packages=(
  # toolchain; clang and its runtime for the libFuzzer targets (scripts/fuzz.sh)
  cmake ninja-build g++ pkg-config clang-format clang libclang-rt-14-dev
  # libraries
  libinsighttoolkit5-dev libdcmtk-dev libgdcm-tools libopenmesh-dev zlib1g-dev libglm-dev libtomlplusplus-dev libgtest-dev
  libepoxy-dev libegl-dev libgl-dev libpng-dev libegl-mesa0 libgl1-mesa-dri libopenexr-dev
  libglfw3-dev libimgui-dev libcgal-dev libeigen3-dev nlohmann-json3-dev libcairo2-dev libxml2-dev
  # the tests' outside readers: OpenEXR's exrheader, file(1), librsvg's rsvg-convert, poppler's
  # pdftoppm and pdfinfo, libxml2's xmllint
  openexr file librsvg2-bin poppler-utils libxml2-utils
  # the real renderers the exporters write for and drive (Blender's add-on needs numpy)
  povray blender python3-numpy
  # real data: the AAL atlas and other templates with their label tables; CGAL's demo data
  # (anatomical meshes: femur, bones, head)
  mricron-data libcgal-demo
  # benchmark peers (bench/): VTK's discrete flying edges, as 3D Slicer uses it, and its
  # vtkPointGaussianMapper splats, which need an X server (Xvfb, also for the window test);
  # nibabel, the NIfTI geometry tests' oracle
  python3-vtk9 python3-nibabel xvfb xauth
  # the window test's mouse: xdotool drags in the window under Xvfb
  xdotool
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo=()
if [ "$(id -u)" -ne 0 ]; then sudo=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -q
"${sudo[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
