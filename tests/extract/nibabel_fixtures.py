#!/usr/bin/python3
"""NIfTI files written by nibabel (Debian's python3-nibabel), the oracle of the NIfTI geometry
tests, and the affine nibabel places each with (its documented rule: the sform where
sform_code > 0, else the qform where qform_code > 0, else a default from pixdim).

    nibabel_fixtures.py write DIR     writes DIR/NAME.nii.gz; prints per file
                                      NAME QCODE SCODE, then 12 numbers: the first three rows
                                      of the affine nibabel takes, then 12 of the qform
    nibabel_fixtures.py mgh DIR       writes FreeSurfer volumes (.mgz, .mgh) and prints per file
                                      NAME and the affine's first three rows
    nibabel_fixtures.py masks DIR     writes folders of masks: DIR/masks (liver, spleen,
                                      kidney_left), DIR/mismatch, DIR/twolabels
    nibabel_fixtures.py multilabel DIR  writes multi-label files with their names and colours in a
                                      header extension, as TotalSegmentator does: DIR/ts.nii.gz
                                      (code 0), DIR/caret.nii (code 30), DIR/badxml.nii.gz,
                                      DIR/badkey.nii.gz, and DIR/other.nii.gz (an extension
                                      that is no label table, a table beside)
    nibabel_fixtures.py centres FILE...
                                      prints per file the lowest non-zero label and the centre
                                      of its voxels in RAS mm, as nibabel places them
"""
import sys

import nibabel as nib
import numpy as np


def rotation(axis, degrees):
    a = np.radians(degrees)
    c, s = np.cos(a), np.sin(a)
    i, j = [(1, 2), (0, 2), (0, 1)][axis]
    r = np.eye(3)
    r[i, i], r[i, j], r[j, i], r[j, j] = c, -s, s, c
    return r


def affine(rot, zooms, offset):
    m = np.eye(4)
    m[:3, :3] = rot @ np.diag(zooms)
    m[:3, 3] = offset
    return m


def volume():
    # A labelled block off-centre, so a wrong transform moves it.
    data = np.zeros((20, 16, 12), dtype=np.uint8)
    data[3:9, 4:10, 2:7] = 1
    data[12:16, 9:14, 6:11] = 2
    return data


def write(folder):
    rot = rotation(2, 30) @ rotation(0, -15)
    placed = affine(rot, (0.8, 1.1, 2.5), (-31.5, 12.25, 40.0))
    other = affine(rotation(1, 20) @ rot, (0.8, 1.1, 2.5), (60.0, -80.0, 5.5))
    shear = placed.copy()
    shear[:3, :3] = shear[:3, :3] @ np.array([[1, 0.2, 0], [0, 1, 0.1], [0, 0, 1]])
    cases = {
        # name: (qform, qform_code, sform, sform_code)
        "both_agree": (placed, 1, placed, 1),
        "disagree": (other, 2, placed, 4),
        "sform_only": (None, 0, placed, 2),
        "qform_only": (placed, 1, None, 0),
        "sheared_sform": (placed, 1, shear, 2),
        "flipped": (affine(np.diag([-1, 1, -1]) @ rot, (1.0, 1.0, 1.0), (5, 6, 7)), 1,
                    affine(np.diag([-1, 1, -1]) @ rot, (1.0, 1.0, 1.0), (5, 6, 7)), 1),
    }
    for name, (q, qc, s, sc) in cases.items():
        img = nib.Nifti1Image(volume(), None)
        img.set_qform(q, code=qc)
        img.set_sform(s, code=sc)
        nib.save(img, f"{folder}/{name}.nii.gz")
        back = nib.load(f"{folder}/{name}.nii.gz")
        qform = back.header.get_qform()
        print(name, qc, sc, " ".join(f"{v:.9g}" for v in back.affine[:3].ravel()),
              " ".join(f"{v:.9g}" for v in qform[:3].ravel()))


def centres(files):
    for f in files:
        img = nib.load(f)
        data = np.asanyarray(img.dataobj)
        labels = np.unique(data)
        label = int(labels[labels != 0][0])
        ijk = np.argwhere(data == label).mean(axis=0)
        world = img.affine @ np.append(ijk, 1.0)
        print(f, label, " ".join(f"{v:.9g}" for v in world[:3]))


def write_mgh(folder):
    # FreeSurfer volumes as nibabel writes them: .mgz and .mgh, uint8, int16, int32 and float
    # voxels, rotated, anisotropic, off-origin; one of two frames, which Fabrica refuses.
    rot = rotation(2, -25) @ rotation(1, 10)
    placed = affine(rot, (0.9, 1.2, 1.5), (-12.5, 30.0, -8.25))
    for name, dtype in (("labels_u8.mgz", np.uint8), ("labels_i16.mgh", np.int16),
                        ("labels_i32.mgz", np.int32), ("values_f32.mgz", np.float32)):
        img = nib.MGHImage(volume().astype(dtype), placed)
        nib.save(img, f"{folder}/{name}")
        back = nib.load(f"{folder}/{name}")
        print(name, " ".join(f"{v:.9g}" for v in back.affine[:3].ravel()))
    frames = np.stack([volume(), volume()], axis=-1).astype(np.int32)
    nib.save(nib.MGHImage(frames, placed), f"{folder}/frames.mgz")


