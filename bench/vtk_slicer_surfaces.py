#!/usr/bin/python3
"""3D Slicer's labelmap-to-closed-surface conversion (vtkBinaryLabelmapToClosedSurfaceConversionRule,
smoothing factor 0.5) of every label of a label volume, as Slicer converts each segment: the
label's extent padded by a voxel, then tests/extract/slicer_surface.py's slicer_conversion()
(discrete flying edges in voxel-index space, windowed sinc with 40 iterations and pass band 0.01,
the voxel geometry, point normals). Debian's python3-vtk9:

    /usr/bin/python3 bench/vtk_slicer_surfaces.py /usr/share/mricron/templates/aal.nii.gz [repeat]

Prints "vtk MEDIAN_SECONDS POINTS LABELS", reading excluded, as bench/smooth.sh expects.
"""
import os
import statistics
import sys
import time

import numpy as np
import vtk
from vtk.util import numpy_support

# The conversion itself, as the smooth-surface tests compare with it.
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "extract"))
from slicer_surface import slicer_conversion  # noqa: E402


def surface(image, extent, label, spacing, origin):
    voi = vtk.vtkExtractVOI()
    voi.SetInputData(image)
    voi.SetVOI(*extent)
    pad = vtk.vtkImageConstantPad()
    pad.SetInputConnection(voi.GetOutputPort())
    pad.SetOutputWholeExtent(extent[0] - 1, extent[1] + 1, extent[2] - 1, extent[3] + 1,
                             extent[4] - 1, extent[5] + 1)
    pad.SetConstant(0)
    return slicer_conversion(pad.GetOutputPort(), label, spacing, origin, orient=False).GetOutput().GetNumberOfPoints()


def main():
    path = sys.argv[1]
    repeat = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    reader = vtk.vtkNIFTIImageReader()
    reader.SetFileName(path)
    reader.Update()
    image = vtk.vtkImageData()
    image.DeepCopy(reader.GetOutput())
    spacing, origin = image.GetSpacing(), image.GetOrigin()
    image.SetSpacing(1, 1, 1)  # index space, as Slicer converts
    image.SetOrigin(0, 0, 0)
    nx, ny, nz = image.GetDimensions()
    a = numpy_support.vtk_to_numpy(image.GetPointData().GetScalars()).reshape(nz, ny, nx)
    labels = [int(v) for v in np.unique(a) if v != 0]
    extents = {}
    for v in labels:  # each segment's extent, as Slicer keeps it; not timed
        z, y, x = np.nonzero(a == v)
        extents[v] = (int(x.min()), int(x.max()), int(y.min()), int(y.max()), int(z.min()), int(z.max()))
    times, points = [], 0
    for _ in range(repeat):
        t0 = time.perf_counter()
        points = sum(surface(image, extents[v], v, spacing, origin) for v in labels)
        times.append(time.perf_counter() - t0)
    print(f"vtk {statistics.median(times):.4f} {points} {len(labels)}")


if __name__ == "__main__":
    main()
