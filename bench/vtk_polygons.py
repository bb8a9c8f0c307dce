#!/usr/bin/python3
"""VTK drawing the same triangles as bench_polygons: the baseline for Fabrica's polygon style.
Run with Debian's python3-vtk9 under xvfb-run (Debian's VTK 9.1 renders only through X; see
bench/vtk_splats.py):

    xvfb-run -a -s "-screen 0 1920x1080x24" /usr/bin/python3 bench/vtk_polygons.py MESH.ply \
        --eye X Y Z --target X Y Z --up X Y Z --fov DEG [--silhouettes] [--frames F]

MESH.ply: the meshes bench_polygons wrote. Gouraud-shaded (vertex normals computed once,
before timing, by vtkPolyDataNormals without splitting), one light, 4x MSAA, perspective
camera as given. --silhouettes adds vtkPolyDataSilhouette (VTK's object-space silhouette edges,
recomputed for each camera) drawn as 2-pixel black lines: VTK's nearest counterpart to the
2006 paper's two-pass z-buffer silhouettes. One warm-up frame, then --frames frames, each
Render() followed by reading the RGBA pixels back. Prints one line of JSON on stdout.
"""
import argparse
import json
import resource
import statistics
import sys
import time

import vtk


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("mesh")
    ap.add_argument("--eye", type=float, nargs=3, required=True)
    ap.add_argument("--target", type=float, nargs=3, required=True)
    ap.add_argument("--up", type=float, nargs=3, required=True)
    ap.add_argument("--fov", type=float, required=True)
    ap.add_argument("--width", type=int, default=1920)
    ap.add_argument("--height", type=int, default=1080)
    ap.add_argument("--frames", type=int, default=5)
    ap.add_argument("--silhouettes", action="store_true")
    a = ap.parse_args()

    reader = vtk.vtkPLYReader()
    reader.SetFileName(a.mesh)
    reader.Update()
    poly = reader.GetOutput()
    if poly.GetNumberOfPolys() == 0:
        print(f"vtk_polygons: {a.mesh}: no triangles could be read", file=sys.stderr)
        sys.exit(1)
    normals = vtk.vtkPolyDataNormals()
    normals.SetInputData(poly)
    normals.SplittingOff()
    normals.ConsistencyOff()
    normals.Update()
    shaded = normals.GetOutput()

    ren = vtk.vtkRenderer()
    ren.SetBackground(1, 1, 1)
    mapper = vtk.vtkPolyDataMapper()
    mapper.SetInputData(shaded)
    mapper.ScalarVisibilityOff()
    actor = vtk.vtkActor()
    actor.SetMapper(mapper)
    actor.GetProperty().SetColor(0.7, 0.7, 0.8)
    actor.GetProperty().SetInterpolationToGouraud()
    ren.AddActor(actor)
    cam = ren.GetActiveCamera()
    cam.SetPosition(*a.eye)
    cam.SetFocalPoint(*a.target)
    cam.SetViewUp(*a.up)
    cam.SetViewAngle(a.fov)
    ren.ResetCameraClippingRange()
    if a.silhouettes:
        sil = vtk.vtkPolyDataSilhouette()
        sil.SetInputData(shaded)
        sil.SetCamera(cam)
        sil.SetEnableFeatureAngle(0)
        smap = vtk.vtkPolyDataMapper()
        smap.SetInputConnection(sil.GetOutputPort())
        sact = vtk.vtkActor()
        sact.SetMapper(smap)
        sact.GetProperty().SetColor(0, 0, 0)
        sact.GetProperty().SetLineWidth(2)
        ren.AddActor(sact)

    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetMultiSamples(4)
    win.SetSize(a.width, a.height)
    win.AddRenderer(ren)
    pixels = vtk.vtkUnsignedCharArray()

    def frame(i):
        cam.Azimuth(1e-4 if i % 2 else -1e-4)   # a new view each frame: silhouettes recomputed
        win.Render()
        win.GetRGBACharPixelData(0, 0, a.width - 1, a.height - 1, 0, pixels)

    frame(0)
    times = []
    for i in range(1, a.frames + 1):
        t0 = time.perf_counter()
        frame(i)
        times.append((time.perf_counter() - t0) * 1e3)
    print(json.dumps({"triangles": shaded.GetNumberOfPolys(), "silhouettes": a.silhouettes,
                      "median_ms": round(statistics.median(times), 1),
                      "peak_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)}))


if __name__ == "__main__":
    main()
