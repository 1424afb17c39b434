#!/usr/bin/env python3
"""Writes docs/examples/environment_image.gltf and the tiny equirectangular image it is lit
by, docs/examples/environment_sky.hdr, and docs/examples/environment_sky.gltf, the same
stage under the polarised Rayleigh sky (Python stdlib only; docs/scene-format.md,
"STOKES_environment").

    python3 docs/examples/make_environment_example.py

The image (64 x 32 Radiance RGBE) follows stokes' orientation convention: row 0 is +Y
(up), the left edge +Z, a quarter across -X, the centre -Z, three quarters +X. It holds a
blue sky brightening toward the horizon, a small bright warm sun at u = 0.75 (toward +X),
30 degrees above the horizon, and a dim brown ground. The scene is a grey floor and two
boxes (one white, one red) seen from +Z; the sun lights them from the right.
"""
import base64
import json
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
W, H = 64, 32


def sky(u, v):
    theta = math.pi * v  # from +Y
    elevation = math.pi / 2 - theta
    if elevation < 0:
        return (0.12, 0.09, 0.06)  # ground
    t = 1.0 - math.sin(elevation)  # 0 at the zenith, 1 at the horizon
    r, g, b = 0.25 + 0.55 * t, 0.45 + 0.4 * t, 0.9 + 0.1 * t
    # the sun: u = 0.75, 30 degrees up
    su, sel = 0.75, math.radians(30)
    phi, sphi = 2 * math.pi * u, 2 * math.pi * su
    d = (-math.sin(theta) * math.sin(phi), math.cos(theta), math.sin(theta) * math.cos(phi))
    st = math.pi / 2 - sel
    s = (-math.sin(st) * math.sin(sphi), math.cos(st), math.sin(st) * math.cos(sphi))
    if sum(a * b for a, b in zip(d, s)) > math.cos(math.radians(4)):
        return (60.0, 52.0, 40.0)
    return (r, g, b)


def rgbe(c):
    m = max(c)
    if m < 1e-32:
        return bytes(4)
    mant, e = math.frexp(m)
    s = mant * 256.0 / m
    return bytes([int(c[0] * s), int(c[1] * s), int(c[2] * s), e + 128])


def write_hdr(path):
    with open(path, "wb") as f:
        f.write(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n")
        f.write(("-Y %d +X %d\n" % (H, W)).encode())
        for y in range(H):
            for x in range(W):
                f.write(rgbe(sky((x + 0.5) / W, (y + 0.5) / H)))


def box(lo, hi):
    """Outward-facing quads of an axis-aligned box: positions, normals, indices."""
    (ax, ay, az), (bx, by, bz) = lo, hi
    faces = [
        ([(ax, ay, bz), (bx, ay, bz), (bx, by, bz), (ax, by, bz)], (0, 0, 1)),
        ([(bx, ay, az), (ax, ay, az), (ax, by, az), (bx, by, az)], (0, 0, -1)),
        ([(bx, ay, bz), (bx, ay, az), (bx, by, az), (bx, by, bz)], (1, 0, 0)),
        ([(ax, ay, az), (ax, ay, bz), (ax, by, bz), (ax, by, az)], (-1, 0, 0)),
        ([(ax, by, bz), (bx, by, bz), (bx, by, az), (ax, by, az)], (0, 1, 0)),
        ([(ax, ay, az), (bx, ay, az), (bx, ay, bz), (ax, ay, bz)], (0, -1, 0)),
    ]
    pos, nrm, idx = [], [], []
    for quad, n in faces:
        b = len(pos)
        pos += quad
        nrm += [n] * 4
        idx += [b, b + 1, b + 2, b, b + 2, b + 3]
    return pos, nrm, idx


def main():
    write_hdr(os.path.join(HERE, "environment_sky.hdr"))
    meshes_geo = [
        ([(-4, 0, 4), (4, 0, 4), (4, 0, -4), (-4, 0, -4)], [(0, 1, 0)] * 4, [0, 1, 2, 0, 2, 3]),
        box((-1.4, 0, -0.6), (-0.2, 1.2, 0.6)),
        box((0.4, 0, -0.4), (1.2, 0.8, 0.4)),
    ]
    data, views, accessors, meshes = b"", [], [], []
    for m, (pos, nrm, idx) in enumerate(meshes_geo):
        prim = {"attributes": {}, "material": m}
        for key, arr, fmt, typ in (("POSITION", pos, "<3f", "VEC3"), ("NORMAL", nrm, "<3f", "VEC3")):
            chunk = b"".join(struct.pack(fmt, *v) for v in arr)
            views.append({"buffer": 0, "byteOffset": len(data), "byteLength": len(chunk)})
            acc = {"bufferView": len(views) - 1, "componentType": 5126, "count": len(arr), "type": typ}
            if key == "POSITION":
                acc["min"] = [min(p[i] for p in arr) for i in range(3)]
                acc["max"] = [max(p[i] for p in arr) for i in range(3)]
            accessors.append(acc)
            prim["attributes"][key] = len(accessors) - 1
            data += chunk
        chunk = struct.pack("<%dH" % len(idx), *idx)
        chunk += b"\0" * (-len(chunk) % 4)
        views.append({"buffer": 0, "byteOffset": len(data), "byteLength": 2 * len(idx)})
        accessors.append({"bufferView": len(views) - 1, "componentType": 5123, "count": len(idx), "type": "SCALAR"})
        prim["indices"] = len(accessors) - 1
        data += chunk
        meshes.append({"primitives": [prim]})
    gltf = {
        "asset": {"version": "2.0", "generator": "docs/examples/make_environment_example.py"},
        "extensionsUsed": ["STOKES_material", "STOKES_environment"],
        "extensions": {"STOKES_environment": {"image": "environment_sky.hdr", "rotation": 0, "radiance": 1}},
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2, 3]}],
        "nodes": [{"mesh": 0}, {"mesh": 1}, {"mesh": 2},
                  {"camera": 0, "translation": [0, 1.6, 6], "rotation": [-0.0998, 0, 0, 0.995]}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.01}}],
        "materials": [
            {"name": "floor", "extensions": {"STOKES_material": {"type": "diffuse", "reflectance": 0.5}}},
            {"name": "white", "extensions": {"STOKES_material": {"type": "diffuse", "reflectance": 0.8}}},
            {"name": "red", "extensions": {"STOKES_material": {"type": "diffuse", "reflectance": {"rgb": [0.7, 0.1, 0.08]}}}},
        ],
        "meshes": meshes,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(data),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}],
    }
    with open(os.path.join(HERE, "environment_image.gltf"), "w") as f:
        json.dump(gltf, f, indent=1)
        f.write("\n")
    # the same stage under the polarised Rayleigh sky, the sun low in the west (+X)
    gltf["extensions"] = {"STOKES_environment": {"sky": {"sun_direction": [1, 0.5, -0.3], "dolp_max": 0.8,
                                                         "radiance": 0.3, "sun_radiance": 3e4}}}
    gltf["asset"]["generator"] += " (sky)"
    with open(os.path.join(HERE, "environment_sky.gltf"), "w") as f:
        json.dump(gltf, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
