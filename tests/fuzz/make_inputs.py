#!/usr/bin/env python3
"""Writes the seed corpora and the regression inputs of the fuzz targets (stdlib only).

    python3 tests/fuzz/make_inputs.py      # rewrites corpus/ and regressions/ next to this script

corpus/<target>/       seeds taken from the committed scenes and data files, made
                       self-contained (external .bin buffers embedded as data: URIs, data
                       files named by scenes replaced by the scratch files s.csv / d.bfc
                       that the targets write, see fuzz_support.h)
regressions/<target>/  one small reproducer per known defect (tests/fuzz/README.md lists
                       them); scripts/fuzz.sh replays every one of them before fuzzing

Input framing (see the targets' sources): fuzz_spectrum_csv reads its first byte as the
value column selector ('0' = column 1), fuzz_stokes_ext its first byte as the slot
('0' = STOKES_material, '1' = STOKES_environment, '2' = STOKES_camera).
"""
import base64
import glob
import json
import os
import shutil
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))


def out(kind, target, name, data):
    d = os.path.join(HERE, kind, target)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def compact(doc):
    return json.dumps(doc, separators=(",", ":"))


def self_contained(path):
    """A .gltf with its external buffers embedded and its data-file references local."""
    with open(path) as f:
        doc = json.load(f)
    for b in doc.get("buffers", []):
        uri = b.get("uri", "")
        if uri and not uri.startswith("data:"):
            with open(os.path.join(os.path.dirname(path), uri), "rb") as f:
                b["uri"] = "data:application/octet-stream;base64," + base64.b64encode(f.read()).decode()

    def fix(v):
        if isinstance(v, dict):
            if "file" in v:
                v["file"] = "s.csv"
                v["column"] = min(int(v.get("column", 1)), 2)
            if isinstance(v.get("donaldson"), str) and not v["donaldson"].startswith("bfc450:"):
                v["donaldson"] = "d.bfc"
            for x in v.values():
                fix(x)
        elif isinstance(v, list):
            for x in v:
                fix(x)
    fix(doc)
    return doc


def extensions(doc):
    """(slot, JSON) of every STOKES_* extension object in a document."""
    found = []
    for m in doc.get("materials", []):
        e = m.get("extensions", {}).get("STOKES_material")
        if e is not None:
            found.append(("0", e))
    e = doc.get("extensions", {}).get("STOKES_environment")
    if e is not None:
        found.append(("1", e))
    for c in doc.get("cameras", []):
        e = c.get("extensions", {}).get("STOKES_camera")
        if e is not None:
            found.append(("2", e))
    return found


