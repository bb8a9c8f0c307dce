#!/usr/bin/env python3
"""Writes the fuzz targets' seed corpus (tests/fuzz/corpus/NAME/): small valid inputs of every
format each reader takes, from which libFuzzer mutates. Run from anywhere; rewrites the folder."""
import gzip
import os
import shutil
import struct

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.join(here, "corpus")


def put(target, name, data):
    d = os.path.join(root, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)


if os.path.isdir(root):
    shutil.rmtree(root)

# Scenes: the keys of docs/scene-format.md; sources beside the scene or Debian's atlas.
put("scene", "minimal.toml", '[[object]]\nsource = "points.ply"\n')
put("scene", "full.toml", """order = ["skin", "bone"]

[output]
background = "#ffffffff"
paper = "A4-landscape"
dpi = 300

[camera]
view = "anterior"
projection = "orthographic"
height = 120

[light]
direction = [-1, 1, 1]

[[object]]
name = "skin"
source = "points.ply"
role = "container"
shading = "cool-warm"
color = "#e0b090"
opacity = 0.3
silhouette = { draw = true, threshold = 0.25, scale = 1.2, width = 2.5, color = "#202020" }
halftone = { intensity = 1.0, area = 1.2, exponent = 2.0 }
shade = { levels = 4, ambient = 0.1, cool = "#0000aa", warm = "#aaaa00", blend = 0.5 }
noise = { amount = 0.3, scale = 6, seed = 3 }
scale = 1.0

[[object]]
name = "bone"
source = "/usr/share/mricron/templates/aal.nii.gz"
labels = ["Hippocampus_L", 38]
role = "focus"
style = "points"
interest = 0.75
cull = true
""")
put("scene", "threshold.toml", """[[object]]
source = "/usr/share/mricron/templates/ch2bet.nii.gz"
threshold = [40, 200]
opacity = 0.5
shading = "none"
""")
put("scene", "camera.toml", """[camera]
eye = [0, -300, 0]
target = [0, 0, 0]
up = [0, 0, 1]
fov = 25

[[object]]
source = "points.ply"
shading = "discrete"
""")

# PLY point sets: ascii, binary of both endiannesses, other elements and list properties.
pts = [(0, 0, 0, 0, 0, 1), (1, 0, 0, 1, 0, 0), (0, 1, 0, 0, 1, 0)]
head = "ply\nformat {}\ncomment fabrica spacing 0.5\ncomment fabrica source test\nelement vertex 3\n"
props = "property float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
put("ply", "ascii.ply", head.format("ascii 1.0") + props + "end_header\n" +
    "".join(" ".join(map(str, p)) + "\n" for p in pts))
put("ply", "binary_le.ply", (head.format("binary_little_endian 1.0") + props + "end_header\n").encode() +
    b"".join(struct.pack("<6f", *p) for p in pts))
put("ply", "closed.ply", head.format("ascii 1.0").replace("element", "comment fabrica closed surface\nelement") +
    props + "end_header\n" + "".join(" ".join(map(str, p)) + "\n" for p in pts))
put("ply", "binary_be_double.ply", ("ply\nformat binary_big_endian 1.0\nelement vertex 3\n"
    "property double x\nproperty double y\nproperty double z\nproperty uchar red\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n").encode() +
    b"".join(struct.pack(">3dB", *p[:3], 7) for p in pts) + struct.pack(">B3i", 3, 0, 1, 2))

# Raw point clouds (XYZ): with normals, without (estimated), a comment line.
import math
ring = [(math.cos(a / 7), math.sin(a / 7), (a % 5) / 5) for a in range(44)]
put("point_cloud", "cylinder.xyz", "".join("%.4f %.4f %.4f\n" % p for p in ring))
put("point_cloud", "with_normals.xyz", "".join("%.4f %.4f %.4f %.4f %.4f 0\n" % (p + p[:2]) for p in ring))
put("point_cloud", "short.xyz", "0 0 0\n1 0 0\n0 1 0\n")

# Label tables: MRIcron's, ITK-SNAP's, 3D Slicer's.
with open("/usr/share/mricron/templates/aal.nii.txt") as f:
    put("label_table", "aal.nii.txt", "".join(f.readlines()[:12]))
put("label_table", "snap.label", '# ITK-SNAP Label Description File\n'
    '    0     0    0    0        0  0  0    "Clear Label"\n'
    '    5   255    0    0        1  1  1    "Left kidney"\n')
put("label_table", "slicer.ctbl", "# Color table file\n# 3 values\n0 Background 0 0 0 0\n"
    "1 liver 221 130 101 255\n2 right_kidney 185 102 83 255\n")
put("label_table", "slicer56.csv", "LabelValue,Name,Color_R,Color_G,Color_B,Color_A\n"
    "1,liver,221,130,101,255\n2,\"kidney, left\",185,102,83,255\n3,,1,2,3,255\n")


