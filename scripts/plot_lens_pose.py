#!/usr/bin/env python3
"""Plot lens_pose.csv written by `overshoot-cli simulate` (dec, tilt, eq. 4 P4-P1 proxy).

usage: scripts/plot_lens_pose.py OUT_DIR [OUT_DIR ...] --png FILE
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def load(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def main(argv):
    png = argv[argv.index("--png") + 1]
    dirs = [a for a in argv[1:] if a not in ("--png", png)]
    fig, ax = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    for d in dirs:
        p = load(f"{d}/lens_pose.csv")
        ax[0].plot(p["t_s"], p["dec_mm"], label=d)
        ax[1].plot(p["t_s"], p["tilt_deg"], label=d)
        ax[2].plot(p["t_s"], p["dx_p4_p1_eq4_mm"], label=d)
    ax[0].set_ylabel("decentration of D (mm)")
    ax[1].set_ylabel("tilt (deg)")
    ax[2].set_ylabel("eq. 4 P4-P1 proxy (mm)")
    ax[2].axhline(-0.2621, color="k", ls="--", lw=0.8, label="exp. Y_peak -0.2621 mm")
    ax[2].axhline(-0.2477, color="gray", ls=":", lw=0.8, label="paper sim. Y_peak -0.2477 mm")
    ax[2].set_xlabel("t (s)")
    for a in ax:
        a.grid(alpha=0.3)
        a.axvline(0.0813, color="r", lw=0.6)
    ax[2].legend(fontsize=7)
    fig.suptitle("Overshoot FSI: lens pose relative to the eye (red line: end of rotation)")
    fig.tight_layout()
    fig.savefig(png, dpi=110)


if __name__ == "__main__":
    main(sys.argv)