# ---- seed corpora --------------------------------------------------------------------------
def corpora():
    for kind in ("corpus",):
        shutil.rmtree(os.path.join(HERE, kind), ignore_errors=True)
    scenes = sorted(glob.glob(os.path.join(ROOT, "docs/examples/*.gltf")))
    scenes += [os.path.join(ROOT, "scenes", n) for n in
               ("cornell.gltf", "cornell_fluorescent.gltf")]  # the others' buffers are 56 KB+
    scenes += sorted(glob.glob(os.path.join(ROOT, "tests/data/scene/*.gltf")))
    scenes += sorted(glob.glob(os.path.join(ROOT, "tests/data/cli/*.gltf")))
    seen = set()
    for path in scenes:
        doc = self_contained(path)
        stem = os.path.basename(os.path.dirname(path)) + "_" + os.path.splitext(os.path.basename(path))[0]
        out("corpus", "fuzz_gltf", stem + ".gltf", compact(doc))
        for slot, ext in extensions(doc):
            text = slot + compact(ext)
            if text not in seen:
                seen.add(text)
                out("corpus", "fuzz_stokes_ext", "%s_%d.json" % (stem, len(seen)), text)
    for path in sorted(glob.glob(os.path.join(ROOT, "tests/data/scene/*.glb"))):
        shutil.copy(path, os.path.join(HERE, "corpus", "fuzz_gltf", os.path.basename(path)))
    # spectra: first byte '0' = column 1, '1' = column 2
    for rel in ("data/d65.csv", "data/illuminant_A.csv", "data/metal_Au.csv", "data/glass_sellmeier.csv",
                "data/lights/blacklight_BLB_Philips_TLD36W_108_digitized.csv",
                "data/fluorescence/fluorescein_pH9.csv", "data/fluorescence/calcofluor_white_2MR_pH9.4.csv"):
        with open(os.path.join(ROOT, rel), "rb") as f:
            data = f.read()
        out("corpus", "fuzz_spectrum_csv", os.path.basename(rel), b"0" + data)
    out("corpus", "fuzz_spectrum_csv", "two_columns_ws.csv", "1# white space\n400 0.1 0.2\n500 0.3 0.4\n600 0.5 0.6\n")
    out("corpus", "fuzz_spectrum_csv", "header.csv", "0wavelength,value\n380,1\n780,2\n")
    for rel in ("data/fluorescence/bispectral_BFC450/HERPICER_donaldson.csv",
                "data/fluorescence/bispectral_BFC450/POLGREE.BFC"):
        with open(os.path.join(ROOT, rel), "rb") as f:
            out("corpus", "fuzz_reradiation", os.path.basename(rel), f.read())
    out("corpus", "fuzz_reradiation", "small_donaldson.csv",
        "# small\nem_nm\\ex_nm,400,410,420\n400,0.5,0,0\n410,0.1,0.5,0\n420,0.05,0.1,0.5\n")
    out("corpus", "fuzz_reradiation", "small.BFC",
        "VEC_01\t3\nBFC-450 Matrix File\n;d.bfc\n;sample\n;operator\n;x\n;x\n;date\n;time\n"
        "400\t420\t10\t3\t400\t10\nr:c:\t400\t410\t420\n400\t0.5\t0\t0\n410\t0.1\t0.5\t0\n420\t0.05\t0.1\t0.5\nEOD\n")
    for slot, ext in (("0", {"type": "emitter", "spectrum": {"file": "s.csv", "column": 2}, "radiance": 3}),
                      ("0", {"type": "fluorescent", "donaldson": "d.csv"}),
                      ("0", {"type": "fluorescent", "donaldson": "d.bfc"}),
                      ("1", {"spectrum": {"wavelengths": [400, 500, 700], "values": [0.1, 0.5, 0.9]}, "radiance": 2}),
                      ("2", {"filters": [{"type": "filter", "transmittance": {"rgb": [0.2, 0.5, 0.9]}}]})):
        out("corpus", "fuzz_stokes_ext", "extra_%d.json" % (len(seen)), slot + compact(ext))
        seen.add(len(seen))


