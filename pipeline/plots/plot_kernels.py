# SPDX-License-Identifier: MIT
# Plots of kernel sets (/kernels/<name> of `admix fit`, layout in pipeline/io/kernel_io.hpp):
# one PNG per carrier-speed group with the capture-ratio and largest-fragment histograms against
# the fitted distribution (probability per bin from the fitted CDF, point masses at 0 and 1 for
# the zero/one-inflated Beta), the fitted mean with its BCa interval, and the fragment-size
# distribution with the fitted power law. Run with Debian's /usr/bin/python3 (matplotlib, h5py,
# scipy): plot_kernels.py KERNELS.h5 OUTDIR [--quiet]. Exit code 2: no kernel sets in the file.
import os
import re
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy import stats  # noqa: E402


def attr(obj, name):
    v = obj.attrs[name]
    return v.decode() if isinstance(v, bytes) else v


def model_cdf(fit, x):
    """P(X <= x) of the fitted family, x an array in [0, 1]."""
    family = attr(fit, "family")
    a, b = float(attr(fit, "alpha")), float(attr(fit, "beta"))
    if family == "beta":
        return stats.beta.cdf(x, a, b)
    if family == "beta_binomial":
        n = int(attr(fit, "n_trials"))
        return stats.betabinom.cdf(np.floor(x * n + 1e-9), n, a, b)
    p0, p1 = float(attr(fit, "p0")), float(attr(fit, "p1"))
    inner = p0 + (1.0 - p0 - p1) * stats.beta.cdf(x, a, b)
    return np.where(x >= 1.0, 1.0, np.where(x < 0.0, 0.0, inner))


def bin_edges(fit, data):
    n = int(attr(fit, "n_trials"))
    if attr(fit, "family") == "beta_binomial" and 0 < n <= 40:
        return (np.arange(n + 2) - 0.5) / n  # one bin per count
    return np.linspace(0.0, 1.0, 21)


def panel(ax, fit, data, title):
    edges = bin_edges(fit, data)
    lo = np.clip(edges[:-1], 0.0, 1.0)
    hi = np.clip(edges[1:], 0.0, 1.0)
    # Bins are (lo, hi]; the first also holds x = 0.
    model = model_cdf(fit, hi) - np.where(np.arange(lo.size) == 0, 0.0, model_cdf(fit, lo))
    if data is not None and len(data):
        counts = np.array([np.sum((data > l) & (data <= h)) for l, h in zip(lo, hi)], dtype=float)
        counts[0] += np.sum(data <= lo[0])
        ax.bar(0.5 * (edges[:-1] + edges[1:]), counts / len(data), width=np.diff(edges) * 0.9,
               color="0.75", label=f"data (n = {len(data)})")
    ax.step(np.r_[edges[0], edges[1:]], np.r_[model[0], model], where="pre", color="C0",
            label=f"{attr(fit, 'family')} a={float(attr(fit, 'alpha')):.3g} b={float(attr(fit, 'beta')):.3g}")
    mean = float(attr(fit, "mean"))
    ci = fit["mean_ci"][()]
    ax.axvline(mean, color="C3", label=f"mean {mean:.3f}")
    ax.axvspan(ci[0], ci[1], color="C3", alpha=0.2,
               label=f"{100 * float(attr(fit, 'confidence')):.0f} % BCa [{ci[0]:.3f}, {ci[1]:.3f}]")
    ax.set_xlim(edges[0], edges[-1])
    ax.set_xlabel(title)
    ax.set_ylabel("probability per bin")
    ax.set_title(f"{title}: GoF p = {float(attr(fit, 'gof_p')):.3g}", fontsize=9)
    ax.legend(fontsize=7)


def fragment_panel(ax, frag, n0):
    edges = frag["bin_edges_primaries"][()]
    prob = frag["probability"][()]
    if len(prob) == 0 or int(attr(frag, "n_fragments")) == 0:
        ax.text(0.5, 0.5, "no secondary fragments", ha="center", transform=ax.transAxes)
        return
    widths = np.diff(edges)
    centres = 0.5 * (edges[:-1] + edges[1:])
    ax.bar(centres, prob / widths, width=widths * 0.9, color="0.75", label="data (per primary count)")
    tau = float(attr(frag, "power_law_exponent"))
    if np.isfinite(tau):
        s = np.arange(1, n0 + 1, dtype=float)
        p = s ** -tau
        p /= p.sum()
        ax.plot(s, p, color="C0", label=f"power law tau = {tau:.3g}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("secondary fragment size (primaries)")
    ax.set_ylabel("probability")
    ax.set_title(f"{int(attr(frag, 'n_fragments'))} fragments, {float(attr(frag, 'mean_count')):.3g} per impact",
                 fontsize=9)
    ax.legend(fontsize=7)


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    quiet = "--quiet" in sys.argv
    if len(args) != 2:
        print("usage: plot_kernels.py KERNELS.h5 OUTDIR [--quiet]", file=sys.stderr)
        return 1
    path, outdir = args
    os.makedirs(outdir, exist_ok=True)
    written = 0
    with h5py.File(path, "r") as f:
        if "kernels" not in f or len(f["kernels"]) == 0:
            return 2
        for name, kset in f["kernels"].items():
            for key, g in kset["groups"].items():
                carrier = attr(g, "carrier_name")
                speed = float(attr(g, "speed_m_s"))
                data = g["data"] if "data" in g else None
                fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
                panel(axes[0], g["capture"], data["capture_ratio"][()] if data is not None else None, "capture ratio")
                panel(axes[1], g["largest_fragment"],
                      data["largest_fragment_fraction"][()] if data is not None else None, "largest-fragment fraction")
                fragment_panel(axes[2], g["fragments"], int(attr(g, "n_primaries")))
                fig.suptitle(f"{name}: carrier {carrier} (id {int(attr(g, 'carrier_id'))}), V = {speed:.4g} m/s, "
                             f"{int(attr(g, 'n_impacts'))} impacts")
                fig.tight_layout()
                safe = re.sub(r"[^A-Za-z0-9_.-]", "_", f"{name}_{key}_{carrier}_{speed:.4g}")
                out = os.path.join(outdir, safe + ".png")
                fig.savefig(out, dpi=100)
                plt.close(fig)
                written += 1
                if not quiet:
                    print(out)
    return 0 if written else 2


if __name__ == "__main__":
    sys.exit(main())
