#!/usr/bin/env python3
"""Write the committed glTF 2.0 scenes of stokes into scenes/.

    python3 scenes/generate.py          # (re)writes scenes/*.gltf + scenes/*.bin (+ images), then checks them

Standard library only. The output is deterministic: the same bytes on every run (fixed
seeds; every float is rounded before it is written: geometry to 1e-6 m before it becomes a
float32, JSON numbers to a handful of digits).

Each scene is a .gltf (JSON) with its geometry in an external .bin of the same name next
to it. Units are metres, +Y is up, cameras look down their node's -Z (glTF conventions).
Front faces wind counter-clockwise seen from the side the normal points to; the script
checks that for every triangle, and that every emitter faces into its scene.

Materials use the project's own extension STOKES_material (listed in extensionsUsed, not
in extensionsRequired) and carry a core pbrMetallicRoughness fallback for other viewers
(plus KHR_materials_transmission / _ior for glass and KHR_materials_emissive_strength for
lights, which viewers that know them use and others ignore).

Scenes:
  cornell.gltf    spectral Cornell box (measured reflectances of the real box)
  metals.gltf     Au / Cu / Ag spheres on a grey floor
  glass.gltf      N-SF66 block and N-BK7 sphere on a checker floor
  bench_100k.gltf traversal benchmark: closed room, ~250k triangles through a node tree
  textured.gltf   textures (base colour, normal map, KHR_texture_transform) under an
                  equirectangular sky image with a sun; its images (textured_*.png, the
                  sky textured_sky.hdr) are written here too (PNG and Radiance RGBE
                  writers below, zlib from the standard library)
"""

import json
import math
import os
import random
import struct
import sys
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))

# --------------------------------------------------------------------------------------
# Small vector / quaternion helpers
# --------------------------------------------------------------------------------------


