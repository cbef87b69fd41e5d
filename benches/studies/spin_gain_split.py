#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Does the aligned-spin bank help eccentric signals only through the ax model's e0 = 0 error?

The seed (Huerta et al. 2017, around Fig. spin_and_ecc) says aligned-spin templates help only for
e0 <= 0.05, because there they compensate the ax model's own e0 -> 0 modelling error, while for
e0 >= 0.1 recovery is dominated by eccentricity. This script tests that reading on the committed
`paper` (aligned spins) and `paper-nonspin` runs: the FF gain of the spin bank per e0, for systems
grouped by how well the non-spinning bank already fits their e0 = 0 signal (the modelling-error
proxy), and how the gain at each e0 follows the gain at e0 = 0 (slope and intercept of a straight
line fit over the systems). Reads results only; no physics is recomputed.

    python3 benches/studies/spin_gain_split.py [results/paper/run/results.csv results/paper-nonspin/run/results.csv]
"""
import csv
import sys

import numpy as np

E0 = [0.0, 0.05, 0.1, 0.15, 0.2, 0.3]
GROUPS = [(0.0, 0.95), (0.95, 0.97), (0.97, 1.0 + 1e-12)]


def fitting_factors(path):
    """(mass1, mass2, e0) -> FF (the refined FF where the run has one)."""
    out = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            if r["status"] == "ok":
                out[(float(r["mass1"]), float(r["mass2"]), float(r["eccentricity"]))] = float(
                    r["fitting_factor_refined"] or r["fitting_factor"])
    return out


def main(spin_path, nonspin_path):
    spin, nonspin = fitting_factors(spin_path), fitting_factors(nonspin_path)
    systems = sorted({k[:2] for k in spin if all(k[:2] + (e,) in spin and k[:2] + (e,) in nonspin for e in E0)})
    gain = np.array([[spin[s + (e,)] - nonspin[s + (e,)] for e in E0] for s in systems])
    ff0 = np.array([nonspin[s + (0.0,)] for s in systems])
    print(f"{len(systems)} systems with every e0 in both runs ({spin_path} - {nonspin_path})")
    print("mean FF gain of the aligned-spin bank; e0 =", " ".join(f"{e:6.2f}" for e in E0))
    for lo, hi in GROUPS:
        sel = (ff0 >= lo) & (ff0 < hi)
        if sel.any():
            g = gain[sel]
            print(f"  e0 = 0 non-spinning FF in [{lo:.2f}, {min(hi, 1):.2f}), {sel.sum():2d} systems: "
                  + " ".join(f"{v:+.4f}" for v in g.mean(0))
                  + "   beyond e0 = 0: " + " ".join(f"{v:+.4f}" for v in (g - g[:, :1]).mean(0)[1:]))
    print("gain at e0 against gain at e0 = 0 over the systems (least squares):")
    for j, e in enumerate(E0[1:], start=1):
        slope, intercept = np.polyfit(gain[:, 0], gain[:, j], 1)
        corr = np.corrcoef(gain[:, 0], gain[:, j])[0, 1]
        print(f"  e0 = {e:4.2f}: slope {slope:.3f}, intercept {intercept:+.4f}, correlation {corr:.3f}")


if __name__ == "__main__":
    a = sys.argv[1:] or ["results/paper/run/results.csv", "results/paper-nonspin/run/results.csv"]
    sys.exit(main(*a))
