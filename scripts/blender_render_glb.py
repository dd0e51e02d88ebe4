# A picture of a drape .glb frame, rendered by Blender headless (Cycles on the CPU):
#   blender -b --factory-startup --python scripts/blender_render_glb.py -f 240 -- RUN/cloth.glb OUT-####.png
# (the README's docs/images/glb-blender.png). Arguments after "--": the .glb and the picture,
# whose #### Blender replaces by the frame number.
import math
import sys

import bpy

glb, png = sys.argv[sys.argv.index("--") + 1:][:2]
bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.fps = 60  # the glTF importer keys frame k at k / fps seconds
bpy.ops.import_scene.gltf(filepath=glb, import_shading="SMOOTH")  # see tests/blender/
for obj in scene.objects:
    mat = bpy.data.materials.new(obj.name)
    mat.diffuse_color = (0.78, 0.22, 0.20, 1) if obj.name.startswith("cloth") else (0.8, 0.8, 0.8, 1)
    mat.use_nodes = True
    mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = mat.diffuse_color
    obj.data.materials.clear()
    obj.data.materials.append(mat)
bpy.ops.object.camera_add(location=(2.2, -2.6, 1.9), rotation=(math.radians(62), 0, math.radians(40)))
scene.camera = bpy.context.object
bpy.ops.object.light_add(type="SUN", rotation=(math.radians(40), math.radians(20), 0))
bpy.context.object.data.energy = 4.0
scene.world = bpy.data.worlds.new("sky")
scene.world.color = (0.6, 0.65, 0.7)
scene.render.engine = "CYCLES"
scene.cycles.samples = 16
scene.cycles.use_denoising = False  # Debian builds Cycles without OpenImageDenoise
scene.render.resolution_x, scene.render.resolution_y = 480, 270
scene.render.image_settings.file_format = "PNG"
scene.render.filepath = png
scene.render.use_file_extension = False
