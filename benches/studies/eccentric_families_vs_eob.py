#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""ax and axPhenomD against independent EOB models: SEOBNRv5EHM (eccentric) and TEOBResumS.

For (10, 10), (20, 10), (30, 30) and (8.75, 1.25) Msun at e0 in {0, 0.05, 0.1, 0.2}: the overlap
(aLIGO ZDHP from 15 Hz, 8192 Hz, face-on, maximised over t_c and phi_c by pycbc.filter.match) of
each fitfactor family with each reference, the eccentric reference's eccentricity and anomaly
optimised over a small grid, because the definitions differ:

- fitfactor (ax, axPhenomD): e0 is the time eccentricity e_t of the 3PN quasi-Keplerian orbit
  (Memmesheimer, Gopakumar & Schaefer 2004, harmonic gauge) at the GW frequency 2 x^{3/2}/(2 pi M) =
  14 Hz, x = (M omega)^{2/3} with omega the orbit-averaged (periastron-to-periastron) azimuthal
  frequency; mean anomaly l = 0 (periastron) there.
- TEOBResumS (Nagar et al. 2018, arXiv:1806.01772; pip teobresums): quasi-circular as shipped on
  PyPI (below); the eccentric TEOBResumS-Dali (Nagar, Bonino & Rettegno 2021, arXiv:2101.08624)
  would take `ecc` at `initial_frequency` with `ecc_freq` and `anomaly`.
- SEOBNRv5EHM (Gamba et al. 2024, arXiv:2404.12541; pip pyseobnr): `eccentricity` and the
  relativistic anomaly `rel_anomaly` at the orbit-averaged (2,2) frequency `f22_start` = 14 Hz.

