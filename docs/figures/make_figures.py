#!/usr/bin/env python3
"""The seed's Figures 2 and 3 (Wilkie, Tobler & Purgathofer, EGWR 2001) from the renderer's
own numbers:

  fig2_fresnel.png       F_perp, F_par, their average and the retardance of copper and of
                         lead crystal (n = 1.9) at 560 nm against the angle of incidence,
                         from `stokes fresnel` (computed by the kernels' Fresnel code)
  fig3_reradiation.png   a measured BFC-450 re-radiation matrix as a density plot and its
                         diagonal / absorbed / re-emitted / resulting reflection spectra,
                         from `stokes reradiation` (the matrix as scenes load it)

    python3 docs/figures/make_figures.py [--stokes build/stokes] [--material bfc450:HERPICER]

Needs matplotlib (installed with pip when missing); the renderer itself never needs Python.
"""
import argparse
import csv
import io
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))


def pyplot():
    try:
        import matplotlib
    except ImportError:
        print("make_figures: installing matplotlib (pip)", file=sys.stderr)
        subprocess.check_call([sys.executable, "-m", "pip", "install", "--quiet", "matplotlib"])
        import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def csv_rows(text):
    lines = [l for l in text.splitlines() if l and not l.startswith("#")]
    return list(csv.reader(io.StringIO("\n".join(lines))))


def fresnel_table(stokes, args):
    out = subprocess.run([stokes, "fresnel"] + args + ["--csv", "--step", "0.5"], check=True, capture_output=True,
                         text=True).stdout
    rows = csv_rows(out)
    head = rows[0]
    return {h: [float(r[i]) for r in rows[1:]] for i, h in enumerate(head)}


def unwrap_retardance(values):
    """Retardance in degrees on a continuous branch (the phase difference wraps at ±180°)."""
    out, prev = [], None
    for v in values:
        if prev is not None:
            while v - prev > 180.0:
                v -= 360.0
            while v - prev < -180.0:
                v += 360.0
        out.append(v)
        prev = v
    return out


def figure2(plt, stokes, out):
    tables = [("Copper, 560 nm", fresnel_table(stokes, ["--metal", "Cu", "--wavelength", "560"])),
              ("Lead crystal (n = 1.9)", fresnel_table(stokes, ["--ior", "1.9"]))]
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    for col, (title, t) in enumerate(tables):
        a = t["angle_deg"]
        ax = axes[0][col]
        ax.plot(a, t["F_perp"], label=r"$F_\perp$")
        ax.plot(a, t["F_par"], label=r"$F_\parallel$")
        ax.plot(a, t["F_avg"], "--", label="average")
        ax.set_ylim(0, 1)
        ax.set_title(title)
        ax.set_ylabel("reflectance")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left")
        ax = axes[1][col]
        ax.plot(a, unwrap_retardance(t["retardance_deg"]), color="C3")
        ax.set_xlabel("angle of incidence (degrees)")
        ax.set_ylabel(r"retardance $\arg r_\parallel - \arg r_\perp$ (degrees)")
        ax.grid(alpha=0.3)
        ax.set_xlim(0, 90)
    fig.suptitle("Fresnel terms from `stokes fresnel` (after Figure 2 of Wilkie et al. 2001)")
    fig.tight_layout()
    fig.savefig(out, dpi=110)


def figure3(plt, stokes, material, out):
    tmp = os.path.join(ROOT, "build", "figures")
    os.makedirs(tmp, exist_ok=True)
    mpath, spath = os.path.join(tmp, "matrix.csv"), os.path.join(tmp, "spectra.csv")
    subprocess.run([stokes, "reradiation", material, "--matrix", mpath, "--spectra", spath], check=True,
                   capture_output=True)
    rows = csv_rows(open(mpath).read())
    ex = [float(x) for x in rows[0][1:]]
    em = [float(r[0]) for r in rows[1:]]
    D = [[float(x) for x in r[1:]] for r in rows[1:]]
    srows = csv_rows(open(spath).read())
    head = srows[0]
    cols = {h: [] for h in head}
    for r in srows[1:]:
        for h, v in zip(head, r):
            cols[h].append(float(v) if v != "" else float("nan"))

    fig, (a0, a1) = plt.subplots(1, 2, figsize=(12, 5), gridspec_kw={"width_ratios": [1, 1.2]})
    import matplotlib.colors as mcolors
    fl = [[D[o][i] if em[o] > ex[i] else 0.0 for i in range(len(ex))] for o in range(len(em))]
    peak = max(max(r) for r in fl)
    im = a0.imshow(fl, origin="lower", aspect="auto", cmap="magma",
                   extent=[ex[0] - 5, ex[-1] + 5, em[0] - 5, em[-1] + 5],
                   norm=mcolors.PowerNorm(0.5, vmin=0, vmax=peak))
    a0.plot([ex[0], ex[-1]], [ex[0], ex[-1]], color="w", lw=0.6, alpha=0.6)
    a0.set_xlabel("excitation wavelength (nm)")
    a0.set_ylabel("emission wavelength (nm)")
    a0.set_title("re-radiation (fluorescent part of D, per 10 nm band)")
    fig.colorbar(im, ax=a0)
    l = cols["lambda_nm"]
    a1.plot(l, cols["diagonal"], label="diagonal (elastic reflectance)")
    a1.plot(l, cols["absorbed"], label="absorbed (1 − diagonal)")
    a1.plot(l, cols["reemitted"], label="re-emitted (fraction, by excitation λ)")
    a1.plot(l, cols["total"], "k", lw=2, label="resulting reflection under D65")
    a1.set_xlabel("wavelength (nm)")
    a1.set_ylim(0, max(1.05, max(v for v in cols["total"] if v == v) * 1.05))
    a1.grid(alpha=0.3)
    a1.legend(fontsize=9)
    a1.set_title(material)
    fig.suptitle("A measured fluorescent material from `stokes reradiation` (after Figure 3 of Wilkie et al. 2001)")
    fig.tight_layout()
    fig.savefig(out, dpi=110)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--stokes", default=os.path.join(ROOT, "build", "stokes"))
    ap.add_argument("--material", default="bfc450:HERPICER")
    a = ap.parse_args()
    if not os.access(a.stokes, os.X_OK):
        sys.exit("make_figures: no stokes binary at %s (build first: scripts/dev.sh build)" % a.stokes)
    plt = pyplot()
    figure2(plt, a.stokes, os.path.join(HERE, "fig2_fresnel.png"))
    figure3(plt, a.stokes, a.material, os.path.join(HERE, "fig3_reradiation.png"))
    print("make_figures: wrote docs/figures/fig2_fresnel.png and docs/figures/fig3_reradiation.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
