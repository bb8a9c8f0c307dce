# Fabrica's Blender add-on: File > Import > Fabrica illustration brings a bundle written by
# `fabrica export blender` (manifest.json and .npy arrays) into the scene: one point object per
# object and pass whose disks Geometry Nodes instance, flat emission materials, the camera and
# light of Fabrica's view, collections by role, and view layers and a compositor tree that
# reproduce Fabrica's transparency order. Scripts call bpy.ops.import_scene.fabrica(filepath=...)
# or fabrica_blender.importer.load(folder). The bundle is read as data only.

bl_info = {
    "name": "Fabrica illustration",
    "author": "Fabrica",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "File > Import > Fabrica illustration",
    "description": "Point-based medical illustrations (silhouette, occluder and halftone disks)",
    "category": "Import-Export",
}

import os

import bpy
from bpy.props import BoolProperty, IntProperty, StringProperty
from bpy_extras.io_utils import ImportHelper

from . import importer


class IMPORT_SCENE_OT_fabrica(bpy.types.Operator, ImportHelper):
    """Import a Fabrica illustration bundle (its manifest.json)"""

    bl_idname = "import_scene.fabrica"
    bl_label = "Import Fabrica illustration"
    bl_options = {"REGISTER", "UNDO"}

    filename_ext = ".json"
    filter_glob: StringProperty(default="manifest.json;*.json", options={"HIDDEN"})
    setup_render: BoolProperty(
        name="Set up rendering",
        description="Also set this scene up to render as Fabrica draws: Cycles, the image size, "
        "Standard colour management, view layers and the compositor's nodes (replaced)",
        default=True,
    )
    samples: IntProperty(name="Cycles samples", default=32, min=1, max=65536)

    def execute(self, context):
        path = self.filepath
        folder = path if os.path.isdir(path) else os.path.dirname(path)
        try:
            summary = importer.load(folder, context.scene, samples=self.samples, setup_render=self.setup_render)
        except importer.BundleError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        for w in summary["warnings"]:
            self.report({"WARNING"}, w)
        self.report({"INFO"}, "Fabrica: %d disks in %d objects" % (summary["disks"], len(summary["objects"])))
        return {"FINISHED"}


def menu_func_import(self, context):
    self.layout.operator(IMPORT_SCENE_OT_fabrica.bl_idname, text="Fabrica illustration (manifest.json)")


def register():
    bpy.utils.register_class(IMPORT_SCENE_OT_fabrica)
    bpy.types.TOPBAR_MT_file_import.append(menu_func_import)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(menu_func_import)
    bpy.utils.unregister_class(IMPORT_SCENE_OT_fabrica)