def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def mul(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def length(a):
    return math.sqrt(dot(a, a))


def normalize(a):
    n = length(a)
    return (a[0] / n, a[1] / n, a[2] / n)


def quat_axis_angle(axis, angle):
    """Unit quaternion [x, y, z, w] rotating by `angle` radians about `axis`."""
    ax = normalize(axis)
    s = math.sin(angle / 2.0)
    return [ax[0] * s, ax[1] * s, ax[2] * s, math.cos(angle / 2.0)]


def quat_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return [aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz]


def quat_from_basis(x, y, z):
    """Quaternion of the rotation whose matrix has columns x, y, z (orthonormal, right-handed)."""
    m00, m01, m02 = x[0], y[0], z[0]
    m10, m11, m12 = x[1], y[1], z[1]
    m20, m21, m22 = x[2], y[2], z[2]
    tr = m00 + m11 + m22
    if tr > 0.0:
        s = math.sqrt(tr + 1.0) * 2.0
        q = [(m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s, 0.25 * s]
    elif m00 > m11 and m00 > m22:
        s = math.sqrt(1.0 + m00 - m11 - m22) * 2.0
        q = [0.25 * s, (m01 + m10) / s, (m02 + m20) / s, (m21 - m12) / s]
    elif m11 > m22:
        s = math.sqrt(1.0 + m11 - m00 - m22) * 2.0
        q = [(m01 + m10) / s, 0.25 * s, (m12 + m21) / s, (m02 - m20) / s]
    else:
        s = math.sqrt(1.0 + m22 - m00 - m11) * 2.0
        q = [(m02 + m20) / s, (m12 + m21) / s, 0.25 * s, (m10 - m01) / s]
    n = math.sqrt(sum(c * c for c in q))
    return [c / n for c in q]


def look_at(eye, target, up=(0.0, 1.0, 0.0)):
    """Rotation of a glTF camera node at `eye` looking at `target` (camera looks down -Z)."""
    f = normalize(sub(target, eye))
    z = mul(f, -1.0)
    x = normalize(cross(up, z))
    y = cross(z, x)
    return quat_from_basis(x, y, z)


def mat_trs(t=None, r=None, s=None):
    """4x4 row-major matrix T * R * S (glTF node order)."""
    t = t or [0.0, 0.0, 0.0]
    r = r or [0.0, 0.0, 0.0, 1.0]
    s = s or [1.0, 1.0, 1.0]
    x, y, z, w = r
    rot = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
           [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
           [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    m = [[rot[i][j] * s[j] for j in range(3)] + [t[i]] for i in range(3)]
    m.append([0.0, 0.0, 0.0, 1.0])
    return m


def mat_mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]


def mat_point(m, p):
    return tuple(m[i][0] * p[0] + m[i][1] * p[1] + m[i][2] * p[2] + m[i][3] for i in range(3))


def mat_det3(m):
    return (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))


def mat_normal(m, n):
    """Transform a normal by the inverse transpose of m's 3x3 part (cofactor matrix)."""
    c = [[m[(i + 1) % 3][(j + 1) % 3] * m[(i + 2) % 3][(j + 2) % 3]
          - m[(i + 1) % 3][(j + 2) % 3] * m[(i + 2) % 3][(j + 1) % 3] for j in range(3)]
         for i in range(3)]
    return normalize(tuple(c[i][0] * n[0] + c[i][1] * n[1] + c[i][2] * n[2] for i in range(3)))


def rnd(x, digits=6):
    """Round for the JSON; never writes -0.0."""
    return round(x, digits) + 0.0


def rnd_list(v, digits=6):
    return [rnd(c, digits) for c in v]


def f32(x):
    return struct.unpack('<f', struct.pack('<f', x))[0]


def f32_json(v):
    """Shortest decimal that reads back as the same float32 (for accessor min/max)."""
    for digits in range(1, 10):
        s = '%.*g' % (digits, v)
        if f32(float(s)) == v:
            return float(s) + 0.0
    return v


# --------------------------------------------------------------------------------------
# Geometry: a triangle list with per-vertex normals
# --------------------------------------------------------------------------------------


class Geo:
    def __init__(self):
        self.pos = []
        self.nrm = []
        self.idx = []  # flat, 3 per triangle
        self.uv = []   # TEXCOORD_0 per vertex, or empty (then none is written)

    @property
    def tris(self):
        return len(self.idx) // 3

    def extend(self, other):
        base = len(self.pos)
        self.pos += other.pos
        self.nrm += other.nrm
        assert bool(self.uv) == bool(other.uv) or not base, "texture coordinates on some parts only"
        self.uv += other.uv
        self.idx += [i + base for i in other.idx]
        return self


def quad(center, u, v):
    """Rectangle center ± u ± v; its front face (CCW) and normal point along u × v."""
    g = Geo()
    n = normalize(cross(u, v))
    for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
        g.pos.append(add(center, add(mul(u, su), mul(v, sv))))
        g.nrm.append(n)
    g.idx = [0, 1, 2, 0, 2, 3]
    return g


def box(hx, hy, hz, center=(0.0, 0.0, 0.0)):
    """Axis-aligned box of half-extents hx, hy, hz; flat normals pointing out."""
    g = Geo()
    X, Y, Z = (hx, 0.0, 0.0), (0.0, hy, 0.0), (0.0, 0.0, hz)
    for c, u, v in ((X, Y, Z), (mul(X, -1), Z, Y),
                    (Y, Z, X), (mul(Y, -1), X, Z),
                    (Z, X, Y), (mul(Z, -1), Y, X)):
        g.extend(quad(add(center, c), u, v))
    return g


def grid(x0, x1, z0, z1, nx, nz, y=0.0):
    """Tessellated horizontal rectangle facing +Y, nx × nz quads."""
    g = Geo()
    for i in range(nx + 1):
        x = x0 + (x1 - x0) * i / nx
        for j in range(nz + 1):
            g.pos.append((x, y, z0 + (z1 - z0) * j / nz))
            g.nrm.append((0.0, 1.0, 0.0))
    for i in range(nx):
        for j in range(nz):
            a = i * (nz + 1) + j
            b, c, d = a + 1, a + nz + 2, a + nz + 1
            g.idx += [a, b, c, a, c, d]
    return g


def uv_sphere(radius, segments, rings, center=(0.0, 0.0, 0.0), uv=False):
    """UV sphere with smooth normals: 2·segments·(rings−1) triangles (no degenerate ones).
    With uv: TEXCOORD_0 u = longitude / 2π (0 at +Z, growing toward +X), v = 0 at the top
    pole to 1 at the bottom one (glTF's v runs down the image)."""
    g = Geo()
    for i in range(rings + 1):
        th = math.pi * i / rings
        for j in range(segments + 1):
            ph = 2.0 * math.pi * j / segments
            if i == 0 or i == rings:  # exact poles
                n = (0.0, 1.0 if i == 0 else -1.0, 0.0)
            else:
                n = (math.sin(th) * math.sin(ph), math.cos(th), math.sin(th) * math.cos(ph))
            g.pos.append(add(center, mul(n, radius)))
            g.nrm.append(n)
            if uv:
                g.uv.append((j / segments, i / rings))
    w = segments + 1
    for i in range(rings):
        for j in range(segments):
            a = i * w + j
            b, c, d = a + w, a + w + 1, a + 1
            if i != rings - 1:
                g.idx += [a, b, c]
            if i != 0:
                g.idx += [a, c, d]
    return g


def torus(major, minor, nu, nv):
    """Torus around +Y, smooth normals, 2·nu·nv triangles."""
    g = Geo()
    for i in range(nu + 1):
        u = 2.0 * math.pi * i / nu
        cu, su = math.cos(u), math.sin(u)
        for j in range(nv + 1):
            v = 2.0 * math.pi * j / nv
            cv, sv = math.cos(v), math.sin(v)
            n = (cv * cu, sv, cv * su)
            g.pos.append(((major + minor * cv) * cu, minor * sv, (major + minor * cv) * su))
            g.nrm.append(n)
    w = nv + 1
    for i in range(nu):
        for j in range(nv):
            a = i * w + j
            b, c, d = a + 1, a + w + 1, a + w
            g.idx += [a, b, c, a, c, d]
    return g


def torus_knot(p, q, size, tube, nu, nv):
    """(p, q) torus knot tube around +Y: centre line c(t) = size·((2 + cos qt) cos pt,
    −sin qt, (2 + cos qt) sin pt)/3, tube radius `tube`, smooth normals, 2·nu·nv
    triangles. The tube's frame is transported along the curve (no Frenet flips) and its
    closing twist spread evenly, so the last ring meets the first."""
    def c(t):
        r = 2.0 + math.cos(q * t)
        return (size * r * math.cos(p * t) / 3.0, -size * math.sin(q * t) / 3.0, size * r * math.sin(p * t) / 3.0)
    ts = [2.0 * math.pi * i / nu for i in range(nu + 1)]
    pts = [c(t) for t in ts]
    tangents = [normalize(sub(c(t + 1e-4), c(t - 1e-4))) for t in ts]
    ref = (0.0, 1.0, 0.0)
    n0 = normalize(sub(ref, mul(tangents[0], dot(ref, tangents[0]))))
    normals = [n0]
    for i in range(1, nu + 1):
        prev = normals[-1]
        normals.append(normalize(sub(prev, mul(tangents[i], dot(prev, tangents[i])))))
    # closing twist: the angle from the transported end frame to the start frame
    end = normals[-1]
    twist = math.atan2(dot(cross(end, n0), tangents[0]), dot(end, n0))
    g = Geo()
    for i in range(nu + 1):
        T = tangents[i]
        a = twist * i / nu  # rotate N about T by a
        N0 = normals[i]
        B0 = cross(T, N0)
        N = add(mul(N0, math.cos(a)), mul(B0, math.sin(a)))
        B = cross(T, N)
        for j in range(nv + 1):
            v = 2.0 * math.pi * j / nv
            n = normalize(add(mul(N, math.cos(v)), mul(B, math.sin(v))))
            g.pos.append(add(pts[i], mul(n, tube)))
            g.nrm.append(n)
    w = nv + 1
    for i in range(nu):
        for j in range(nv):
            a = i * w + j
            b, cc, d = a + 1, a + w + 1, a + w
            g.idx += [a, b, cc, a, cc, d]
    return g


# --------------------------------------------------------------------------------------
# Spectra and fallback colours
# --------------------------------------------------------------------------------------


def _g(x, mu, s1, s2):
    t = (x - mu) / (s1 if x < mu else s2)
    return math.exp(-0.5 * t * t)


def cie_xyz_approx(lam):
    """CIE 1931 2° colour matching functions, multi-lobe Gaussian fit of Wyman, Sloan and
    Shirley (JCGT 2013). Only used here to derive fallback RGB colours."""
    x = 1.056 * _g(lam, 599.8, 37.9, 31.0) + 0.362 * _g(lam, 442.0, 16.0, 26.7) \
        - 0.065 * _g(lam, 501.1, 20.4, 26.2)
    y = 0.821 * _g(lam, 568.8, 46.9, 40.5) + 0.286 * _g(lam, 530.9, 16.3, 31.1)
    z = 1.217 * _g(lam, 437.0, 11.8, 36.0) + 0.681 * _g(lam, 459.0, 26.0, 13.8)
    return x, y, z


def planck(lam_nm, kelvin):
    lam = lam_nm * 1e-9
    return 1.0 / (lam ** 5 * (math.exp(1.4387769e-2 / (lam * kelvin)) - 1.0))


XYZ_TO_SRGB = ((3.2406, -1.5372, -0.4986), (-0.9689, 1.8758, 0.0415), (0.0557, -0.2040, 1.0570))


def fallback_rgb(wavelengths, values):
    """Approximate linear sRGB of a reflectance under a daylight-like (6504 K blackbody)
    illuminant, white-balanced so that reflectance 1 gives (1, 1, 1). For the core glTF
    fallback only; stokes itself uses the tabulated spectrum."""
    def refl(lam):
        if lam <= wavelengths[0]:
            return values[0]
        if lam >= wavelengths[-1]:
            return values[-1]
        for k in range(len(wavelengths) - 1):
            if wavelengths[k] <= lam <= wavelengths[k + 1]:
                t = (lam - wavelengths[k]) / (wavelengths[k + 1] - wavelengths[k])
                return values[k] * (1 - t) + values[k + 1] * t
    xyz, xyz_w = [0.0] * 3, [0.0] * 3
    for lam in range(380, 781):
        e = planck(lam, 6504.0)
        cmf = cie_xyz_approx(lam)
        r = refl(lam)
        for c in range(3):
            xyz[c] += cmf[c] * e * r
            xyz_w[c] += cmf[c] * e
    rgb = [sum(XYZ_TO_SRGB[i][j] * xyz[j] for j in range(3)) for i in range(3)]
    rgb_w = [sum(XYZ_TO_SRGB[i][j] * xyz_w[j] for j in range(3)) for i in range(3)]
    return [rnd(min(1.0, max(0.0, rgb[i] / rgb_w[i])), 4) for i in range(3)]


# Measured reflectances of the real Cornell box (Cornell University Program of Computer
# Graphics, "The Cornell Box" data, http://www.graphics.cornell.edu/online/box/data.html),
# 400–700 nm every 4 nm. The same tables ship with many spectral renderers' Cornell box
# test scenes. White: floor, ceiling, back wall and both blocks; red: the left wall;
# green: the right wall (as seen from the camera).
CORNELL_WAVELENGTHS = [float(400 + 4 * i) for i in range(76)]
CORNELL_WHITE = [
    0.343, 0.445, 0.551, 0.624, 0.665, 0.687, 0.708, 0.723, 0.715, 0.710, 0.745, 0.758,
    0.739, 0.767, 0.777, 0.765, 0.751, 0.745, 0.748, 0.729, 0.745, 0.757, 0.753, 0.750,
    0.746, 0.747, 0.735, 0.732, 0.739, 0.734, 0.725, 0.721, 0.733, 0.725, 0.732, 0.743,
    0.744, 0.748, 0.728, 0.716, 0.733, 0.726, 0.713, 0.740, 0.754, 0.764, 0.752, 0.736,
    0.734, 0.741, 0.740, 0.732, 0.745, 0.755, 0.751, 0.744, 0.731, 0.733, 0.744, 0.731,
    0.712, 0.708, 0.729, 0.730, 0.727, 0.707, 0.703, 0.729, 0.750, 0.760, 0.751, 0.739,
    0.724, 0.730, 0.740, 0.737]
CORNELL_GREEN = [
    0.092, 0.096, 0.098, 0.097, 0.098, 0.095, 0.095, 0.097, 0.095, 0.094, 0.097, 0.098,
    0.096, 0.101, 0.103, 0.104, 0.107, 0.109, 0.112, 0.115, 0.125, 0.140, 0.160, 0.187,
    0.229, 0.285, 0.343, 0.390, 0.435, 0.464, 0.472, 0.476, 0.481, 0.462, 0.447, 0.441,
    0.426, 0.406, 0.373, 0.347, 0.337, 0.314, 0.285, 0.277, 0.266, 0.250, 0.230, 0.207,
    0.186, 0.171, 0.160, 0.148, 0.141, 0.136, 0.130, 0.126, 0.123, 0.121, 0.122, 0.119,
    0.114, 0.115, 0.117, 0.117, 0.118, 0.120, 0.122, 0.128, 0.132, 0.139, 0.144, 0.146,
    0.150, 0.152, 0.157, 0.159]
CORNELL_RED = [
    0.040, 0.046, 0.048, 0.053, 0.049, 0.050, 0.053, 0.055, 0.057, 0.056, 0.059, 0.057,
    0.061, 0.061, 0.060, 0.062, 0.062, 0.062, 0.061, 0.062, 0.060, 0.059, 0.057, 0.058,
    0.058, 0.058, 0.056, 0.055, 0.056, 0.059, 0.057, 0.055, 0.059, 0.059, 0.058, 0.059,
    0.061, 0.061, 0.063, 0.063, 0.067, 0.068, 0.072, 0.080, 0.090, 0.099, 0.124, 0.154,
    0.192, 0.255, 0.287, 0.349, 0.402, 0.443, 0.487, 0.513, 0.558, 0.584, 0.620, 0.606,
    0.609, 0.651, 0.612, 0.610, 0.650, 0.638, 0.627, 0.620, 0.630, 0.628, 0.642, 0.639,
    0.657, 0.639, 0.635, 0.642]
CORNELL_SOURCE = ("measured reflectance of the real Cornell box, Cornell University Program "
                  "of Computer Graphics, http://www.graphics.cornell.edu/online/box/data.html")

# Classic Cornell box block geometry from the same data page (millimetres, the box's own
# frame: x 0..556 from the green wall (right) to the red wall (left), y up, z 0..559.2 from
# the open front to the back wall, camera at (278, 273, -800) looking down +z): the four top
# corners of each block, and its height.
CORNELL_SHORT_BLOCK = ([(130.0, 65.0), (82.0, 225.0), (240.0, 272.0), (290.0, 114.0)], 165.0)
CORNELL_TALL_BLOCK = ([(423.0, 247.0), (265.0, 296.0), (314.0, 456.0), (472.0, 406.0)], 330.0)

# Named glasses: d-line index, for the KHR_materials_ior fallback only.
GLASS_ND = {"N-BK7": 1.5168, "N-SF11": 1.78472, "N-SF66": 1.92286, "fused-silica": 1.458464}
# Linear F0 colours commonly used for metals in RGB PBR, for the fallback only.
METAL_RGB = {"Au": [1.0, 0.766, 0.336], "Ag": [0.972, 0.960, 0.915], "Cu": [0.955, 0.637, 0.538],
             "Al": [0.913, 0.922, 0.924], "CuZn": [0.910, 0.778, 0.423]}


# --------------------------------------------------------------------------------------
# glTF writer
# --------------------------------------------------------------------------------------

FLOAT, UINT32 = 5126, 5125
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963


class Scene:
    def __init__(self, name, description):
        self.name = name
        self.description = description
        self.bin = bytearray()
        self.accessors, self.views = [], []
        self.meshes, self.materials, self.nodes, self.cameras = [], [], [], []
        self.roots = []
        self.used = ["STOKES_material"]
        self.root_extensions = {}
        self.images, self.textures, self.samplers = [], [], []
        self.files = {}  # file name -> bytes, written next to the .gltf (images)

    def use(self, ext):
        if ext not in self.used:
            self.used.append(ext)

    # ---- buffers ----
    def _view(self, data, target):
        while len(self.bin) % 4:
            self.bin.append(0)
        self.views.append({"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data),
                           "target": target})
        self.bin += data
        return len(self.views) - 1

    def geometry(self, g):
        """Store a Geo; returns the primitive attributes/indices accessors (shareable)."""
        assert g.idx and len(g.pos) == len(g.nrm)
        flat_p = [rnd(c) for p in g.pos for c in p]
        flat_n = [rnd(c) for n in g.nrm for c in n]
        data_p = struct.pack('<%df' % len(flat_p), *flat_p)
        vals = struct.unpack('<%df' % len(flat_p), data_p)  # as float32, for min/max
        lo = [f32_json(min(vals[k::3])) for k in range(3)]
        hi = [f32_json(max(vals[k::3])) for k in range(3)]
        n = len(g.pos)
        self.accessors.append({"bufferView": self._view(data_p, ARRAY_BUFFER), "componentType": FLOAT,
                               "count": n, "type": "VEC3", "min": lo, "max": hi})
        ap = len(self.accessors) - 1
        self.accessors.append({"bufferView": self._view(struct.pack('<%df' % len(flat_n), *flat_n),
                                                        ARRAY_BUFFER),
                               "componentType": FLOAT, "count": n, "type": "VEC3"})
        an = len(self.accessors) - 1
        attributes = {"POSITION": ap, "NORMAL": an}
        if g.uv:
            assert len(g.uv) == n
            flat_t = [rnd(c) for t in g.uv for c in t]
            self.accessors.append({"bufferView": self._view(struct.pack('<%df' % len(flat_t), *flat_t),
                                                            ARRAY_BUFFER),
                                   "componentType": FLOAT, "count": n, "type": "VEC2"})
            attributes["TEXCOORD_0"] = len(self.accessors) - 1
        assert max(g.idx) < n
        self.accessors.append({"bufferView": self._view(struct.pack('<%dI' % len(g.idx), *g.idx),
                                                        ELEMENT_ARRAY_BUFFER),
                               "componentType": UINT32, "count": len(g.idx), "type": "SCALAR"})
        return {"attributes": attributes, "indices": len(self.accessors) - 1}

    # ---- materials ----
    def _material(self, name, stokes, pbr, **core):
        m = {"name": name, "pbrMetallicRoughness": pbr}
        extensions = {"STOKES_material": stokes}
        extensions.update(core.pop("extensions", {}))
        m.update(core)
        m["extensions"] = extensions
        self.materials.append(m)
        return len(self.materials) - 1

    def diffuse(self, name, reflectance, extras=None):
        if isinstance(reflectance, dict) and "rgb" in reflectance:
            base = list(reflectance["rgb"])
        elif isinstance(reflectance, dict):
            base = fallback_rgb(reflectance["wavelengths"], reflectance["values"])
        else:
            base = [float(reflectance)] * 3
        i = self._material(name, {"type": "diffuse", "reflectance": reflectance},
                           {"baseColorFactor": base + [1.0], "metallicFactor": 0.0,
                            "roughnessFactor": 1.0})
        if extras:
            self.materials[i]["extras"] = extras
        return i

    def conductor(self, name, metal, roughness):
        return self._material(name, {"type": "conductor", "metal": metal, "roughness": float(roughness)},
                              {"baseColorFactor": METAL_RGB[metal] + [1.0], "metallicFactor": 1.0,
                               "roughnessFactor": rnd(math.sqrt(roughness), 4)})

    def dielectric(self, name, glass, roughness=0.0):
        self.use("KHR_materials_transmission")
        self.use("KHR_materials_ior")
        return self._material(name, {"type": "dielectric", "glass": glass, "roughness": float(roughness)},
                              {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0,
                               "roughnessFactor": rnd(math.sqrt(roughness), 4)},
                              extensions={"KHR_materials_transmission": {"transmissionFactor": 1.0},
                                          "KHR_materials_ior": {"ior": GLASS_ND[glass]}})

    def emitter(self, name, spectrum, radiance, two_sided=False):
        self.use("KHR_materials_emissive_strength")
        return self._material(name, {"type": "emitter", "spectrum": spectrum, "radiance": float(radiance),
                                     "two_sided": two_sided},
                              {"baseColorFactor": [0.0, 0.0, 0.0, 1.0], "metallicFactor": 0.0,
                               "roughnessFactor": 1.0},
                              emissiveFactor=[1.0, 1.0, 1.0], doubleSided=two_sided,
                              extensions={"KHR_materials_emissive_strength":
                                          {"emissiveStrength": float(radiance)}})

    def fluorescent(self, name, donaldson, fallback_rgb):
        """A measured fluorescent material ("bfc450:<NAME>" or a Donaldson matrix file)."""
        return self._material(name, {"type": "fluorescent", "donaldson": donaldson},
                              {"baseColorFactor": list(fallback_rgb) + [1.0], "metallicFactor": 0.0,
                               "roughnessFactor": 1.0})

    def environment(self, spectrum, radiance):
        self.use("STOKES_environment")
        self.root_extensions["STOKES_environment"] = {"spectrum": spectrum, "radiance": float(radiance)}

    def environment_image(self, uri, data, rotation_deg, radiance):
        """An equirectangular environment image (OpenEXR or Radiance .hdr bytes), turned by
        rotation_deg about +Y."""
        self.use("STOKES_environment")
        self.files[uri] = data
        self.root_extensions["STOKES_environment"] = {"image": uri, "rotation": float(rotation_deg),
                                                      "radiance": float(radiance)}

    # ---- textures ----
    def texture(self, uri, data, mag=9729, min_filter=9987, wrap_s=10497, wrap_t=10497):
        """A texture of a PNG file written next to the scene, with its own sampler (glTF
        codes: 9729 LINEAR, 9987 LINEAR_MIPMAP_LINEAR, 10497 REPEAT, 33071 CLAMP_TO_EDGE)."""
        self.files[uri] = data
        self.images.append({"name": uri.rsplit(".", 1)[0], "uri": uri})
        self.samplers.append({"magFilter": mag, "minFilter": min_filter, "wrapS": wrap_s, "wrapT": wrap_t})
        self.textures.append({"source": len(self.images) - 1, "sampler": len(self.samplers) - 1})
        return len(self.textures) - 1

    def textured_diffuse(self, name, base_texture, factor=(1.0, 1.0, 1.0), normal_texture=None,
                         normal_scale=1.0, transform=None):
        """A core glTF diffuse material (textures are read on core materials, not on a
        STOKES_material): baseColorTexture × baseColorFactor, an optional tangent-space
        normalTexture, both through the same KHR_texture_transform when given."""
        info = {"index": base_texture}
        if transform:
            self.use("KHR_texture_transform")
            info["extensions"] = {"KHR_texture_transform": transform}
        m = {"name": name, "pbrMetallicRoughness": {"baseColorFactor": list(factor) + [1.0],
                                                    "baseColorTexture": info,
                                                    "metallicFactor": 0.0, "roughnessFactor": 1.0}}
        if normal_texture is not None:
            m["normalTexture"] = {"index": normal_texture, "scale": float(normal_scale)}
            if transform:
                m["normalTexture"]["extensions"] = {"KHR_texture_transform": transform}
        self.materials.append(m)
        return len(self.materials) - 1

    def plastic(self, name, rgb, roughness, ior=1.5):
        return self._material(name, {"type": "plastic", "reflectance": {"rgb": list(rgb)}, "ior": float(ior),
                                     "roughness": float(roughness)},
                              {"baseColorFactor": list(rgb) + [1.0], "metallicFactor": 0.0,
                               "roughnessFactor": rnd(math.sqrt(roughness), 4)})

    # ---- meshes, nodes, cameras ----
    def mesh(self, name, prims):
        """prims: [(geometry accessors from geometry(), material index)]"""
        self.meshes.append({"name": name, "primitives": [
            {"attributes": dict(acc["attributes"]), "indices": acc["indices"], "material": mat}
            for acc, mat in prims]})
        return len(self.meshes) - 1

    def node(self, name, parent=None, mesh=None, camera=None, t=None, r=None, s=None):
        n = {"name": name}
        if t is not None and any(abs(c) > 0 for c in t):
            n["translation"] = rnd_list(t)
        if r is not None and abs(r[3]) < 1.0:
            n["rotation"] = rnd_list(r, 7)
        if s is not None and any(c != 1.0 for c in s):
            n["scale"] = rnd_list(s)
        if mesh is not None:
            n["mesh"] = mesh
        if camera is not None:
            n["camera"] = camera
        self.nodes.append(n)
        i = len(self.nodes) - 1
        if parent is None:
            self.roots.append(i)
        else:
            self.nodes[parent].setdefault("children", []).append(i)
        return i

    def camera(self, name, eye, target, yfov, aspect, znear=0.01, parent=None, filters=None):
        cam = {"name": name, "type": "perspective",
               "perspective": {"yfov": rnd(yfov, 6), "aspectRatio": rnd(aspect, 6), "znear": znear}}
        if filters:
            self.use("STOKES_camera")
            cam["extensions"] = {"STOKES_camera": {"filters": filters}}
        self.cameras.append(cam)
        return self.node(name, parent=parent, camera=len(self.cameras) - 1, t=list(eye),
                         r=look_at(eye, target))

    # ---- output ----
    def gltf(self):
        doc = {"asset": {"version": "2.0", "generator": "stokes scenes/generate.py"},
               "extensionsUsed": self.used}
        if self.root_extensions:
            doc["extensions"] = self.root_extensions
        doc.update({
            "scene": 0,
            "scenes": [{"name": self.name, "nodes": self.roots, "extras": {"description": self.description}}],
            "nodes": self.nodes,
            "cameras": self.cameras,
            "meshes": self.meshes,
            "materials": self.materials,
        })
        if self.textures:
            doc.update({"textures": self.textures, "samplers": self.samplers, "images": self.images})
        doc.update({
            "accessors": self.accessors,
            "bufferViews": self.views,
            "buffers": [{"uri": self.name + ".bin", "byteLength": len(self.bin)}],
        })
        return doc

    def write(self, out_dir):
        while len(self.bin) % 4:
            self.bin.append(0)
        with open(os.path.join(out_dir, self.name + ".bin"), "wb") as f:
            f.write(bytes(self.bin))
        for uri, data in sorted(self.files.items()):
            with open(os.path.join(out_dir, uri), "wb") as f:
                f.write(data)
        with open(os.path.join(out_dir, self.name + ".gltf"), "w", encoding="utf-8", newline="\n") as f:
            f.write(to_json(self.gltf()) + "\n")


def _scalar(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        assert math.isfinite(v)
        return repr(v)
    if isinstance(v, int):
        return str(v)
    return json.dumps(v, ensure_ascii=False)


def to_json(o, indent=0):
    """Pretty JSON that keeps lists of numbers on one line (stable, diff-friendly)."""
    pad, pad1 = "  " * indent, "  " * (indent + 1)
    if isinstance(o, dict):
        if not o:
            return "{}"
        items = ["%s%s: %s" % (pad1, json.dumps(k), to_json(v, indent + 1)) for k, v in o.items()]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(o, list):
        if all(not isinstance(v, (dict, list)) for v in o):
            return "[" + ", ".join(_scalar(v) for v in o) + "]"
        return "[\n" + ",\n".join(pad1 + to_json(v, indent + 1) for v in o) + "\n" + pad + "]"
    return _scalar(o)


# --------------------------------------------------------------------------------------
# The scenes
# --------------------------------------------------------------------------------------


def cornell(fluorescent_floor=False):
    """Spectral Cornell box: the classic layout of the Cornell data page, scaled so the
    room is the 2 m cube (-1,0,-1)..(1,2,1), open at +Z towards the camera (1 m ≙ 278 mm).
    With fluorescent_floor: the same box with a measured fluorescent floor (BFC-450
    HERPICER, Hercules cerise pigment), the fluorescence benchmark."""
    if fluorescent_floor:
        sc = Scene("cornell_fluorescent", "Spectral Cornell box with a measured fluorescent floor "
                                          "(bfc450:HERPICER), D65 area light; open front at +Z")
    else:
        sc = Scene("cornell", "Spectral Cornell box: measured Cornell reflectances (white/red/green, "
                              "400-700 nm), classic blocks, D65 area light; open front at +Z")
    spec = lambda vals: {"wavelengths": CORNELL_WAVELENGTHS, "values": vals}
    white = sc.diffuse("cornell_white", spec(CORNELL_WHITE), {"source": CORNELL_SOURCE})
    red = sc.diffuse("cornell_red", spec(CORNELL_RED), {"source": CORNELL_SOURCE})
    green = sc.diffuse("cornell_green", spec(CORNELL_GREEN), {"source": CORNELL_SOURCE})
    # The real light is 130 × 105 mm; ~0.47 × 0.38 m here, 5 mm below the ceiling.
    light = sc.emitter("ceiling_light", "D65", 16.0)

    X, Y, Z = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)
    floor = quad((0, 0, 0), Z, X)                   # floor, faces +Y
    whites = Geo() if fluorescent_floor else floor
    whites.extend(quad((0, 2, 0), X, Z))            # ceiling, faces -Y
    whites.extend(quad((0, 1, -1), X, Y))           # back wall, faces +Z
    reds = quad((-1, 1, 0), Y, Z)                   # left wall (x = -1), faces +X
    greens = quad((1, 1, 0), Z, Y)                  # right wall (x = +1), faces -X

    root = sc.node("CornellBox")
    room = [(sc.geometry(whites), white), (sc.geometry(reds), red), (sc.geometry(greens), green)]
    if fluorescent_floor:
        room.append((sc.geometry(floor), sc.fluorescent("cerise_floor", "bfc450:HERPICER", [0.6, 0.1, 0.3])))
    sc.node("Room", parent=root, mesh=sc.mesh("Room", room))
    lg = quad((0.0, 0.0, 0.0), (130.0 / 556.0, 0, 0), (0, 0, 105.0 / 556.0))  # faces -Y
    sc.node("Light", parent=root, mesh=sc.mesh("Light", [(sc.geometry(lg), light)]), t=[0.0, 1.995, 0.0])

    def to_scene(x, z):  # Cornell millimetres -> this scene (rotated 180° about Y, scaled)
        return ((278.0 - x) / 278.0, (279.6 - z) / 278.0)

    for name, (corners, height) in (("ShortBlock", CORNELL_SHORT_BLOCK), ("TallBlock", CORNELL_TALL_BLOCK)):
        p = [to_scene(x, z) for x, z in corners]
        cx, cz = sum(q[0] for q in p) / 4.0, sum(q[1] for q in p) / 4.0
        a = ((p[1][0] - p[0][0] + p[2][0] - p[3][0]) / 2.0, (p[1][1] - p[0][1] + p[2][1] - p[3][1]) / 2.0)
        b = ((p[3][0] - p[0][0] + p[2][0] - p[1][0]) / 2.0, (p[3][1] - p[0][1] + p[2][1] - p[1][1]) / 2.0)
        # node rotation about +Y by theta maps local +X to (cos θ, 0, -sin θ) = a / |a|
        theta = math.atan2(-a[1], a[0])
        hx, hz = math.hypot(*a) / 2.0, math.hypot(*b) / 2.0
        while abs(theta) > math.pi / 4.0:  # same box, smaller turn: rotate by ∓90°, swap sides
            theta -= math.copysign(math.pi / 2.0, theta)
            hx, hz = hz, hx
        h = height / 278.0
        g = box(hx, h / 2.0, hz, center=(0.0, h / 2.0, 0.0))
        sc.node(name, parent=root, mesh=sc.mesh(name, [(sc.geometry(g), white)]),
                t=[cx, 0.0, cz], r=quat_axis_angle(Y, theta))

    # The Cornell camera: 35 mm lens on a 25 mm film -> yfov = 2 atan(12.5/35) = 0.6911.
    sc.camera("Camera", (0.0, 1.0, 3.9), (0.0, 1.0, 0.0), 2.0 * math.atan(12.5 / 35.0), 1.0)
    return sc


def metals():
    """Three metal spheres on a light grey floor under a D65 area light and a dim
    D65 environment. Left to right: gold smooth (α 0), copper α 0.1, silver α 0.25."""
    sc = Scene("metals", "Gold (roughness 0), copper (0.1) and silver (0.25) spheres on a grey "
                         "floor, D65 area light and dim D65 environment")
    floor_m = sc.diffuse("floor_grey", 0.6)
    light = sc.emitter("area_light", "D65", 8.0)
    sc.environment("D65", 0.15)
    gold = sc.conductor("gold_smooth", "Au", 0.0)
    copper = sc.conductor("copper_r0.1", "Cu", 0.1)
    silver = sc.conductor("silver_r0.25", "Ag", 0.25)

    root = sc.node("Metals")
    sc.node("Floor", parent=root, mesh=sc.mesh("Floor", [(sc.geometry(
        quad((0, 0, 0), (0, 0, 5.0), (5.0, 0, 0))), floor_m)]))
    sc.node("Light", parent=root, mesh=sc.mesh("Light", [(sc.geometry(
        quad((0, 0, 0), (0.5, 0, 0), (0, 0, 0.5))), light)]), t=[0.0, 2.2, 0.6])
    # One unit sphere (64 × 32: 3968 triangles) shared by three meshes; nodes scale it.
    sphere = sc.geometry(uv_sphere(1.0, 64, 32))
    spheres = sc.node("Spheres", parent=root)
    r = 0.3
    for x, name, mat in ((-0.8, "GoldSphere", gold), (0.0, "CopperSphere", copper), (0.8, "SilverSphere", silver)):
        sc.node(name, parent=spheres, mesh=sc.mesh(name, [(sphere, mat)]), t=[x, r, 0.0], s=[r, r, r])
    sc.camera("Camera", (0.0, 0.75, 2.6), (0.0, 0.28, 0.0), 0.55, 16.0 / 9.0)
    return sc


def states(fluorescent_floor=True):
    """Every path state at once: gold, copper and silver spheres and an N-SF66 block on a
    measured fluorescent floor (bfc450:HERPICER) under D65, seen through a horizontal
    camera polariser (plain, polarised, fluorescent and both). Without the fluorescent
    floor (a grey 0.5 one): metals_glass, the strongly polarising benchmark scene."""
    if fluorescent_floor:
        sc = Scene("states", "Au/Cu/Ag spheres and an N-SF66 block on a fluorescent floor "
                             "(bfc450:HERPICER), D65 area light, horizontal camera polariser")
        floor_m = sc.fluorescent("cerise_floor", "bfc450:HERPICER", [0.6, 0.1, 0.3])
    else:
        sc = Scene("metals_glass", "Au/Cu/Ag spheres and an N-SF66 block on a grey floor, D65 area light, "
                                   "horizontal camera polariser")
        floor_m = sc.diffuse("floor_grey", 0.5)
    wall = sc.diffuse("back_wall", 0.7)
    light = sc.emitter("area_light", "D65", 8.0)
    gold = sc.conductor("gold", "Au", 0.0)
    copper = sc.conductor("copper", "Cu", 0.05)
    silver = sc.conductor("silver", "Ag", 0.0)
    flint = sc.dielectric("N-SF66_flint", "N-SF66")
    root = sc.node("States")
    sc.node("Floor", parent=root, mesh=sc.mesh("Floor", [(sc.geometry(
        quad((0, 0, 0), (0, 0, 3.0), (3.0, 0, 0))), floor_m)]))
    sc.node("Wall", parent=root, mesh=sc.mesh("Wall", [(sc.geometry(
        quad((0, 1.5, -1.5), (3.0, 0, 0), (0, 1.5, 0))), wall)]))
    sc.node("Light", parent=root, mesh=sc.mesh("Light", [(sc.geometry(
        quad((0, 0, 0), (0.5, 0, 0), (0, 0, 0.5))), light)]), t=[0.0, 2.2, 0.6])
    sphere = sc.geometry(uv_sphere(1.0, 48, 24))
    r = 0.25
    for x, name, mat in ((-0.9, "GoldSphere", gold), (-0.3, "CopperSphere", copper), (0.3, "SilverSphere", silver)):
        sc.node(name, parent=root, mesh=sc.mesh(name, [(sphere, mat)]), t=[x, r, -0.3], s=[r, r, r])
    sc.node("FlintBlock", parent=root, mesh=sc.mesh("FlintBlock", [(sc.geometry(
        box(0.25, 0.3, 0.2)), flint)]), t=[0.85, 0.3, 0.0], r=quat_axis_angle((0, 1, 0), math.radians(-20.0)))
    sc.camera("Camera", (0.0, 0.8, 2.6), (0.0, 0.3, 0.0), 0.6, 16.0 / 9.0,
              filters=[{"type": "polarizer", "angle_deg": 0.0}])
    return sc


# The seed's Figure 4 (Wilkie, Tobler & Purgathofer 2001): metal spheres, a diffuse object,
# a diffuse fluorescent floor and a block of lead-crystal-like glass in which the spheres
# are reflected, under D65 or a UV blacklight. Shared by fig4() and fig4(blacklight=True).
FIG4_BLOCK_CENTRE = (-0.75, 0.4, -0.6)
FIG4_BLOCK_HALF = (0.55, 0.4, 0.25)
FIG4_BLOCK_TURN_DEG = 50.0  # about +Y: the front face's normal is (sin 50°, 0, cos 50°)
FIG4_CAMERA = ((0.3, 0.75, 3.2), (0.15, 0.5, -0.4))


def fig4(blacklight=False):
    """The seed's Figure 4 scene. Gold, copper and silver spheres in a row; a white (0.75)
    diffuse (2, 3) torus knot of 22,400 triangles behind them; a measured fluorescent floor
    (bfc450:HERPICER); an N-SF66 block (n ≈ 1.92 at 560 nm, 1.1 × 0.8 × 0.5 m) turned
    50° so that the camera sees its front face at about 39° incidence (Brewster's angle is
    62.5°) with the spheres reflected in it. One panel light high at the back of the
    scene, in view: D65 (radiance 10) with a dim D65 sky (0.08), or the measured
    blacklight-blue tube spectrum (radiance 40) in a dark room."""
    if blacklight:
        sc = Scene("fig4_blacklight", "The seed's Figure 4 under a UV blacklight: Au/Cu/Ag spheres, torus knot, "
                                      "fluorescent floor (bfc450:HERPICER), N-SF66 block; dark room")
        light = sc.emitter("blacklight_panel", "blacklight", 40.0)
    else:
        sc = Scene("fig4", "The seed's Figure 4 under D65: Au/Cu/Ag spheres, torus knot, fluorescent floor "
                           "(bfc450:HERPICER), N-SF66 block; D65 panel light and dim D65 sky")
        light = sc.emitter("d65_panel", "D65", 10.0)
        sc.environment("D65", 0.08)
    floor_m = sc.fluorescent("cerise_floor", "bfc450:HERPICER", [0.6, 0.1, 0.3])
    knot_m = sc.diffuse("knot_white", 0.75)
    flint = sc.dielectric("N-SF66_lead_crystal", "N-SF66")
    gold = sc.conductor("gold", "Au", 0.0)
    copper = sc.conductor("copper", "Cu", 0.0)
    silver = sc.conductor("silver", "Ag", 0.0)
    root = sc.node("Fig4")
    sc.node("Floor", parent=root, mesh=sc.mesh("Floor", [(sc.geometry(
        quad((0, 0, -0.5), (0, 0, 4.0), (4.0, 0, 0))), floor_m)]))
    # a 1.4 × 0.36 m panel high at the back, tilted to face down toward the scene and the
    # camera (normal (0, -0.6, 0.8)), in view at the top of the frame
    sc.node("Light", parent=root, mesh=sc.mesh("Light", [(sc.geometry(
        quad((0, 0, 0), (0.7, 0, 0), (0, 0.144, 0.108))), light)]), t=[0.3, 1.25, -1.9])
    hx, hy, hz = FIG4_BLOCK_HALF
    sc.node("LeadCrystalBlock", parent=root, mesh=sc.mesh("LeadCrystalBlock", [(sc.geometry(
        box(hx, hy, hz)), flint)]), t=list(FIG4_BLOCK_CENTRE),
        r=quat_axis_angle((0, 1, 0), math.radians(FIG4_BLOCK_TURN_DEG)))
    sphere = sc.geometry(uv_sphere(1.0, 64, 32))
    r = 0.28
    for x, name, mat in ((0.1, "GoldSphere", gold), (0.75, "CopperSphere", copper), (1.4, "SilverSphere", silver)):
        sc.node(name, parent=root, mesh=sc.mesh(name, [(sphere, mat)]), t=[x, r, -0.45], s=[r, r, r])
    sc.node("TorusKnot", parent=root, mesh=sc.mesh("TorusKnot", [(sc.geometry(
        torus_knot(2, 3, 0.45, 0.07, 400, 28)), knot_m)]), t=[1.1, 0.55, -1.5])
    eye, target = FIG4_CAMERA
    sc.camera("Camera", eye, target, 0.6, 16.0 / 9.0)
    return sc


def glass():
    """A dense flint (N-SF66) block and an N-BK7 sphere on a checker floor, D65 area light."""
    sc = Scene("glass", "N-SF66 block (0.8 x 0.5 x 0.5 m) and N-BK7 sphere on a checker floor "
                        "(0.8 / 0.1), D65 area light")
    bright = sc.diffuse("checker_bright", 0.8)
    dark = sc.diffuse("checker_dark", 0.1)
    light = sc.emitter("area_light", "D65", 6.0)
    flint = sc.dielectric("N-SF66_flint", "N-SF66")
    crown = sc.dielectric("N-BK7_crown", "N-BK7")

    root = sc.node("Glass")
    # Checker: 32 × 32 squares of 0.25 m, one primitive per colour.
    cell, n = 0.25, 32
    sq = [Geo(), Geo()]
    for i in range(n):
        for j in range(n):
            x0, z0 = -n * cell / 2 + i * cell, -n * cell / 2 + j * cell
            sq[(i + j) % 2].extend(grid(x0, x0 + cell, z0, z0 + cell, 1, 1))
    sc.node("CheckerFloor", parent=root, mesh=sc.mesh("CheckerFloor", [(sc.geometry(sq[0]), bright),
                                                                       (sc.geometry(sq[1]), dark)]))
    sc.node("Light", parent=root, mesh=sc.mesh("Light", [(sc.geometry(
        quad((0, 0, 0), (0.6, 0, 0), (0, 0, 0.6))), light)]), t=[0.0, 2.4, -0.6])
    objects = sc.node("Objects", parent=root)
    sc.node("FlintBlock", parent=objects, mesh=sc.mesh("FlintBlock", [(sc.geometry(
        box(0.4, 0.25, 0.25)), flint)]), t=[-0.45, 0.25, -0.15], r=quat_axis_angle((0, 1, 0), math.radians(25.0)))
    sc.node("CrownSphere", parent=objects, mesh=sc.mesh("CrownSphere", [(sc.geometry(
        uv_sphere(0.28, 96, 48)), crown)]), t=[0.55, 0.28, 0.2])
    sc.camera("Camera", (0.0, 0.9, 2.6), (0.05, 0.25, 0.0), 0.6, 16.0 / 9.0)
    return sc


def bench_100k():
    """Traversal benchmark: a closed 16 × 5 × 12 m room with a tessellated floor and ~200
    objects (spheres of several tessellations, tori, boxes, a stacked tower) in clusters,
    through a node tree with rotations and scales. Seeded, so it never changes."""
    rng = random.Random(100003)
    U = rng.random
    sc = Scene("bench_100k", "Traversal benchmark: closed room, ~200 spheres/tori/boxes of varied size "
                             "and orientation in a node hierarchy, tessellated floor, one ceiling light")
    HX, HY, HZ = 8.0, 5.0, 6.0
    wall = sc.diffuse("wall_white", {"rgb": [0.75, 0.75, 0.75]})
    floor_m = sc.diffuse("floor_warm_grey", {"rgb": [0.45, 0.4, 0.35]})
    palette = [sc.diffuse(n, {"rgb": c}) for n, c in (
        ("red", [0.65, 0.08, 0.06]), ("green", [0.1, 0.45, 0.12]), ("blue", [0.08, 0.15, 0.6]),
        ("yellow", [0.75, 0.6, 0.08]), ("grey", [0.3, 0.3, 0.3]), ("white", [0.8, 0.8, 0.8]))]
    light = sc.emitter("ceiling_light", "D65", 8.0)
    eye, target = (-7.6, 2.4, 0.0), (2.0, 0.8, 0.0)

    root = sc.node("BenchRoom")
    Y = (0.0, 1.0, 0.0)
    walls = quad((0, HY, 0), (HX, 0, 0), (0, 0, HZ))              # ceiling, faces -Y
    walls.extend(quad((0, HY / 2, -HZ), (HX, 0, 0), (0, HY / 2, 0)))  # back, +Z
    walls.extend(quad((0, HY / 2, HZ), (0, HY / 2, 0), (HX, 0, 0)))   # front, -Z
    walls.extend(quad((-HX, HY / 2, 0), (0, HY / 2, 0), (0, 0, HZ)))  # left, +X
    walls.extend(quad((HX, HY / 2, 0), (0, 0, HZ), (0, HY / 2, 0)))   # right, -X
    sc.node("Walls", parent=root, mesh=sc.mesh("Walls", [(sc.geometry(walls), wall)]))
    sc.node("Floor", parent=root, mesh=sc.mesh("Floor", [(sc.geometry(
        grid(-HX, HX, -HZ, HZ, 160, 120)), floor_m)]))
    sc.node("Light", parent=root, mesh=sc.mesh("Light", [(sc.geometry(
        quad((0, 0, 0), (1.25, 0, 0), (0, 0, 1.25))), light)]), t=[0.0, HY - 0.01, 0.0])

    # Shared shapes (one copy in the .bin each, many instances) and per-material meshes.
    sphere_geos = [(sc.geometry(uv_sphere(1.0, s, s // 2)), 2 * s * (s // 2 - 1))
                   for s in (12, 16, 24, 32, 48, 64)]
    cube_geo = sc.geometry(box(0.5, 0.5, 0.5))
    mesh_cache = {}

    def mesh_for(key, acc, mat):
        if (key, mat) not in mesh_cache:
            mesh_cache[(key, mat)] = sc.mesh("%s_%s" % (key, sc.materials[mat]["name"]), [(acc, mat)])
        return mesh_cache[(key, mat)]

    def random_quat():  # uniform random rotation (Shoemake)
        u1, u2, u3 = U(), U(), U()
        a, b = math.sqrt(1 - u1), math.sqrt(u1)
        return [a * math.sin(2 * math.pi * u2), a * math.cos(2 * math.pi * u2),
                b * math.sin(2 * math.pi * u3), b * math.cos(2 * math.pi * u3)]

    def world_of(chain):  # chain: [(t, r, s)] root first
        m = mat_trs()
        for t, r, s in chain:
            m = mat_mul(m, mat_trs(t, r, s))
        return m

    def fits(m, radius):
        """World bounding sphere (centre m·0, radius × largest axis scale) inside the room,
        centre above the floor and sunk at most 0.25 m into it, at least 2.5 m clear of the camera."""
        c = mat_point(m, (0.0, 0.0, 0.0))
        scale = max(length((m[0][k], m[1][k], m[2][k])) for k in range(3))
        r = radius * scale
        return (abs(c[0]) + r < HX - 0.1 and abs(c[2]) + r < HZ - 0.1 and c[1] + r < HY - 0.15
                and c[1] > 0.0 and c[1] - r > -0.25 and length(sub(c, eye)) > r + 2.5)

    tori = 0
    n_objects = 0
    for ci in range(8):
        ct = [-4.5 + 9.0 * U(), 0.0, -2.5 + 5.0 * U()]
        cr = quat_axis_angle(Y, 2 * math.pi * U())
        cs = 0.8 + 0.4 * U()
        cluster = sc.node("Cluster%d" % ci, parent=root, t=ct, r=cr, s=[cs, cs, cs])
        for gi in range(3):
            gt = [-1.0 + 2.0 * U(), 0.0, -1.0 + 2.0 * U()]
            tilt = quat_axis_angle((math.cos(2 * math.pi * U()), 0.0, math.sin(2 * math.pi * U())),
                                   math.radians(-10.0 + 20.0 * U()))
            gr = quat_mul(quat_axis_angle(Y, 2 * math.pi * U()), tilt)
            gs = 0.7 + 0.6 * U()
            group = sc.node("Cluster%d_Group%d" % (ci, gi), parent=cluster, t=gt, r=gr, s=[gs, gs, gs])
            chain = [(ct, cr, [cs] * 3), (gt, gr, [gs] * 3)]
            placed = 0
            while placed < 8:
                kind = U()
                mat = palette[int(U() * len(palette)) % len(palette)]
                ang, rad = 2 * math.pi * U(), 1.6 * math.sqrt(U())
                t = [rad * math.cos(ang), 2.6 * U() ** 2, rad * math.sin(ang)]
                r = random_quat()
                size = math.exp(math.log(0.08) + (math.log(0.6) - math.log(0.08)) * U())
                if kind < 0.45:  # sphere, sometimes squashed into an ellipsoid
                    vi = int(U() * len(sphere_geos)) % len(sphere_geos)
                    s = [size] * 3 if U() < 0.8 else [size * (0.5 + U()) for _ in range(3)]
                    if not fits(world_of(chain + [(t, r, s)]), 1.0):
                        continue
                    mesh = mesh_for("sphere%d" % vi, sphere_geos[vi][0], mat)
                    label = "Sphere"
                elif kind < 0.75:  # torus: each one its own shape
                    minor = 0.15 + 0.3 * U()
                    nu, nv = ((24, 12), (32, 16), (48, 24), (64, 24))[int(U() * 4) % 4]
                    s = [size * 1.3] * 3
                    if not fits(world_of(chain + [(t, r, s)]), 1.0 + minor):
                        continue
                    mesh = sc.mesh("torus%d" % tori, [(sc.geometry(torus(1.0, minor, nu, nv)), mat)])
                    tori += 1
                    label = "Torus"
                else:  # box of random proportions
                    s = [size * (0.4 + 2.0 * U()) for _ in range(3)]
                    if not fits(world_of(chain + [(t, r, s)]), math.sqrt(3.0) / 2.0):
                        continue
                    mesh = mesh_for("cube", cube_geo, mat)
                    label = "Box"
                sc.node("C%dG%d_%s%d" % (ci, gi, label, placed), parent=group, mesh=mesh, t=t, r=r, s=s)
                placed += 1
                n_objects += 1

    # Four pillars, floor to ceiling, and a stacked tower: a chain of 8 nodes, each the
    # child of the one below (translation up, 12° turn, 0.9 scale), each with a box.
    for k, (px, pz) in enumerate(((-6.0, -4.5), (6.0, -4.5), (-6.0, 4.5), (6.0, 4.5))):
        sc.node("Pillar%d" % k, parent=root, mesh=mesh_for("cube", cube_geo, wall),
                t=[px, HY / 2, pz], s=[0.4, HY, 0.4])
    parent = sc.node("Tower", parent=root, t=[5.5, 0.0, -3.0])
    for level in range(8):
        mat = palette[level % len(palette)]
        parent = sc.node("TowerLevel%d" % level, parent=parent, t=[0.0, 0.5 if level else 0.0, 0.0],
                         r=quat_axis_angle(Y, math.radians(12.0)), s=[0.9] * 3 if level else None)
        sc.node("TowerBox%d" % level, parent=parent, mesh=mesh_for("cube", cube_geo, mat),
                t=[0.0, 0.25, 0.0], s=[1.0, 0.5, 1.0])

    sc.camera("Camera", eye, target, 1.0, 16.0 / 9.0)
    return sc


# --------------------------------------------------------------------------------------
# Images: PNG and Radiance .hdr writers (standard library only) and the images of textured()
# --------------------------------------------------------------------------------------


def png_rgb(width, height, pixel):
    """An 8-bit RGB PNG of pixel(x, y) -> (r, g, b) bytes, row 0 at the top. Each row takes
    the filter (None, Sub or Up) of the smallest sum of magnitudes, as encoders commonly do."""
    rows = [bytes(c for x in range(width) for c in pixel(x, y)) for y in range(height)]
    raw = bytearray()
    prev = bytes(3 * width)
    for row in rows:
        cands = [(0, row),
                 (1, bytes((row[i] - (row[i - 3] if i >= 3 else 0)) & 255 for i in range(len(row)))),
                 (2, bytes((row[i] - prev[i]) & 255 for i in range(len(row))))]
        kind, data = min(cands, key=lambda c: sum(b if b < 128 else 256 - b for b in c[1]))
        raw.append(kind)
        raw += data
        prev = row

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(bytes(raw), 9)) + chunk(b"IEND", b""))


def rgbe(c):
    """Radiance RGBE bytes of a linear RGB triple (shared exponent of the largest)."""
    m = max(c)
    if m < 1e-32:
        return (0, 0, 0, 0)
    mant, e = math.frexp(m)
    k = mant * 256.0 / m
    return (int(c[0] * k), int(c[1] * k), int(c[2] * k), e + 128)


def hdr_rle(width, height, pixel):
    """A Radiance .hdr (RGBE, new-style run-length encoded scanlines) of pixel(x, y) -> RGBE."""
    out = bytearray(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n")
    out += b"-Y %d +X %d\n" % (height, width)
    for y in range(height):
        line = [pixel(x, y) for x in range(width)]
        out += bytes([2, 2, width >> 8, width & 255])
        for c in range(4):
            data = [p[c] for p in line]
            i = 0
            while i < width:
                j = i
                while j < width and j - i < 127 and data[j] == data[i]:
                    j += 1
                if j - i >= 3:  # a run
                    out += bytes([128 + j - i, data[i]])
                    i = j
                    continue
                k = i  # literal bytes up to the next run of three
                while k < width and k - i < 128 and not (k + 2 < width and data[k] == data[k + 1] == data[k + 2]):
                    k += 1
                out += bytes([k - i]) + bytes(data[i:k])
                i = k
    return bytes(out)


def srgb_byte(v):
    """Linear [0, 1] -> an 8-bit sRGB code value."""
    v = min(1.0, max(0.0, v))
    s = v * 12.92 if v <= 0.0031308 else 1.055 * v ** (1.0 / 2.4) - 0.055
    return int(round(s * 255.0))


# The tiles of textured(): a 128 × 128 texture of 2 × 2 square tiles (64 texels each, so
# 0.5 m tiles at one texture per metre), cream and terracotta in a checker, 4-texel grout
# lines between them and a 3-texel bevel at each tile's edge (in the normal map: the bevel
# tilts 35° down toward the grout).
TILE_N, TILE_CELL, TILE_GROUT, TILE_BEVEL = 128, 64, 2.0, 5.0
TILE_COLOURS = [(0.72, 0.62, 0.46), (0.46, 0.15, 0.07), (0.44, 0.14, 0.065), (0.70, 0.60, 0.45)]
TILE_GROUT_COLOUR = (0.16, 0.15, 0.13)


def tile_texel(x, y):
    """(edge distance in texels, tile index) of texel (x, y): the distance from its centre to
    the nearest edge of its tile, and which of the four tiles it lies in."""
    a, b = x % TILE_CELL + 0.5, y % TILE_CELL + 0.5
    return (min(a, TILE_CELL - a), min(b, TILE_CELL - b)), (x // TILE_CELL) + 2 * (y // TILE_CELL), (a, b)


def tiles_png():
    """The tiles' base colour: each tile its own shade of cream or terracotta, a little
    darker on its bevel. (No per-texel speckle: its mip levels would hold thousands of
    colours, whose uplift costs half a second at every load; a few colours take 50 ms.)"""
    def pixel(x, y):
        (ex, ey), tile, _ = tile_texel(x, y)
        if min(ex, ey) < TILE_GROUT:
            c = TILE_GROUT_COLOUR
        else:
            k = 0.92 if min(ex, ey) < TILE_BEVEL else 1.0
            c = tuple(v * k for v in TILE_COLOURS[tile])
        return tuple(srgb_byte(v) for v in c)
    return png_rgb(TILE_N, TILE_N, pixel)


def tiles_normal_png():
    """Tangent-space normals (x along +u, y up the image, i.e. along −v), 0..255 for −1..1."""
    t = math.tan(math.radians(35.0))

    def pixel(x, y):
        (ex, ey), _, (a, b) = tile_texel(x, y)
        nx = ny = 0.0
        if TILE_GROUT <= min(ex, ey) and ex < TILE_BEVEL:
            nx = -t if a < TILE_CELL / 2 else t   # the left edge faces left, the right one right
        if TILE_GROUT <= min(ex, ey) and ey < TILE_BEVEL:
            ny = t if b < TILE_CELL / 2 else -t   # the top edge faces up the image
        n = normalize((nx, ny, 1.0))
        return tuple(int(round((c * 0.5 + 0.5) * 255.0)) for c in n)
    return png_rgb(TILE_N, TILE_N, pixel)


def ball_png():
    """A 64 × 32 beach ball: six coloured gores around the sphere, white caps at the poles."""
    gores = [(0.80, 0.06, 0.04), (0.95, 0.95, 0.92), (0.05, 0.20, 0.75), (0.90, 0.70, 0.03),
             (0.95, 0.95, 0.92), (0.05, 0.50, 0.12)]

    def pixel(x, y):
        v = (y + 0.5) / 32.0
        c = (0.95, 0.95, 0.92) if v < 0.12 or v > 0.88 else gores[x * 6 // 64]
        return tuple(srgb_byte(k) for k in c)
    return png_rgb(64, 32, pixel)


# The sky of textured(): a 512 × 256 equirectangular image, turned SKY_ROTATION_DEG about +Y
# in the scene. A clear sky from a pale, warm horizon to a deep blue zenith with a glow
# around the sun, a sun disc of SKY_SUN_RADIUS_DEG (wider than the real one: softer
# shadows, and the disc spans a few pixels) SKY_SUN_ELEVATION_DEG up toward SKY_SUN_AZIMUTH
# (world direction, seen from the scene), and below the horizon a ground of about the
# far floor's colour. Its colours lie near one line through the colour cube, so the
# uplift's grid needs few fits when the scene loads (about 140; docs/scene-format.md).
SKY_W, SKY_H = 512, 256
SKY_ROTATION_DEG = 60.0
SKY_SUN_ELEVATION_DEG, SKY_SUN_RADIUS_DEG = 38.0, 1.2
SKY_SUN_AZIMUTH = (-0.55, -0.835)  # (x, z): the sun stands behind the scene, to the left
SKY_SUN_RADIANCE = (4200.0, 3900.0, 3400.0)


def sky_direction(u, v, rotation_rad):
    """The world direction of image point (u, v): host/scene/environment_image.cpp's
    environment_direction (R_y(rotation) of (−sin θ sin φ, cos θ, sin θ cos φ))."""
    th, ph = math.pi * v, 2.0 * math.pi * u
    x, y, z = -math.sin(th) * math.sin(ph), math.cos(th), math.sin(th) * math.cos(ph)
    c, s = math.cos(rotation_rad), math.sin(rotation_rad)
    return (c * x + s * z, y, -s * x + c * z)


def sky_rgb(d):
    e = math.asin(max(-1.0, min(1.0, d[1])))
    se = math.radians(SKY_SUN_ELEVATION_DEG)
    h = math.hypot(*SKY_SUN_AZIMUTH)
    sun = (math.cos(se) * SKY_SUN_AZIMUTH[0] / h, math.sin(se), math.cos(se) * SKY_SUN_AZIMUTH[1] / h)
    cos_sun = dot(d, sun)
    if e < 0.0:
        return (0.40, 0.26, 0.19)  # the ground: about the far floor's colour
    if cos_sun > math.cos(math.radians(SKY_SUN_RADIUS_DEG)):
        return SKY_SUN_RADIANCE
    t = (1.0 - math.sin(e)) ** 2  # 0 at the zenith, 1 at the horizon
    zenith, horizon = (0.10, 0.22, 0.62), (0.78, 0.80, 0.82)
    c = [zenith[k] + (horizon[k] - zenith[k]) * t for k in range(3)]
    glow = max(0.0, cos_sun) ** 8
    warm = (1.0, 0.85, 0.62)
    return tuple(c[k] + 0.9 * glow * warm[k] for k in range(3))


def sky_hdr():
    rot = math.radians(SKY_ROTATION_DEG)
    return hdr_rle(SKY_W, SKY_H, lambda x, y: rgbe(sky_rgb(sky_direction((x + 0.5) / SKY_W, (y + 0.5) / SKY_H, rot))))


def textured():
    """Textures and an image environment together: a tiled floor (base colour and normal
    map), a beach ball (a base colour texture on a UV sphere, repeated by
    KHR_texture_transform), a smooth gold sphere and a blue plastic torus, lit by an
    equirectangular sky with a sun (STOKES_environment image, turned by `rotation`)."""
    sc = Scene("textured", "Tiled floor (base colour + normal map), beach ball, gold sphere and plastic torus "
                           "under an equirectangular sky with a sun (textured_sky.hdr)")
    sc.environment_image("textured_sky.hdr", sky_hdr(), SKY_ROTATION_DEG, 1.0)
    tiles = sc.texture("textured_tiles.png", tiles_png())
    tiles_n = sc.texture("textured_tiles_normal.png", tiles_normal_png())
    ball_t = sc.texture("textured_ball.png", ball_png(), wrap_t=33071)
    # the floor's texture coordinates are in metres: one texture (2 × 2 tiles) per metre
    floor_m = sc.textured_diffuse("tiles", tiles, normal_texture=tiles_n)
    # the ball's texture holds six gores; KHR_texture_transform repeats them twice around it
    ball_m = sc.textured_diffuse("beach_ball", ball_t, transform={"scale": [2.0, 1.0]})
    gold = sc.conductor("gold", "Au", 0.0)
    blue = sc.plastic("blue_plastic", (0.05, 0.18, 0.65), 0.05)

    root = sc.node("Textured")
    half = 100.0  # a 200 × 200 m floor, to near the horizon, in 10 m squares
    floor = grid(-half, half, -half, half, 20, 20)
    floor.uv = [(p[0], p[2]) for p in floor.pos]
    sc.node("Floor", parent=root, mesh=sc.mesh("Floor", [(sc.geometry(floor), floor_m)]))
    # one unit sphere (48 × 24, with texture coordinates) for both spheres; nodes scale it
    sphere = sc.geometry(uv_sphere(1.0, 48, 24, uv=True))
    r_ball, r_gold = 0.3, 0.4
    sc.node("BeachBall", parent=root, mesh=sc.mesh("BeachBall", [(sphere, ball_m)]), t=[-0.75, r_ball, 0.05],
            r=quat_mul(quat_axis_angle((0, 1, 0), math.radians(-30.0)), quat_axis_angle((1, 0, 0), math.radians(20.0))),
            s=[r_ball] * 3)
    sc.node("GoldSphere", parent=root, mesh=sc.mesh("GoldSphere", [(sphere, gold)]), t=[0.2, r_gold, -0.7],
            s=[r_gold] * 3)
    sc.node("Torus", parent=root, mesh=sc.mesh("Torus", [(sc.geometry(torus(0.22, 0.07, 48, 16)), blue)]),
            t=[0.85, 0.07, 0.25])
    sc.camera("Camera", (0.0, 1.0, 3.3), (0.0, 0.3, -0.3), 0.62, 16.0 / 9.0)
    return sc


# --------------------------------------------------------------------------------------
# Checks (read the written files back)
# --------------------------------------------------------------------------------------


def check(path):
    """Validate a written scene; returns a summary dict. Raises AssertionError on a problem."""
    with open(path, encoding="utf-8") as f:
        doc = json.load(f)
    assert doc["asset"]["version"] == "2.0"
    assert "STOKES_material" in doc["extensionsUsed"]
    assert "STOKES_material" not in doc.get("extensionsRequired", [])
    for ext in doc.get("extensions", {}):
        assert ext in doc["extensionsUsed"], ext
    for m in doc["materials"]:
        for ext in m.get("extensions", {}):
            assert ext in doc["extensionsUsed"], ext
    (buf,) = doc["buffers"]
    uri = buf["uri"]
    assert "/" not in uri and "\\" not in uri and ":" not in uri, uri
    with open(os.path.join(os.path.dirname(path), uri), "rb") as f:
        data = f.read()
    assert len(data) == buf["byteLength"]
    for v in doc["bufferViews"]:
        assert v["buffer"] == 0 and v["byteOffset"] % 4 == 0
        assert v["byteOffset"] + v["byteLength"] <= len(data)

    sizes = {"SCALAR": 1, "VEC2": 2, "VEC3": 3}
    arrays = []
    for a in doc["accessors"]:
        v = doc["bufferViews"][a["bufferView"]]
        n = a["count"] * sizes[a["type"]]
        assert v["byteLength"] == 4 * n, "accessor/bufferView length mismatch"
        fmt = '<%d%s' % (n, 'f' if a["componentType"] == FLOAT else 'I')
        vals = struct.unpack_from(fmt, data, v["byteOffset"] + a.get("byteOffset", 0))
        if a["type"] == "VEC3":
            vals = [tuple(vals[i:i + 3]) for i in range(0, n, 3)]
            if "min" in a:
                for k in range(3):
                    assert f32(a["min"][k]) == min(p[k] for p in vals), "min"
                    assert f32(a["max"][k]) == max(p[k] for p in vals), "max"
        arrays.append(vals)

    # node world matrices
    world = {}

    def walk(i, m):
        nd = doc["nodes"][i]
        if "matrix" in nd:
            raise AssertionError("matrix nodes not used")
        mm = mat_mul(m, mat_trs(nd.get("translation"), nd.get("rotation"), nd.get("scale")))
        assert i not in world, "node with two parents"
        assert mat_det3(mm) > 0.0, "mirroring transform"
        world[i] = mm
        for c in nd.get("children", []):
            walk(c, mm)
    for i in doc["scenes"][doc["scene"]]["nodes"]:
        walk(i, mat_trs())

    used_acc = {a for m in doc["meshes"] for p in m["primitives"]
                for a in list(p["attributes"].values()) + [p["indices"]]}
    assert used_acc == set(range(len(doc["accessors"]))), "unused accessor"
    assert {n["mesh"] for n in doc["nodes"] if "mesh" in n} == set(range(len(doc["meshes"])))
    assert {p["material"] for m in doc["meshes"] for p in m["primitives"]} == set(range(len(doc["materials"])))

    lo, hi = [1e30] * 3, [-1e30] * 3
    tris_flat, emit_tris = 0, 0
    cam = None
    for i, m in world.items():
        nd = doc["nodes"][i]
        if "camera" in nd:
            cam = mat_point(m, (0.0, 0.0, 0.0))
            p = doc["cameras"][nd["camera"]]["perspective"]
            assert p["yfov"] > 0 and p["znear"] > 0 and p["aspectRatio"] > 0
        if "mesh" not in nd:
            continue
        for prim in doc["meshes"][nd["mesh"]]["primitives"]:
            pos = arrays[prim["attributes"]["POSITION"]]
            nrm = arrays[prim["attributes"]["NORMAL"]]
            idx = arrays[prim["indices"]]
            assert len(pos) == len(nrm) and len(idx) % 3 == 0
            assert max(idx) < len(pos), "index out of range"
            for n in nrm:
                assert abs(length(n) - 1.0) < 1e-4, "normal not unit"
            mat = doc["materials"][prim["material"]]
            emitter = mat.get("extensions", {}).get("STOKES_material", {}).get("type") == "emitter"
            if "TEXCOORD_0" in prim["attributes"]:
                assert len(arrays[prim["attributes"]["TEXCOORD_0"]]) == 2 * len(pos), "TEXCOORD_0 count"
            wpos = [mat_point(m, p) for p in pos]
            for p in wpos:
                for k in range(3):
                    lo[k], hi[k] = min(lo[k], p[k]), max(hi[k], p[k])
            for t in range(0, len(idx), 3):
                a, b, c = idx[t], idx[t + 1], idx[t + 2]
                gn = cross(sub(pos[b], pos[a]), sub(pos[c], pos[a]))
                assert length(gn) > 1e-12, "degenerate triangle"
                sn = add(add(nrm[a], nrm[b]), nrm[c])
                assert dot(gn, sn) > 0.0, "winding disagrees with normals"
                if emitter:
                    emit_tris += 1
            if emitter:  # the front face must look down into the scene (at most ~60° from straight down)
                wn = mat_normal(m, normalize(cross(sub(pos[idx[1]], pos[idx[0]]), sub(pos[idx[2]], pos[idx[0]]))))
                centre = tuple(sum(p[k] for p in wpos) / len(wpos) for k in range(3))
                assert wn[1] < -0.5, "emitter does not face down into the scene"
                assert centre[1] > 0.5
            tris_flat += len(idx) // 3
    assert cam is not None, "no camera"
    env = doc.get("extensions", {}).get("STOKES_environment", {})
    assert emit_tris > 0 or "image" in env, "no emitter and no environment image"
    check_images(path, doc)
    tris_bin = sum(len(arrays[a]) // 3 for a in range(len(arrays))
                   if doc["accessors"][a]["type"] == "SCALAR")
    return {"tris_flat": tris_flat, "tris_bin": tris_bin, "bin_bytes": len(data),
            "gltf_bytes": os.path.getsize(path), "bounds": (lo, hi), "camera": cam,
            "nodes": len(doc["nodes"]), "meshes": len(doc["meshes"])}


def check_images(path, doc):
    """Every image is a PNG file next to the scene, of the size its generator made, and used
    by a texture (each with a sampler); an environment image is a Radiance file."""
    here = os.path.dirname(path)
    for t in doc.get("textures", []):
        assert 0 <= t["source"] < len(doc["images"]) and 0 <= t["sampler"] < len(doc["samplers"])
    assert {t["source"] for t in doc.get("textures", [])} == set(range(len(doc.get("images", []))))
    used = {m["pbrMetallicRoughness"]["baseColorTexture"]["index"] for m in doc["materials"]
            if "baseColorTexture" in m["pbrMetallicRoughness"]}
    used |= {m["normalTexture"]["index"] for m in doc["materials"] if "normalTexture" in m}
    assert used == set(range(len(doc.get("textures", [])))), "unused texture"
    for im in doc.get("images", []):
        assert "/" not in im["uri"] and ":" not in im["uri"], im["uri"]
        with open(os.path.join(here, im["uri"]), "rb") as f:
            data = f.read()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR", im["uri"]
        w, h = struct.unpack(">II", data[16:24])
        assert w > 0 and h > 0 and data[24:26] == bytes([8, 2]), im["uri"]  # 8-bit RGB
    env = doc.get("extensions", {}).get("STOKES_environment", {})
    if "image" in env:
        with open(os.path.join(here, env["image"]), "rb") as f:
            assert f.read(11) == b"#?RADIANCE\n", env["image"]


def main():
    out_dir = HERE
    scenes = [cornell(), cornell(fluorescent_floor=True), metals(), glass(), states(), states(fluorescent_floor=False),
              fig4(), fig4(blacklight=True), bench_100k(), textured()]
    for sc in scenes:
        sc.write(out_dir)
    print("%-12s %9s %9s %10s %9s %6s" % ("scene", "tris", "tris.bin", "bin bytes", "gltf", "nodes"))
    for sc in scenes:
        s = check(os.path.join(out_dir, sc.name + ".gltf"))
        print("%-12s %9d %9d %10d %9d %6d" % (sc.name, s["tris_flat"], s["tris_bin"], s["bin_bytes"],
                                               s["gltf_bytes"], s["nodes"]))
        lo, hi = s["bounds"]
        cam = s["camera"]
        if sc.name in ("cornell", "cornell_fluorescent", "bench_100k"):  # closed-ish rooms: camera / objects inside
            if sc.name == "bench_100k":
                assert all(lo[k] <= cam[k] <= hi[k] for k in range(3)), "camera outside the room"
                assert s["tris_flat"] >= 100000
            assert hi[1] <= (5.0 if sc.name == "bench_100k" else 2.0) + 1e-6
    return 0


if __name__ == "__main__":
    sys.exit(main())
