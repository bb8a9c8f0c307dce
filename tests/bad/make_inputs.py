#!/usr/bin/env python3
"""Writes tests/bad/inputs/: one small broken file per failure mode of cases.toml. Run from
anywhere; rewrites the folder. Scenes are written by hand in cases.toml's comments' spirit: each
holds one mistake."""
import bz2
import gzip
import os
import shutil
import struct
import zlib

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.join(here, "inputs")
# The broken DICOM SEGs (seg-*.dcm) were written with DCMTK's dcmseg by
# tests/extract/dicom_seg_writer.cpp, as DicomSeg.MalformedSegsAreRefusedNamingTheFile makes them;
# Python here has no DICOM writer, so they are kept.
kept = {}
if os.path.isdir(root):
    for name in os.listdir(root):
        if name.startswith("seg-") and name.endswith(".dcm"):
            with open(os.path.join(root, name), "rb") as f:
                kept[name] = f.read()
    shutil.rmtree(root)
os.makedirs(root)
for name, data in kept.items():
    with open(os.path.join(root, name), "wb") as f:
        f.write(data)


def put(name, data):
    with open(os.path.join(root, name), "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)


# --- point sets (PLY) --------------------------------------------------------------------
props = "property float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
head = "ply\nformat binary_little_endian 1.0\ncomment fabrica spacing 1\nelement vertex {}\n" + props + "end_header\n"
pts = [(x, y, z, 0, 0, 1) for x in range(3) for y in range(3) for z in range(3)]
body = b"".join(struct.pack("<6f", *p) for p in pts)
put("points.ply", head.format(len(pts)).encode() + body)  # a good one, for scenes
put("truncated.ply", head.format(len(pts)).encode() + body[: len(body) // 2])
put("billion-vertices.ply", head.format(4_000_000_000).encode() + body)
put("nan-position.ply", "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
    "property float z\nend_header\n0 0 0\n1 nan 0\n")
put("inf-normal.ply", "ply\nformat ascii 1.0\nelement vertex 1\n" + props + "end_header\n0 0 0 inf 0 0\n")
put("text-where-a-number-goes.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
    "property float y\nproperty float z\nend_header\n0 zero 0\n")
put("no-end-header.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n")
put("empty.ply", "")
put("xyz-garbage.xyz", "1 2 3\nfour five six\n")

# --- meshes ------------------------------------------------------------------------------
put("index-out-of-range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
put("nan-vertex.off", "OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n")
put("no-faces.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n")
put("truncated.stl", b"\0" * 80 + struct.pack("<I", 1000) + struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0))
put("off-claims-a-billion.off", "OFF\n1000000000 1000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
put("mesh-no-end-header.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
    "property float z\nelement face 1\nproperty list uchar int vertex_indices\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
put("mesh-billion-faces.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
    "property float z\nelement face 1000000000\nproperty list uchar int vertex_indices\nend_header\n"
    "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
put("cube.off", "OFF\n8 6 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
    "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7\n")  # a good one
put("degenerate-only.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n")


# --- volumes -----------------------------------------------------------------------------
def nifti(dims, datatype, bitpix, data, pixdim=(1, 1, 1), offset=352.0):
    h = bytearray(352)
    struct.pack_into("<i", h, 0, 348)
    d = [len(dims)] + list(dims) + [1] * (7 - len(dims))
    struct.pack_into("<8h", h, 40, *d)
    struct.pack_into("<hh", h, 70, datatype, bitpix)
    struct.pack_into("<8f", h, 76, 1, *pixdim, 0, 0, 0, 0)
    struct.pack_into("<f", h, 108, offset)
    struct.pack_into("<f", h, 112, 1)
    h[344:348] = b"n+1\0"
    return bytes(h) + data


cube = bytes([0] * 21 + [1, 1] + [0] * 41)
put("nan-pixdim.nii", nifti((4, 4, 4), 2, 8, cube, (1, float("nan"), 1)))
put("huge.mha", "ObjectType = Image\nNDims = 3\nDimSize = 100000 100000 100000\nElementType = MET_UCHAR\n"
    "ElementDataFile = LOCAL\n".encode() + cube)
# Data cut short: raw (half the voxels) and zlib (half the stream CompressedDataSize declares).
# ITK reads both as zeros without a word.
ball = bytes((1 if (x - 4) ** 2 + (y - 4) ** 2 + (z - 4) ** 2 < 9 else 0)
             for z in range(8) for y in range(8) for x in range(8))
put("raw-cut-short.mha", "ObjectType = Image\nNDims = 3\nDimSize = 8 8 8\nElementType = MET_UCHAR\n"
    "ElementDataFile = LOCAL\n".encode() + ball[:256])
packed = zlib.compress(ball)
put("zlib-cut-short.mha", ("ObjectType = Image\nNDims = 3\nDimSize = 8 8 8\nElementType = MET_UCHAR\n"
                           "CompressedData = True\nCompressedDataSize = %d\n"
                           "ElementDataFile = LOCAL\n" % len(packed)).encode() + packed[:len(packed) // 2])
# NRRD: raw data cut short, and a gzip stream of a few bytes declaring 600^3 voxels.
put("raw-cut-short.nrrd", b"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 8 8 8\nencoding: raw\n\n"
    + ball[:256])
put("claims-too-much.nrrd", b"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 600 600 600\n"
    b"encoding: gzip\n\n" + gzip.compress(bytes(4096), mtime=0))
# NRRD text data cut short (ITK's NrrdIO counts the values), and bzip2 data (which ITK 5.2's
# NrrdIO cannot decode at all): both refused when the voxels are read.
put("text-cut-short.nrrd", b"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 8 8 8\nencoding: text\n\n"
    + b" ".join(b"%d" % v for v in ball[:256]) + b"\n")
put("bzip2.nrrd", b"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 8 8 8\nencoding: bzip2\n\n"
    + bz2.compress(ball))
# MetaIO (ITK 5.2) aborts on a key of more than 254 characters and loops for ever on a slice
# pattern's step of 0: both refused before ITK reads the header.
put("long-key.mha", ("ObjectType = Image\nNDims = 3\n" + "K" * 260 + " = 1\nDimSize = 4 4 4\n"
                     "ElementType = MET_UCHAR\nElementDataFile = LOCAL\n").encode() + cube)
put("step-zero.mha", "ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementType = MET_UCHAR\n"
    "ElementDataFile = slice%03d.raw 1 4 0\n")
# A well-formed NIfTI-2 file: ITK 5.2 reads NIfTI-1 only (and anything else as NIfTI-1).
nifti2 = bytearray(544)
struct.pack_into("<i8shh8q", nifti2, 0, 540, b"n+2\0\r\n\x1a\n", 2, 8, 3, 4, 4, 4, 1, 1, 1, 1)
struct.pack_into("<8d", nifti2, 104, 0, 1, 1, 1, 1, 1, 1, 1)
struct.pack_into("<q", nifti2, 168, 544)
struct.pack_into("<ii6d12d", nifti2, 344, 1, 1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0)
put("nifti2.nii", bytes(nifti2) + cube)
put("claims-a-gigabyte.nii", nifti((1000, 1000, 1000), 2, 8, cube))
# bitpix 0 with uint16 voxels: niftilib sizes the data by the datatype, and so must the check.
put("bitpix-zero.nii", nifti((1000, 1000, 1000), 512, 0, cube))
put("claims-a-gigabyte.nii.gz", gzip.compress(nifti((1000, 1000, 1000), 2, 8, cube), mtime=0))
put("float-labels.nii", nifti((4, 4, 4), 16, 32, b"".join(struct.pack("<f", v / 2) for v in cube)))
put("inf-intensity.nii", nifti((4, 4, 4), 16, 32, b"".join(struct.pack("<f", float("inf") if i == 5 else 100.0)
                                                         for i in range(64))))
put("vector-image.nrrd", "NRRD0004\ntype: uint8\ndimension: 4\nsizes: 3 4 4 4\nencoding: raw\n\n".encode() + cube * 3)
put("gzip-garbage.nii.gz", b"\x1f\x8b\x08\x00" + b"\x55" * 200)
put("bad-labels.txt", "1 Hippocampus_L\nzz not a label\n")
os.makedirs(os.path.join(root, "empty-dicom"))
put("empty-dicom/README", "a folder with no DICOM series in it\n")
