# Imports a .glb or .bvh into an empty Blender scene and prints what the export tests compare:
#   RESULT {"actions": {name: {bone: keyframe count}}, "frames": [...], "delta": {...}}
# where "delta" is the bone's rotation relative to its rest pose and to its parent's motion, in
# Blender's armature axes, evaluated at keyframe KEY of that bone: [w, x, y, z], plus the key's
# frame and the scene's fps.
# Usage: blender -b --factory-startup --python-exit-code 1 --python blender_check.py --
#          FORMAT FILE BONE KEY
import builtins
import json
import sys

import bpy
import numpy

# Debian's numpy 1.24 dropped numpy.bool, which Blender 3.4's glTF importer still uses.
numpy.bool = bool

fmt, path, bone_name, key_index = sys.argv[sys.argv.index("--") + 1:][:4]
key_index = int(key_index)

bpy.ops.wm.read_factory_settings(use_empty=True)
if fmt == "glb":
    bpy.ops.import_scene.gltf(filepath=path, import_shading="SMOOTH")
else:
    # Blender 3.4's BVH importer opens files with mode 'rU', which Python 3.11 rejects.
    real_open = builtins.open

    def open_without_u(file, mode="r", *args, **kwargs):
        return real_open(file, mode.replace("U", ""), *args, **kwargs)

    builtins.open = open_without_u
    try:
        bpy.ops.import_anim.bvh(filepath=path, update_scene_fps=True, update_scene_duration=True)
    finally:
        builtins.open = real_open

armature = next(o for o in bpy.data.objects if o.type == "ARMATURE")
actions = {}
for action in bpy.data.actions:
    counts = {}
    for fcurve in action.fcurves:
        # data_path is like pose.bones["jaw"].rotation_quaternion
        if "rotation" not in fcurve.data_path:
            continue
        name = fcurve.data_path.split('"')[1]
        counts[name] = max(counts.get(name, 0), len(fcurve.keyframe_points))
    actions[action.name] = counts

action = armature.animation_data.action
curve = next(f for f in action.fcurves
             if f.data_path.startswith('pose.bones["%s"].rotation' % bone_name))
frames = [k.co[0] for k in curve.keyframe_points]
frame = frames[key_index]
scene = bpy.context.scene
scene.frame_set(int(frame), subframe=frame - int(frame))
bpy.context.view_layer.update()

pose_bone = armature.pose.bones[bone_name]
bone = pose_bone.bone


def delta(pb):
    # posed armature-space rotation times the inverse of the rest one
    return pb.matrix.to_quaternion() @ pb.bone.matrix_local.to_quaternion().inverted()


q = delta(pose_bone)
if pose_bone.parent is not None:
    q = delta(pose_bone.parent).inverted() @ q
result = {
    "actions": actions,
    "frames": frames[:3],
    "fps": scene.render.fps / scene.render.fps_base,
    "delta": [q.w, q.x, q.y, q.z],
}
print("RESULT " + json.dumps(result))