# ---- regression inputs ---------------------------------------------------------------------
def scene(positions, indices=None, nodes=None, extra=None, scene_nodes=None, mesh_extra=None):
    """A minimal .gltf: one mesh of the given triangles (positions: list of xyz)."""
    pos = struct.pack("<%df" % (3 * len(positions)), *[c for p in positions for c in p])
    data = pos
    accessors = [{"bufferView": 0, "componentType": 5126, "count": len(positions), "type": "VEC3",
                  "min": [min(p[i] for p in positions) for i in range(3)],
                  "max": [max(p[i] for p in positions) for i in range(3)]}]
    views = [{"buffer": 0, "byteOffset": 0, "byteLength": len(pos)}]
    prim = {"attributes": {"POSITION": 0}}
    if indices is not None:
        idx = struct.pack("<%dI" % len(indices), *indices)
        views.append({"buffer": 0, "byteOffset": len(data), "byteLength": len(idx)})
        accessors.append({"bufferView": 1, "componentType": 5125, "count": len(indices), "type": "SCALAR"})
        data += idx
        prim["indices"] = 1
    if mesh_extra:
        prim.update(mesh_extra)
    doc = {"asset": {"version": "2.0"}, "scene": 0,
           "scenes": [{"nodes": scene_nodes if scene_nodes is not None else [0]}],
           "nodes": nodes if nodes is not None else [{"mesh": 0}],
           "meshes": [{"primitives": [prim]}],
           "accessors": accessors, "bufferViews": views,
           "buffers": [{"byteLength": len(data),
                        "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}]}
    if extra:
        doc.update(extra)
    return doc


TRI = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]


def png_rgb(width, height):
    """An all-black 8-bit RGB PNG, compressed as far as deflate goes."""
    def chunk(tag, body):
        return struct.pack(">I", len(body)) + tag + body + struct.pack(">I", zlib.crc32(tag + body) & 0xffffffff)
    z = zlib.compressobj(9)
    row = b"\0" * (1 + 3 * width)
    parts = [z.compress(row) for _ in range(height)]
    parts.append(z.flush())
    idat = b"".join(parts)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", idat) + chunk(b"IEND", b""))


def regressions():
    # (files are overwritten, not removed: regressions/ also holds fuzzer-found inputs)
    g = "fuzz_gltf"
    # BVH binning: two triangles whose centroids differ by 1e-38 (< 1e-37) on x only
    d = 1e-38
    out("regressions", g, "centroids_1e-38.gltf", compact(scene(
        [(0, 0, 0), (0, 1, 0), (0, 0, 1), (d, 0, 0), (d, 1, 0), (d, 0, 1)])))
    # a chain of 2000 nested nodes (recursion depth): the recursive visit it regresses
    # overflowed the stack at about 900 levels under ASan (8000 without); 2000 keeps the
    # sanitised parse of the replay short (tests/hostile_scene_test.cpp has the deep chains)
    n = 2000
    nodes = [{"children": [i + 1]} for i in range(n - 1)] + [{"mesh": 0}]
    out("regressions", g, "nested_2000.gltf", compact(scene(TRI, nodes=nodes)))
    # cameras: a node with zero scale, a node with an all-zero matrix
    cam = {"cameras": [{"type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.01}}]}
    out("regressions", g, "camera_zero_scale.gltf", compact(scene(
        TRI, nodes=[{"mesh": 0}, {"camera": 0, "translation": [0, 0, 3], "scale": [0, 0, 0]}],
        scene_nodes=[0, 1], extra=cam)))
    out("regressions", g, "camera_zero_matrix.gltf", compact(scene(
        TRI, nodes=[{"mesh": 0}, {"camera": 0, "matrix": [0] * 16}], scene_nodes=[0, 1], extra=cam)))
    # .glb whose BIN chunk claims more bytes than the file holds
    pos = struct.pack("<9f", *[c for p in TRI for c in p])
    js = compact({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
                  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
                  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                                 "min": [0, 0, 0], "max": [1, 1, 0]}],
                  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}],
                  "buffers": [{"byteLength": 36}]}).encode()
    js += b" " * ((4 - len(js) % 4) % 4)
    claimed = 1 << 20
    body = struct.pack("<I4s", len(js), b"JSON") + js + struct.pack("<I4s", claimed, b"BIN\0") + pos
    out("regressions", g, "glb_bin_chunk_too_long.glb", struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body)
    # a node DAG instancing one mesh 2^26 times: 26 levels of two nodes, each with both
    # nodes of the next level as children
    levels = 26
    nodes = []
    for k in range(levels):
        nxt = [2 * (k + 1), 2 * (k + 1) + 1]
        nodes += [{"children": nxt}, {"children": nxt}]
    nodes += [{"mesh": 0}, {"mesh": 0}]
    out("regressions", g, "dag_2pow26_instances.gltf", compact(scene(TRI, nodes=nodes)))
    # a 12000 x 12000 PNG as a base colour texture
    png = png_rgb(12000, 12000)
    doc = scene(TRI, mesh_extra={"material": 0})
    doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0}}]
    doc["textures"] = [{"source": 0}]
    doc["images"] = [{"uri": "data:image/png;base64," + base64.b64encode(png).decode()}]
    out("regressions", g, "texture_12000x12000.gltf", compact(doc))
    # buffer URIs: a directory, a bad %-escape
    for name, uri in (("buffer_uri_directory.gltf", "."), ("buffer_uri_bad_escape.gltf", "buf%zz%4.bin")):
        doc = scene(TRI)
        doc["buffers"][0]["uri"] = uri
        out("regressions", g, name, compact(doc))
    # indices beyond 32 bits: material 2^32, POSITION accessor 2^32 + 1
    out("regressions", g, "material_index_2pow32.gltf",
        compact(scene(TRI, mesh_extra={"material": 4294967296}, extra={"materials": [{}]})))
    doc = scene(TRI)
    doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 4294967297
    out("regressions", g, "position_accessor_2pow32_plus1.gltf", compact(doc))

    e = "fuzz_stokes_ext"
    out("regressions", e, "spectrum_file_dev_zero.json",
        "0" + compact({"type": "diffuse", "reflectance": {"file": "/dev/zero"}}))
    # scripts/fuzz.sh makes this FIFO ($TMPDIR/stokes-fuzz-regression.fifo; the scratch
    # directory is $TMPDIR/stokes-fuzz-<pid>) and never opens it for writing
    out("regressions", e, "spectrum_file_fifo.json",
        "0" + compact({"type": "diffuse", "reflectance": {"file": "../stokes-fuzz-regression.fifo"}}))
    out("regressions", e, "emitter_radiance_1e38.json", "0" + '{"type":"emitter","spectrum":1,"radiance":1e38}')
    out("regressions", e, "emitter_radiance_1e39.json", "0" + '{"type":"emitter","spectrum":1,"radiance":1e39}')


