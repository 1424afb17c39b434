#!/usr/bin/env python3
"""Peer benchmark: stokes against Mitsuba 3 on the same scenes, in the same run.

    scripts/dev.sh bench-peers [OPTIONS]        # installs what is missing, builds, runs this
    python3 bench/peers/mitsuba.py [OPTIONS]    # the same, without the Debian packages and the build

Options: --res WxH, --spp S, --depth D, --repeats R, --scenes a,b,...|all, --quick,
--stokes-bin PATH, --wavelengths N (stokes' lanes per path), --no-docs, --out FILE, --venv DIR.

Run by the system python3, it makes its own virtual environment (build/peers-venv), installs
Mitsuba 3.9.x and numpy there with pip, points DRJIT_LIBLLVM_PATH at the newest libLLVM the
system has (Debian 12: libllvm19 from bookworm, installed by dev.sh), and runs itself again
inside it. Then, per scene:

- converts the glTF scene (plain Python + numpy: the .gltf JSON, its .bin, the STOKES_*
  extensions of docs/scene-format.md) into a Mitsuba scene: the same world-space triangles
  and vertex normals, the same camera (position, direction, vertical fov, the image's
  aspect), the same tabulated spectra (the project's data/*.csv, end values held outside
  the table as stokes does), conductors from data/metal_*.csv, constant-ior dielectrics,
  box pixel filter, Mitsuba's `ldsampler` (a scrambled (0,2)-sequence, the class of stokes'
  own sampler; `--mitsuba-sampler independent` for its independent one), Mitsuba max_depth = stokes --max-depth + 1 and
  Russian roulette from the same vertex (rr_depth 3: stokes' depth + 1 >= 3);
- renders it with `stokes render` (warm-up, then R timed runs) and with mi.render (warm-up
  at the same settings, so no JIT compile in the timings), interleaved: stokes, Mitsuba,
  stokes, Mitsuba, ...; samples/s = W·H·spp / time (stokes: its own "rendering" seconds;
  Mitsuba: mi.render + reading the image back);
- compares the images: mean luminance Y (from linear sRGB, the same Rec. 709 row for both)
  with its standard error from the per-pixel variance over the independent renders
  (the warm-ups included), an 8×8-block chi² of the two mean images (≈ 1 when they agree
  within noise everywhere, not only on average) and, for the polarised scenes, the mean
  degree of linear polarisation over the object's pixels.

Writes JSON to stdout and to bench/results/peers-<date>-<host>.json, prints a markdown
table at the end (on stderr) and puts it into docs/performance.md between the
<!-- peers:begin --> and <!-- peers:end --> markers (added at the end when absent).
--quick: a tiny smoke run, written under build/peers/ only.
"""

import argparse
import base64
import datetime
import json
import math
import os
import re
import socket
import statistics
import struct
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
# This file is called mitsuba.py: without its folder on the path, `import mitsuba` is the package.
sys.path[:] = [p for p in sys.path if os.path.abspath(p or os.curdir) != HERE]
MITSUBA_REQ = "mitsuba>=3.9,<3.10"

# The scenes this benchmark knows. `stokes_flag`: render stokes with --stokes (and compare
# the degree of linear polarisation); `polarised`: use Mitsuba's polarised variant.
SCENES = {
    "cornell": {"file": "scenes/cornell.gltf", "polarised": False, "stokes_flag": False,
                "what": "spectral Cornell box (measured reflectances, D65 light)"},
    "gold_sphere": {"file": "bench/peers/scenes/gold_sphere.gltf", "polarised": True, "stokes_flag": True,
                    "what": "smooth gold sphere, uniform environment, Stokes output"},
    "glass_block": {"file": "bench/peers/scenes/glass_block.gltf", "polarised": True, "stokes_flag": True,
                    "what": "smooth glass block (ior 1.5), uniform environment, Stokes output"},
    "metals_glass_const": {"file": "bench/peers/scenes/metals_glass_const.gltf", "polarised": True,
                           "stokes_flag": False,
                           "what": "scenes/metals_glass.gltf with a constant-ior (1.92286) block, "
                                   "through its horizontal camera polariser"},
}
DEFAULT_SCENES = ["cornell", "gold_sphere", "glass_block", "metals_glass_const"]

# Y of linear sRGB (Rec. 709 primaries, D65 white): the middle row of sRGB -> XYZ, as each
# renderer made its RGB. stokes derives its matrix from the chromaticities
# (host/spectra/colour.cpp); Mitsuba 3 uses the rounded XYZ -> sRGB matrix below
# (include/mitsuba/core/spectrum.h), whose inverse's middle row is used for its images.
Y_OF_RGB = (0.2126390, 0.7151687, 0.0721923)
MITSUBA_XYZ_TO_SRGB = ((3.240479, -1.537150, -0.498535),
                       (-0.969256, 1.875991, 0.041556),
                       (0.055648, -0.204043, 1.057311))
LAMBDA_MIN, LAMBDA_MAX = 360.0, 830.0  # both renderers sample wavelengths here


# ======================================================================================
# Bootstrap: venv, Mitsuba, LLVM (standard library only; runs under the system python3)
# ======================================================================================

def llvm_candidates():
    """libLLVM shared libraries on this system, newest version first: [(version, path)]."""
    found = {}
    try:
        pkgs = subprocess.run(["dpkg-query", "-W", "-f", "${Package} ${Status}\\n", "libllvm*"],
                              capture_output=True, text=True).stdout.splitlines()
    except OSError:
        pkgs = []
    for line in pkgs:
        m = re.match(r"(libllvm(\d+))(:\S+)? install ok installed$", line.strip())
        if not m:
            continue
        parts = [m.group(1)]
        files = subprocess.run(["dpkg", "-L", parts[0]], capture_output=True, text=True).stdout.split()
        libs = [f for f in files if re.search(r"/libLLVM[-.\d]*\.so[.\d]*$", f) and os.path.exists(f)]
        if libs:  # prefer libLLVM-N.so, then the shortest name
            libs.sort(key=lambda f: (not re.search(r"libLLVM-\d+\.so$", f), len(f)))
            found[int(m.group(2))] = libs[0]
    if not found:  # not a Debian system: look in the usual places
        import glob
        for f in glob.glob("/usr/lib*/**/libLLVM*.so*", recursive=True):
            m = re.search(r"libLLVM[-.]?(\d+)", os.path.basename(f))
            if m and int(m.group(1)) not in found:
                found[int(m.group(1))] = f
    return sorted(found.items(), reverse=True)


def find_llvm():
    """(path, version, note). DRJIT_LIBLLVM_PATH wins when set; else LLVM 19 (what this
    benchmark was run with; Debian 12's default LLVM 15 is too old for Mitsuba 3.9's
    llvm variants), else the newest libLLVM installed."""
    env = os.environ.get("DRJIT_LIBLLVM_PATH")
    if env:
        m = re.search(r"libLLVM[-.]?(\d+)", os.path.basename(os.path.realpath(env)))
        return env, int(m.group(1)) if m else None, "from DRJIT_LIBLLVM_PATH"
    cands = llvm_candidates()
    if not cands:
        sys.exit("bench/peers/mitsuba.py: no libLLVM found; on Debian 12: apt-get install libllvm19 "
                 "(scripts/dev.sh bench-peers does it)")
    for version, path in cands:
        if version == 19:
            return path, version, "libllvm19"
    version, path = cands[0]
    note = "LLVM %d, the newest installed (no LLVM 19)%s" % (
        version, "; Mitsuba's llvm variants want one newer than 15" if version <= 15 else "")
    return path, version, note


