#!/usr/bin/env python3
"""Fitting-factor throughput: a plain PyCBC loop against `fitfactor scan`, same run, same pairs.

The same bank, injections and PSD go through

  PyCBC      for each injection: its signal (get_fd_waveform) once; for each template of the bank:
             get_fd_waveform, then pycbc.filter.match(template, signal, psd, f_lower) -- the plain
             per-pair loop of a banksim-style script, one process;
  fitfactor  `fitfactor scan --exhaustive` (every template of the bank against every injection),
             one process using the machine's cores (rayon); and once more with RAYON_NUM_THREADS=1
             for the per-core comparison.

Both sides work on the grid the scan chooses for each injection (delta_f = sample_rate/N, N the
power of two of fitfactor's analysis_grid rule: 1.25 x the longest of the signal's chirp time from
f_ecc = 14 Hz and the chirp-mass window's templates' chirp times from f_lower, + 2 s), with
pycbc.psd.aLIGOZeroDetHighPower on those bins, f_lower 15 Hz, f_upper Nyquist. Pairs per second
are (injections x templates) / wall time of each side, template generation included on both sides;
PyCBC's time for the match calls alone (templates generated beforehand, untimed) is printed too.
As a check, the per-injection FF (max over the bank) of both sides is compared (PyCBC's `match`
takes the peak at whole samples, so it reads below fitfactor's continuous maximum), and, untimed,
PyCBC's optimized_match of each injection with fitfactor's best template is compared with
fitfactor's FF.

Usage (from the repository root, after `cargo build --release`)

    nice -n 19 /opt/lalenv/bin/python benches/pycbc_throughput.py [--n-injections 20] \
        [--n-templates 138] [--sample-rate 4096] [--fitfactor target/release/fitfactor] [--json]

Needs: pip install pycbc lalsuite numpy. Nothing of PyCBC is copied; it is only run.

Measured (2026-12-14, the 2-core development machine shared with other jobs, load average ~5,
everything under nice -n 19; pycbc 2.11.0, lalsuite 8.0.2; release build; defaults: 20 injections x
138 templates = 2760 pairs, delta_f 1/32 Hz at 4096 Hz):

    run 1: fitfactor 316.8 pairs/s, PyCBC loop 23.4 pairs/s: 13.5x (PyCBC match calls alone 31.5 pairs/s: 10.1x)
    run 2: fitfactor 281.2 pairs/s (one thread 289.0), PyCBC loop 22.8 pairs/s: 12.4x
           (match calls alone 32.3 pairs/s: 8.7x; one fitfactor thread vs the PyCBC process: 12.7x)

On that loaded machine the second rayon thread gained nothing; on idle cores the two-thread figure
should be up to twice the one-thread one. fitfactor's FF equalled PyCBC's optimized_match with the
same best template to 2.6e-14; PyCBC's whole-sample `match` read up to 3.4e-3 lower.
"""

import argparse
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

F_LOWER = 15.0
F_ECC = 14.0
MTSUN_SI = 4.925490947641267e-06
MCHIRP_WINDOW = 0.3  # fitfactor scan's default; fixes the grid also for --exhaustive
REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def chirp_time(m1, m2, f):
    m = (m1 + m2) * MTSUN_SI
    eta = m1 * m2 / (m1 + m2) ** 2
    return 5.0 / (256.0 * math.pi * f * eta) * (math.pi * m * f) ** (-5.0 / 3.0)


def mchirp(m1, m2):
    return (m1 * m2) ** 0.6 / (m1 + m2) ** 0.2


def analysis_grid(duration, sample_rate):
    seconds = max(1.25 * duration + 2.0, 1.0)
    n = 1 << (math.ceil(seconds * sample_rate) - 1).bit_length()
    return sample_rate / n, n // 2 + 1


def scan_grid(inj, bank, sample_rate):
    """The grid `fitfactor scan` uses for one injection (window widened x2 until non-empty)."""
    mc = mchirp(*inj)
    window = MCHIRP_WINDOW
    while True:
        cand = [t for t in bank if abs(mchirp(t[0], t[1]) / mc - 1.0) <= window]
        if cand:
            break
        window *= 2.0
    longest = max(chirp_time(t[0], t[1], F_LOWER) for t in cand)
    return analysis_grid(max(chirp_time(inj[0], inj[1], min(F_LOWER, F_ECC)), longest), sample_rate)


def read_rows(path):
    with open(path) as fh:
        return list(csv.DictReader(line for line in fh if not line.startswith("#")))


