# blender -b --factory-startup --python blender_import_gltf.py -- FILE.glb FRAME
# Imports FILE with Blender's glTF importer (bpy.ops.import_scene.gltf) into an empty scene, sets
# the scene to FRAME and prints one line "MIMIC_JSON {...}": the actions, the NLA tracks they
# are stashed in, the scene's fps (the importer keys a glTF time t at frame t * scene fps), every
# mesh object's shape-key values at FRAME, and every object's rotation quaternion at FRAME.
import json
import sys

import bpy
import numpy

# Debian 12's Blender 3.4.1 glTF importer still uses numpy.bool, which numpy 1.24 (Debian's
# python3-numpy) removed; the alias restores what it meant (the builtin bool).
if "bool" not in numpy.__dict__:
    numpy.bool = bool

args = sys.argv[sys.argv.index("--") + 1:]
path, frame = args[0], int(args[1])
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=path)
scene = bpy.context.scene
scene.frame_set(frame)
out = {
    "actions": sorted(a.name for a in bpy.data.actions),
    "fps": scene.render.fps,
    "fps_base": scene.render.fps_base,
    "frame": scene.frame_current,
    "nla_tracks": {},
    "shape_keys": {},
    "rotations": {},
}
for ob in bpy.data.objects:
    ob_rot = ob.matrix_world.to_quaternion()
    out["rotations"][ob.name] = [ob_rot.w, ob_rot.x, ob_rot.y, ob_rot.z]
    holders = [ob] + ([ob.data.shape_keys] if ob.type == "MESH" and ob.data.shape_keys else [])
    for h in holders:
        if h.animation_data:
            out["nla_tracks"][h.name] = [t.name for t in h.animation_data.nla_tracks]
    if ob.type == "MESH" and ob.data.shape_keys:
        out["shape_keys"][ob.name] = {
            kb.name: kb.value for kb in ob.data.shape_keys.key_blocks[1:]}
print("MIMIC_JSON " + json.dumps(out), flush=True)
