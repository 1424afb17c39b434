"""Builds a small scene in Blender and exports it as glTF 2.0 the way a Blender user would:
a textured plane (a generated 16 x 16 checker image), a metallic sphere with smooth normals,
a camera and a point light; written as OUT/blender_scene.gltf (+ .bin + the PNG) and as
OUT/blender_scene.glb, with OUT/blender_reference.json: where Blender's camera sees the
objects at the export resolution.

Run headless through scripts/blender/export_scenes.sh (Debian's `blender` package):

    blender --background --factory-startup --python scripts/blender/export_scenes.py -- OUT

The reference JSON holds, in pixels from the image's top-left corner (x right, y down):
  - "points": named world points (the sphere's centre, the plane's four corners) as
    bpy_extras.object_utils.world_to_camera_view projects them;
  - "masks": per object, the pixels whose centre ray from Blender's camera (through its view
    frame, Camera.view_frame) hits that object first (scene.ray_cast): their count and
    centroid, and the bounding box of the pixels hit;
  - the resolution, the camera's lens and sensor, and the Blender version.
tests/camera_blender_test.cpp loads both exports, renders them and compares.
"""
import json
import os
import shutil
import sys
import tempfile

import bpy
from bpy_extras.object_utils import world_to_camera_view
from mathutils import Vector

WIDTH, HEIGHT = 192, 108  # the export resolution: glTF aspectRatio 16:9


def reset():
    bpy.ops.wm.read_factory_settings(use_empty=True)


