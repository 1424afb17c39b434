#!/usr/bin/env python3
"""Writes the example scenes of docs/scene-format.md (Python stdlib only).

    python3 docs/examples/make_examples.py

Most examples are the same little stage: a floor quad, one or two sample quads tilted
towards the camera, an emitting quad overhead, and a perspective camera. Only the
materials (and, in camera_filters.gltf, the cameras' filters) differ. The sheet examples
(polarizer.gltf, sheets.gltf) are an optical bench instead: an emitting panel facing the
camera with thin sheets stacked in front of it. The quad geometry is one data-URI buffer
shared by all meshes.
"""
import base64
import json
import math
import os
import re
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def quad_buffer():
    # Unit quad in the y = 0 plane, facing +Y (counter-clockwise seen from above).
    pos = [(-1, 0, 1), (1, 0, 1), (1, 0, -1), (-1, 0, -1)]
    nrm = [(0, 1, 0)] * 4
    uv = [(0, 1), (1, 1), (1, 0), (0, 0)]
    idx = [0, 1, 2, 0, 2, 3]
    data = b"".join(struct.pack("<3f", *p) for p in pos)
    data += b"".join(struct.pack("<3f", *n) for n in nrm)
    data += b"".join(struct.pack("<2f", *t) for t in uv)
    data += struct.pack("<6H", *idx)
    views = [{"buffer": 0, "byteOffset": 0, "byteLength": 48},
             {"buffer": 0, "byteOffset": 48, "byteLength": 48},
             {"buffer": 0, "byteOffset": 96, "byteLength": 32},
             {"buffer": 0, "byteOffset": 128, "byteLength": 12}]
    accessors = [
        {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1, 0, -1], "max": [1, 0, 1]},
        {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
        {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
        {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"},
    ]
    buffers = [{"byteLength": len(data),
                "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}]
    return views, accessors, buffers


def rot_x(degrees):
    h = math.radians(degrees) / 2
    return [round(math.sin(h), 6), 0, 0, round(math.cos(h), 6)]


def stage(title, floor, samples, light, extensions_used, extra_nodes=(), root_extensions=None, cameras=None):
    """floor/light: a material; samples: a list of (material, x offset);
    cameras: a list of (name, extensions or None), all at the one camera position."""
    views, accessors, buffers = quad_buffer()
    materials = [floor, light] + [m for m, _ in samples]
    meshes = [{"name": m.get("name", "mesh %d" % i),
               "primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2},
                               "indices": 3, "material": i}]} for i, m in enumerate(materials)]
    nodes = [
        {"name": "camera", "camera": 0, "translation": [0, 1.2, 3.5], "rotation": rot_x(-9.7)},
        {"name": "floor", "mesh": 0, "scale": [2, 1, 2]},
        {"name": "light", "mesh": 1, "translation": [0, 2.2, 0], "rotation": [1, 0, 0, 0], "scale": [0.5, 1, 0.5]},
    ]
    size = 0.5 if len(samples) < 3 else 0.42
    for i, (m, x) in enumerate(samples):
        nodes.append({"name": "sample " + m.get("name", str(i)), "mesh": 2 + i,
                      "translation": [x, 0.6, 0], "rotation": rot_x(45), "scale": [size, 1, size]})
    nodes.extend(extra_nodes)
    camera_list = [{"name": "main", "type": "perspective",
                    "perspective": {"yfov": 0.6981, "aspectRatio": 1.3333, "znear": 0.01}}]
    if cameras:
        camera_list = []
        for i, (name, exts) in enumerate(cameras):
            cam = {"name": name, "type": "perspective",
                   "perspective": {"yfov": 0.6981, "aspectRatio": 1.3333, "znear": 0.01}}
            if exts:
                cam["extensions"] = exts
            camera_list.append(cam)
            if i == 0:
                nodes[0]["name"] = "camera " + name
            else:
                nodes.append(dict(nodes[0], name="camera " + name, camera=i))
    doc = {
        "asset": {"version": "2.0", "generator": "docs/examples/make_examples.py", "extras": {"title": title}},
        "extensionsUsed": sorted(extensions_used),
        "scene": 0,
        "scenes": [{"nodes": list(range(len(nodes)))}],
        "nodes": nodes,
        "cameras": camera_list,
        "meshes": meshes,
        "materials": materials,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": buffers,
    }
    if root_extensions:
        doc["extensions"] = root_extensions
    return doc


def bench(title, light, sheets, extensions_used):
    """An optical bench: `light` (an emitter material) on a 2.4 x 1.6 m panel facing the camera
    at z = -1; `sheets`: a list of (material, (x, y, z) centre, (width, height)), each a quad
    facing the camera (+Z); the camera at z = 3 looks down -Z."""
    views, accessors, buffers = quad_buffer()
    materials = [light] + [m for m, _, _ in sheets]
    meshes = [{"name": m.get("name", "mesh %d" % i),
               "primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2},
                               "indices": 3, "material": i}]} for i, m in enumerate(materials)]
    facing_camera = rot_x(90)  # the quad's +Y normal turned to +Z
    nodes = [
        {"name": "camera", "camera": 0, "translation": [0, 0, 3]},
        {"name": "light", "mesh": 0, "translation": [0, 0, -1], "rotation": facing_camera, "scale": [1.2, 1, 0.8]},
    ]
    for i, (m, centre, (w, h)) in enumerate(sheets):
        nodes.append({"name": "sheet " + m["name"], "mesh": 1 + i, "translation": list(centre),
                      "rotation": facing_camera, "scale": [w / 2, 1, h / 2]})
    return {
        "asset": {"version": "2.0", "generator": "docs/examples/make_examples.py", "extras": {"title": title}},
        "extensionsUsed": sorted(extensions_used),
        "scene": 0,
        "scenes": [{"nodes": list(range(len(nodes)))}],
        "nodes": nodes,
        "cameras": [{"name": "main", "type": "perspective",
                     "perspective": {"yfov": 0.6981, "aspectRatio": 1.3333, "znear": 0.01}}],
        "meshes": meshes,
        "materials": materials,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": buffers,
    }


