# Imports a .glb into an empty Blender scene and prints its actions, each one's shape-key
# curves' value at a time, and the armature's bones:
#   RESULT {"actions": [names], "keys": {action: {shape key: value at TIME_S}}, "bones": [...]}
# Usage: blender -b --factory-startup --python-exit-code 1 --python blender_shape_keys.py --
#          FILE TIME_S
import json
import sys

import bpy
import numpy

numpy.bool = bool  # Debian's numpy 1.24 dropped numpy.bool, which Blender 3.4's importer uses.

path, time_s = sys.argv[sys.argv.index("--") + 1:][:2]
time_s = float(time_s)
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=path, import_shading="SMOOTH")
scene = bpy.context.scene
fps = scene.render.fps / scene.render.fps_base
keys = {}
frame = None
for action in bpy.data.actions:
    values = {}
    for fcurve in action.fcurves:
        # The take's first key is its time 0.
        frame = fcurve.keyframe_points[0].co[0] + time_s * fps
        if fcurve.data_path.startswith('key_blocks["') and fcurve.data_path.endswith('"].value'):
            values[fcurve.data_path.split('"')[1]] = fcurve.evaluate(frame)
    keys[action.name] = values
bones = []
for o in bpy.data.objects:
    if o.type == "ARMATURE":
        bones += [b.name for b in o.data.bones]
meshes = [o.name for o in bpy.data.objects if o.type == "MESH"]
print("RESULT " + json.dumps({"actions": [a.name for a in bpy.data.actions], "keys": keys,
                              "bones": bones, "meshes": meshes, "frame": frame}))