# Volumes: the first byte picks the format (0 .nii, 1 .nii.gz, 2 .nrrd, 3 .mha; +4 reads as
# intensities).
def nifti(dims, datatype, bitpix, data, pixdim=(1, 1, 1)):
    h = bytearray(352)
    struct.pack_into("<i", h, 0, 348)
    d = [len(dims)] + list(dims) + [1] * (7 - len(dims))
    struct.pack_into("<8h", h, 40, *d)
    struct.pack_into("<hh", h, 70, datatype, bitpix)
    struct.pack_into("<8f", h, 76, 1, *pixdim, 0, 0, 0, 0)
    struct.pack_into("<f", h, 108, 352)  # vox_offset
    struct.pack_into("<f", h, 112, 1)  # scl_slope
    struct.pack_into("<h", h, 254, 1)  # sform_code
    struct.pack_into("<4f", h, 280, pixdim[0], 0, 0, 0)
    struct.pack_into("<4f", h, 296, 0, pixdim[1], 0, 0)
    struct.pack_into("<4f", h, 312, 0, 0, pixdim[2], 0)
    h[344:348] = b"n+1\0"
    return bytes(h) + data


labels = bytes([0] * 21 + [1, 2] + [0] * 41)
put("volume", "labels.nii", b"\x00" + nifti((4, 4, 4), 2, 8, labels, (1, 1, 2.5)))
put("volume", "labels.nii.gz", b"\x01" + gzip.compress(nifti((4, 4, 4), 2, 8, labels), mtime=0))
put("volume", "labels.nrrd", b"\x02" + b"NRRD0004\ntype: uint8\ndimension: 3\nspace: left-posterior-superior\n"
    b"sizes: 4 4 4\nspace directions: (1,0,0) (0,1,0) (0,0,2)\nencoding: raw\nspace origin: (0,0,0)\n\n" + labels)
# A layered segmentation, as 3D Slicer writes overlapping segments: two layers a voxel.
layered = bytes(b for pair in zip(labels, reversed(labels)) for b in pair)
put("volume", "layered.nrrd", b"\x02" + b"NRRD0004\ntype: uint8\ndimension: 4\nspace: left-posterior-superior\n"
    b"sizes: 2 4 4 4\nspace directions: none (1,0,0) (0,1,0) (0,0,2)\nkinds: list domain domain domain\n"
    b"encoding: raw\nspace origin: (0,0,0)\nSegment0_LabelValue:=1\nSegment0_Layer:=0\nSegment0_Name:=a\n"
    b"Segment1_LabelValue:=2\nSegment1_Layer:=1\nSegment1_Name:=b\n\n" + layered)
put("volume", "labels.mha", b"\x03" + b"ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementSpacing = 1 1 1\n"
    b"ElementType = MET_UCHAR\nElementDataFile = LOCAL\n" + labels)
ct = b"".join(struct.pack("<f", v) for v in [-1000.0] * 30 + [400.0] * 4 + [-1000.0] * 30)
put("volume", "ct.nii", b"\x04" + nifti((4, 4, 4), 16, 32, ct))
put("volume", "ct.nrrd", b"\x06" + b"NRRD0004\ntype: float\ndimension: 3\nsizes: 4 4 4\nendian: little\nencoding: gzip\n\n" +
    gzip.compress(ct, mtime=0))
put("volume", "ct.mha", b"\x87" + b"ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementType = MET_FLOAT\n"
    b"ElementDataFile = LOCAL\n" + ct)


def inr(fields, data):
    """An INRIMAGE-4 file as CGAL writes one: the header padded to 256 bytes, then the data."""
    h = "#INRIMAGE-4#{\n" + fields
    h += "\n" * (252 - len(h)) + "##}\n"
    return h.encode() + data


# INRIMAGE: the first byte picks .inr (even) or .inr.gz (odd), labels or intensities (bit 1).
inr_fields = "XDIM=4\nYDIM=4\nZDIM=4\nVDIM=1\nTYPE={}\nPIXSIZE={} bits\nSCALE=2**0\nCPU={}\nVX=1\nVY=1\nVZ=2.5\n"
put("inr", "labels.inr", b"\x00" + inr(inr_fields.format("unsigned fixed", 8, "decm"), labels))
put("inr", "labels.inr.gz", b"\x01" + gzip.compress(inr(inr_fields.format("unsigned fixed", 8, "decm") +
    "TX=-10\nTY=5.5\nTZ=0\n", labels), mtime=0))
put("inr", "labels16.inr", b"\x00" + inr(inr_fields.format("signed fixed", 16, "sun"),
    b"".join(struct.pack(">h", v) for v in labels)))
put("inr", "ct.inr", b"\x02" + inr(inr_fields.format("float", 32, "pc"), ct))
put("inr", "ct64.inr.gz", b"\x83" + gzip.compress(inr(inr_fields.format("float", 64, "sgi"),
    b"".join(struct.pack(">d", v) for v in [-1000.0] * 30 + [400.0] * 4 + [-1000.0] * 30)), mtime=0))

