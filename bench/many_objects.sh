#!/usr/bin/env bash
# Many translucent objects at one place (issue 25): N copies of one 200-point ball, each its own
# object, rendered at 400 x 300. Times the whole `fabrica render` for each N given.
# Usage: bench/many_objects.sh [N ...]   (default 250 1000; after scripts/setup.sh built build/)
set -euo pipefail
cd "$(dirname "$0")/.."
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
/usr/bin/python3 - "$work" <<'PY'
import math, struct, sys
n = 200
with open(sys.argv[1] + "/ball.ply", "wb") as f:
    f.write(b"ply\nformat binary_little_endian 1.0\ncomment fabrica spacing 1.2\n"
            b"element vertex 200\nproperty float x\nproperty float y\nproperty float z\n"
            b"property float nx\nproperty float ny\nproperty float nz\nend_header\n")
    for i in range(n):  # a Fibonacci sphere of radius 5 mm
        z = 1 - 2 * (i + 0.5) / n
        r, t = math.sqrt(1 - z * z), math.pi * (1 + 5 ** 0.5) * (i + 0.5)
        p = (r * math.cos(t), r * math.sin(t), z)
        f.write(struct.pack("<6f", *(5 * c for c in p), *p))
PY
for n in "${@:-250 1000}"; do
  for count in $n; do
    {
      printf '[output]\nwidth = 400\nheight = 300\n[camera]\nview = "left"\n'
      for ((k = 0; k < count; ++k)); do
        printf '[[object]]\nname = "o%d"\nsource = "ball.ply"\nopacity = 0.5\n' "$k"
      done
    } > "$work/many$count.toml"
    /usr/bin/time -f "$count objects: %e s, %M KB" build/fabrica render "$work/many$count.toml" \
      -o "$work/many.png" > /dev/null
  done
done
