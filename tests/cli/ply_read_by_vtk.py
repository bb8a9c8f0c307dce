#!/usr/bin/python3
"""A PLY written by `fabrica extract` is read by an independent reader, VTK's vtkPLYReader
(Debian's python3-vtk9), with the same points, unit normals and the label's colour (red, green,
blue after the normal).

    ply_read_by_vtk.py FABRICA AAL.nii.gz
"""
import math
import os
import struct
import subprocess
import sys
import tempfile

import vtk


def main():
    fabrica, aal = sys.argv[1], sys.argv[2]
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "hippocampus.ply")
        subprocess.run([fabrica, "extract", aal, "--label", "Hippocampus_L", "-q", "-o", out], check=True)
        data = open(out, "rb").read()
        body = data.index(b"end_header\n") + len(b"end_header\n")
        header = data[:body].decode()
        colours = "property uchar red\nproperty uchar green\nproperty uchar blue\n" in header
        record = 27 if colours else 24
        count = (len(data) - body) // record
        ours = [struct.unpack_from("<6f3B" if colours else "<6f", data, body + record * n)
                for n in range(count)]

        reader = vtk.vtkPLYReader()
        reader.SetFileName(out)
        reader.Update()
        poly = reader.GetOutput()
        normals = poly.GetPointData().GetNormals()
        failures = []
        if not colours:
            failures.append("the PLY has no colour (aal.nii.lut gives the label one)")
        rgb = poly.GetPointData().GetScalars()
        if colours and (rgb is None or rgb.GetNumberOfComponents() != 3):
            failures.append("VTK found no colours")
        elif colours and any(tuple(int(c) for c in rgb.GetTuple3(n)) != ours[n][6:9]
                             for n in range(min(count, poly.GetNumberOfPoints()))):
            failures.append("VTK's colours are not the file's")
        if poly.GetNumberOfPoints() != count:
            failures.append(f"VTK read {poly.GetNumberOfPoints()} points, the file holds {count}")
        if normals is None:
            failures.append("VTK found no normals")
        else:
            for n in range(min(count, poly.GetNumberOfPoints())):
                p, q = poly.GetPoint(n), normals.GetTuple3(n)
                if any(abs(a - b) > 1e-6 for a, b in zip(p + q, ours[n][:6])):
                    failures.append(f"point {n}: VTK {p} {q}, file {ours[n]}")
                    break
                if abs(math.sqrt(sum(c * c for c in q)) - 1) > 1e-5:
                    failures.append(f"point {n}: normal not unit length")
                    break
        print(f"vtkPLYReader: {poly.GetNumberOfPoints()} points, normals {'yes' if normals else 'no'}, "
              f"colours {'yes' if rgb is not None else 'no'}")
        if failures:
            print("\n".join(failures))
            return 1
        return 0


if __name__ == "__main__":
    sys.exit(main())
