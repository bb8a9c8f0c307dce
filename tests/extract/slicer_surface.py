#!/usr/bin/python3
"""3D Slicer's labelmap-to-closed-surface conversion (vtkBinaryLabelmapToClosedSurfaceConversionRule,
smoothing factor 0.5), as Debian's python3-vtk9 builds it: discrete flying edges in voxel-index
space, windowed-sinc smoothing (20 + 40 s iterations, pass band 10^(-4 s)), then the voxel
geometry and point normals. The peer the smooth-surface tests compare Fabrica with.

    slicer_surface.py MASK.raw NX NY NZ SX SY SZ OX OY OZ OUT.bin

MASK.raw: NX * NY * NZ bytes, x fastest, non-zero inside; the grid's axes are the world's, with
spacing S and the centre of voxel (0, 0, 0) at O. OUT.bin: the vertex count (uint32), then per
vertex x y z nx ny nz as float32.
"""
import struct
import sys

import vtk
from vtk.util import numpy_support
import numpy as np


def slicer_conversion(port, label, spacing, origin, orient=True):
    """The conversion of one label of the image at `port` (voxel-index space, padded by a voxel):
    discrete flying edges, windowed sinc with smoothing factor 0.5, the voxel geometry and point
    normals, turned outward with `orient` (which Slicer does not do: the tests measure normals'
    errors, the benchmark takes Slicer's time). Returns the vtkPolyDataNormals filter, updated."""
    fe = vtk.vtkDiscreteFlyingEdges3D()
    fe.SetInputConnection(port)
    fe.SetValue(0, label)
    fe.ComputeNormalsOff()
    fe.ComputeGradientsOff()
    fe.ComputeScalarsOff()
    s = 0.5
    smoother = vtk.vtkWindowedSincPolyDataFilter()
    smoother.SetInputConnection(fe.GetOutputPort())
    smoother.SetNumberOfIterations(int(20 + s * 40))
    smoother.SetPassBand(10.0 ** (-4.0 * s))
    smoother.BoundarySmoothingOff()
    smoother.FeatureEdgeSmoothingOff()
    smoother.NonManifoldSmoothingOn()
    smoother.NormalizeCoordinatesOn()
    transform = vtk.vtkTransform()
    transform.Translate(*origin)
    transform.Scale(*spacing)
    to_world = vtk.vtkTransformPolyDataFilter()
    to_world.SetInputConnection(smoother.GetOutputPort())
    to_world.SetTransform(transform)
    normals = vtk.vtkPolyDataNormals()
    normals.SetInputConnection(to_world.GetOutputPort())
    normals.ConsistencyOn()
    normals.SplittingOff()
    if orient:
        normals.AutoOrientNormalsOn()
    normals.Update()
    return normals


def main():
    raw, out = sys.argv[1], sys.argv[11]
    n = [int(v) for v in sys.argv[2:5]]
    spacing = [float(v) for v in sys.argv[5:8]]
    origin = [float(v) for v in sys.argv[8:11]]
    mask = np.fromfile(raw, dtype=np.uint8)
    assert mask.size == n[0] * n[1] * n[2]
    image = vtk.vtkImageData()
    image.SetDimensions(*n)
    image.GetPointData().SetScalars(numpy_support.numpy_to_vtk((mask != 0).astype(np.uint8), deep=1))
    pad = vtk.vtkImageConstantPad()
    pad.SetInputData(image)
    pad.SetOutputWholeExtent(-1, n[0], -1, n[1], -1, n[2])
    pad.SetConstant(0)
    normals = slicer_conversion(pad.GetOutputPort(), 1, spacing, origin)
    poly = normals.GetOutput()
    p = numpy_support.vtk_to_numpy(poly.GetPoints().GetData()).astype(np.float32)
    nn = numpy_support.vtk_to_numpy(poly.GetPointData().GetNormals()).astype(np.float32)
    with open(out, "wb") as f:
        f.write(struct.pack("<I", p.shape[0]))
        f.write(np.hstack([p, nn]).astype("<f4").tobytes())


if __name__ == "__main__":
    main()
