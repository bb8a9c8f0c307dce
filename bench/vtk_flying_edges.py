#!/usr/bin/python3
"""VTK's discrete flying edges with normals on every AAL label: what 3D Slicer uses to
turn a label map into surfaces. Run with Debian's python3-vtk9:

    /usr/bin/python3 bench/vtk_flying_edges.py /usr/share/mricron/templates/aal.nii.gz [repeat] [nonormals]

Prints the median seconds, excluding reading, as bench/run.sh expects.
"""
import statistics
import sys
import time

import vtk


def main():
    path = sys.argv[1]
    repeat = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    with_normals = not (len(sys.argv) > 3 and sys.argv[3] == "nonormals")
    reader = vtk.vtkNIFTIImageReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    lo, hi = image.GetScalarRange()
    labels = [v for v in range(int(lo), int(hi) + 1) if v != 0]
    times = []
    points = 0
    for _ in range(repeat):
        t0 = time.perf_counter()
        fe = vtk.vtkDiscreteFlyingEdges3D()
        fe.SetInputData(image)
        for n, v in enumerate(labels):
            fe.SetValue(n, v)
        fe.ComputeNormalsOff()
        fe.ComputeGradientsOff()
        if with_normals:
            normals = vtk.vtkPolyDataNormals()
            normals.SetInputConnection(fe.GetOutputPort())
            normals.SplittingOff()
            normals.ConsistencyOff()
            normals.Update()
            out = normals.GetOutput()
        else:
            fe.Update()
            out = fe.GetOutput()
        times.append(time.perf_counter() - t0)
        points = out.GetNumberOfPoints()
    print(f"vtk {statistics.median(times):.4f} {points} {len(labels)}")


if __name__ == "__main__":
    main()
