# Headless entry point that `fabrica export blender --render` runs:
#   blender -b --factory-startup --python render.py -- BUNDLE OUT.png [--samples N]
#           [--blend OUT.blend] [--import-only] [--counts]
# Imports BUNDLE into the empty scene with the add-on and renders it with Cycles on the CPU.
# Every argument is data; errors are one line "fabrica: error: ..." and exit status 2.

import argparse
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import bpy  # noqa: E402

from fabrica_blender import importer  # noqa: E402


def main(argv):
    p = argparse.ArgumentParser(prog="fabrica_blender/render.py")
    p.add_argument("bundle")
    p.add_argument("output")
    p.add_argument("--samples", type=int, default=32)
    p.add_argument("--blend")
    p.add_argument("--import-only", action="store_true")
    p.add_argument("--counts", action="store_true", help="print the instances per object")
    a = p.parse_args(argv)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    summary = importer.load(a.bundle, scene, samples=max(1, a.samples))
    for w in summary["warnings"]:
        print("fabrica: warning: " + w)
    print("fabrica: imported %d disks in %d objects (%.2f s)" % (summary["disks"], len(summary["objects"]), summary["seconds"]))
    sys.stdout.flush()
    if a.counts:
        # Each object is evaluated in the view layer that renders it.
        counts = {}
        for layer in scene.view_layers:
            with bpy.context.temp_override(view_layer=layer):
                depsgraph = bpy.context.evaluated_depsgraph_get()
            seen = {}
            for inst in depsgraph.object_instances:
                if inst.is_instance and inst.parent is not None:
                    key = inst.parent.original.name
                    seen[key] = seen.get(key, 0) + 1
            for key, n in seen.items():
                counts[key] = max(counts.get(key, 0), n)
        objects = {o.name: {"pass": o.get("fabrica_pass"), "disks": o.get("fabrica_disks"),
                            "vertices": len(o.data.vertices), "instances": counts.get(o.name, 0),
                            "collection": o.users_collection[0].name}
                   for o in scene.objects if o.get("fabrica_pass")}
        print("fabrica: counts " + json.dumps(objects, sort_keys=True))
    if a.blend:
        bpy.ops.wm.save_as_mainfile(filepath=a.blend, check_existing=False, compress=False)
    if a.import_only:
        return
    t0 = time.perf_counter()
    bpy.ops.render.render(write_still=False)
    bpy.data.images["Render Result"].save_render(a.output, scene=scene)
    print("fabrica: rendered %s (%.2f s)" % (a.output, time.perf_counter() - t0))


if __name__ == "__main__":
    args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    try:
        main(args)
    except importer.BundleError as e:
        print("fabrica: error: %s" % e)
        sys.stdout.flush()
        sys.exit(2)
