#!/usr/bin/env python3
"""Write the peer benchmark's own glTF scenes into bench/peers/scenes/.

    python3 bench/peers/make_scenes.py     # (re)writes bench/peers/scenes/*.gltf + *.bin

Uses scenes/generate.py's geometry, writer and conventions (metres, +Y up, cameras down
their node's -Z, CCW front faces, STOKES_material with a core fallback), so the output is
deterministic in the same way. Each scene is renderable by stokes and convertible to a
Mitsuba 3 scene by bench/peers/mitsuba.py (no dispersion, no fluorescence, no sheets):

  gold_sphere.gltf         smooth gold sphere (r 1 m, STOKES conductor "Au") in a uniform
                           environment (spectrum E, radiance 1), camera 4 m away
  glass_block.gltf         smooth glass block (constant ior 1.5), turned and tilted so that
                           the camera sees three faces, in the same environment
  metals_glass_const.gltf  scenes/metals_glass.gltf with its N-SF66 block (dispersive,
                           Sellmeier) replaced by a constant-ior block (n_d = 1.92286)
"""

import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "scenes"))

import generate as g  # noqa: E402  (scenes/generate.py)

OUT = os.path.join(HERE, "scenes")

class Scene(g.Scene):
    """generate.py's scene writer, naming this script as the generator."""

    def gltf(self):
        doc = super().gltf()
        doc["asset"]["generator"] = "stokes bench/peers/make_scenes.py"
        return doc


# N-SF66's d-line index (587.56 nm), from data/glass_sellmeier.csv's nd column.
N_SF66_ND = 1.92286


def constant_dielectric(sc, name, ior, roughness=0.0):
    """A dielectric with the same index at every wavelength (no dispersion)."""
    sc.use("KHR_materials_transmission")
    sc.use("KHR_materials_ior")
    return sc._material(name, {"type": "dielectric", "ior": float(ior), "roughness": float(roughness)},
                        {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0,
                         "roughnessFactor": g.rnd(math.sqrt(roughness), 4)},
                        extensions={"KHR_materials_transmission": {"transmissionFactor": 1.0},
                                    "KHR_materials_ior": {"ior": float(ior)}})


def gold_sphere():
    sc = Scene("gold_sphere", "Smooth gold sphere (r 1 m) in a uniform environment (E, radiance 1)")
    gold = sc.conductor("gold_smooth", "Au", 0.0)
    sc.environment("E", 1.0)
    root = sc.node("GoldSphere")
    sc.node("Sphere", parent=root, mesh=sc.mesh("Sphere", [(sc.geometry(g.uv_sphere(1.0, 64, 32)), gold)]))
    # 4 m away on +Z, slightly above: the sphere fills about 85 % of the 0.6 rad field
    sc.camera("Camera", (0.0, 0.6, 3.95), (0.0, 0.0, 0.0), 0.6, 1.0)
    return sc


def glass_block():
    sc = Scene("glass_block", "Smooth glass block (ior 1.5, 1.6 x 1.0 x 1.0 m), turned 35 deg and "
                                "tilted 20 deg, in a uniform environment (E, radiance 1)")
    glass = constant_dielectric(sc, "glass_ior1.5", 1.5)
    sc.environment("E", 1.0)
    root = sc.node("GlassBlock")
    r = g.quat_mul(g.quat_axis_angle((1, 0, 0), math.radians(20.0)), g.quat_axis_angle((0, 1, 0), math.radians(35.0)))
    sc.node("Block", parent=root, mesh=sc.mesh("Block", [(sc.geometry(g.box(0.8, 0.5, 0.5)), glass)]), r=r)
    sc.camera("Camera", (0.0, 1.0, 3.9), (0.0, 0.0, 0.0), 0.6, 1.0)
    return sc


def metals_glass_const():
    sc = g.states(fluorescent_floor=False)
    sc.__class__ = Scene
    sc.name = "metals_glass_const"
    sc.description = sc.description.replace("an N-SF66 block", "a constant-ior (1.92286) block")
    for m in sc.materials:
        st = m["extensions"]["STOKES_material"]
        if st.get("type") == "dielectric" and "glass" in st:
            assert st["glass"] == "N-SF66"
            m["name"] = "flint_const_ior"
            m["extensions"]["STOKES_material"] = {"type": "dielectric", "ior": N_SF66_ND,
                                                  "roughness": st.get("roughness", 0.0)}
            m["extensions"]["KHR_materials_ior"] = {"ior": N_SF66_ND}
    return sc


def main():
    os.makedirs(OUT, exist_ok=True)
    for sc in (gold_sphere(), glass_block(), metals_glass_const()):
        sc.write(OUT)
        path = os.path.join(OUT, sc.name + ".gltf")
        if sc.name == "metals_glass_const":
            tris = g.check(path)["tris_flat"]  # generate.py's full check (it wants an emitter triangle)
        else:  # lit by the environment only: no emitter for check() to find; one node, one mesh
            tris = sum(a["count"] // 3 for a in sc.accessors if a["type"] == "SCALAR")
        print("%-20s %6d triangles" % (sc.name, tris))
    return 0


if __name__ == "__main__":
    sys.exit(main())
