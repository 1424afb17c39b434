#!/usr/bin/env python3
"""Writes docs/examples/textured.gltf: a base-colour-textured floor (an 8 x 8 checker of two
colours, NEAREST, repeated twice by KHR_texture_transform) and a wall whose texture is read
with TEXCOORD_1 (bilinear, MIRRORED_REPEAT), under a constant environment. Everything is
embedded (data: URIs), so the file is the whole example. Run from anywhere."""
import json, os, struct

from example_files import png, uri


checker = png(8, 8, [[(230, 200, 120) if (x + y) % 2 else (40, 70, 140) for x in range(8)] for y in range(8)])
gradient = png(4, 4, [[(60 * x + 40, 40 + 50 * y, 200 - 40 * x) for x in range(4)] for y in range(4)])

# floor: y = 0, x, z in [-1, 1]; wall: z = -1, x in [-1, 1], y in [0, 1.5]
pos = [(-1, 0, 1), (1, 0, 1), (1, 0, -1), (-1, 0, -1), (-1, 0, -1), (1, 0, -1), (1, 1.5, -1), (-1, 1.5, -1)]
nrm = [(0, 1, 0)] * 4 + [(0, 0, 1)] * 4
uv0 = [(0, 1), (1, 1), (1, 0), (0, 0)] * 2
uv1 = [(0, 0), (0, 0), (0, 0), (0, 0), (-0.5, 1.5), (1.5, 1.5), (1.5, -0.5), (-0.5, -0.5)]
idx = [0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7]
blob = (b"".join(struct.pack("<3f", *p) for p in pos) + b"".join(struct.pack("<3f", *n) for n in nrm) +
        b"".join(struct.pack("<2f", *t) for t in uv0) + b"".join(struct.pack("<2f", *t) for t in uv1) +
        struct.pack("<12H", *idx))
views = [(0, 96), (96, 96), (192, 64), (256, 64), (320, 24)]


def prim(first, material):
    return {"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2, "TEXCOORD_1": 3}, "indices": 4 + first,
            "material": material}


doc = {
    "asset": {"version": "2.0", "generator": "docs/examples/make_textured.py"},
    "extensionsUsed": ["KHR_texture_transform", "STOKES_environment"],
    "scene": 0,
    "scenes": [{"nodes": [0, 1]}],
    "nodes": [{"mesh": 0}, {"camera": 0, "translation": [0, 1.2, 3.2], "rotation": [-0.1305, 0, 0, 0.9914]}],
    "cameras": [{"type": "perspective", "perspective": {"yfov": 0.7, "aspectRatio": 1.0, "znear": 0.01}}],
    "meshes": [{"primitives": [prim(0, 0), prim(1, 1)]}],
    "materials": [
        {"name": "checker floor", "pbrMetallicRoughness": {"metallicFactor": 0, "baseColorTexture": {
            "index": 0, "extensions": {"KHR_texture_transform": {"scale": [2, 2], "rotation": 0.3}}}}},
        {"name": "gradient wall", "pbrMetallicRoughness": {"metallicFactor": 0, "baseColorFactor": [1, 0.9, 0.8, 1],
                                                           "baseColorTexture": {"index": 1, "texCoord": 1}}},
    ],
    "textures": [{"source": 0, "sampler": 0}, {"source": 1, "sampler": 1}],
    "samplers": [{"magFilter": 9728, "minFilter": 9728},
                 {"magFilter": 9729, "minFilter": 9729, "wrapS": 33648, "wrapT": 33648}],
    "images": [{"name": "checker", "uri": uri("image/png", checker)}, {"name": "gradient", "uri": uri("image/png", gradient)}],
    "accessors": [
        {"bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3", "min": [-1, 0, -1], "max": [1, 1.5, 1]},
        {"bufferView": 1, "componentType": 5126, "count": 8, "type": "VEC3"},
        {"bufferView": 2, "componentType": 5126, "count": 8, "type": "VEC2"},
        {"bufferView": 3, "componentType": 5126, "count": 8, "type": "VEC2"},
        {"bufferView": 4, "byteOffset": 0, "componentType": 5123, "count": 6, "type": "SCALAR"},
    ],
    "bufferViews": [{"buffer": 0, "byteOffset": o, "byteLength": n} for o, n in views],
    "buffers": [{"byteLength": len(blob), "uri": uri("application/octet-stream", blob)}],
    "extensions": {"STOKES_environment": {"spectrum": "D65", "radiance": 1.0}},
}
# the wall's six indices: a second accessor into the same view
doc["accessors"].append({"bufferView": 4, "byteOffset": 12, "componentType": 5123, "count": 6, "type": "SCALAR"})

out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "textured.gltf")
with open(out, "w") as f:
    json.dump(doc, f, indent=1)
    f.write("\n")
print("wrote", out)
