#!/usr/bin/env python3
"""Time LALSimulation template generation, for comparison with fitfactor.

Run with the LALSuite venv (pip install lalsuite==8.0.2 numpy):

    /opt/lalenv/bin/python benches/lal_timing.py [--reps N] [--json]

Each case is generated in-process, timed with time.perf_counter over several
repetitions (after one untimed warm-up call), and the median is reported.

Cases
  1. SimInspiralChooseFDWaveform, IMRPhenomD / IMRPhenomXAS / TaylorF2, for
     (10,10), (36,29), (8.75,1.25) Msun, non-spinning, f_lower = f_ref = 15 Hz,
     f_max = 4096 Hz, delta_f = 1/T with T = next power of two >=
     SimInspiralChirpTimeBound(15 Hz, m1, m2, 0, 0) + 1 s (the grid a matched
     filter sampled at 8192 Hz would use).
  2. SimInspiralChooseTDWaveform TaylorT4 (5,5) from 15 Hz, delta_t = 1/8192 s
     (default amplitude / phase order, f_ref = 0).
  3. SimInspiralChooseTDWaveform EccentricTD (5,5), eccentricity (at f_min)
     0.4 and 0.0, f_lower = f_ref = 15 Hz, delta_t = 1/8192 s.  EccentricTD
     takes the eccentricity at f_min; f_ref only fixes where phi_ref applies
     (it must be 0 or >= f_min).  With eccentricity exactly 0.0 LAL 8.0.2 does
     not return (observed: > 120 s, killed), so that case runs in a child
     process with a timeout (--ecc0-timeout) and e = 1e-8 is timed as the
     quasi-circular stand-in.

With --json the last line printed is one JSON object {"case": median_seconds}
(null for a case that timed out).
"""

import argparse
import json
import math
import multiprocessing as mp
import statistics
import time

import lal
import lalsimulation as ls

MSUN = lal.MSUN_SI
DIST = 1e6 * lal.PC_SI
F_LOWER = 15.0
F_MAX = 4096.0


def fd_grid(m1, m2):
    tau = ls.SimInspiralChirpTimeBound(F_LOWER, m1 * MSUN, m2 * MSUN, 0.0, 0.0)
    T = 2.0 ** math.ceil(math.log2(tau + 1.0))
    return 1.0 / T, tau


def gen_fd(approx, m1, m2, df):
    return ls.SimInspiralChooseFDWaveform(
        m1 * MSUN, m2 * MSUN, 0, 0, 0, 0, 0, 0, DIST, 0.0, 0.0, 0.0, 0.0, 0.0,
        df, F_LOWER, F_MAX, F_LOWER, None, approx)


def gen_t4(m1, m2, dt):
    return ls.SimInspiralChooseTDWaveform(
        m1 * MSUN, m2 * MSUN, 0, 0, 0, 0, 0, 0, DIST, 0.0, 0.0, 0.0, 0.0, 0.0,
        dt, F_LOWER, 0.0, None, ls.TaylorT4)


def gen_ecc(m1, m2, dt, ecc):
    return ls.SimInspiralChooseTDWaveform(
        m1 * MSUN, m2 * MSUN, 0, 0, 0, 0, 0, 0, DIST, 0.0, 0.0, 0.0, ecc, 0.0,
        dt, F_LOWER, F_LOWER, None, ls.EccentricTD)


def timeit(fn, reps):
    out = fn()  # warm-up (also returns the series for the size column)
    ts = []
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts), min(ts), out