def write_masks(folder):
    # A folder of masks as TotalSegmentator writes them, one structure a file on one grid (its
    # masks are uint8 0/1); the kidney overlaps the liver by 2 x 2 x 2 voxels. Beside it, folders
    # with a mask of another grid and a file of two labels.
    import os
    placed = affine(rotation(2, 15), (0.8, 0.8, 2.0), (-20.0, 10.0, 30.0))
    blocks = {"liver": (slice(2, 9), slice(3, 9), slice(1, 6)),
              "spleen": (slice(12, 17), slice(2, 7), slice(4, 9)),
              "kidney_left": (slice(7, 11), slice(7, 12), slice(4, 8))}
    for sub in ("masks", "mismatch", "twolabels"):
        os.makedirs(f"{folder}/{sub}", exist_ok=True)
    for name, b in blocks.items():
        data = np.zeros((20, 16, 12), dtype=np.uint8)
        data[b] = 1
        nib.save(nib.Nifti1Image(data, placed), f"{folder}/masks/{name}.nii.gz")
        nib.save(nib.Nifti1Image(data, placed), f"{folder}/mismatch/{name}.nii.gz")
        data[b] = 3
        data[0, 0, 0] = 4
        nib.save(nib.Nifti1Image(data, placed), f"{folder}/twolabels/{name}.nii.gz")
    moved = placed.copy()
    moved[0, 3] += 1.0
    data = np.zeros((20, 16, 12), dtype=np.uint8)
    nib.save(nib.Nifti1Image(data, moved), f"{folder}/mismatch/zz_moved.nii.gz")


def label_xml(labels):
    # TotalSegmentator's nifti_ext_header.add_label_map_to_nifti() writes this XML (a CaretExtension
    # as Connectome Workbench reads it): colours 0 to 1, each name in CDATA.
    body = "".join(f'<Label Key="{k}" Red="{r / 255}" Green="{g / 255}" Blue="{b / 255}" Alpha="1">'
                   f"<![CDATA[{name}]]></Label>\n" for k, name, (r, g, b) in labels)
    return ('<?xml version="1.0" encoding="UTF-8"?> <CaretExtension>  <Date><![CDATA[2013-07-14T05:45:09]]>'
            '</Date>   <VolumeInformation Index="0">   <LabelTable>\n' + body +
            '\n  </LabelTable>  <StudyMetaDataLinkSet>  </StudyMetaDataLinkSet>  <VolumeType>'
            '<![CDATA[Label]]></VolumeType>   </VolumeInformation></CaretExtension>\n              ')


def write_multilabel(folder):
    import os
    os.makedirs(folder, exist_ok=True)
    placed = affine(rotation(2, 10), (1.5, 1.5, 3.0), (-30.0, 12.0, 40.0))
    data = np.zeros((20, 16, 12), dtype=np.uint8)
    data[2:9, 3:9, 1:6] = 1
    data[12:17, 2:7, 4:9] = 2
    data[7:11, 10:14, 4:8] = 5
    labels = [(1, "spleen", (255, 0, 0)), (2, "kidney_right", (0, 255, 0)),
              (5, "liver & gallbladder", (255, 128, 0))]

    def save(name, xml, code=0):
        img = nib.Nifti1Image(data, placed)
        img.header.extensions.append(nib.nifti1.Nifti1Extension(code, xml.encode("utf-8")))
        nib.save(img, f"{folder}/{name}")

    save("ts.nii.gz", label_xml(labels))
    save("caret.nii", label_xml(labels[:2]), 30)
    save("badxml.nii.gz", label_xml(labels).replace("</LabelTable>", "</Label"))
    save("badkey.nii.gz", label_xml(labels).replace('Key="2"', 'Key="two"'))
    save("other.nii.gz", "<AFNI_attributes><LabelTableless/></AFNI_attributes>", 4)
    with open(f"{folder}/other.nii.txt", "w") as f:
        f.write("1 beside_one 1\n2 beside_two 2\n5 beside_five 5\n")


if __name__ == "__main__":
    if sys.argv[1] == "write":
        write(sys.argv[2])
    elif sys.argv[1] == "mgh":
        write_mgh(sys.argv[2])
    elif sys.argv[1] == "masks":
        write_masks(sys.argv[2])
    elif sys.argv[1] == "multilabel":
        write_multilabel(sys.argv[2])
    else:
        centres(sys.argv[2:])
