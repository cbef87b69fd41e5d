#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Spot check of the ax IMR model (e0 = 0) against LALSimulation's SEOBNRv2, the seed's reference.

The committed t*_opt map is calibrated against IMRPhenomD (`fitfactor ax-attach-map`); this script
checks that the verdict does not depend on that choice. It generates ax with the fitfactor binary
(`fitfactor waveform --approximant ax`), SEOBNRv2 and TaylorT4 with LALSimulation (pip lalsuite),
and computes the overlap maximised over t_c and phi_c with the aLIGO ZDHP PSD from 15 Hz, with
numpy FFTs (a direct, independent implementation of the noise-weighted overlap).

    python3 benches/studies/ax_vs_seobnrv2.py --fitfactor target/release/fitfactor [--out results/ax_vs_seobnrv2.csv]
"""
import argparse
import os
import subprocess
import tempfile

import lal
import lalsimulation as ls
import numpy as np

SAMPLE_RATE = 8192.0
F_LOWER = 15.0


def ax_plus(binary, m1, m2):
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "ax.txt")
        subprocess.run([binary, "waveform", "--approximant", "ax", "--mass1", str(m1), "--mass2", str(m2),
                        "--f-ecc", str(F_LOWER), "--f-lower", str(F_LOWER), "--quiet", "--out", out], check=True)
        return np.loadtxt(out)[:, 1]


def lal_plus(approximant, m1, m2):
    hp, _ = ls.SimInspiralChooseTDWaveform(m1 * lal.MSUN_SI, m2 * lal.MSUN_SI, 0, 0, 0, 0, 0, 0, 1e6 * lal.PC_SI,
                                           0, 0, 0, 0, 0, 1 / SAMPLE_RATE, F_LOWER, F_LOWER, lal.CreateDict(),
                                           ls.GetApproximantFromString(approximant))
    return hp.data.data


def overlap(a, b):
    n = 1
    while n < 2 * max(len(a), len(b)):
        n *= 2
    fa, fb = np.fft.rfft(a, n) / SAMPLE_RATE, np.fft.rfft(b, n) / SAMPLE_RATE
    df = SAMPLE_RATE / n
    f = np.arange(len(fa)) * df
    weight = np.zeros(len(f))
    for i in np.nonzero(f >= F_LOWER)[0]:
        weight[i] = 1.0 / ls.SimNoisePSDaLIGOZeroDetHighPower(f[i])
    norm = lambda x: np.sqrt(4 * df * np.sum(np.abs(x) ** 2 * weight))
    corr = np.fft.ifft(np.concatenate([fa * np.conj(fb) * weight, np.zeros(n - len(fa))])) * n
    return 4 * df * np.max(np.abs(corr)) / norm(fa) / norm(fb)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fitfactor", default="target/release/fitfactor")
    ap.add_argument("--out", default="results/ax_vs_seobnrv2.csv")
    args = ap.parse_args()
    pairs = [(5, 5), (10, 10), (15, 15), (30, 30), (50, 50), (20, 5), (40, 5), (50, 10), (30, 10)]
    rows = ["mass1,mass2,ax_vs_seobnrv2,taylort4_vs_seobnrv2"]
    for m1, m2 in pairs:
        eob = lal_plus("SEOBNRv2", m1, m2)
        o_ax = overlap(ax_plus(args.fitfactor, m1, m2), eob)
        o_t4 = overlap(lal_plus("TaylorT4", m1, m2), eob)
        rows.append(f"{m1},{m2},{o_ax:.4f},{o_t4:.4f}")
        print(rows[-1], flush=True)
    with open(args.out, "w") as fh:
        fh.write(f"# ax IMR (e0 = 0, committed map) and LAL TaylorT4 vs LAL SEOBNRv2 (lalsuite {lal.__version__}), "
                 f"ZDHP, f_lower {F_LOWER} Hz, {SAMPLE_RATE} Hz; written by benches/studies/ax_vs_seobnrv2.py\n")
        fh.write("\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