def bootstrap(argv):
    """Make sure we run inside the peer venv with Mitsuba 3.9.x; re-exec there if not."""
    venv = os.path.abspath(_arg_value(argv, "--venv") or os.environ.get("STOKES_PEERS_VENV")
                           or os.path.join(ROOT, "build", "peers-venv"))
    py = os.path.join(venv, "bin", "python")
    if os.path.realpath(sys.prefix) == os.path.realpath(venv):
        return
    if not os.path.exists(py):
        print("bench-peers: creating %s" % venv, file=sys.stderr)
        r = subprocess.run([sys.executable, "-m", "venv", venv])
        if r.returncode != 0:
            sys.exit("bench-peers: python3 -m venv failed (on Debian: apt-get install python3-venv)")
    check = "import mitsuba, numpy, sys; sys.exit(0 if mitsuba.__version__.startswith('3.9.') else 1)"
    if subprocess.run([py, "-c", check], capture_output=True).returncode != 0:
        print("bench-peers: pip install '%s' numpy into %s" % (MITSUBA_REQ, venv), file=sys.stderr)
        r = subprocess.run([py, "-m", "pip", "install", "-q", "--disable-pip-version-check",
                            MITSUBA_REQ, "numpy"])
        if r.returncode != 0:
            sys.exit("bench-peers: pip install failed")
    path, version, note = find_llvm()
    env = dict(os.environ, DRJIT_LIBLLVM_PATH=path, STOKES_PEERS_LLVM_NOTE=note,
               STOKES_PEERS_LLVM_VERSION=str(version or ""))
    print("bench-peers: DRJIT_LIBLLVM_PATH=%s (%s)" % (path, note), file=sys.stderr)
    os.execve(py, [py, os.path.abspath(__file__)] + argv, env)


def _arg_value(argv, name):
    for i, a in enumerate(argv):
        if a == name and i + 1 < len(argv):
            return argv[i + 1]
        if a.startswith(name + "="):
            return a.split("=", 1)[1]
    return None


# ======================================================================================
# glTF reading (numpy)
# ======================================================================================

class NotConvertible(Exception):
    """The scene uses something this converter cannot express in Mitsuba 3 the same way."""


def _np():
    import numpy
    return numpy


