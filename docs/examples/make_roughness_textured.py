#!/usr/bin/env python3
"""Writes docs/examples/roughness_textured.gltf: a floor with a glTF metallicRoughnessTexture
(stripes of polished metal, rough metal and diffuse paint: B metallic, G roughness) under a
gold base colour, and a wall of STOKES_material aluminium whose roughness_texture (a
left-to-right ramp of G) runs from a mirror to roughness 0.4, under a constant environment
and a directional light. Everything is embedded (data: URIs), so the file is the whole
example. Run from anywhere."""
import json, os, struct

from example_files import png, uri


# metallicRoughness: (unused R, G roughness, B metallic): polished metal, rough metal, paint
stripes = png(3, 1, [[(0, 20, 255), (0, 200, 255), (0, 255, 0)]])
ramp = png(8, 1, [[(0, 255 * x // 7, 0) for x in range(8)]])

# floor: y = 0, x, z in [-1, 1]; wall: z = -1, x in [-1, 1], y in [0, 1.5]
pos = [(-1, 0, 1), (1, 0, 1), (1, 0, -1), (-1, 0, -1), (-1, 0, -1), (1, 0, -1), (1, 1.5, -1), (-1, 1.5, -1)]
nrm = [(0, 1, 0)] * 4 + [(0, 0, 1)] * 4
uv0 = [(0, 1), (1, 1), (1, 0), (0, 0)] * 2
idx = [0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7]
blob = (b"".join(struct.pack("<3f", *p) for p in pos) + b"".join(struct.pack("<3f", *n) for n in nrm) +
        b"".join(struct.pack("<2f", *t) for t in uv0) + struct.pack("<12H", *idx))
views = [(0, 96), (96, 96), (192, 64), (256, 24)]


def prim(first, material):
    return {"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3 + first, "material": material}


doc = {
    "asset": {"version": "2.0", "generator": "docs/examples/make_roughness_textured.py"},
    "extensionsUsed": ["STOKES_environment", "STOKES_material", "KHR_lights_punctual"],
    "scene": 0,
    "scenes": [{"nodes": [0, 1, 2]}],
    "nodes": [{"mesh": 0}, {"camera": 0, "translation": [0, 1.2, 3.2], "rotation": [-0.1305, 0, 0, 0.9914]},
              {"rotation": [-0.3827, 0.0, 0.0, 0.9239], "extensions": {"KHR_lights_punctual": {"light": 0}}}],
    "cameras": [{"type": "perspective", "perspective": {"yfov": 0.7, "aspectRatio": 1.0, "znear": 0.01}}],
    "meshes": [{"primitives": [prim(0, 0), prim(1, 1)]}],
    "materials": [
        {"name": "striped floor", "pbrMetallicRoughness": {
            "baseColorFactor": [0.95, 0.75, 0.35, 1], "metallicFactor": 1, "roughnessFactor": 1,
            "metallicRoughnessTexture": {"index": 0}}},
        {"name": "brushed wall", "extensions": {"STOKES_material": {
            "type": "conductor", "metal": "Al", "roughness": 0.4, "roughness_texture": {"index": 1}}}},
    ],
    "textures": [{"source": 0, "sampler": 0}, {"source": 1, "sampler": 1}],
    "samplers": [{"magFilter": 9728, "minFilter": 9728}, {"magFilter": 9729, "minFilter": 9729, "wrapS": 33071}],
    "images": [{"name": "stripes", "uri": uri("image/png", stripes)}, {"name": "ramp", "uri": uri("image/png", ramp)}],
    "accessors": [
        {"bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3", "min": [-1, 0, -1], "max": [1, 1.5, 1]},
        {"bufferView": 1, "componentType": 5126, "count": 8, "type": "VEC3"},
        {"bufferView": 2, "componentType": 5126, "count": 8, "type": "VEC2"},
        {"bufferView": 3, "byteOffset": 0, "componentType": 5123, "count": 6, "type": "SCALAR"},
    ],
    "bufferViews": [{"buffer": 0, "byteOffset": o, "byteLength": n} for o, n in views],
    "buffers": [{"byteLength": len(blob), "uri": uri("application/octet-stream", blob)}],
    "extensions": {"STOKES_environment": {"spectrum": "D65", "radiance": 0.3},
                   "KHR_lights_punctual": {"lights": [{"type": "directional", "intensity": 2000}]}},
}
# the wall's six indices: a second accessor into the same view
doc["accessors"].append({"bufferView": 3, "byteOffset": 12, "componentType": 5123, "count": 6, "type": "SCALAR"})

out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "roughness_textured.gltf")
with open(out, "w") as f:
    json.dump(doc, f, indent=1)
    f.write("\n")
print("wrote", out)