# A NIfTI whose sform shears, which ITK 5.2 refuses and Fabrica reads itself.
sheared = bytearray(nifti((4, 4, 4), 2, 8, labels, (1, 1, 2.5)))
struct.pack_into("<4f", sheared, 280, 1, 0.3, 0, -2)
struct.pack_into("<4f", sheared, 296, 0, 1, 0.2, 3)
put("volume", "sheared.nii", b"\x00" + bytes(sheared))

# A multi-label NIfTI naming its labels in a header extension, as TotalSegmentator does (code 0,
# a CaretExtension's LabelTable), the voxels after it.
xml = (b'<?xml version="1.0" encoding="UTF-8"?><CaretExtension><VolumeInformation Index="0">'
       b'<LabelTable><Label Key="1" Red="1" Green="0" Blue="0" Alpha="1"><![CDATA[spleen]]></Label>'
       b'<Label Key="2" Red="0" Green="0.5" Blue="1" Alpha="1"><![CDATA[liver]]></Label>'
       b'</LabelTable></VolumeInformation></CaretExtension>')
xml += b"\0" * ((-len(xml) - 8) % 16)
extended = bytearray(nifti((4, 4, 4), 2, 8, b""))
extended[348] = 1  # extensions follow
extended += struct.pack("<ii", len(xml) + 8, 0) + xml
struct.pack_into("<f", extended, 108, len(extended))  # vox_offset: after the extension
put("volume", "labels-extension.nii", b"\x00" + bytes(extended) + labels)


def mgh(dims, kind, data, good=True):
    """A FreeSurfer MGH file: the 284-byte big-endian header, then the voxels."""
    h = bytearray(284)
    struct.pack_into(">iiiiiii", h, 0, 1, *dims, 1, kind, 0)
    struct.pack_into(">h", h, 28, 1 if good else 0)
    if good:
        struct.pack_into(">3f", h, 30, 1, 1, 2.5)
        struct.pack_into(">9f", h, 42, -1, 0, 0, 0, 0, -1, 0, 1, 0)
        struct.pack_into(">3f", h, 78, 10, -5, 3)
    return bytes(h) + data


# MGH: the first byte picks .mgh (even) or .mgz (odd), labels or intensities (bit 1).
put("mgh", "labels.mgh", b"\x00" + mgh((4, 4, 4), 0, labels))
put("mgh", "labels.mgz", b"\x01" + gzip.compress(mgh((4, 4, 4), 1,
    b"".join(struct.pack(">i", v) for v in labels)), mtime=0))
put("mgh", "labels16.mgh", b"\x00" + mgh((4, 4, 4), 4, b"".join(struct.pack(">h", v) for v in labels),
    good=False))
put("mgh", "ct.mgz", b"\x83" + gzip.compress(mgh((4, 4, 4), 3,
    b"".join(struct.pack(">f", v) for v in [-1000.0] * 30 + [400.0] * 4 + [-1000.0] * 30)), mtime=0))

# Meshes: the first byte picks the format (0 .obj, 1 .off, 2 .ply, 3 .stl).
put("mesh", "tetra.obj", "\x00# tetrahedron\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
    "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n")
put("mesh", "quads.obj", "\x00v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1 4//1\n")
put("mesh", "cube.off", "\x01OFF\n8 6 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
    "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7\n")
put("mesh", "coloured.off", "\x01# Geomview OFF\nCOFF 4 4 6 # counts on the header line\n0 0 0 1 0 0 1\n"
    "1 0 0 0 1 0 1\n0 1 0 0 0 1 1\n# the last vertex\n0 0 1 0.5 0.5 0.5 1\n3 0 2 1 255 0 0\n"
    "3 0 1 3 0.5 0.5 0.5 1\n3 0 3 2 7\n3 1 2 3\n")
put("mesh", "homogeneous.off", "\x014OFF\n4 4\n0 0 0 1\n2 0 0 2\n0 0.5 0 0.5\n0 0 -1 -1\n"
    "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n")
put("mesh", "tetra.ply", "\x02ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
    "property float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n"
    "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n")
put("mesh", "tri.stl", "\x03solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
    "vertex 0 1 0\nendloop\nendfacet\nendsolid t\n")
put("mesh", "tri_binary.stl", b"\x03" + b"\0" * 80 + struct.pack("<I", 1) +
    struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0))

# Exports: two cut points, then the names and the title.
for name, data in {
    "plain": b"\x0b\x07hippocampusskinscenes/brain.toml",
    "quotes": b'\x08\x0a"a"\\b\nc#declare X=1;\n"*/ /*\r\n',
    "markup": b"\x14\x0e</g><script>x</script>&amp;]]><!--title&lt;",
    "utf8": "\x08\x06Gehirn\u00e4\u00df\u043c\u043e\u0437\u0433\u8133".encode(),
    "bytes": b"\x04\x04\xff\xfe\x00\x01\x1b[31m\x7f\xc3(t",
}.items():
    put("export", name, data)