def run_pycbc(bank, injections, sample_rate):
    import pycbc.filter
    import pycbc.psd
    from pycbc.waveform import get_fd_waveform

    psds = {}
    ffs = []
    match_only = 0.0
    t0 = time.perf_counter()
    for m1, m2 in injections:
        delta_f, n_bins = scan_grid((m1, m2), bank, sample_rate)
        if delta_f not in psds:
            psds[delta_f] = pycbc.psd.aLIGOZeroDetHighPower(n_bins, delta_f, F_LOWER)
        psd = psds[delta_f]
        hs, _ = get_fd_waveform(approximant="IMRPhenomD", mass1=m1, mass2=m2, delta_f=delta_f, f_lower=F_LOWER)
        hs.resize(n_bins)
        best = 0.0
        for tm1, tm2, s1, s2 in bank:
            ht, _ = get_fd_waveform(
                approximant="IMRPhenomD", mass1=tm1, mass2=tm2, spin1z=s1, spin2z=s2, delta_f=delta_f,
                f_lower=F_LOWER,
            )
            ht.resize(n_bins)
            tm = time.perf_counter()
            m, _ = pycbc.filter.match(ht, hs, psd=psd, low_frequency_cutoff=F_LOWER)
            match_only += time.perf_counter() - tm
            best = max(best, m)
        ffs.append(best)
    return time.perf_counter() - t0, match_only, ffs