def _ecc0_child(q, dt):
    t0 = time.perf_counter()
    hp, _ = gen_ecc(5.0, 5.0, dt, 0.0)
    q.put((time.perf_counter() - t0, hp.data.length))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--reps", type=int, default=7, help="timed repetitions per case")
    ap.add_argument("--json", action="store_true", help="also print one JSON object")
    ap.add_argument("--ecc0-timeout", type=float, default=60.0,
                    help="seconds to wait for EccentricTD with e = 0.0 (0 skips it)")
    ap.add_argument("--fitfactor", metavar="BIN",
                    help="also run `BIN --json bench templates` on the same grids in this run and "
                         "print LAL/fitfactor time ratios (e.g. target/release/fitfactor)")
    args = ap.parse_args()

    print(f"lal {lal.__version__}  lalsimulation {ls.__version__}  reps={args.reps} (median)")
    rows = []
    res = {}

    for (m1, m2) in ((10.0, 10.0), (36.0, 29.0), (8.75, 1.25)):
        df, tau = fd_grid(m1, m2)
        nb = int(math.floor(F_MAX / df)) - int(math.floor(F_LOWER / df)) + 1
        for name, ap_ in (("IMRPhenomD", ls.IMRPhenomD), ("IMRPhenomXAS", ls.IMRPhenomXAS),
                          ("TaylorF2", ls.TaylorF2)):
            med, mn, (hp, _) = timeit(lambda: gen_fd(ap_, m1, m2, df), args.reps)
            key = f"fd_{name}_{m1:g}_{m2:g}"
            res[key] = med
            rows.append((key, med, mn,
                         f"df=1/{round(1 / df)} Hz (tau={tau:.1f} s) bins[15,4096]={nb} "
                         f"lal_len={hp.data.length}"))

    dt = 1.0 / 8192.0
    med, mn, (hp, _) = timeit(lambda: gen_t4(5.0, 5.0, dt), args.reps)
    res["td_TaylorT4_5_5"] = med
    rows.append(("td_TaylorT4_5_5", med, mn, f"dt=1/8192 n={hp.data.length} "
                 f"({hp.data.length * dt:.1f} s)"))

    for e in (0.4, 1e-8):
        reps = max(1, min(args.reps, 3))
        med, mn, (hp, _) = timeit(lambda: gen_ecc(5.0, 5.0, dt, e), reps)
        key = f"td_EccentricTD_5_5_e{e:g}"
        res[key] = med
        rows.append((key, med, mn, f"dt=1/8192 n={hp.data.length} "
                     f"({hp.data.length * dt:.1f} s) reps={reps}"))

    key = "td_EccentricTD_5_5_e0"
    if args.ecc0_timeout > 0:
        ctx = mp.get_context("fork")
        q = ctx.Queue()
        p = ctx.Process(target=_ecc0_child, args=(q, dt))
        p.start()
        p.join(args.ecc0_timeout)
        if p.is_alive():
            p.terminate()
            p.join()
            res[key] = None
            rows.append((key, float("nan"), float("nan"),
                         f"did not return within {args.ecc0_timeout:g} s (killed)"))
        else:
            t, n = q.get()
            res[key] = t
            rows.append((key, t, t, f"dt=1/8192 n={n} (single run)"))

    w = max(len(r[0]) for r in rows)
    print(f"{'case':{w}s}  {'median_s':>10s}  {'min_s':>10s}  notes")
    for k, med, mn, note in rows:
        print(f"{k:{w}s}  {med:10.5f}  {mn:10.5f}  {note}")
    if args.fitfactor:
        import subprocess
        grids = []
        for (m1, m2) in ((10.0, 10.0), (36.0, 29.0), (8.75, 1.25)):
            df, _ = fd_grid(m1, m2)
            grids += ["--grid", f"{m1:g}:{m2:g}:{df!r}"]
        cmd = [args.fitfactor, "--json", "bench", "templates", "--repeats", str(args.reps)] + grids
        ff = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
        print(f"\n{'case':{w}s}  {'LAL_s':>10s}  {'fitfactor_s':>11s}  {'LAL/fitfactor':>13s}")
        for k, t_ff in ff.items():
            t_lal = res.get(k)
            if t_lal:
                print(f"{k:{w}s}  {t_lal:10.5f}  {t_ff:11.5f}  {t_lal / t_ff:13.2f}")
        res["fitfactor"] = ff
    if args.json:
        print(json.dumps(res))


if __name__ == "__main__":
    main()