def axis_at(degrees):
    """A unit axis in the sheet plane (z = const), `degrees` counter-clockwise from +X as the camera sees it."""
    a = math.radians(degrees)
    return [round(math.cos(a), 6), round(math.sin(a), 6), 0]


def stokes(name, **params):
    return {"name": name, "extensions": {"STOKES_material": params}}


GREY_FLOOR = stokes("floor", type="diffuse", reflectance=0.5)
D65_LIGHT = stokes("light", type="emitter", spectrum="D65", radiance=5)


def write(name, doc):
    text = json.dumps(doc, indent=1)
    text = re.sub(r"\[\s*([-0-9.e, \n]+?)\s*\]",
                  lambda m: "[" + ", ".join(x.strip() for x in m.group(1).split(",")) + "]", text)
    with open(os.path.join(HERE, name), "w") as f:
        f.write(text + "\n")


def main():
    write("diffuse.gltf", stage(
        "diffuse: an RGB-uplifted and a tabulated reflectance",
        GREY_FLOOR,
        [(stokes("orange", type="diffuse", reflectance={"rgb": [0.8, 0.3, 0.1]}), -0.6),
         (stokes("measured", type="diffuse",
                 reflectance={"wavelengths": [380, 480, 580, 680, 780], "values": [0.05, 0.1, 0.6, 0.8, 0.8]}), 0.6)],
        D65_LIGHT, ["STOKES_material"]))

    write("conductor.gltf", stage(
        "conductor: a named metal and explicit eta/k",
        GREY_FLOOR,
        [(stokes("gold", type="conductor", metal="Au", roughness=0.05), -0.6),
         (stokes("custom", type="conductor", eta={"wavelengths": [400, 550, 700], "values": [1.2, 0.9, 0.4]},
                 k=3.5, roughness=0.2), 0.6)],
        D65_LIGHT, ["STOKES_material"]))

    write("dielectric.gltf", stage(
        "dielectric: a named glass, explicit Sellmeier coefficients, a constant ior; dim environment",
        GREY_FLOOR,
        [(stokes("bk7", type="dielectric", glass="N-BK7"), -1.0),
         (stokes("silica", type="dielectric",
                 sellmeier=[0.6961663, 0.0046791, 0.4079426, 0.0135121, 0.8974794, 97.934003]), 0.0),
         (stokes("frosted-water", type="dielectric", ior=1.333, roughness=0.1), 1.0)],
        D65_LIGHT, ["STOKES_material", "STOKES_environment"],
        root_extensions={"STOKES_environment": {"spectrum": "E", "radiance": 0.05}}))

    write("emitter.gltf", stage(
        "emitter: a blackbody ceiling light and a two-sided narrow-band panel",
        GREY_FLOOR,
        [(stokes("amber-panel", type="emitter", two_sided=True, radiance=2,
                 spectrum={"wavelengths": [570, 590, 600, 610, 630], "values": [0, 0.5, 1, 0.5, 0]}), 0.0)],
        stokes("light", type="emitter", spectrum={"blackbody": 2700}, radiance=10),
        ["STOKES_material"]))

    bulb = {"name": "bulb", "translation": [1, 2, 2], "extensions": {"KHR_lights_punctual": {"light": 0}}}
    doc = stage(
        "core glTF materials: diffuse, metal (Gulbrandsen eta/k), transmission, emissive + a point light",
        {"name": "floor", "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1], "metallicFactor": 0}},
        [({"name": "brass", "pbrMetallicRoughness": {"baseColorFactor": [0.95, 0.78, 0.4, 1],
                                                       "metallicFactor": 1, "roughnessFactor": 0.3}}, -0.6),
         ({"name": "glass", "pbrMetallicRoughness": {"metallicFactor": 0, "roughnessFactor": 0},
           "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1},
                          "KHR_materials_ior": {"ior": 1.5}}}, 0.6)],
        {"name": "light", "emissiveFactor": [1, 1, 1],
         "pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1], "metallicFactor": 0},
         "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 5}}},
        ["KHR_lights_punctual", "KHR_materials_emissive_strength", "KHR_materials_ior", "KHR_materials_transmission"],
        extra_nodes=[bulb],
        root_extensions={"KHR_lights_punctual": {"lights": [
            {"name": "bulb", "type": "point", "color": [1, 0.9, 0.8], "intensity": 20}]}})
    write("core_materials.gltf", doc)

    write("polarizer.gltf", bench(
        "polarizer: unpolarised light through a polariser at 0° (left: 1/2 passes) and then one at 60° "
        "(right: 1/2 cos² 60° = 1/8 passes)",
        stokes("light", type="emitter", spectrum="E", radiance=4),
        [(stokes("polarizer 0", type="polarizer", axis=axis_at(0)), (0, 0, -0.5), (2.0, 1.2)),
         (stokes("polarizer 60", type="polarizer", axis=axis_at(60)), (0.5, 0, -0.25), (1.0, 1.2))],
        ["STOKES_material"]))

    write("sheets.gltf", bench(
        "sheets: a polariser at 0°, then (left to right) a half-wave retarder at 22.5°, a 90° rotator "
        "and a 50% neutral density filter, then an analysing polariser at 90° over the top half",
        stokes("light", type="emitter", spectrum="E", radiance=4),
        [(stokes("polarizer 0", type="polarizer", axis=axis_at(0)), (0, 0, -0.6), (2.0, 1.2)),
         (stokes("half-wave 22.5", type="retarder", waves=0.5, wavelength=550, fast_axis=axis_at(22.5)),
          (-0.65, 0, -0.4), (0.6, 1.2)),
         (stokes("rotator 90", type="rotator", angle_deg=90), (0, 0, -0.4), (0.6, 1.2)),
         (stokes("nd 50%", type="filter", transmittance=0.5), (0.65, 0, -0.4), (0.6, 1.2)),
         (stokes("analyser 90", type="polarizer", axis=axis_at(90)), (0, 0.3, -0.2), (2.0, 0.6))],
        ["STOKES_material"]))

    write("fluorescent.gltf", stage(
        "fluorescent: a floor of a measured fluorescent pigment (bfc450:HERPICER), a parametric "
        "rhodamine 6G dye and a measured green pigment from a raw .BFC file, under a D65 light",
        stokes("floor", type="fluorescent", donaldson="bfc450:HERPICER"),
        [(stokes("rhodamine 6G", type="fluorescent", reflectance=0.1,
                 excitation={"file": "../../data/fluorescence/rhodamine6G_EtOH.csv", "column": 1},
                 emission={"file": "../../data/fluorescence/rhodamine6G_EtOH.csv", "column": 2},
                 **{"yield": 0.95}), -0.6),
         (stokes("polymer green", type="fluorescent",
                 donaldson="../../data/fluorescence/bispectral_BFC450/POLGREE.BFC"), 0.6)],
        D65_LIGHT, ["STOKES_material"]))

    write("camera_filters.gltf", stage(
        "camera filters: smooth glass and gold under a dim sky, seen through a horizontal polariser "
        "(camera 'horizontal', the default), a vertical one, a circular analyser, or nothing",
        GREY_FLOOR,
        [(stokes("glass", type="dielectric", glass="N-BK7"), -0.6),
         (stokes("gold", type="conductor", metal="Au"), 0.6)],
        D65_LIGHT, ["STOKES_material", "STOKES_environment", "STOKES_camera"],
        root_extensions={"STOKES_environment": {"spectrum": "E", "radiance": 0.2}},
        cameras=[
            ("horizontal", {"STOKES_camera": {"filters": [{"type": "polarizer", "angle_deg": 0}]}}),
            ("vertical", {"STOKES_camera": {"filters": [{"type": "polarizer", "angle_deg": 90}]}}),
            ("circular", {"STOKES_camera": {"filters": [
                {"type": "retarder", "waves": 0.25, "wavelength": 550, "angle_deg": 45},
                {"type": "polarizer", "angle_deg": 0}]}}),
            ("unfiltered", None)]))


if __name__ == "__main__":
    main()