def check_best_templates(bank, injections, ff_results, sample_rate):
    """Untimed: PyCBC's optimized_match of each injection with fitfactor's best template, against
    fitfactor's FF (they agree to ~1e-12; tests/pycbc_match.rs holds them to 1e-4)."""
    import pycbc.filter
    import pycbc.psd
    from pycbc.waveform import get_fd_waveform

    dev = 0.0
    for (m1, m2), r in zip(injections, ff_results):
        delta_f, n_bins = scan_grid((m1, m2), bank, sample_rate)
        psd = pycbc.psd.aLIGOZeroDetHighPower(n_bins, delta_f, F_LOWER)
        tm1, tm2, s1, s2 = bank[int(r["template_index"])]
        hs, _ = get_fd_waveform(approximant="IMRPhenomD", mass1=m1, mass2=m2, delta_f=delta_f, f_lower=F_LOWER)
        ht, _ = get_fd_waveform(approximant="IMRPhenomD", mass1=tm1, mass2=tm2, spin1z=s1, spin2z=s2,
                                delta_f=delta_f, f_lower=F_LOWER)
        hs.resize(n_bins)
        ht.resize(n_bins)
        om, _ = pycbc.filter.optimized_match(ht, hs, psd=psd, low_frequency_cutoff=F_LOWER)
        dev = max(dev, abs(float(r["fitting_factor"]) - om))
    return dev


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n-injections", type=int, default=20)
    ap.add_argument("--n-templates", type=int, default=138, help="first N templates of the example bank")
    ap.add_argument("--bank", default=os.path.join(REPO, "banks/examples/bbh-8-12-nonspinning.csv"))
    ap.add_argument("--sample-rate", type=float, default=4096.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--fitfactor", default=os.path.join(REPO, "target/release/fitfactor"))
    ap.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    ap.add_argument("--keep", action="store_true", help="keep the temporary bank, injections and scan results")
    a = ap.parse_args()

    rows = read_rows(a.bank)[: a.n_templates]
    bank = [(float(r["mass1"]), float(r["mass2"]), float(r.get("spin1z", 0) or 0), float(r.get("spin2z", 0) or 0))
            for r in rows]
    work = tempfile.mkdtemp(prefix="ff-pycbc-bench-")
    bank_csv = os.path.join(work, "bank.csv")
    with open(bank_csv, "w") as fh:
        fh.write("mass1,mass2,spin1z,spin2z\n")
        for t in bank:
            fh.write("%r,%r,%r,%r\n" % t)
    m_lo = min(min(t[0], t[1]) for t in bank)
    m_hi = max(max(t[0], t[1]) for t in bank)
    inj_csv = os.path.join(work, "inj.csv")
    subprocess.run(
        [a.fitfactor, "--quiet", "inject", "random", "--n", str(a.n_injections), "--mass1-min", str(m_lo),
         "--mass1-max", str(m_hi), "--mass2-min", str(m_lo), "--mass2-max", str(m_hi), "--eccentricity-max", "0",
         "--approximant", "IMRPhenomD", "--f-lower", str(F_LOWER), "--f-ecc", str(F_ECC), "--seed", str(a.seed),
         "--out", inj_csv],
        check=True,
    )
    injections = [(float(r["mass1"]), float(r["mass2"])) for r in read_rows(inj_csv)]
    n_pairs = len(injections) * len(bank)
    grids = sorted({scan_grid(i, bank, a.sample_rate)[0] for i in injections})
    print(f"{len(injections)} injections x {len(bank)} templates = {n_pairs} pairs; IMRPhenomD signals and "
          f"templates, aLIGOZeroDetHighPower, f_lower {F_LOWER} Hz, sample rate {a.sample_rate} Hz, delta_f {grids}")

    def scan(out_dir, threads=None):
        env = dict(os.environ)
        if threads:
            env["RAYON_NUM_THREADS"] = str(threads)
        t0 = time.perf_counter()
        p = subprocess.run(
            [a.fitfactor, "--json", "scan", "--bank", bank_csv, "--injections", inj_csv, "--out", out_dir,
             "--exhaustive", "--f-lower", str(F_LOWER), "--sample-rate", str(a.sample_rate)],
            check=True, capture_output=True, text=True, env=env,
        )
        return time.perf_counter() - t0, p

    out_dir = os.path.join(work, "scan")
    ff_wall, p = scan(out_dir)
    ff_wall_1, _ = scan(os.path.join(work, "scan-1thread"), threads=1)
    ff_summary = json.loads(p.stdout.strip().splitlines()[-1])
    ff_results = read_rows(os.path.join(out_dir, "results.csv"))
    ff_ffs = [float(r["fitting_factor"]) for r in ff_results]
    assert all(int(r["n_candidates"]) == len(bank) for r in ff_results)

    py_wall, py_match_only, py_ffs = run_pycbc(bank, injections, a.sample_rate)

    opt_dev = check_best_templates(bank, injections, ff_results, a.sample_rate)

    ff_rate = n_pairs / ff_wall
    py_rate = n_pairs / py_wall
    diff = np.array(ff_ffs) - np.array(py_ffs)
    print(f"fitfactor scan --exhaustive: {ff_wall:8.2f} s  {ff_rate:10.1f} pairs/s  "
          f"(its own count, screening + exact re-evaluations: {ff_summary['pairs_per_s']:.0f} overlaps/s)")
    print(f"fitfactor, one thread (RAYON_NUM_THREADS=1): {ff_wall_1:8.2f} s  {n_pairs / ff_wall_1:10.1f} pairs/s")
    print(f"PyCBC get_fd_waveform + match loop: {py_wall:8.2f} s  {py_rate:10.1f} pairs/s  "
          f"(match calls alone: {py_match_only:.2f} s, {n_pairs / py_match_only:.1f} pairs/s)")
    print(f"ratio fitfactor / PyCBC: {ff_rate / py_rate:.1f}x  (against PyCBC's match calls alone: "
          f"{ff_rate / (n_pairs / py_match_only):.1f}x; one fitfactor thread against the one-process PyCBC loop: "
          f"{py_wall / ff_wall_1:.1f}x); cores: {os.cpu_count()}")
    print(f"FF check: fitfactor FF - PyCBC max-over-bank match per injection: min {diff.min():.2e}, "
          f"max {diff.max():.2e} (whole-sample peaks read low); |fitfactor FF - optimized_match with the same "
          f"best template|: max {opt_dev:.2e}")
    if a.keep:
        print(f"inputs and results kept in {work}")
    else:
        shutil.rmtree(work, ignore_errors=True)
    if a.json:
        print(json.dumps({
            "n_injections": len(injections), "n_templates": len(bank), "n_pairs": n_pairs,
            "sample_rate": a.sample_rate, "delta_f": grids,
            "fitfactor_wall_s": ff_wall, "fitfactor_pairs_per_s": ff_rate,
            "fitfactor_1thread_wall_s": ff_wall_1, "fitfactor_1thread_pairs_per_s": n_pairs / ff_wall_1,
            "pycbc_wall_s": py_wall, "pycbc_pairs_per_s": py_rate,
            "pycbc_match_only_s": py_match_only, "ratio": ff_rate / py_rate,
            "ff_minus_pycbc_min": float(diff.min()), "ff_minus_pycbc_max": float(diff.max()),
            "ff_vs_optimized_match_max_abs": opt_dev,
            "cpu_count": os.cpu_count(),
        }))


if __name__ == "__main__":
    sys.exit(main())
