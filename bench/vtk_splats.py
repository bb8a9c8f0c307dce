#!/usr/bin/python3
"""VTK's splat renderer, vtkPointGaussianMapper, drawing a point set as opaque disks: the
baseline for our own OpenGL splat renderer. Run with Debian's python3-vtk9 (the pyenv
python3 on PATH has no vtk):

    xvfb-run -a -s "-screen 0 1920x1080x24" /usr/bin/python3 bench/vtk_splats.py POINTS.ply \
        --radius R_MM --width 1920 --height 1080 --frames 20 --height-mm H

Debian's VTK 9.1 is built for X only (vtkXOpenGLRenderWindow; no EGL or OSMesa window),
so even with SetOffScreenRendering(1) it needs an X server and aborts with "bad X server
connection" without one: hence xvfb-run (apt-get install xvfb xauth). Rendering goes to an
offscreen framebuffer, drawn by Mesa's llvmpipe on the CPU (LP_NUM_THREADS, default all
cores).

POINTS.ply: binary little-endian PLY, float x y z nx ny nz per vertex. The camera is
orthographic, looking along +y from (0, -1000, 0) with z up, showing H mm of world over
the image height. Each splat is a screen-facing mid-grey opaque disk of radius R_MM world
mm, drawn with 4x MSAA. One warm-up frame, then --frames frames, each Render() followed
by reading the RGBA pixels back (as our renderer does). Prints one line of JSON on stdout;
the GL renderer, the MSAA check and per-frame times go to stderr.
"""
import argparse
import json
import os
import resource
import statistics
import sys
import time

import vtk
from vtk.util.numpy_support import vtk_to_numpy

# Opaque disk: the fragment shader gets the offset from the splat centre in units of the
# splat radius; drop fragments outside the unit circle and keep the flat colour inside.
DISK_SHADER = (
    "//VTK::Color::Impl\n"
    "float dist = dot(offsetVCVSOutput.xy, offsetVCVSOutput.xy);\n"
    "if (dist > 1.0) { discard; }\n"
)


def fail(msg):
    print(f"vtk_splats: {msg}", file=sys.stderr)
    sys.exit(1)


def read_points(path):
    # Check the header and size first: on a truncated file vtkPLYReader warns once per
    # missing value and returns zeros, rather than failing.
    try:
        size = os.path.getsize(path)
        with open(path, "rb") as f:
            head = f.read(4096)
    except OSError as e:
        fail(f"{path}: cannot read ({e.strerror})")
    end = head.find(b"end_header\n")
    if not head.startswith(b"ply\n") or end < 0:
        fail(f"{path}: not a PLY file")
    header = head[:end].decode("ascii", "replace")
    lines = header.splitlines()
    elements = [l.split() for l in lines if l.startswith("element ")]
    floats = sum(l.split()[1] in ("float", "float32") for l in lines if l.startswith("property "))
    if len(elements) == 1 and elements[0][1] == "vertex" and "binary_little_endian" in header:
        if size < end + len(b"end_header\n") + int(elements[0][2]) * 4 * floats:
            fail(f"{path}: truncated ({size} bytes for {elements[0][2]} vertices)")
    reader = vtk.vtkPLYReader()
    reader.SetFileName(path)
    vtk.vtkObject.GlobalWarningDisplayOff()   # our own one-line message instead
    reader.Update()
    vtk.vtkObject.GlobalWarningDisplayOn()
    poly = reader.GetOutput()
    if poly.GetNumberOfPoints() == 0:
        fail(f"{path}: no vertices could be read")
    return poly


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("points")
    ap.add_argument("--radius", type=float, required=True, help="splat radius, world mm")
    ap.add_argument("--width", type=int, default=1920)
    ap.add_argument("--height", type=int, default=1080)
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--height-mm", type=float, required=True, help="world mm over image height")
    a = ap.parse_args()
    poly = read_points(a.points)

    mapper = vtk.vtkPointGaussianMapper()
    mapper.SetInputData(poly)
    mapper.ScalarVisibilityOff()          # colour from the actor, not from point data
    mapper.SetScaleFactor(a.radius)       # no scale array: every splat has this radius
    mapper.SetSplatShaderCode(DISK_SHADER)
    mapper.SetTriangleScale(1.0)          # triangle just encloses the unit disk (default 3)
    mapper.SetEmissive(0)                 # emissive = additive blending, invisible on white
    actor = vtk.vtkActor()
    actor.SetMapper(mapper)
    actor.GetProperty().SetColor(0.5, 0.5, 0.5)
    actor.GetProperty().SetOpacity(1.0)

    ren = vtk.vtkRenderer()
    ren.SetBackground(1, 1, 1)
    ren.AddActor(actor)
    cam = ren.GetActiveCamera()
    cam.ParallelProjectionOn()
    cam.SetPosition(0, -1000, 0)
    cam.SetFocalPoint(0, 0, 0)
    cam.SetViewUp(0, 0, 1)
    cam.SetParallelScale(a.height_mm / 2)
    cam.SetClippingRange(1, 2000)         # fixed near/far planes: world y from -999 to 1000 mm

    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetMultiSamples(4)                # must be set before the first Render()
    win.SetSize(a.width, a.height)
    win.AddRenderer(ren)

    pixels = vtk.vtkUnsignedCharArray()

    def frame(i):
        cam.Azimuth(1e-4 if i % 2 else -1e-4)   # tiny change so no work can be skipped
        win.Render()
        win.GetRGBACharPixelData(0, 0, a.width - 1, a.height - 1, 0, pixels)

    frame(0)                              # warm-up: context, shader compile, VBO upload
    caps = win.ReportCapabilities()
    gl = [l.strip() for l in caps.splitlines() if l.startswith(("OpenGL renderer", "OpenGL version"))]
    print("vtk_splats: " + "; ".join(gl[:2]) + f"; VTK {vtk.vtkVersion.GetVTKVersion()}",
          file=sys.stderr)

    times = []
    for i in range(1, a.frames + 1):
        t0 = time.perf_counter()
        frame(i)
        times.append((time.perf_counter() - t0) * 1e3)

    rgb = vtk_to_numpy(pixels).reshape(-1, 4)[:, :3]
    ink = (rgb < 255).any(axis=1)
    ink_fraction = float(ink.mean())
    # 4x MSAA shows as pixels between the splat grey (128) and white in quarter steps. It
    # resolves triangle edges only: the disk's rim is cut by discard, once per pixel, so it
    # stays aliased, and only where a triangle edge touches the rim is there blending.
    blended = int(((rgb > 128) & (rgb < 255)).all(axis=1).sum())
    print(f"vtk_splats: MSAA requested 4, window has {win.GetMultiSamples()}; "
          f"{blended} blended pixels", file=sys.stderr)
    print("vtk_splats: frame ms " + " ".join(f"{t:.1f}" for t in times), file=sys.stderr)
    if ink_fraction <= 0.01:
        fail(f"only {100 * ink_fraction:.3f}% of the image is ink: nothing was drawn")

    print(json.dumps({
        "renderer": "vtkPointGaussianMapper", "points": poly.GetNumberOfPoints(),
        "width": a.width, "height": a.height, "frames": a.frames,
        "median_ms": round(statistics.median(times), 2), "min_ms": round(min(times), 2),
        "max_ms": round(max(times), 2),
        "peak_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1),
        "ink_fraction": round(ink_fraction, 4)}))


if __name__ == "__main__":
    main()