def load_gltf(path):
    """World-space triangles grouped by material, the first perspective camera, the
    environment. Follows docs/scene-format.md "What is read"."""
    np = _np()
    base = os.path.dirname(os.path.abspath(path))
    with open(path, "rb") as f:
        raw = f.read()
    glb_bin = None
    if raw[:4] == b"glTF":  # binary glTF: header, JSON chunk, optional BIN chunk
        off, doc = 12, None
        while off < len(raw):
            n, kind = struct.unpack_from("<II", raw, off)
            chunk = raw[off + 8: off + 8 + n]
            if kind == 0x4E4F534A:
                doc = json.loads(chunk.decode("utf-8"))
            elif kind == 0x004E4942:
                glb_bin = chunk
            off += 8 + n
    else:
        doc = json.loads(raw.decode("utf-8"))

    buffers = []
    for b in doc.get("buffers", []):
        uri = b.get("uri")
        if uri is None:
            buffers.append(glb_bin)
        elif uri.startswith("data:"):
            buffers.append(base64.b64decode(uri.split(",", 1)[1]))
        else:
            with open(os.path.join(base, uri), "rb") as f:
                buffers.append(f.read())

    ctypes = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
    ncomp = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}

    def accessor(i):
        a = doc["accessors"][i]
        if "sparse" in a:
            raise NotConvertible("sparse accessors")
        dt = np.dtype(ctypes[a["componentType"]])
        k, count = ncomp[a["type"]], a["count"]
        v = doc["bufferViews"][a["bufferView"]]
        buf = buffers[v["buffer"]]
        off = v.get("byteOffset", 0) + a.get("byteOffset", 0)
        stride = v.get("byteStride", 0) or dt.itemsize * k
        if stride == dt.itemsize * k:
            arr = np.frombuffer(buf, dtype=dt, count=count * k, offset=off).reshape(count, k)
        else:
            rows = [np.frombuffer(buf, dtype=dt, count=k, offset=off + j * stride) for j in range(count)]
            arr = np.array(rows).reshape(count, k)
        return arr.copy()

    def local_matrix(nd):
        if "matrix" in nd:
            return np.array(nd["matrix"], dtype=np.float64).reshape(4, 4).T  # column-major
        t = nd.get("translation", [0.0, 0.0, 0.0])
        x, y, z, w = nd.get("rotation", [0.0, 0.0, 0.0, 1.0])
        s = nd.get("scale", [1.0, 1.0, 1.0])
        r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                      [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                      [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
        m = np.eye(4)
        m[:3, :3] = r * np.array(s)[None, :]
        m[:3, 3] = t
        return m

    if "scenes" in doc and doc["scenes"]:
        roots = doc["scenes"][doc.get("scene", 0)].get("nodes", [])
    else:
        children = {c for nd in doc.get("nodes", []) for c in nd.get("children", [])}
        roots = [i for i in range(len(doc.get("nodes", []))) if i not in children]

    groups = {}  # (material index or -1, has normals) -> [positions, normals, faces]
    camera = None
    warnings = []

    def visit(i, parent):
        nonlocal camera
        nd = doc["nodes"][i]
        m = parent @ local_matrix(nd)
        if "camera" in nd and camera is None:
            cam = doc["cameras"][nd["camera"]]
            if cam.get("type") == "perspective":
                p = cam["perspective"]
                fwd = -m[:3, 2] / np.linalg.norm(m[:3, 2])
                up = m[:3, 1] / np.linalg.norm(m[:3, 1])
                camera = {"name": cam.get("name", nd.get("name", "")), "position": m[:3, 3].tolist(),
                          "forward": fwd.tolist(), "up": up.tolist(), "yfov": float(p["yfov"]),
                          "aspect": float(p["aspectRatio"]) if p.get("aspectRatio") else None,
                          "znear": float(p.get("znear", 0.01)),
                          "filters": cam.get("extensions", {}).get("STOKES_camera", {}).get("filters", [])}
        if "mesh" in nd:
            lin = m[:3, :3]
            det = np.linalg.det(lin)
            nmat = np.linalg.inv(lin).T
            for prim in doc["meshes"][nd["mesh"]]["primitives"]:
                mode = prim.get("mode", 4)
                if mode not in (4, 5, 6):
                    warnings.append("primitive mode %d skipped" % mode)
                    continue
                pos = accessor(prim["attributes"]["POSITION"]).astype(np.float64)
                nrm = accessor(prim["attributes"]["NORMAL"]).astype(np.float64) \
                    if "NORMAL" in prim["attributes"] else None
                if "indices" in prim:
                    idx = accessor(prim["indices"]).reshape(-1).astype(np.int64)
                else:
                    idx = np.arange(len(pos), dtype=np.int64)
                if mode == 4:
                    tri = idx.reshape(-1, 3)
                elif mode == 5:  # strip: alternate the winding
                    tri = np.array([(idx[j], idx[j + 1], idx[j + 2]) if j % 2 == 0 else (idx[j + 1], idx[j], idx[j + 2])
                                    for j in range(len(idx) - 2)], dtype=np.int64).reshape(-1, 3)
                else:  # fan
                    tri = np.array([(idx[0], idx[j], idx[j + 1]) for j in range(1, len(idx) - 1)],
                                   dtype=np.int64).reshape(-1, 3)
                wpos = pos @ lin.T + m[:3, 3]
                wn = None
                if nrm is not None:
                    wn = nrm @ nmat.T
                    wn /= np.maximum(np.linalg.norm(wn, axis=1, keepdims=True), 1e-30)
                if det < 0:  # mirrored: keep front faces front faces
                    tri = tri[:, [0, 2, 1]]
                key = (prim.get("material", -1), wn is not None)
                g = groups.setdefault(key, [[], [], [], 0])
                g[0].append(wpos)
                if wn is not None:
                    g[1].append(wn)
                g[2].append(tri + g[3])
                g[3] += len(wpos)
        for c in nd.get("children", []):
            visit(c, m)

    for r in roots:
        visit(r, np.eye(4))
    if camera is None:
        raise NotConvertible("no perspective camera (stokes would frame the scene itself)")
    if doc.get("extensions", {}).get("KHR_lights_punctual", {}).get("lights"):
        raise NotConvertible("KHR_lights_punctual lights")

    meshes = []
    for (mat, has_n), (ps, ns, fs, _) in sorted(groups.items(), key=lambda kv: (kv[0][0], kv[0][1])):
        meshes.append({"material": mat, "positions": np.concatenate(ps).astype(np.float32),
                       "normals": np.concatenate(ns).astype(np.float32) if has_n else None,
                       "faces": np.concatenate(fs).astype(np.uint32)})
    return {"doc": doc, "base": base, "meshes": meshes, "camera": camera,
            "materials": doc.get("materials", []),
            "environment": doc.get("extensions", {}).get("STOKES_environment"), "warnings": warnings}


# ======================================================================================
# Spectra: the stokes spectrum values (docs/scene-format.md "Spectrum values") as tables
# ======================================================================================

def read_csv(path, column=1):
    """stokes' CSV convention: '#' comments, an optional header row, wavelength first."""
    wl, val = [], []
    with open(path, encoding="utf-8") as f:
        for line in f:
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            fields = [x.strip() for x in line.split(",")]
            try:
                w, v = float(fields[0]), float(fields[column])
            except ValueError:
                continue  # the header row
            wl.append(w)
            val.append(v)
    return wl, val


def data_path(name):
    return os.path.join(ROOT, "data", name)


def planck(lam_nm, kelvin):
    lam = lam_nm * 1e-9
    return 1.0 / (lam ** 5 * math.expm1(1.4387768775039337e-2 / (lam * kelvin)))


def spectrum_table(value, base, what):
    """A stokes spectrum value -> ("uniform", v) or ("table", wavelengths, values)."""
    if isinstance(value, bool):
        raise NotConvertible("%s: a boolean is not a spectrum" % what)
    if isinstance(value, (int, float)):
        return ("uniform", float(value))
    if isinstance(value, str):
        if value == "E":
            return ("uniform", 1.0)
        if value in ("D65", "A"):
            wl, v = read_csv(data_path("d65.csv" if value == "D65" else "illuminant_A.csv"))
            return ("table", wl, [x / 100.0 for x in v])  # 100 at 560 nm -> 1
        m = re.match(r"cie1931-([xyz])$", value)
        if m:
            return ("table",) + read_csv(data_path("cie1931_2deg.csv"), "xyz".index(m.group(1)) + 1)
        m = re.match(r"metal-(\w+)-(eta|k)$", value)
        if m:
            return ("table",) + read_csv(data_path("metal_%s.csv" % m.group(1)), 1 if m.group(2) == "eta" else 2)
        raise NotConvertible("%s: named spectrum %r" % (what, value))
    if isinstance(value, dict):
        if "wavelengths" in value:
            return ("table", [float(x) for x in value["wavelengths"]], [float(x) for x in value["values"]])
        if "file" in value:
            return ("table",) + read_csv(os.path.join(base, value["file"]), int(value.get("column", 1)))
        if "blackbody" in value:
            t = float(value["blackbody"])
            wl = [float(w) for w in range(360, 831)]
            n = planck(560.0, t)
            return ("table", wl, [planck(w, t) / n for w in wl])
        if "rgb" in value:
            raise NotConvertible("%s: rgb spectra (stokes' RGB uplift is not Mitsuba's)" % what)
    raise NotConvertible("%s: spectrum %r" % (what, value))


def mitsuba_spectrum(value, base, what, scale=1.0):
    """A Mitsuba spectrum dict for a stokes spectrum value. Mitsuba's irregular spectrum
    is 0 outside its table, stokes holds the end values: the table is extended with its
    end values to 360 and 830 nm, where both renderers sample."""
    t = spectrum_table(value, base, what)
    if t[0] == "uniform":
        return {"type": "uniform", "value": t[1] * scale}
    wl, v = list(t[1]), [x * scale for x in t[2]]
    if wl[0] > LAMBDA_MIN:
        wl.insert(0, LAMBDA_MIN)
        v.insert(0, v[0])
    if wl[-1] < LAMBDA_MAX:
        wl.append(LAMBDA_MAX)
        v.append(v[-1])
    return {"type": "irregular", "wavelengths": ", ".join("%.9g" % w for w in wl),
            "values": ", ".join("%.9g" % x for x in v)}


# ======================================================================================
# Conversion to a Mitsuba scene dict
# ======================================================================================

def convert_material(mat, base):
    """(bsdf dict, emitter dict or None, polarising) for a glTF material."""
    name = mat.get("name", "?")
    st = mat.get("extensions", {}).get("STOKES_material")
    if st is None:
        raise NotConvertible("material %r: core glTF material (no STOKES_material)" % name)
    kind = st["type"]
    black = {"type": "diffuse", "reflectance": {"type": "uniform", "value": 0.0}}
    if kind == "diffuse":
        return {"type": "diffuse", "reflectance": mitsuba_spectrum(st["reflectance"], base, name)}, None, False
    if kind == "conductor":
        if "metal" in st:
            eta = mitsuba_spectrum("metal-%s-eta" % st["metal"], base, name)
            k = mitsuba_spectrum("metal-%s-k" % st["metal"], base, name)
        else:
            eta, k = mitsuba_spectrum(st["eta"], base, name), mitsuba_spectrum(st["k"], base, name)
        a = float(st.get("roughness", 0.0))
        if a == 0.0:
            return {"type": "conductor", "eta": eta, "k": k}, None, True
        return {"type": "roughconductor", "distribution": "ggx", "alpha": a, "eta": eta, "k": k}, None, True
    if kind == "dielectric":
        if "ior" not in st:
            raise NotConvertible("material %r: dispersive dielectric (%s); Mitsuba 3's dielectric takes a "
                                 "constant index" % (name, "glass " + st["glass"] if "glass" in st else "sellmeier"))
        a = float(st.get("roughness", 0.0))
        d = {"type": "dielectric" if a == 0.0 else "roughdielectric", "int_ior": float(st["ior"]), "ext_ior": 1.0}
        if a:
            d.update(distribution="ggx", alpha=a)
        return d, None, True
    if kind == "emitter":
        if st.get("two_sided"):
            raise NotConvertible("material %r: two-sided emitter (Mitsuba's area lights emit on one side)" % name)
        rad = mitsuba_spectrum(st["spectrum"], base, name, float(st.get("radiance", 1.0)))
        return black, {"type": "area", "radiance": rad}, False
    raise NotConvertible("material %r: type %r" % (name, kind))


def analyser_of(filters):
    """stokes camera filters -> the weights (a0, a1) of the measured intensity
    a0·S0 + a1·S1 (in stokes' per-pixel frame), or None for no filter. Only one ideal
    linear polariser at 0° or 90°, which is all the benchmark scenes need."""
    if not filters:
        return None
    if len(filters) != 1 or filters[0].get("type") != "polarizer" or \
            set(filters[0]) - {"type", "angle_deg"} or float(filters[0]["angle_deg"]) % 90.0 != 0.0:
        raise NotConvertible("camera filters %r (only one ideal polarizer at 0 or 90 degrees)" % filters)
    return (0.5, 0.5 if float(filters[0]["angle_deg"]) % 180.0 == 0.0 else -0.5)


def mitsuba_scene_dict(mi, scene, width, height, spp, depth, polarised, sampler="ldsampler"):
    np = _np()
    import drjit as dr
    d = {"type": "scene"}
    any_polarising = False
    for j, m in enumerate(scene["meshes"]):
        mat = scene["materials"][m["material"]] if m["material"] >= 0 else \
            {"name": "default", "extensions": {"STOKES_material": {"type": "diffuse", "reflectance": 0.8}}}
        bsdf, emitter, pol = convert_material(mat, scene["base"])
        any_polarising |= pol
        props = mi.Properties()
        props["bsdf"] = mi.load_dict(bsdf)
        if emitter is not None:
            props["emitter"] = mi.load_dict(emitter)
        has_n = m["normals"] is not None
        mesh = mi.Mesh("%s_%d" % (mat.get("name", "mesh"), j), len(m["positions"]), len(m["faces"]),
                       props=props, has_vertex_normals=has_n)
        p = mi.traverse(mesh)
        p["vertex_positions"] = dr.ravel(mi.Point3f(np.ascontiguousarray(m["positions"].T)))
        p["faces"] = dr.ravel(mi.Vector3u(np.ascontiguousarray(m["faces"].T)))
        if has_n:
            p["vertex_normals"] = dr.ravel(mi.Normal3f(np.ascontiguousarray(m["normals"].T)))
        p.update()
        d["mesh_%d" % j] = mesh
    env = scene["environment"]
    if env is not None:
        d["environment"] = {"type": "constant",
                            "radiance": mitsuba_spectrum(env["spectrum"], scene["base"], "STOKES_environment",
                                                         float(env.get("radiance", 1.0)))}
    cam = scene["camera"]
    pos, fwd = cam["position"], cam["forward"]
    # Mitsuba's camera looks down its local +Z with +Y up (its +X is the image's left);
    # look_at gives exactly the glTF camera's forward and up.
    d["sensor"] = {
        "type": "perspective", "fov_axis": "y", "fov": math.degrees(cam["yfov"]),
        "near_clip": cam["znear"], "far_clip": 1.0e5,
        "to_world": mi.ScalarTransform4f().look_at(origin=pos, target=[pos[i] + fwd[i] for i in range(3)],
                                                   up=cam["up"]),
        "film": {"type": "hdrfilm", "width": width, "height": height, "pixel_format": "rgba",
                 "component_format": "float32", "rfilter": {"type": "box"}},
        "sampler": {"type": sampler, "sample_count": spp},
    }
    path = {"type": "path", "max_depth": depth + 1, "rr_depth": 3, "hide_emitters": False}
    d["integrator"] = {"type": "stokes", "integrator": path} if polarised else path
    return d, any_polarising


# ======================================================================================
# Running stokes
# ======================================================================================

def parse_stokes_summary(stdout):
    """stokes render's summary line -> {"render_s", "total_s", "width", "height", "spp"}.
    'cornell.gltf: 256x256, 64 spp, 3.21 s rendering (5.10 s total, 0.40 s building kernels), 1.31 Msamples/s, ...'
    (host/cli/cmd_render.cpp). A change of that format is one edit here."""
    m = None
    for line in stdout.splitlines():
        m = re.search(r": (\d+)x(\d+), (\d+) spp, ([\d.]+) s rendering \(([\d.]+) s total[^)]*\)", line) or m
    if m is None:
        raise RuntimeError("no summary line in stokes' output:\n" + stdout)
    w, h, spp, rs, ts = m.groups()
    return {"width": int(w), "height": int(h), "spp": int(spp), "render_s": float(rs), "total_s": float(ts)}


def run_stokes(binary, scene_file, out, width, height, spp, depth, seed, stokes_flag, wavelengths):
    cmd = [binary, "render", scene_file, "-o", out, "--res", "%dx%d" % (width, height), "--spp", str(spp),
           "--max-depth", str(depth), "--seed", str(seed), "--wavelengths", str(wavelengths), "--quiet"]
    if stokes_flag:
        cmd.append("--stokes")
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    if r.returncode != 0:
        raise RuntimeError("%s failed (%d):\n%s%s" % (" ".join(cmd), r.returncode, r.stdout, r.stderr))
    s = parse_stokes_summary(r.stdout)
    if (s["width"], s["height"], s["spp"]) != (width, height, spp):
        raise RuntimeError("stokes rendered %r, asked for %dx%d at %d spp" % (s, width, height, spp))
    return s, cmd


def read_exr_channels(mi, path):
    """{channel name: HxW float array} of an EXR, through Mitsuba's bitmap reader."""
    np = _np()
    bmp = mi.Bitmap(path)
    names = [f.name for f in bmp.struct_()]
    arr = np.array(bmp)
    if arr.ndim == 2:
        arr = arr[:, :, None]
    return {n: arr[:, :, i].astype(np.float64) for i, n in enumerate(names)}


def luminance(ch, prefix="", weights=Y_OF_RGB):
    return sum(w * ch[prefix + c] for w, c in zip(weights, "RGB"))


def mitsuba_y_weights():
    return tuple(float(x) for x in _np().linalg.inv(_np().array(MITSUBA_XYZ_TO_SRGB))[1])


def mitsuba_xyz_scale(mi):
    """What Mitsuba's film makes of a constant spectral radiance 1: it divides ∫ L x̄ dλ by
    1 / MI_CIE_Y_NORMALIZATION = 106.7502 instead of its own ∫ ȳ dλ (106.857), so its
    X, Y, Z (and RGB, and Stokes components) are 1.0010 times stokes' ∫ L x̄ dλ / ∫ ȳ dλ.
    Mitsuba's images are divided by this before they are compared."""
    np = _np()
    lam = np.arange(LAMBDA_MIN, LAMBDA_MAX + 1.0, 1.0)  # exact for its 5 nm piecewise-linear table
    y = np.array(mi.cie1931_y(mi.Float(lam.astype(np.float32)))).astype(np.float64)
    return float(np.trapezoid(y, lam) * mi.MI_CIE_Y_NORMALIZATION)


def stokes_frame_rotation(cam, width, height):
    """(cos 2θ, sin 2θ) per pixel that turn Mitsuba's Stokes S1, S2 into stokes' frame.
    stokes measures each pixel's Stokes vector against x_s = the camera's right made ⊥ to
    the ray (kernels/generate.cl); Mitsuba's stokes integrator against x_m = ray.d × the
    camera's up (src/integrators/stokes.cpp). Both are the image's horizontal on the
    optical axis; off it they differ by θ (up to ~5° in the corners of a 0.6 rad square
    image). With light travelling along k = −d and y = k × x, θ is the angle from x_m to x_s
    toward y_m, and S' = R(θ) S: S1' = cos 2θ S1 + sin 2θ S2, S2' = −sin 2θ S1 + cos 2θ S2
    (docs/polarisation.md). Pixel centres stand for the pixel."""
    np = _np()
    f, u = np.array(cam["forward"]), np.array(cam["up"])
    r = np.cross(f, u)
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    t = math.tan(0.5 * cam["yfov"])
    j, i = np.meshgrid(np.arange(width), np.arange(height))
    sx, sy = (j + 0.5) / width, (i + 0.5) / height
    d = f + ((2 * sx - 1) * t * width / height)[..., None] * r + ((1 - 2 * sy) * t)[..., None] * u
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    xm = np.cross(d, u)
    xm /= np.linalg.norm(xm, axis=-1, keepdims=True)
    xs = r - (d @ r)[..., None] * d
    xs /= np.linalg.norm(xs, axis=-1, keepdims=True)
    theta = np.arctan2((np.cross(-d, xm) * xs).sum(-1), (xm * xs).sum(-1))
    return np.cos(2 * theta), np.sin(2 * theta)


def coverage(mi, msc, width, height, k=4):
    """Fraction of each pixel the scene's geometry covers (k×k rays per pixel through
    Mitsuba's camera): the object's pixels are those it covers entirely."""
    np = _np()
    sensor = msc.sensors()[0]
    j, i = np.meshgrid(np.arange(width * k), np.arange(height * k))
    u = ((j + 0.5) / (width * k)).ravel().astype(np.float32)
    v = ((i + 0.5) / (height * k)).ravel().astype(np.float32)
    half = mi.Float(np.full(u.size, 0.5, np.float32))
    ray, _ = sensor.sample_ray(mi.Float(np.zeros(u.size, np.float32)), half,
                               mi.Point2f(mi.Float(u), mi.Float(v)), mi.Point2f(half, half))
    hit = np.array(msc.ray_intersect(ray).is_valid()).astype(np.float64).reshape(height * k, width * k)
    return hit.reshape(height, k, width, k).mean((1, 3))


# ======================================================================================
# Statistics
# ======================================================================================

def level_stats(images):
    """Mean of the average of independent images and its standard error: the per-pixel
    sample variance over the images, summed (the image mean is a mean of independent
    pixels). Also returns the mean image and its per-pixel variance (of the mean)."""
    np = _np()
    stack = np.stack(images)
    n = len(images)
    mean_img = stack.mean(0)
    var_img = stack.var(0, ddof=1) / n if n > 1 else np.full(mean_img.shape, np.nan)
    npix = mean_img.size
    return {"mean": float(mean_img.mean()), "se": float(math.sqrt(var_img.sum()) / npix),
            "per_render": [float(x.mean()) for x in images]}, mean_img, var_img


def ratio_with_se(a, sa, b, sb):
    r = a / b
    se = abs(r) * math.sqrt((sa / a) ** 2 + (sb / b) ** 2)
    return r, se


def block_chi2(a, va, b, vb, block=8):
    """Mean over block×block tiles of (mean_a − mean_b)² / (var_a + var_b): about 1 when
    the two images agree within their noise everywhere."""
    np = _np()
    h, w = (a.shape[0] // block) * block, (a.shape[1] // block) * block
    if h == 0 or w == 0:
        return None

    def tiles(x):
        return x[:h, :w].reshape(h // block, block, w // block, block)
    ma, mb = tiles(a).mean((1, 3)), tiles(b).mean((1, 3))
    v = (tiles(va).sum((1, 3)) + tiles(vb).sum((1, 3))) / float(block * block) ** 2
    ok = v > 0
    if not ok.any():
        return None
    return float(((ma - mb)[ok] ** 2 / v[ok]).mean())


def jackknife(stack, f, min_n=2):
    """Standard error of f(stack) by the delete-one jackknife over the renders."""
    n = len(stack)
    if n <= min_n:
        return None
    np = _np()
    jk = [f(np.delete(stack, i, axis=0)) for i in range(n)]
    m = sum(jk) / n
    return math.sqrt((n - 1) / n * sum((x - m) ** 2 for x in jk))


def dolp_stats(stokes_stack, mask):
    """The degree of linear polarisation over the mask's pixels, from Y of S0, S1, S2 (as
    stokes --polvis does):
    - mean: the mean of √(S1²+S2²)/S0 on the average of the renders. Noise in S1 and S2
      raises it, so where the light is barely polarised it mostly measures noise;
    - rms_debiased: √(mean of P²/S0²) with P² = Σ_{a≠b} (S1_a S1_b + S2_a S2_b) / (n(n−1))
      over pairs of independent renders a, b: an unbiased estimate of the squared polarised
      intensity, free of that noise floor.
    Standard errors by the jackknife over the renders."""
    np = _np()
    s = np.stack(stokes_stack)  # (renders, 3, H, W): Y of S0, S1, S2

    def mean_dolp(st):
        avg = st.mean(0)
        d = np.sqrt(avg[1] ** 2 + avg[2] ** 2) / np.maximum(avg[0], 1e-12)
        return float(d[mask].mean())

    def rms_dolp(st):
        n = len(st)
        tot = st.sum(0)
        p2 = (tot[1] ** 2 - (st[:, 1] ** 2).sum(0) + tot[2] ** 2 - (st[:, 2] ** 2).sum(0)) / (n * (n - 1))
        s0 = np.maximum(st[:, 0].mean(0), 1e-12)
        return float(math.sqrt(max(float((p2 / s0 ** 2)[mask].mean()), 0.0)))
    out = {"mean": mean_dolp(s), "se": jackknife(s, mean_dolp, 1)}
    if len(s) >= 2:
        out["rms_debiased"] = rms_dolp(s)
        out["rms_debiased_se"] = jackknife(s, rms_dolp, 2)
    return out


def summarise_times(seconds, samples):
    ts = sorted(seconds)
    return {"seconds": seconds, "min_s": ts[0], "median_s": statistics.median(ts),
            "samples_per_s_median": samples / statistics.median(ts), "samples_per_s_best": samples / ts[0]}


# ======================================================================================
# The benchmark
# ======================================================================================

def bench_scene(mi, name, spec, args, stokes_bin, workdir, log):
    np = _np()
    import drjit as dr
    scene_file = os.path.join(ROOT, spec["file"])
    scene = load_gltf(scene_file)
    cam = scene["camera"]
    width, height = args.width, args.height
    if cam["aspect"] and abs(cam["aspect"] - width / height) > 1e-3:
        height = max(1, int(round(width / cam["aspect"])))  # the file's aspect: stokes uses the image's
    spp, depth, reps = args.spp, args.depth, args.repeats
    analyser = analyser_of(cam["filters"])
    polarised = spec["polarised"]
    if polarised is None:  # a scene from the command line: polarised where anything polarises
        used = {m["material"] for m in scene["meshes"]}
        polarised = bool(cam["filters"]) or any(
            convert_material(scene["materials"][i], scene["base"])[2] for i in used if i >= 0)
    variant = "llvm_ad_spectral_polarized" if polarised else "llvm_ad_spectral"
    if analyser is not None and not polarised:
        raise NotConvertible("a camera polariser needs the polarised variant")
    mi.set_variant(variant)
    d, any_pol = mitsuba_scene_dict(mi, scene, width, height, spp, depth, polarised, args.mitsuba_sampler)
    if any_pol and not polarised:
        raise NotConvertible("polarising materials: stokes renders them polarised, use the polarised variant")
    msc = mi.load_dict(d)
    samples = width * height * spp

    def mitsuba_render(seed):
        t0 = time.perf_counter()
        img = mi.render(msc, spp=spp, seed=seed)
        arr = np.array(img)
        dr.sync_thread()
        return time.perf_counter() - t0, arr

    mnames = []  # the developed film's channels, in order (R, G, B, A[, S0.R, ..., S3.B])

    def mitsuba_channels(arr):
        if not mnames:
            mnames.extend(f.name for f in msc.sensors()[0].film().bitmap().struct_())
        if arr.shape[-1] != len(mnames):
            raise RuntimeError("Mitsuba image has %d channels, its film %s" % (arr.shape[-1], mnames))
        return {n: arr[:, :, i].astype(np.float64) / (1.0 if n == "A" else xyz_scale)
                for i, n in enumerate(mnames)}

    def stokes_render(seed):
        out = os.path.join(workdir, "%s_stokes_%d.exr" % (name, seed))
        s, cmd = run_stokes(stokes_bin, scene_file, out, width, height, spp, depth, seed,
                            spec["stokes_flag"], args.wavelengths)
        return s, cmd, read_exr_channels(mi, out)

    yw = mitsuba_y_weights()
    xyz_scale = mitsuba_xyz_scale(mi)

    if polarised:
        c2, s2 = stokes_frame_rotation(cam, width, height)

    def mitsuba_components(ch):
        """Y of Mitsuba's S0..S3 in stokes' frame and convention: S1, S2 turned into stokes'
        per-pixel frame; Mitsuba's S3 > 0 turns the other way, so −S3."""
        y = [luminance(ch, p, yw) for p in ("S0.", "S1.", "S2.", "S3.")]
        return [y[0], c2 * y[1] + s2 * y[2], -s2 * y[1] + c2 * y[2], -y[3]]

    def mitsuba_level(ch):  # stokes' level is always its S0's Y: any camera filter is in its paths
        if analyser is None:
            return luminance(ch, "", yw)
        y = mitsuba_components(ch)
        return analyser[0] * y[0] + analyser[1] * y[1]

    def stokes_components(ch):  # Y of S0..S3 (stokes' S0 is its R, G, B)
        return [luminance(ch, p) for p in ("", "S1.", "S2.", "S3.")]

    log("%s: %dx%d, %d spp, max depth %d, %s" % (name, width, height, spp, depth, variant))
    # warm-ups: PoCL's kernel cache, Mitsuba's JIT kernel cache (same settings, other seed)
    warm_seed = 1000
    _, stokes_cmd, ch = stokes_render(warm_seed)
    s_levels, s_stokes = [luminance(ch)], []
    t_warm, arr = mitsuba_render(warm_seed)
    mch = mitsuba_channels(arr)
    m_levels, m_stokes = [mitsuba_level(mch)], []
    if spec["stokes_flag"]:
        s_stokes.append(stokes_components(ch))
        m_stokes.append(mitsuba_components(mch))
    log("  warm-up: Mitsuba %.2f s (with JIT compile)" % t_warm)

    s_times, m_times = [], []
    for r in range(reps):
        s, _, ch = stokes_render(r)
        s_times.append(s["render_s"])
        s_levels.append(luminance(ch))
        dt, arr = mitsuba_render(r)
        m_times.append(dt)
        mch = mitsuba_channels(arr)
        m_levels.append(mitsuba_level(mch))
        if spec["stokes_flag"]:
            s_stokes.append(stokes_components(ch))
            m_stokes.append(mitsuba_components(mch))
        log("  repeat %d: stokes %.2f s, Mitsuba %.2f s" % (r + 1, s["render_s"], dt))

    st, sm = summarise_times(s_times, samples), summarise_times(m_times, samples)
    ls, s_img, s_var = level_stats(s_levels)
    lm, m_img, m_var = level_stats(m_levels)
    ratio, ratio_se = ratio_with_se(ls["mean"], ls["se"], lm["mean"], lm["se"])
    res = {
        "scene": name, "file": spec["file"], "what": spec["what"],
        "settings": {"width": width, "height": height, "spp": spp, "max_depth_stokes": depth,
                     "max_depth_mitsuba": depth + 1, "rr_depth_mitsuba": 3, "repeats": reps,
                     "images_per_renderer": reps + 1},
        "stokes": {"command": " ".join(os.path.relpath(c, ROOT) if os.path.isabs(c) else c for c in stokes_cmd),
                   "wavelengths_per_path": args.wavelengths, **st},
        "mitsuba": {"variant": variant, "integrator": "stokes(path)" if polarised else "path",
                    "wavelengths_per_path": 4, "warmup_s_with_jit": t_warm,
                    "xyz_normalisation_divided_out": xyz_scale, **sm},
        "speed_ratio_stokes_over_mitsuba": {
            "median": st["samples_per_s_median"] / sm["samples_per_s_median"],
            "best": st["samples_per_s_best"] / sm["samples_per_s_best"]},
        # Monte Carlo efficiency 1 / (variance × time): the per-pixel variance of Y summed
        # over the image (the same number of renders on both sides), median times. It
        # counts what the 8 wavelengths of a stokes path buy against Mitsuba's 4.
        "efficiency_ratio_stokes_over_mitsuba":
            float(np.nansum(m_var) * sm["median_s"] / (np.nansum(s_var) * st["median_s"]))
            if np.nansum(s_var) > 0 else None,
        "level": {"quantity": "mean luminance Y (from linear sRGB)",
                  "stokes": ls, "mitsuba": lm, "ratio": ratio, "ratio_se": ratio_se,
                  "z": (ratio - 1.0) / ratio_se if ratio_se > 0 else None,
                  "block8_chi2": block_chi2(s_img, s_var, m_img, m_var)},
        "triangles": int(sum(len(m["faces"]) for m in scene["meshes"])),
        "conversion_warnings": scene["warnings"],
    }
    if analyser is not None:
        res["level"]["quantity"] = "mean Y through the camera's horizontal polariser: stokes' S0 (filter in " \
                                   "the path), Mitsuba's (S0 + S1)/2 from its Stokes output turned into stokes' frame"
    if spec["stokes_flag"]:
        mask = coverage(mi, msc, width, height) == 1.0  # the pixels the object covers entirely
        ds, dm = dolp_stats([c[:3] for c in s_stokes], mask), dolp_stats([c[:3] for c in m_stokes], mask)
        se = math.sqrt(ds["se"] ** 2 + dm["se"] ** 2) if ds["se"] is not None else None
        res["dolp"] = {"pixels": int(mask.sum()), "stokes": ds, "mitsuba": dm,
                       "difference": ds["mean"] - dm["mean"], "difference_se": se}
        chi2 = {}
        for k in (1, 2, 3):  # the Stokes images themselves, component by component, stokes' frame
            _, a, va = level_stats([c[k] for c in s_stokes])
            _, b, vb = level_stats([c[k] for c in m_stokes])
            chi2["S%d" % k] = block_chi2(a, va, b, vb)
        res["stokes_components_block8_chi2"] = chi2
    np.save(os.path.join(workdir, "%s_stokes_meanY.npy" % name), s_img)
    np.save(os.path.join(workdir, "%s_mitsuba_meanY.npy" % name), m_img)
    return res


def fmt_pm(x, se, digits=3):
    """x ± se, with at least `digits` decimals and enough to show two figures of se."""
    if se is None or not math.isfinite(se):
        return "%.*f" % (digits, x)
    if se > 0:
        digits = min(max(digits, 1 - int(math.floor(math.log10(se)))), 7)
    return "%.*f ± %.*f" % (digits, x, digits, se)


def markdown(report):
    s = report["settings"]
    lines = ["| scene | image | stokes Msamples/s | Mitsuba Msamples/s | speed, stokes ÷ Mitsuba | efficiency, "
             "stokes ÷ Mitsuba | level ratio ± SE (z) | block χ² | mean DoLP, stokes / Mitsuba "
             "| rms DoLP (debiased), stokes / Mitsuba | χ² S1 / S2 / S3 |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]

    def chi(x):
        return "%.2f" % x if x is not None else "–"
    for r in report["scenes"]:
        if "error" in r:
            lines.append("| %s | – | – | – | – | – | not converted: %s | – | – | – | – |" % (r["scene"], r["error"]))
            continue
        g, lv = r["settings"], r["level"]
        dolp = rms = comps = "–"
        if "dolp" in r:
            a, b = r["dolp"]["stokes"], r["dolp"]["mitsuba"]
            dolp = "%s / %s" % (fmt_pm(a["mean"], a["se"], 4), fmt_pm(b["mean"], b["se"], 4))
            if "rms_debiased" in a:
                rms = "%s / %s" % (fmt_pm(a["rms_debiased"], a["rms_debiased_se"], 4),
                                   fmt_pm(b["rms_debiased"], b["rms_debiased_se"], 4))
            c = r["stokes_components_block8_chi2"]
            comps = " / ".join(chi(c[k]) for k in ("S1", "S2", "S3"))
        eff = r["efficiency_ratio_stokes_over_mitsuba"]
        lines.append("| %s | %dx%d, %d spp | %.3f | %.3f | %.2f | %s | %s (%+.1f) | %s | %s | %s | %s |" % (
            r["scene"], g["width"], g["height"], g["spp"], r["stokes"]["samples_per_s_median"] * 1e-6,
            r["mitsuba"]["samples_per_s_median"] * 1e-6, r["speed_ratio_stokes_over_mitsuba"]["median"],
            "%.2f" % eff if eff is not None else "–",
            fmt_pm(lv["ratio"], lv["ratio_se"], 4), lv["z"] or 0.0, chi(lv["block8_chi2"]), dolp, rms, comps))
    m = report["devices"]["mitsuba"]
    head = ("`scripts/dev.sh bench-peers` (bench/peers/mitsuba.py), %s, stokes %s. stokes on %s, %d wavelengths "
            "per path; Mitsuba %s (llvm_ad_spectral, llvm_ad_spectral_polarized for the polarising scenes with "
            "the `stokes` integrator around `path`; 4 wavelengths per path; LLVM %s); CPU: %s, %s cores. Max depth "
            "%d (Mitsuba max_depth %d), Russian roulette from the third vertex in both, box filter; samplers: stokes' "
            "Owen-scrambled Sobol' pairs, Mitsuba's `%s`. Timed "
            "renders: %d each, interleaved, after a warm-up each; medians. Efficiency: 1 / (variance × time), the "
            "per-pixel variance of Y summed over the image. Level: mean luminance Y, stokes ÷ Mitsuba "
            "(Mitsuba's 1.001 XYZ normalisation divided out), SE from the per-pixel variance over the %d renders "
            "of each; block χ²: 8×8-pixel tiles of the two mean images, ≈ 1 when they agree within noise. DoLP "
            "over the pixels the object covers entirely."
            % (report["date"], report["stokes_commit"][:10], report["devices"]["stokes"], s["wavelengths_stokes"],
               m["version"], m["llvm_version"] or "?", report["devices"]["cpu"], report["devices"]["cores"],
               s["depth"], s["depth"] + 1, s["sampler_mitsuba"], s["repeats"], s["repeats"] + 1))
    return head + "\n\n" + "\n".join(lines) + "\n"


def update_docs(md):
    path = os.path.join(ROOT, "docs", "performance.md")
    begin, end = "<!-- peers:begin -->", "<!-- peers:end -->"
    text = open(path, encoding="utf-8").read() if os.path.exists(path) else ""
    block = begin + "\n## Against Mitsuba 3 (peer benchmark)\n\n" + md + end
    if begin in text and end in text:
        text = text[:text.index(begin)] + block + text[text.index(end) + len(end):]
    else:
        text = text.rstrip("\n") + "\n\n" + block + "\n"
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


def git_commit():
    """HEAD, with "-dirty" when tracked files differ from it (other than the two this
    benchmark writes itself)."""
    r = subprocess.run(["git", "-C", ROOT, "rev-parse", "HEAD"], capture_output=True, text=True)
    commit = r.stdout.strip() or "unknown"
    status = subprocess.run(["git", "-C", ROOT, "status", "--porcelain", "--untracked-files=no"],
                            capture_output=True, text=True).stdout.splitlines()
    dirty = [line[3:] for line in status if line[3:] != "docs/performance.md" and
             not line[3:].startswith("bench/results/")]
    return commit + ("-dirty" if dirty else "")


def stokes_device(stokes_bin):
    r = subprocess.run([stokes_bin, "devices"], capture_output=True, text=True)
    for line in r.stdout.splitlines():
        m = re.match(r"\s*\[\d+\]\*\s*(.*)", line)
        if m:
            return m.group(1).strip()
    return r.stdout.strip().splitlines()[0] if r.stdout.strip() else "unknown"


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown"


def parse_args(argv):
    p = argparse.ArgumentParser(description="stokes vs Mitsuba 3 peer benchmark")
    p.add_argument("--res", default="256x256", help="WxH (a scene whose camera has another aspect ratio "
                                                    "keeps W and gets H = W / aspect)")
    p.add_argument("--spp", type=int, default=64,
                   help="samples per pixel; a power of 4 with ldsampler, a square with stratified or multijitter "
                        "(Mitsuba rounds any other count up, and the samples/s would count fewer than it drew)")
    p.add_argument("--depth", type=int, default=8, help="stokes --max-depth (Mitsuba max_depth = depth + 1)")
    p.add_argument("--repeats", type=int, default=3, help="timed runs per renderer, after a warm-up each")
    p.add_argument("--scenes", default=",".join(DEFAULT_SCENES), help="comma-separated: %s, or all"
                   % ", ".join(SCENES))
    p.add_argument("--quick", action="store_true", help="smoke run: 32x32, 4 spp, depth 4, 1 repeat")
    p.add_argument("--stokes-bin", default=os.path.join(ROOT, os.environ.get("STOKES_BUILD_DIR", "build"), "stokes"))
    p.add_argument("--wavelengths", type=int, default=8, help="stokes --wavelengths (Mitsuba carries 4)")
    p.add_argument("--mitsuba-sampler", default="ldsampler", choices=["ldsampler", "independent", "multijitter", "stratified"],
                   help="Mitsuba's sampler (default ldsampler: a scrambled (0,2)-sequence, like stokes' own)")
    p.add_argument("--no-docs", action="store_true", help="do not update docs/performance.md")
    p.add_argument("--out", help="write the JSON here instead of bench/results/peers-<date>-<host>.json")
    p.add_argument("--venv", help="the virtual environment (default build/peers-venv)")
    a = p.parse_args(argv)
    if a.quick:
        a.res, a.spp, a.depth, a.repeats = "32x32", 4, 4, 1
    m = re.match(r"^(\d+)x(\d+)$", a.res)
    if not m:
        p.error("--res must be WxH")
    a.width, a.height = int(m.group(1)), int(m.group(2))
    a.scene_list = list(SCENES) if a.scenes == "all" else [s.strip() for s in a.scenes.split(",") if s.strip()]
    for s in a.scene_list:
        if s not in SCENES and not s.endswith((".gltf", ".glb")):
            p.error("unknown scene %r (known: %s; or a .gltf/.glb file)" % (s, ", ".join(SCENES)))
    if a.repeats < 1:
        p.error("--repeats must be >= 1")
    root = int(round(math.sqrt(a.spp))) if a.spp > 0 else 0
    square = a.spp > 0 and root * root == a.spp
    if a.mitsuba_sampler == "ldsampler" and not (square and root & (root - 1) == 0):
        p.error("--spp %d: Mitsuba's ldsampler draws a power of 4 (1, 4, 16, 64, 256, ...) and would round "
                "%d up" % (a.spp, a.spp))
    if a.mitsuba_sampler in ("stratified", "multijitter") and not square:
        p.error("--spp %d: Mitsuba's %s draws a square count and would round %d up" % (a.spp, a.mitsuba_sampler, a.spp))
    return a


def main(argv):
    args = parse_args(argv)

    def log(msg):
        print("bench-peers: " + msg, file=sys.stderr, flush=True)

    import mitsuba as mi
    import drjit as dr
    stokes_bin = os.path.abspath(args.stokes_bin)
    if not os.access(stokes_bin, os.X_OK):
        sys.exit("bench-peers: no stokes binary at %s (scripts/dev.sh build, or --stokes-bin PATH)" % stokes_bin)
    workdir = os.path.join(ROOT, "build", "peers")
    os.makedirs(workdir, exist_ok=True)
    llvm = os.environ.get("DRJIT_LIBLLVM_PATH", "")
    date = datetime.date.today().isoformat()
    report = {
        "benchmark": "peers: stokes vs Mitsuba 3",
        "date": date, "host": socket.gethostname(), "stokes_commit": git_commit(),
        "settings": {"res": "%dx%d" % (args.width, args.height), "spp": args.spp, "depth": args.depth,
                     "repeats": args.repeats, "wavelengths_stokes": args.wavelengths, "wavelengths_mitsuba": 4,
                     "pixel_filter": "box", "sampler_stokes": "Owen-scrambled Sobol' (0,2)-sequence per pair of dimensions",
                     "sampler_mitsuba": args.mitsuba_sampler, "russian_roulette": "from depth 3 in both",
                     "quick": args.quick},
        "devices": {"stokes": stokes_device(stokes_bin), "cpu": cpu_model(), "cores": os.cpu_count(),
                    "mitsuba": {"version": mi.__version__, "drjit_version": dr.__version__,
                                "llvm_path": llvm, "llvm_realpath": os.path.realpath(llvm) if llvm else "",
                                "llvm_version": os.environ.get("STOKES_PEERS_LLVM_VERSION", ""),
                                "llvm_note": os.environ.get("STOKES_PEERS_LLVM_NOTE", ""),
                                "threads": dr.thread_count() if hasattr(dr, "thread_count") else None}},
        "scenes": [],
    }
    for entry in args.scene_list:
        if entry in SCENES:
            name, spec = entry, SCENES[entry]
        else:  # a file: Mitsuba's variant from its content, no Stokes output
            name = os.path.splitext(os.path.basename(entry))[0]
            spec = {"file": os.path.relpath(os.path.abspath(entry), ROOT), "polarised": None,
                    "stokes_flag": False, "what": "given on the command line"}
        try:
            report["scenes"].append(bench_scene(mi, name, spec, args, stokes_bin, workdir, log))
        except NotConvertible as e:
            log("%s: not converted: %s" % (name, e))
            report["scenes"].append({"scene": name, "file": spec["file"], "error": str(e)})

    md = markdown(report)
    out_json = json.dumps(report, indent=1)
    print(out_json)
    if args.out:
        path = os.path.abspath(args.out)
    elif args.quick:
        path = os.path.join(workdir, "peers-quick.json")
    else:
        host = re.sub(r"[^A-Za-z0-9._-]+", "-", socket.gethostname()) or "host"
        path = os.path.join(ROOT, "bench", "results", "peers-%s-%s.json" % (date, host))
    with open(path, "w", encoding="utf-8") as f:
        f.write(out_json + "\n")
    log("wrote " + os.path.relpath(path, ROOT))
    if not args.quick and not args.no_docs:
        update_docs(md)
        log("updated docs/performance.md (between <!-- peers:begin --> and <!-- peers:end -->)")
    print("\n" + md, file=sys.stderr)
    return 0


if __name__ == "__main__":
    bootstrap(sys.argv[1:])
    sys.exit(main(sys.argv[1:]))