def checker_image(work_dir):
    """A 16 x 16 two-colour checker (4 x 4 texel squares), saved as PNG and reloaded (the
    exporter writes it beside the .gltf under its file name)."""
    size = 16
    img = bpy.data.images.new("checker", size, size, alpha=False)
    px = []
    for j in range(size):
        for i in range(size):
            on = ((i // 4) + (j // 4)) % 2 == 0
            px += [0.9, 0.75, 0.2, 1.0] if on else [0.1, 0.3, 0.8, 1.0]
    img.pixels = px
    path = os.path.join(work_dir, "checker.png")
    img.filepath_raw = path
    img.file_format = "PNG"
    img.save()
    bpy.data.images.remove(img)
    img = bpy.data.images.load(path)
    img.name = "checker"
    return img


def textured_material(img):
    mat = bpy.data.materials.new("checker plane")
    mat.use_nodes = True
    nodes = mat.node_tree.nodes
    bsdf = nodes["Principled BSDF"]
    bsdf.inputs["Metallic"].default_value = 0.0
    bsdf.inputs["Roughness"].default_value = 0.8
    tex = nodes.new("ShaderNodeTexImage")
    tex.image = img
    tex.interpolation = "Closest"
    mat.node_tree.links.new(tex.outputs["Color"], bsdf.inputs["Base Color"])
    return mat


def metal_material():
    mat = bpy.data.materials.new("gold sphere")
    mat.use_nodes = True
    bsdf = mat.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (0.95, 0.7, 0.3, 1.0)
    bsdf.inputs["Metallic"].default_value = 1.0
    bsdf.inputs["Roughness"].default_value = 0.25
    return mat


def build(work_dir):
    reset()
    scene = bpy.context.scene
    scene.render.resolution_x = WIDTH
    scene.render.resolution_y = HEIGHT
    scene.render.resolution_percentage = 100

    img = checker_image(work_dir)

    bpy.ops.mesh.primitive_plane_add(size=4.0, location=(0.0, 0.0, 0.0))
    plane = bpy.context.active_object
    plane.name = "plane"
    plane.data.materials.append(textured_material(img))

    bpy.ops.mesh.primitive_uv_sphere_add(segments=32, ring_count=16, radius=0.6, location=(0.4, -0.3, 0.6))
    sphere = bpy.context.active_object
    sphere.name = "sphere"
    bpy.ops.object.shade_smooth()
    sphere.data.materials.append(metal_material())

    cam_data = bpy.data.cameras.new("blender camera")
    cam_data.lens = 35.0
    cam_data.sensor_width = 36.0
    cam_data.sensor_fit = "AUTO"
    cam = bpy.data.objects.new("camera", cam_data)
    scene.collection.objects.link(cam)
    cam.location = (3.2, -4.6, 2.9)
    target = Vector((0.1, 0.0, 0.3))
    cam.rotation_mode = "QUATERNION"
    cam.rotation_quaternion = (target - cam.location).to_track_quat("-Z", "Y")
    scene.camera = cam

    light_data = bpy.data.lights.new("lamp", type="POINT")
    light_data.energy = 800.0
    light = bpy.data.objects.new("lamp", light_data)
    scene.collection.objects.link(light)
    light.location = (-1.5, -2.0, 4.0)

    bpy.context.view_layer.update()
    return scene, cam, plane, sphere


def pixel(scene, cam, co):
    v = world_to_camera_view(scene, cam, co)  # x, y in [0, 1] from the bottom-left, z the depth
    return [v.x * WIDTH, (1.0 - v.y) * HEIGHT]


def masks(scene, cam, objects):
    """Per object: the pixels whose centre ray from the camera hits it first."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    frame = cam.data.view_frame(scene=scene)  # camera space: top-right, bottom-right, bottom-left, top-left
    tr, br, bl, tl = frame
    m = cam.matrix_world
    origin = m.translation
    stats = {o.name: {"count": 0, "sx": 0.0, "sy": 0.0, "x0": WIDTH, "y0": HEIGHT, "x1": -1, "y1": -1}
             for o in objects}
    for j in range(HEIGHT):
        v = (j + 0.5) / HEIGHT
        for i in range(WIDTH):
            u = (i + 0.5) / WIDTH
            local = tl + (tr - tl) * u + (bl - tl) * v
            direction = (m.to_3x3() @ local).normalized()
            hit, _, _, _, obj, _ = scene.ray_cast(depsgraph, origin, direction)
            if not hit or obj is None or obj.name not in stats:
                continue
            s = stats[obj.name]
            s["count"] += 1
            s["sx"] += i + 0.5
            s["sy"] += j + 0.5
            s["x0"], s["y0"] = min(s["x0"], i), min(s["y0"], j)
            s["x1"], s["y1"] = max(s["x1"], i), max(s["y1"], j)
    out = {}
    for name, s in stats.items():
        n = s["count"]
        out[name] = {"pixels": n,
                     "centroid": [s["sx"] / n, s["sy"] / n] if n else None,
                     "bbox": [s["x0"], s["y0"], s["x1"] + 1, s["y1"] + 1]}
    return out


def export(out_dir, scene, cam, plane, sphere):
    common = dict(export_cameras=True, export_lights=True, export_yup=True, export_apply=True,
                  export_normals=True, export_texcoords=True, export_materials="EXPORT")
    gltf = os.path.join(out_dir, "blender_scene.gltf")
    bpy.ops.export_scene.gltf(filepath=gltf, export_format="GLTF_SEPARATE", **common)
    bpy.ops.export_scene.gltf(filepath=os.path.join(out_dir, "blender_scene.glb"), export_format="GLB", **common)

    half = 2.0  # the plane's half size
    corners = {"plane corner (-x, -y)": (-half, -half, 0.0), "plane corner (+x, -y)": (half, -half, 0.0),
               "plane corner (+x, +y)": (half, half, 0.0), "plane corner (-x, +y)": (-half, half, 0.0)}
    points = {"sphere centre": pixel(scene, cam, sphere.location)}
    for name, co in corners.items():
        points[name] = pixel(scene, cam, plane.matrix_world @ Vector(co))
    ref = {
        "generator": "scripts/blender/export_scenes.py",
        "blender": bpy.app.version_string,
        "resolution": [WIDTH, HEIGHT],
        "camera": {"lens_mm": cam.data.lens, "sensor_width_mm": cam.data.sensor_width,
                   "sensor_fit": cam.data.sensor_fit, "location": list(cam.location)},
        "points": points,
        "masks": masks(scene, cam, [plane, sphere]),
        "note": "pixels from the image's top-left corner, x right, y down; Blender Z-up world (glTF: Y-up)",
    }
    with open(os.path.join(out_dir, "blender_reference.json"), "w") as f:
        json.dump(ref, f, indent=1)
        f.write("\n")


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(argv) != 1:
        raise SystemExit("usage: blender --background --factory-startup --python export_scenes.py -- OUT_DIR")
    out_dir = os.path.abspath(argv[0])
    os.makedirs(out_dir, exist_ok=True)
    work_dir = tempfile.mkdtemp(prefix="stokes_blender_")
    try:
        scene, cam, plane, sphere = build(work_dir)
        export(out_dir, scene, cam, plane, sphere)
    finally:
        shutil.rmtree(work_dir)


main()
