#!/usr/bin/env python3
"""Writes docs/examples/reflectance_texture.gltf: four squares facing the camera (2 x 2)
under a constant D65 environment, each a STOKES_material with the same reflectance_texture
(a 4 x 4 checker of white, black and grey texels, NEAREST): a spectral diffuse (the texels
multiply its reflectance) and a plastic (the black texels keep the coating's reflection) at
the top; a parametric fluorescent dye (the black texels keep its orange re-emission; its
reflectance is 0 in the excitation band) and a measured one (bfc450:HERPICER, the texels
scale its matrix's diagonal) below. Everything is embedded (data: URIs), so the file is the
whole example. Run from anywhere."""
import json, os, struct

from example_files import png, uri


shades = [(255, 255, 255), (0, 0, 0), (128, 128, 128)]
checker = png(4, 4, [[shades[(x + 2 * y) % 3] for x in range(4)] for y in range(4)])

# four squares of side 2 in the plane z = 0, their lower-left corners at (±1.1 - 1, ±1.1 - 1)
corners = [(-2.1, 0.1), (0.1, 0.1), (-2.1, -2.1), (0.1, -2.1)]
pos, nrm, uv, idx = [], [], [], []
for q, (x0, y0) in enumerate(corners):
    pos += [(x0, y0, 0), (x0 + 2, y0, 0), (x0 + 2, y0 + 2, 0), (x0, y0 + 2, 0)]
    nrm += [(0, 0, 1)] * 4
    uv += [(0, 1), (1, 1), (1, 0), (0, 0)]
    idx += [4 * q + i for i in (0, 1, 2, 0, 2, 3)]
blob = (b"".join(struct.pack("<3f", *p) for p in pos) + b"".join(struct.pack("<3f", *n) for n in nrm) +
        b"".join(struct.pack("<2f", *t) for t in uv) + struct.pack("<24H", *idx))
views = [(0, 192), (192, 192), (384, 128), (512, 48)]

texture = {"index": 0}
materials = [
    {"name": "spectral diffuse", "extensions": {"STOKES_material": {
        "type": "diffuse", "reflectance": {"wavelengths": [400, 500, 600, 700], "values": [0.3, 0.8, 0.4, 0.7]},
        "reflectance_texture": texture}}},
    {"name": "red plastic", "extensions": {"STOKES_material": {
        "type": "plastic", "reflectance": {"rgb": [0.8, 0.1, 0.08]}, "ior": 1.5, "roughness": 0.1,
        "reflectance_texture": texture}}},
    {"name": "dye", "extensions": {"STOKES_material": {
        "type": "fluorescent", "yield": 0.8,
        "excitation": {"wavelengths": [400, 420, 480, 500], "values": [0, 1, 1, 0]},
        "emission": {"wavelengths": [540, 570, 620, 660], "values": [0, 1, 1, 0]},
        "reflectance": {"wavelengths": [300, 490, 500, 830], "values": [0, 0, 0.6, 0.6]},
        "reflectance_texture": texture}}},
    {"name": "cerise", "extensions": {"STOKES_material": {
        "type": "fluorescent", "donaldson": "bfc450:HERPICER", "reflectance_texture": texture}}},
]

doc = {
    "asset": {"version": "2.0", "generator": "docs/examples/make_reflectance_texture.py"},
    "extensionsUsed": ["STOKES_material", "STOKES_environment"],
    "scene": 0,
    "scenes": [{"nodes": [0, 1]}],
    "nodes": [{"mesh": 0}, {"camera": 0, "translation": [0, 0, 6]}],
    "cameras": [{"type": "perspective", "perspective": {"yfov": 0.75, "aspectRatio": 1.0, "znear": 0.01}}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3 + q,
                                "material": q} for q in range(4)]}],
    "materials": materials,
    "textures": [{"source": 0, "sampler": 0}],
    "samplers": [{"magFilter": 9728, "minFilter": 9728}],
    "images": [{"name": "checker", "uri": uri("image/png", checker)}],
    "accessors": [
        {"bufferView": 0, "componentType": 5126, "count": 16, "type": "VEC3", "min": [-2.1, -2.1, 0], "max": [2.1, 2.1, 0]},
        {"bufferView": 1, "componentType": 5126, "count": 16, "type": "VEC3"},
        {"bufferView": 2, "componentType": 5126, "count": 16, "type": "VEC2"},
    ] + [{"bufferView": 3, "byteOffset": 12 * q, "componentType": 5123, "count": 6, "type": "SCALAR"} for q in range(4)],
    "bufferViews": [{"buffer": 0, "byteOffset": o, "byteLength": n} for o, n in views],
    "buffers": [{"byteLength": len(blob), "uri": uri("application/octet-stream", blob)}],
    "extensions": {"STOKES_environment": {"spectrum": "D65", "radiance": 1.0}},
}

out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "reflectance_texture.gltf")
with open(out, "w") as f:
    json.dump(doc, f, indent=1)
    f.write("\n")
print("wrote", out)
