#!/usr/bin/env python3
"""Writes the camera example scenes of docs/scene-format.md ("Cameras", "Thin lens"):

  wide.gltf         a 16:9 perspective camera (aspectRatio): 512x288 without --res
  orthographic.gltf an orthographic camera (xmag 2.4, ymag 1.35) looking down at an angle
  thin_lens.gltf    wide.gltf's camera with a thin lens (STOKES_camera aperture_radius 0.05 m),
                    focused on the middle one of five boxes receding from the camera
                    (focus_distance 5.5507 m, its distance)

The same small set-up in each: a grey floor, five boxes in a diagonal row (1.5 m apart),
a ceiling quad light and a dim environment. Python standard library only:

    python3 tests/data/cameras/make_cameras.py      (rewrites the three files beside it)
"""
import base64
import json
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def box(lo, hi):
    (a, b, c), (d, e, f) = lo, hi
    quads = [  # outward, counter-clockwise seen from outside
        [(a, b, f), (d, b, f), (d, e, f), (a, e, f)], [(d, b, c), (a, b, c), (a, e, c), (d, e, c)],
        [(d, b, f), (d, b, c), (d, e, c), (d, e, f)], [(a, b, c), (a, b, f), (a, e, f), (a, e, c)],
        [(a, e, f), (d, e, f), (d, e, c), (a, e, c)], [(a, b, c), (d, b, c), (d, b, f), (a, b, f)]]
    return quads


def quad_y(y, half, flip=False):
    q = [(-half, y, half), (half, y, half), (half, y, -half), (-half, y, -half)]
    return [list(reversed(q))] if flip else [q]


def scene(camera, camera_node):
    meshes, accessors, views = [], [], []
    blob = bytearray()
    parts = [("floor", quad_y(0.0, 8.0), 0), ("light", quad_y(3.5, 1.0, flip=True), 1)]
    for k in range(5):
        x, z = -1.2 + 0.6 * k, 1.0 - 1.5 * k
        parts.append((f"box {k}", box((x - 0.3, 0.0, z - 0.3), (x + 0.3, 0.6, z + 0.3)), 2 + k % 2))
    for name, quads, material in parts:
        pos = [p for q in quads for p in q]
        idx = [i for n in range(len(quads)) for i in (4 * n, 4 * n + 1, 4 * n + 2, 4 * n, 4 * n + 2, 4 * n + 3)]
        p0 = len(blob)
        for p in pos:
            blob += struct.pack("<3f", *p)
        i0 = len(blob)
        for i in idx:
            blob += struct.pack("<H", i)
        while len(blob) % 4:
            blob += b"\0"
        v = len(views)
        views += [{"buffer": 0, "byteOffset": p0, "byteLength": 12 * len(pos)},
                  {"buffer": 0, "byteOffset": i0, "byteLength": 2 * len(idx)}]
        a = len(accessors)
        accessors += [{"bufferView": v, "componentType": 5126, "count": len(pos), "type": "VEC3",
                       "min": [min(p[j] for p in pos) for j in range(3)],
                       "max": [max(p[j] for p in pos) for j in range(3)]},
                      {"bufferView": v + 1, "componentType": 5123, "count": len(idx), "type": "SCALAR"}]
        meshes.append({"name": name, "primitives": [{"attributes": {"POSITION": a}, "indices": a + 1,
                                                     "material": material}]})
    nodes = [{"name": m["name"], "mesh": i} for i, m in enumerate(meshes)] + [dict(camera_node, camera=0)]
    return {
        "asset": {"version": "2.0", "generator": "tests/data/cameras/make_cameras.py"},
        "extensionsUsed": ["STOKES_material", "STOKES_environment", "STOKES_camera"],
        "extensions": {"STOKES_environment": {"spectrum": "D65", "radiance": 0.05}},
        "scene": 0, "scenes": [{"nodes": list(range(len(nodes)))}], "nodes": nodes,
        "cameras": [camera],
        "meshes": meshes,
        "materials": [
            {"name": "floor", "extensions": {"STOKES_material": {"type": "diffuse", "reflectance": 0.5}}},
            {"name": "light", "extensions": {"STOKES_material": {"type": "emitter", "spectrum": "D65", "radiance": 8}}},
            {"name": "orange", "extensions": {"STOKES_material": {"type": "diffuse", "reflectance": {"rgb": [0.8, 0.35, 0.1]}}}},
            {"name": "blue", "extensions": {"STOKES_material": {"type": "diffuse", "reflectance": {"rgb": [0.1, 0.3, 0.8]}}}}],
        "accessors": accessors, "bufferViews": views,
        "buffers": [{"byteLength": len(blob),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(blob)).decode()}],
    }


def look_node(eye, target):
    """A node at eye whose -Z looks at target, +Y up: its rotation quaternion (x, y, z, w)."""
    f = [t - e for t, e in zip(target, eye)]
    n = math.sqrt(sum(c * c for c in f))
    f = [c / n for c in f]
    yaw = math.atan2(-f[0], -f[2])
    pitch = math.asin(f[1])
    cy, sy, cp, sp = math.cos(yaw / 2), math.sin(yaw / 2), math.cos(pitch / 2), math.sin(pitch / 2)
    # yaw about +Y, then pitch about the turned +X: q = q_yaw * q_pitch
    q = (cy * sp, sy * cp, -sy * sp, cy * cp)
    return {"translation": [round(c, 6) for c in eye], "rotation": [round(c, 6) for c in q]}


def write(name, doc):
    with open(os.path.join(HERE, name), "w") as f:
        json.dump(doc, f, separators=(",", ":"))
        f.write("\n")


def main():
    eye = (1.6, 1.4, 3.2)
    write("wide.gltf", scene({"name": "wide", "type": "perspective",
                              "perspective": {"yfov": 0.6, "aspectRatio": 16 / 9, "znear": 0.01}},
                             dict(look_node(eye, (0.0, 0.3, -2.0)), name="wide camera")))
    write("orthographic.gltf", scene({"name": "ortho", "type": "orthographic",
                                      "orthographic": {"xmag": 2.4, "ymag": 1.35, "znear": 0.0, "zfar": 50.0}},
                                     dict(look_node((4.0, 4.0, 4.0), (0.0, 0.3, -2.0)), name="ortho camera")))
    target = (0.0, 0.3, -2.0)  # the middle box
    focus = math.dist(eye, target)
    write("thin_lens.gltf", scene({"name": "lens", "type": "perspective",
                                   "perspective": {"yfov": 0.6, "aspectRatio": 16 / 9, "znear": 0.01},
                                   "extensions": {"STOKES_camera": {"aperture_radius": 0.05,
                                                                    "focus_distance": round(focus, 4)}}},
                                  dict(look_node(eye, target), name="lens camera")))


main()
