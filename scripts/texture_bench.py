#!/usr/bin/env python3
"""Writes the scenes of the texture benchmark (docs/performance.md, "Textures") into OUT_DIR:
scenes/cornell.gltf with its diffuse materials as core glTF materials (their
baseColorFactor) and planar texture coordinates added, once untextured (plain.gltf) and once
with every diffuse material textured (textured.gltf: a SIZE x SIZE image of smooth colour
noise, bilinear, REPEAT, the texture repeated 4 times across a wall). The emitter keeps its
STOKES_material.

  python3 scripts/texture_bench.py OUT_DIR [SIZE]      (SIZE default 1024)
"""
import base64, json, math, os, random, struct, sys, zlib

here = os.path.dirname(os.path.abspath(__file__))
src = os.path.join(here, "..", "scenes", "cornell.gltf")
out_dir = sys.argv[1]
size = int(sys.argv[2]) if len(sys.argv) > 2 else 1024
os.makedirs(out_dir, exist_ok=True)

doc = json.load(open(src))
blob = bytearray(open(os.path.join(os.path.dirname(src), doc["buffers"][0]["uri"]), "rb").read())


def read_vec3(acc):
    a = doc["accessors"][acc]
    v = doc["bufferViews"][a["bufferView"]]
    off = v.get("byteOffset", 0) + a.get("byteOffset", 0)
    stride = v.get("byteStride", 12)
    return [struct.unpack_from("<3f", blob, off + i * stride) for i in range(a["count"])]


# planar texture coordinates per primitive: the two axes of the largest extent, 1 unit = 1/2 texture
for mesh in doc["meshes"]:
    for prim in mesh["primitives"]:
        pos = read_vec3(prim["attributes"]["POSITION"])
        ext = [max(p[k] for p in pos) - min(p[k] for p in pos) for k in range(3)]
        axes = sorted(range(3), key=lambda k: -ext[k])[:2]
        while len(blob) % 4:
            blob.append(0)
        at = len(blob)
        for p in pos:
            blob += struct.pack("<2f", 2.0 * p[axes[0]], 2.0 * p[axes[1]])
        doc["bufferViews"].append({"buffer": 0, "byteOffset": at, "byteLength": 8 * len(pos)})
        doc["accessors"].append({"bufferView": len(doc["bufferViews"]) - 1, "componentType": 5126,
                                 "count": len(pos), "type": "VEC2"})
        prim["attributes"]["TEXCOORD_0"] = len(doc["accessors"]) - 1
doc["buffers"][0]["byteLength"] = len(blob)
doc["buffers"][0]["uri"] = "scene.bin"
open(os.path.join(out_dir, "scene.bin"), "wb").write(bytes(blob))

for m in doc["materials"]:
    ext = m.get("extensions", {}).get("STOKES_material", {})
    if ext.get("type") == "diffuse":
        del m["extensions"]["STOKES_material"]
        m["pbrMetallicRoughness"]["metallicFactor"] = 0.0
    m.pop("extras", None)
with open(os.path.join(out_dir, "plain.gltf"), "w") as f:
    json.dump(doc, f)


def png(width, height, pixel):
    raw = bytearray()
    for y in range(height):
        raw.append(0)
        for x in range(width):
            raw += bytes(pixel(x, y))
    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(bytes(raw), 6)) + chunk(b"IEND", b""))


random.seed(1)
waves = [(random.uniform(1, 9), random.uniform(1, 9), random.uniform(0, 6.3)) for _ in range(9)]


def pixel(x, y):
    u, v = 2 * math.pi * x / size, 2 * math.pi * y / size
    c = []
    for k in range(3):
        s = sum(math.sin(round(a) * u + round(b) * v + p) for a, b, p in waves[3 * k:3 * k + 3])
        c.append(max(0, min(255, int(128 + 40 * s + random.uniform(-20, 20)))))
    return c


open(os.path.join(out_dir, "noise.png"), "wb").write(png(size, size, pixel))
doc["images"] = [{"uri": "noise.png"}]
doc["samplers"] = [{"magFilter": 9729, "minFilter": 9729}]
doc["textures"] = [{"source": 0, "sampler": 0}]
for m in doc["materials"]:
    if "STOKES_material" not in m.get("extensions", {}):
        m["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 0}
with open(os.path.join(out_dir, "textured.gltf"), "w") as f:
    json.dump(doc, f)
print("wrote", out_dir, "plain.gltf, textured.gltf,", size, "x", size, "noise.png")
