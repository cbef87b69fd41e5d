#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""How far can the seed's ax inspiral go with a perfect merger?

The e0 = 0 ax IMR model overlaps IMRPhenomD at a mean of 0.78 (results/ax_vs_phenomd.csv), far
from the seed's ~0.95 against SEOBNRv2. Two parts could be to blame: the inspiral (the seed's 6PN
add-ons, Eq. dxdtT4_byho) and the merger (gIRS, which as printed can only be attached inside
r ~ 4.2-4.5 M, later than the seed's window r* in [5M, 8M]). This script separates them.

For each (m1, m2) it takes the ax inspiral (`fitfactor waveform --inspiral-only`, e0 = 0) and
replaces everything after an attachment time t* by the reference itself: LAL's time-domain
IMRPhenomD, shifted in time so that its GW frequency at the join equals the inspiral's, and
rotated and scaled so that the complex strain h = h+ - i hx is continuous there (amplitude, phase
and frequency continuous: the standard hybrid). The merger part is then exact, so the overlap of
this hybrid with IMRPhenomD (aLIGO ZDHP, 15 Hz, maximised over t_c and phi_c) is what the inspiral
allows when attached at t*. The best over t* in the seed's window (harmonic r* in [5M, 8M]) is
what a correct merger attached there gives the seed's inspiral; a merger that is wrong in a way
that cancels part of the inspiral's error could do better (this is not a bound on such mergers).

The same is done with the 3.5PN-only inspiral (`--qc-corrections 3.5pn`, ~TaylorT4), which
checks the method: at q ~ 1, where TaylorT4 tracks NR, it must come out near 1.

Usage (needs `pip install lalsuite pycbc`; up to about 10 minutes on 2 cores):
    cargo build --release
    python benches/studies/ax_hybrid_bound.py target/release/fitfactor [--out results/ax_hybrid_bound.csv]
"""

import argparse
import os
import subprocess
import sys
import tempfile
from multiprocessing import Pool

import numpy as np
from scipy.interpolate import CubicSpline

import lal
from pycbc.filter import match
from pycbc.psd import aLIGOZeroDetHighPower
from pycbc.types import TimeSeries
from pycbc.waveform import get_fd_waveform, get_td_waveform
from pycbc.waveform.utils import td_taper

SAMPLE_RATE = 8192.0
F_LOWER = 15.0
MTSUN = lal.MTSUN_SI
MASSES = [5, 7.5, 10, 12.5, 15, 20, 25, 30, 40, 50]
# Seed's attachment window, harmonic separation r*/M.
WINDOW = (5.0, 8.0)
# Attachment candidates: harmonic r*/M from R_MAX down to the inspiral's end (R_END).
R_MAX, R_END, N_R = 10.0, 4.2, 48


def harmonic_r(x, eta):
    """Harmonic-gauge separation r/M of a circular orbit at x, 2PN (Blanchet, LRR 17, 2, Eq. 234):
    M/r = x[1 + (1 - eta/3)x + (1 - 65 eta/12)x^2]."""
    return 1.0 / (x * (1.0 + (1.0 - eta / 3.0) * x + (1.0 - 65.0 * eta / 12.0) * x * x))


def complex_strain(hp, hc):
    """h = h+ - i hx, its amplitude and its (increasing) phase."""
    z = np.asarray(hp) - 1j * np.asarray(hc)
    return z, np.abs(z), -np.unwrap(np.angle(z))


def ax_inspiral(exe, m1, m2, qc):
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "ax.txt")
        cmd = [exe, "waveform", "--approximant", "ax", "--mass1", str(m1), "--mass2", str(m2),
               "--eccentricity", "0", "--f-ecc", str(F_LOWER), "--f-lower", str(F_LOWER),
               "--sample-rate", str(SAMPLE_RATE), "--inspiral-only", "--r-end", str(R_END),
               "--qc-corrections", qc, "--quiet", "--out", out]
        subprocess.run(cmd, check=True)
        d = np.loadtxt(out)
    return d[:, 1], d[:, 2]


def one_pair(args):
    exe, m1, m2, reference, variants = args
    M = m1 + m2
    eta = m1 * m2 / M**2
    m_s = M * MTSUN
    dt = 1.0 / SAMPLE_RATE

    # Reference in the time domain, from below f_lower so that any join frequency is covered.
    rp, rc = get_td_waveform(approximant=reference, mass1=m1, mass2=m2, delta_t=dt, f_lower=10.0)
    _, r_amp, r_phase = complex_strain(rp, rc)
    k_peak = int(np.argmax(r_amp))
    r_t = np.arange(len(r_amp)) * dt
    r_omega = np.gradient(r_phase, dt)
    # Monotonic part of the reference frequency before the peak (for the frequency inversion).
    k0 = int(np.searchsorted(r_t, r_t[k_peak] - 2.0))  # frequency settles within ~2 s of the peak
    seg = slice(k0, k_peak)
    om_seg = np.maximum.accumulate(r_omega[seg])
    amp_spline = CubicSpline(r_t, r_amp)
    phase_spline = CubicSpline(r_t, r_phase)

    rows = []
    for qc in variants:
        hp, hc = ax_inspiral(exe, m1, m2, qc)
        a_z, a_amp, a_phase = complex_strain(hp, hc)
        a_omega = np.gradient(a_phase, dt)
        x = (a_omega * m_s / 2.0) ** (2.0 / 3.0)
        r = harmonic_r(x, eta)
        n_ring = int(np.ceil((len(r_amp) - k_peak) + 0.5 * SAMPLE_RATE))
        n_total = len(hp) + n_ring
        n_fft = 1 << int(np.ceil(np.log2(max(n_total, len(rp)) + SAMPLE_RATE)))
        df = SAMPLE_RATE / n_fft
        if reference == "IMRPhenomD":
            fp, _ = get_fd_waveform(approximant=reference, mass1=m1, mass2=m2, delta_f=df,
                                    f_lower=F_LOWER, f_final=SAMPLE_RATE / 2)
            fp.resize(n_fft // 2 + 1)
        else:
            # A time-domain reference: its own h+ from 10 Hz, start tapered below the band.
            tp = TimeSeries(np.asarray(rp), delta_t=dt)
            tp = td_taper(tp, tp.start_time, tp.start_time + 0.25, side="left")
            tp.resize(n_fft)
            fp = tp.to_frequencyseries()
        psd = aLIGOZeroDetHighPower(n_fft // 2 + 1, df, F_LOWER)

        # The window's edges are sampled exactly.
        targets = np.unique(np.concatenate([np.linspace(R_MAX, R_END + 0.05, N_R), WINDOW]))[::-1]
        best = {"all": (-1.0, None), "window": (-1.0, None)}
        # Smoothed r (monotonic decreasing along the inspiral) for choosing t*.
        r_mono = np.minimum.accumulate(r)
        for r_star in targets:
            j = int(np.searchsorted(-r_mono, -r_star))
            if j < 3 or j >= len(hp) - 3:
                continue
            w = a_omega[j]
            if not (om_seg[0] < w < om_seg[-1]):
                continue
            # The reference time where its (monotonic envelope of the) frequency equals w.
            t_r = float(np.interp(w, om_seg, r_t[seg]))
            tt = t_r + dt * np.arange(1, int((r_t[-1] - t_r) / dt))
            scale = a_amp[j] / amp_spline(t_r)
            dphi = a_phase[j] - phase_spline(t_r)
            z_m = scale * amp_spline(tt) * np.exp(-1j * (phase_spline(tt) + dphi))
            z = np.concatenate([a_z[: j + 1], z_m])
            h = TimeSeries(np.real(z), delta_t=dt)
            # The abrupt start at f_lower tapered over 0.25 s, as `fitfactor ax-validate` does.
            h = td_taper(h, h.start_time, h.start_time + 0.25, side="left")
            h.resize(n_fft)
            o, _ = match(h, fp, psd=psd, low_frequency_cutoff=F_LOWER)
            if o > best["all"][0]:
                best["all"] = (o, r_star)
            if WINDOW[0] <= r_star <= WINDOW[1] and o > best["window"][0]:
                best["window"] = (o, r_star)
        rows.append((m1, m2, qc, best["window"][0], best["window"][1], best["all"][0], best["all"][1]))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("fitfactor", help="path to the fitfactor binary")
    ap.add_argument("--out", default="results/ax_hybrid_bound.csv")
    ap.add_argument("--pairs", default=None, help="m1:m2,m1:m2,... (default: the 55-pair grid of ax-validate)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count())
    ap.add_argument("--reference", default="IMRPhenomD", help="IMRPhenomD (default) or SEOBNRv2 (LAL, time domain)")
    ap.add_argument("--variants", default="6pn,3.5pn", type=lambda v: v.split(","),
                    help="ax --qc-corrections values to test (default 6pn,3.5pn)")
    a = ap.parse_args()
    if a.pairs:
        pairs = [tuple(float(v) for v in p.split(":")) for p in a.pairs.split(",")]
    else:
        pairs = [(m1, m2) for i, m1 in enumerate(MASSES) for m2 in MASSES[: i + 1]]
    with Pool(a.jobs) as pool:
        res = pool.map(one_pair, [(a.fitfactor, m1, m2, a.reference, a.variants) for m1, m2 in pairs])
    rows = [r for rr in res for r in rr]
    infeasible = [r[:3] for r in rows if r[4] is None or r[6] is None]
    if infeasible:
        sys.exit(f"no feasible join (reference frequency range) for {infeasible}: the summary would be wrong")
    summary = []
    for qc in a.variants:
        ow = np.array([r[3] for r in rows if r[2] == qc])
        oa = np.array([r[5] for r in rows if r[2] == qc])
        summary.append(f"{qc:6s} best in window: mean {ow.mean():.4f} min {ow.min():.4f};  "
                       f"best over the scan: mean {oa.mean():.4f} min {oa.min():.4f}  ({len(ow)} pairs)")
    with open(a.out, "w") as f:
        f.write(f"# written by benches/studies/ax_hybrid_bound.py (lalsuite {lal.__version__}): ax e0 = 0 inspiral + the exact "
                f"{a.reference} merger (h, frequency continuous at r*), overlap with {a.reference} (ZDHP, 15 Hz, "
                f"8192 Hz); best r* in the seed's window [{WINDOW[0]}, {WINDOW[1]}] M (harmonic r, 2PN) and "
                f"over the scanned r* in [{R_END + 0.05}, {R_MAX}] M (r_any_m = {R_MAX}: best at the scan's outer end)\n")
        for line in summary:
            f.write(f"# {line}\n")
        f.write("mass1,mass2,qc_corrections,overlap_window,r_window_m,overlap_any,r_any_m\n")
        for r in rows:  # every r* is set (infeasible joins refused above)
            f.write("%g,%g,%s,%.6f,%.3f,%.6f,%.3f\n" % r)
    print("\n".join(summary))


if __name__ == "__main__":
    sys.exit(main())