Grid (e0 = 0: one run), the best reference kept per family; only the (2,2) mode of each reference:
- SEOBNRv5EHM: e_ref in e0 x {0.7, 0.85, 1, 1.15, 1.3}, rel_anomaly in {0, pi/2, pi, 3pi/2};
- TEOBResumS: one run at e_ref = 0. The teobresums wheel on PyPI (4.4.1) is the quasi-circular
  model: its output does not change with `ecc`, `ecc_freq` or `anomaly` (checked: identical samples),
  so it has no eccentric configuration; at e0 > 0 its column is the overlap with the quasi-circular
  TEOBResumS signal (the seed's nice_fig_two quantity), not an eccentric comparison.

Usage (needs `pip install lalsuite pycbc teobresums` and, with libgsl-dev,
`SETUPTOOLS_USE_DISTUTILS=stdlib pip install pyseobnr`; about 15 minutes on 2 cores):
    cargo build --release
    python benches/studies/eccentric_families_vs_eob.py target/release/fitfactor \
        [--out results/eccentric_families_vs_eob.csv] [--references TEOBResumS,SEOBNRv5EHM]
"""

import argparse
import os
import sys
from multiprocessing import Pool

import numpy as np
from zdhp_overlap import fitfactor_hplus, zdhp_overlap

SAMPLE_RATE = 8192.0
F_ECC = 14.0
F_LOWER = 15.0
SYSTEMS = [(10.0, 10.0), (20.0, 10.0), (30.0, 30.0), (8.75, 1.25)]
ECCENTRICITIES = [0.0, 0.05, 0.1, 0.2]
GRIDS = {
    "SEOBNRv5EHM": ([0.7, 0.85, 1.0, 1.15, 1.3], [0.0, 0.5 * np.pi, np.pi, 1.5 * np.pi]),
    "TEOBResumS": ([], []),
}


def family(exe, approximant, m1, m2, e0):
    return fitfactor_hplus(exe, approximant, m1, m2, e0, F_ECC, F_ECC, SAMPLE_RATE)


def teobresums(m1, m2, e, anomaly):
    import EOBRun_module
    pars = {"M": m1 + m2, "q": max(m1, m2) / min(m1, m2), "chi1": 0.0, "chi2": 0.0, "ecc": e, "ecc_freq": 3,
            "anomaly": anomaly, "initial_frequency": F_ECC, "use_mode_lm": [1], "srate_interp": SAMPLE_RATE,
            "use_geometric_units": "no", "interp_uniform_grid": "yes", "domain": 0, "distance": 1.0,
            "inclination": 0.0, "output_hpc": "no", "arg_out": "no"}
    _, hp, _ = EOBRun_module.EOBRunPy(pars)
    return np.asarray(hp)


def seobnrv5ehm(m1, m2, e, anomaly):
    from pyseobnr.generate_waveform import GenerateWaveform
    p = {"mass1": max(m1, m2), "mass2": min(m1, m2), "spin1z": 0.0, "spin2z": 0.0, "eccentricity": e,
         "rel_anomaly": anomaly, "f22_start": F_ECC, "deltaT": 1.0 / SAMPLE_RATE, "approximant": "SEOBNRv5EHM",
         "distance": 1.0, "inclination": 0.0, "phi_ref": 0.0, "f_max": SAMPLE_RATE / 2, "mode_array": [(2, 2)]}
    hp, _ = GenerateWaveform(p).generate_td_polarizations()
    return np.asarray(hp.data.data)


REFERENCES = {"TEOBResumS": teobresums, "SEOBNRv5EHM": seobnrv5ehm}


def overlap(a, b):
    return zdhp_overlap(a, b, SAMPLE_RATE, F_LOWER)


def one_case(args):
    exe, reference, m1, m2, e0 = args
    signals = {name: family(exe, name, m1, m2, e0) for name in ("ax", "axPhenomD")}
    factors, anomalies = GRIDS[reference]
    grid = [(e0 * f, a) for f in factors for a in anomalies] if e0 > 0 and factors else [(0.0, 0.0)]
    best = {name: (-1.0, None) for name in signals}
    for e_ref, anomaly in grid:
        h_ref = REFERENCES[reference](m1, m2, e_ref, anomaly)
        for name, h in signals.items():
            o = overlap(h, h_ref)
            if o > best[name][0]:
                best[name] = (o, (e_ref, anomaly))
    return [m1, m2, e0, reference, best["ax"][0], best["axPhenomD"][0], *best["ax"][1], *best["axPhenomD"][1]]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("fitfactor")
    ap.add_argument("--out", default="results/eccentric_families_vs_eob.csv")
    ap.add_argument("--references", default="TEOBResumS,SEOBNRv5EHM")
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--merge", action="store_true",
                    help="keep the rows of the other references already in --out (rerun one reference)")
    args = ap.parse_args()
    kept = []
    if args.merge and os.path.exists(args.out):
        with open(args.out) as fh:
            lines = [l for l in fh if not l.startswith("#") and not l.startswith("mass1")]
        kept = [l.strip() for l in lines if l.split(",")[3] not in args.references.split(",")]
    jobs = [(args.fitfactor, r, m1, m2, e0) for r in args.references.split(",") for m1, m2 in SYSTEMS
            for e0 in ECCENTRICITIES]
    rows = []
    with Pool(args.processes) as pool:
        for row in pool.imap(one_case, jobs):
            rows.append(row)
            print(",".join(str(v) for v in row), file=sys.stderr, flush=True)
    import lal
    versions = [f"lalsuite {lal.__version__}"]
    for mod in ("teobresums", "pyseobnr"):
        try:
            from importlib.metadata import version
            versions.append(f"{mod} {version(mod)}")
        except Exception:  # not installed
            pass
    with open(args.out, "w") as fh:
        fh.write(f"# written by benches/studies/eccentric_families_vs_eob.py ({', '.join(versions)}): overlap of ax and "
                 f"axPhenomD (e0 at {F_ECC} Hz, mean anomaly 0) with TEOBResumS-Dali and SEOBNRv5EHM ((2,2) mode), "
                 f"the reference's eccentricity and anomaly the best of its grid (e0 x factors, anomalies): "
                 f"{GRIDS}; ZDHP, f_lower {F_LOWER} Hz, {SAMPLE_RATE} Hz, face-on\n")
        fh.write("mass1,mass2,e0,reference,ax,axPhenomD,ref_e_for_ax,ref_anomaly_for_ax,ref_e_for_axPhenomD,"
                 "ref_anomaly_for_axPhenomD\n")
        for line in kept:
            fh.write(line + "\n")
        for r in rows:
            fh.write(",".join(f"{v:.6f}" if isinstance(v, float) else str(v) for v in r) + "\n")


if __name__ == "__main__":
    main()