DICTS = {
    "fuzz_gltf": ["asset", "version", "2.0", "scene", "scenes", "nodes", "children", "mesh", "meshes",
                  "primitives", "attributes", "POSITION", "NORMAL", "TEXCOORD_0", "TEXCOORD_1", "indices",
                  "material", "materials", "mode", "accessors", "bufferView", "bufferViews", "byteOffset",
                  "byteLength", "byteStride", "componentType", "count", "type", "SCALAR", "VEC2", "VEC3",
                  "VEC4", "MAT4", "min", "max", "normalized", "buffers", "buffer", "uri",
                  "data:application/octet-stream;base64,", "data:image/png;base64,", "images", "textures",
                  "source", "sampler", "samplers", "baseColorTexture", "baseColorFactor", "pbrMetallicRoughness",
                  "metallicFactor", "roughnessFactor", "emissiveFactor", "doubleSided", "camera", "cameras",
                  "perspective", "orthographic", "yfov", "znear", "zfar", "aspectRatio", "matrix",
                  "translation", "rotation", "scale", "skins", "targets", "extensions", "extensionsUsed",
                  "extensionsRequired", "extras", "KHR_lights_punctual", "lights", "light", "point", "spot",
                  "directional", "intensity", "color", "range", "innerConeAngle", "outerConeAngle",
                  "KHR_materials_emissive_strength", "emissiveStrength", "KHR_materials_ior", "ior",
                  "KHR_materials_transmission", "transmissionFactor", "STOKES_material", "STOKES_environment",
                  "STOKES_camera", "5120", "5121", "5122", "5123", "5125", "5126", "4294967296", "-1", "1e39",
                  "glTF", "JSON", "BIN\\x00", "s.csv", "d.csv", "d.bfc", "bfc450:HERPICER"],
}
EXT_WORDS = ["type", "diffuse", "conductor", "dielectric", "emitter", "fluorescent", "polarizer", "retarder",
             "rotator", "filter", "reflectance", "transmittance", "spectrum", "radiance", "two_sided", "metal",
             "eta", "k", "roughness", "glass", "sellmeier", "ior", "donaldson", "yield", "excitation",
             "emission", "axis", "extinction_ratio", "waves", "wavelength", "fast_axis", "retardance_deg",
             "angle_deg", "filters", "blackbody", "rgb", "wavelengths", "values", "file", "column", "D65", "A",
             "E", "cie1931-x", "cie1931-y", "cie1931-z", "metal-Au-eta", "metal-Ag-k", "Au", "Ag", "Cu", "Al",
             "CuZn", "BK7", "blacklight", "uv-led-365", "bfc450:HERPICER", "bfc450:POLGREE", "s.csv", "d.csv",
             "d.bfc", "/dev/zero", "1e38", "1e39", "-0", "NaN", "true", "null", "[]", "{}"]
SPECTRUM_WORDS = ["#", ",", "wavelength_nm", "value", "nm", "1e308", "1e-320", "nan", "inf", "-0", "0x1p3",
                  "\\x0a", "\\x0d\\x0a", "\\x09"]
RERAD_WORDS = ["VEC_01", "BFC-450 Matrix File", "r:c:", "EOD", "em_nm\\\\ex_nm", ";", "#", ",", "\\x09",
               "\\x0a", "300", "380", "780", "10", "49", "1e308", "nan", "-1"]


def dictionaries():
    d = os.path.join(HERE, "dict")
    os.makedirs(d, exist_ok=True)

    def write(name, words):
        with open(os.path.join(d, name + ".dict"), "w") as f:
            f.write("# libFuzzer dictionary (-dict=), written by tests/fuzz/make_inputs.py\n")
            for i, w in enumerate(words):
                f.write('kw%d="%s"\n' % (i, w.replace('"', '\\"')))
    write("fuzz_gltf", DICTS["fuzz_gltf"])
    write("fuzz_stokes_ext", EXT_WORDS)
    write("fuzz_spectrum_csv", SPECTRUM_WORDS)
    write("fuzz_reradiation", RERAD_WORDS)


if __name__ == "__main__":
    corpora()
    regressions()
    dictionaries()
