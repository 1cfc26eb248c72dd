# SPDX-License-Identifier: MIT
# `admix plot regime-map RESULT...`: the St-Lambda regime map of mixer runs (regime_map.png), one
# point per run from its /mix/summary: St = cumulative kinetic energy imparted / (N_contacts,0
# W_contact) on x, Lambda = Gamma_ff / Gamma_fc on y, both logarithmic, coloured by the regime
# the run was classified in, the line Lambda = 1 that separates coalescence (above) from jamming
# (below) among the insufficient-energy runs, and each point labelled with its file. A run whose
# blend had not settled by the end of its drive (/mix/summary/plateau_reached = 0) is drawn
# hollow: its regime is provisional.
from plotlib import PlotInputError, describe, open_result, plural, save, stem, text

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

REGIMES = [("sufficient", "sufficient energy (good mixing)", "C2", "o"),
           ("excess", "excess energy (detachment, debris)", "C3", "^"),
           ("insufficient-coalescence", "insufficient, \u039b > 1 (agglomerates coalesce)", "C0", "s"),
           ("insufficient-jamming", "insufficient, \u039b \u2264 1 (carriers jam)", "C1", "D"),
           ("", "not classified (no drug or no samples)", "0.5", "x")]


def read_point(path):
    with open_result(path) as f:
        if "mix/summary" not in f:
            raise PlotInputError(f"{path}: not a mixer run: no /mix/summary ({describe(f)})")
        g = f["mix/summary"]
        for k in ("stokes_number", "lambda", "regime"):
            if k not in g:
                raise PlotInputError(f"{path}: /mix/summary/{k} is missing (an incomplete or older mixer result)")
        # Results written before the plateau test have no verdict: drawn as settled (filled).
        settled = int(g["plateau_reached"][()]) != 0 if "plateau_reached" in g else True
        return float(g["stokes_number"][()]), float(g["lambda"][()]), text(g["regime"][()]), settled


def plot(files, outdir, options):
    points = [(path,) + read_point(path) for path in files]
    st = np.array([p[1] for p in points])
    lam = np.array([p[2] for p in points])
    bad = [p[0] for p in points if not (np.isfinite(p[2]) and p[2] > 0)]
    if bad:
        raise PlotInputError(f"{bad[0]}: Lambda = Gamma_ff / Gamma_fc is not a positive number; it cannot go on the "
                             "logarithmic map")
    positive = st[np.isfinite(st) & (st > 0)]
    lo = positive.min() / 10 if positive.size else 1e-3
    hi = positive.max() * 10 if positive.size else 1e3
    fig, ax = plt.subplots(figsize=(8.6, 6.6))
    known = {r for r, *_ in REGIMES}
    edge_note = False
    provisional = False
    for regime, label, colour, marker in REGIMES:
        sel = [i for i, p in enumerate(points) if (p[3] if p[3] in known else "") == regime]
        if not sel:
            continue
        x = np.array([st[i] if st[i] > 0 else lo for i in sel])
        edge_note |= any(st[i] <= 0 for i in sel)
        settled = np.array([points[i][4] for i in sel])
        face = [colour if ok else "none" for ok in settled]
        ax.scatter(x, lam[sel], s=70, facecolors=face, edgecolors=colour, linewidths=1.5, marker=marker,
                   label=f"{label} ({len(sel)})", zorder=3)
        provisional |= not settled.all()
        for i, xi in zip(sel, x):
            ax.annotate(stem(points[i][0]), (xi, lam[i]), textcoords="offset points", xytext=(6, 5), fontsize=9)
    ax.axhline(1.0, color="k", ls="--", lw=1, label="\u039b = 1")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(lo / 2, hi)
    ylo, yhi = min(lam.min(), 1.0), max(lam.max(), 1.0)
    ax.set_ylim(ylo / 3, yhi * 3)
    # Lambda spans a decade or two: label 1-2-5 steps, the default log axis would label only 1.
    ticks = [m * 10.0 ** e for e in range(-4, 5) for m in (1, 2, 5) if ylo / 3 <= m * 10.0 ** e <= yhi * 3]
    ax.set_yticks(ticks)
    ax.set_yticklabels([f"{t:g}" for t in ticks])
    ax.yaxis.set_minor_formatter(plt.NullFormatter())
    ax.set_xlabel(r"St = imparted kinetic energy / ($N_{C,0}\,W_{contact}$) (dimensionless)")
    ax.set_ylabel(r"$\Lambda = \Gamma_{ff} / \Gamma_{fc}$ (dimensionless)")
    ax.grid(alpha=0.3, which="both")
    title = f"regime map of {plural(len(points), 'mixer run')}"
    if edge_note:
        title += "\n(St = 0 drawn at the left edge)"
    if provisional:
        title += "\n(hollow: blend still changing at the end of the drive, regime provisional)"
    ax.set_title(title)
    ax.legend(loc="best", framealpha=0.85)
    fig.tight_layout()
    written = []
    save(fig, outdir, "regime_map", written)
    return written
