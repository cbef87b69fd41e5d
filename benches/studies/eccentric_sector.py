#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The eccentric sector of ax and axPhenomD: two different quantities, each labelled.

For (5, 5), (8.75, 1.25), (10, 10), (22.5, 22.5) Msun at e0 in {0.05, 0.1, 0.2, 0.4} (at 14 Hz,
mean anomaly 0, f_lower 15 Hz, aLIGO ZDHP, 8192 Hz, face-on):

- `*_twin`: the overlap of the e0 > 0 signal with the same family's e0 = 0 signal (`fitfactor match`,
  maximised over t_c and phi_c);
- `*_vs_IMRPhenomD` and `*_vs_SEOBNRv2`: the seed's nice_fig_two quantity as the seed defines it, the
  overlap with the quasi-circular signal of the same masses: IMRPhenomD (`fitfactor match`) and
  LAL's SEOBNRv2 (SimInspiralTD, pycbc.filter.match).

For axPhenomD the two agree (its e0 = 0 signal is IMRPhenomD to 0.999); for ax they differ by ax's
own zero-eccentricity mismatch.

Usage (needs `pip install lalsuite pycbc`; about 3 minutes on 2 cores):
    cargo build --release
    python benches/studies/eccentric_sector.py target/release/fitfactor [--out results/eccentric_sector.csv]
"""

import argparse
import json
import subprocess

import lal
import lalsimulation as ls
import numpy as np
from zdhp_overlap import fitfactor_hplus, zdhp_overlap

SAMPLE_RATE = 8192.0
F_LOWER = 15.0
F_ECC = 14.0
SYSTEMS = [(5.0, 5.0), (8.75, 1.25), (10.0, 10.0), (22.5, 22.5)]
ECCENTRICITIES = [0.05, 0.1, 0.2, 0.4]


def ff_match(exe, signal, template):
    out = subprocess.run([exe, "match", "--signal", signal, "--template", template, "--json"], check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out)["match"]


def waveform(exe, approximant, m1, m2, e0):
    return fitfactor_hplus(exe, approximant, m1, m2, e0, F_ECC, F_LOWER, SAMPLE_RATE)


def seobnrv2(m1, m2):
    hp, _ = ls.SimInspiralTD(m1 * lal.MSUN_SI, m2 * lal.MSUN_SI, 0, 0, 0, 0, 0, 0, 1e6 * lal.PC_SI, 0, 0, 0, 0, 0,
                             1 / SAMPLE_RATE, F_LOWER, F_LOWER, lal.CreateDict(), ls.SEOBNRv2)
    return hp.data.data


def overlap(a, b):
    return zdhp_overlap(a, b, SAMPLE_RATE, F_LOWER)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("fitfactor")
    ap.add_argument("--out", default="results/eccentric_sector.csv")
    args = ap.parse_args()
    cols = ["mass1", "mass2", "e0"]
    for fam in ("ax", "axPhenomD"):
        cols += [f"{fam}_twin", f"{fam}_vs_IMRPhenomD", f"{fam}_vs_SEOBNRv2"]
    rows = []
    for m1, m2 in SYSTEMS:
        eob = seobnrv2(m1, m2)
        for e0 in ECCENTRICITIES:
            row = [m1, m2, e0]
            for fam in ("ax", "axPhenomD"):
                sig = f"approximant={fam},mass1={m1},mass2={m2},eccentricity={e0},f_ecc={F_ECC}"
                row.append(ff_match(args.fitfactor, sig, f"approximant={fam},mass1={m1},mass2={m2}"))
                row.append(ff_match(args.fitfactor, sig, f"approximant=IMRPhenomD,mass1={m1},mass2={m2}"))
                row.append(overlap(waveform(args.fitfactor, fam, m1, m2, e0), eob))
            rows.append(row)
            print(",".join(f"{v:.4f}" for v in row), flush=True)
    with open(args.out, "w") as fh:
        fh.write(f"# written by benches/studies/eccentric_sector.py (lalsuite {lal.__version__}): *_twin = overlap "
                 f"with the same family at e0 = 0; *_vs_IMRPhenomD, *_vs_SEOBNRv2 = the seed's nice_fig_two quantity "
                 f"(overlap with the quasi-circular signal); e0 at {F_ECC} Hz, ZDHP, f_lower {F_LOWER} Hz, "
                 f"{SAMPLE_RATE} Hz, face-on\n")
        fh.write(",".join(cols) + "\n")
        for r in rows:
            fh.write(",".join([f"{r[0]}", f"{r[1]}", f"{r[2]}"] + [f"{v:.6f}" for v in r[3:]]) + "\n")


if __name__ == "__main__":
    main()
