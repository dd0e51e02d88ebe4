# Run by Blender (`blender -b --factory-startup --python-exit-code 1 --python THIS -- RUN_DIR
# FPS F1 F2 F3`): imports RUN_DIR/cloth.glb with Blender's bundled glTF importer, and
# RUN_DIR/frame_0000.obj twice with the Mesh Cache modifier reading cloth.pc2 and cloth.mdd, then
# compares every vertex at frames F1 F2 F3 with drape's own frame_NNNN.obj, after Blender's
# axis conversion (drape and glTF are Y-up, Blender Z-up: (x, y, z) -> (x, -z, y)), within 1e-5 m.
import sys

import bpy

TOLERANCE = 1e-5  # m

args = sys.argv[sys.argv.index("--") + 1:]
run_dir, fps, frames = args[0], int(args[1]), [int(f) for f in args[2:]]


def fail(message):
    print(f"blender: FAIL: {message}")
    raise RuntimeError(message)  # --python-exit-code makes it the exit status


def drape_frame(frame):
    """Vertex positions of drape's OBJ frame, in Blender's axes."""
    out = []
    with open(f"{run_dir}/frame_{frame:04d}.obj") as f:
        for line in f:
            if line.startswith("v "):
                x, y, z = (float(v) for v in line.split()[1:4])
                out.append((x, -z, y))
    return out


def world_positions(obj):
    depsgraph = bpy.context.evaluated_depsgraph_get()
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    out = [tuple(evaluated.matrix_world @ v.co) for v in mesh.vertices]
    evaluated.to_mesh_clear()
    return out


def imported(op, **kwargs):
    before = set(bpy.data.objects)
    op(**kwargs)
    return [o for o in bpy.data.objects if o not in before]


bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.fps = fps  # the glTF importer turns seconds into frames at the scene's rate
clients = {}
# Shading "SMOOTH": Debian's Blender 3.4 with NumPy 1.24 fails in the default "NORMALS" path
# (np.bool, removed from NumPy).
glb = imported(bpy.ops.import_scene.gltf, filepath=f"{run_dir}/cloth.glb", import_shading="SMOOTH")
clients["glb"] = next(o for o in glb if o.name.startswith("cloth"))
for fmt in ("pc2", "mdd"):
    obj = imported(bpy.ops.wm.obj_import, filepath=f"{run_dir}/frame_0000.obj")[0]
    cache = obj.modifiers.new(name=fmt, type="MESH_CACHE")
    cache.cache_format = fmt.upper()
    cache.filepath = f"{run_dir}/cloth.{fmt}"
    # The cache holds drape's Y-up coordinates as the OBJ does: the importer turns the object
    # Z-up by its matrix, so the cache keeps the modifier's default axes.
    clients[fmt] = obj

worst = 0.0
for frame in frames:
    expected = drape_frame(frame)
    for name, obj in clients.items():
        # glTF keys sit at t * fps (Blender frame = drape frame); the caches count from frame 0.
        scene.frame_set(frame)
        got = world_positions(obj)
        if len(got) != len(expected):
            fail(f"{name}: {len(got)} vertices, drape has {len(expected)}")
        error = max(max(abs(a - b) for a, b in zip(p, q)) for p, q in zip(got, expected))
        worst = max(worst, error)
        print(f"blender {name} frame {frame}: vertex 0 at {tuple(round(c, 6) for c in got[0])}, "
              f"largest difference {error:.3g} m")
        if error > TOLERANCE:
            fail(f"{name} frame {frame}: off by {error:.3g} m (> {TOLERANCE} m)")
print(f"blender: glb, pc2 and mdd match drape's frames within {worst:.3g} m")
