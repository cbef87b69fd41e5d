#!/usr/bin/env python3
"""Stochastic bank size and build time: fitfactor against sbank (PyPI `sbank`), same run, same region.

Both builders place IMRPhenomD templates stochastically with the same proposal distribution
(uniform in the chirp times tau0, tau3; sbank's aligned-spin draw), the aLIGOZeroDetHighPower PSD,
the same f_lower, minimal match and upper frequency (sbank --fhigh-max = fitfactor's sample_rate/2),
and the same stopping rule: sbank's --convergence-threshold N (stop when the proposals per
acceptance, averaged over the last ten acceptances, reach N) -- fitfactor implements that rule
exactly. sbank runs with --cache-waveforms (fitfactor caches too).

Then both banks are checked with the same `fitfactor bank verify` points (sbank's bank is converted
to CSV with h5py and imported), so their coverage is compared on equal terms.

Run with the Python of the lalsuite venv (sbank and h5py installed there):

    /opt/lalenv/bin/pip install sbank h5py
    cargo build --release
    /opt/lalenv/bin/python benches/studies/sbank_compare.py                    # the issue's region, N = 20
    /opt/lalenv/bin/python benches/studies/sbank_compare.py --convergence-threshold 100 --verify 1000

Both builders run one after the other (never at the same time), each under `nice -n 19` (--nice),
timed the same way (wall clock around the process, and its user + system CPU time); sbank is
single-threaded, fitfactor uses --threads (default: all cores), so both wall and CPU time are
reported. The two use different random generators (same seed number), so their banks are different
samples of the same process; sizes agree only to within that noise.

The issue's full region at sbank's default threshold takes sbank hours on a 2-core machine; the run
quoted in results/bank_sbank_compare.json is a smaller identical region:

    nice -n 19 /opt/lalenv/bin/python benches/studies/sbank_compare.py --mass1-min 8 --mass1-max 10 \
        --spin-min -0.2 --spin-max 0.2 --convergence-threshold 30 --verify 500 \
        --workdir /tmp/sbank_cmp --summary-out results/bank_sbank_compare.json

Prints a table and a JSON summary (also written to WORKDIR/summary.json and --summary-out). The
acceptance target is fitfactor's size <= 1.1 x sbank's and a shorter wall time.
"""

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import time


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def timed(cmd, log):
    """Run cmd (stdout and stderr to log); its wall time and CPU time (user + system, children)."""
    print("+ " + " ".join(cmd), flush=True)
    load = os.getloadavg()[0]
    t0, c0 = time.perf_counter(), children_cpu()
    with open(log, "w") as f:
        p = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT)
    wall, cpu = time.perf_counter() - t0, children_cpu() - c0
    if p.returncode != 0:
        sys.exit(f"{cmd[0]} failed (exit {p.returncode}); see {log}")
    print(f"  wall {wall:.1f} s, cpu {cpu:.1f} s (load average before: {load:.2f})", flush=True)
    return wall, cpu


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fitfactor", default=os.path.join(here, "..", "target", "release", "fitfactor"))
    ap.add_argument("--sbank", default=shutil.which("sbank") or "/opt/lalenv/bin/sbank")
    ap.add_argument("--mass1-min", type=float, default=5.0)
    ap.add_argument("--mass1-max", type=float, default=10.0)
    ap.add_argument("--mass2-min", type=float, default=None)
    ap.add_argument("--mass2-max", type=float, default=None)
    ap.add_argument("--spin-min", type=float, default=-0.5, help="both components")
    ap.add_argument("--spin-max", type=float, default=0.5)
    ap.add_argument("--f-lower", type=float, default=15.0)
    ap.add_argument("--sample-rate", type=float, default=4096.0, help="fitfactor; sbank gets --fhigh-max = half")
    ap.add_argument("--min-match", type=float, default=0.97)
    ap.add_argument("--convergence-threshold", type=float, default=20)
    ap.add_argument("--seed", type=int, default=1729)
    ap.add_argument("--threads", type=int, default=None, help="fitfactor worker threads (default: all cores)")
    ap.add_argument("--verify", type=int, default=0, help="verify both banks with N points (0: skip)")
    ap.add_argument("--nice", type=int, default=19, help="run both builders under `nice -n N` (-1: not niced)")
    ap.add_argument("--workdir", default="sbank_compare_out")
    ap.add_argument("--summary-out", default=None, help="also write the JSON summary here")
    ap.add_argument("--skip-sbank", action="store_true", help="reuse WORKDIR/sbank.h5 and its timing")
    args = ap.parse_args()
    m2min = args.mass2_min if args.mass2_min is not None else args.mass1_min
    m2max = args.mass2_max if args.mass2_max is not None else args.mass1_max
    os.makedirs(args.workdir, exist_ok=True)
    w = lambda name: os.path.join(args.workdir, name)
    ff = os.path.abspath(args.fitfactor)
    niced = ["nice", "-n", str(args.nice)] if args.nice >= 0 else []

    summary = {"region": {"mass1": [args.mass1_min, args.mass1_max], "mass2": [m2min, m2max],
                          "spin": [args.spin_min, args.spin_max]},
               "f_lower": args.f_lower, "f_upper": args.sample_rate / 2, "min_match": args.min_match,
               "convergence_threshold": args.convergence_threshold, "seed": args.seed,
               "approximant": "IMRPhenomD", "psd": "aLIGOZeroDetHighPower", "nice": args.nice,
               "cores": os.cpu_count(), "fitfactor_threads": args.threads or os.cpu_count(), "sbank_threads": 1,
               "date_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    try:
        from importlib.metadata import version

        summary["sbank_version"] = version("sbank")
        summary["lalsuite_version"] = version("lalsuite")
    except Exception:  # noqa: BLE001 -- versions are informative only
        pass

    # --- sbank -----------------------------------------------------------------------------
    sb_out = w("sbank.h5")
    timing = w("sbank_timing.json")
    if args.skip_sbank:
        with open(timing) as f:
            sb_wall, sb_cpu = json.load(f)
    else:
        if os.path.exists(sb_out):
            os.remove(sb_out)
        sb_cmd = [args.sbank, "--approximant", "IMRPhenomD", "--aligned-spin",
                  "--mass1-min", str(args.mass1_min), "--mass1-max", str(args.mass1_max),
                  "--mass2-min", str(m2min), "--mass2-max", str(m2max),
                  "--spin1-min", str(args.spin_min), "--spin1-max", str(args.spin_max),
                  "--spin2-min", str(args.spin_min), "--spin2-max", str(args.spin_max),
                  "--match-min", str(args.min_match), "--flow", str(args.f_lower),
                  "--noise-model", "aLIGOZeroDetHighPower", "--fhigh-max", str(args.sample_rate / 2),
                  "--convergence-threshold", str(int(args.convergence_threshold)), "--seed", str(args.seed),
                  "--cache-waveforms", "--output-filename", sb_out, "--verbose"]
        sb_wall, sb_cpu = timed(niced + sb_cmd, w("sbank.log"))
        with open(timing, "w") as f:
            json.dump([sb_wall, sb_cpu], f)
    import h5py

    with h5py.File(sb_out, "r") as f:
        cols = [f[k][:] for k in ("mass1", "mass2", "spin1z", "spin2z")]
    sb_n = len(cols[0])
    with open(w("sbank.csv"), "w") as f:
        f.write("mass1,mass2,spin1z,spin2z\n")
        for row in zip(*cols):
            f.write(",".join(repr(float(x)) for x in row) + "\n")

    # --- fitfactor -------------------------------------------------------------------------
    ff_out = w("fitfactor.bank")
    ff_cmd = [ff, "--json", "bank", "stochastic",
              "--mass1-min", str(args.mass1_min), "--mass1-max", str(args.mass1_max),
              "--mass2-min", str(m2min), "--mass2-max", str(m2max),
              f"--spin1z-min={args.spin_min}", f"--spin1z-max={args.spin_max}",
              "--f-lower", str(args.f_lower), "--sample-rate", str(args.sample_rate),
              "--min-match", str(args.min_match), "--convergence-threshold", str(args.convergence_threshold),
              "--seed", str(args.seed), "--no-checkpoint", "--out", ff_out]
    if args.threads:
        ff_cmd += ["--threads", str(args.threads)]
    ff_wall, ff_cpu = timed(niced + ff_cmd, w("fitfactor.json"))
    with open(w("fitfactor.json")) as f:
        ff_stats = json.loads(f.read().strip().splitlines()[-1])
    ff_n = ff_stats["templates"]

    summary["sbank"] = {"templates": sb_n, "wall_s": sb_wall, "cpu_s": sb_cpu}
    # sbank --verbose ends its log with its totals
    if os.path.exists(w("sbank.log")):
        with open(w("sbank.log")) as f:
            for line in f:
                for key, label in (("proposals", "total number of proposed templates:"),
                                   ("matches", "total number of match calculations:")):
                    if line.startswith(label):
                        summary["sbank"][key] = int(line.split(":")[1])
    summary["fitfactor"] = {"templates": ff_n, "wall_s": ff_wall, "cpu_s": ff_cpu,
                            "proposals": ff_stats["stats"]["proposals"],
                            "matches": ff_stats["stats"]["counters"]["matches"],
                            "stop_reason": ff_stats["stop_reason"]}

    # --- the same verification for both ----------------------------------------------------
    if args.verify > 0:
        sb_bank = w("sbank.bank")
        subprocess.run(niced + [ff, "--quiet", "bank", "import", w("sbank.csv"), "--approximant", "IMRPhenomD",
                        "--f-lower", str(args.f_lower), "--sample-rate", str(args.sample_rate),
                        "--out", sb_bank], check=True)
        # verify both against the region fitfactor was asked for (the imported bank only knows
        # the bounding box of its templates): check points come from the fitfactor bank's region
        for name, bank in (("fitfactor", ff_out), ("sbank", sb_bank)):
            cmd = [ff, "--json", "bank", "verify", bank, "--n", str(args.verify), "--seed", "12345",
                   "--min-match", str(args.min_match), "--points-out", w(f"{name}_points.csv")]
            if name == "sbank":
                cmd += ["--region-from", ff_out]
            out = subprocess.run(niced + cmd, check=True, capture_output=True, text=True).stdout
            v = json.loads(out.strip().splitlines()[-1])
            summary[name]["verify"] = {k: v[k] for k in
                                       ("n_points", "fraction_above", "ff_min", "ff_p01", "ff_p05", "ff_median")}

    size_ok = ff_n <= 1.1 * sb_n
    faster = ff_wall < sb_wall
    summary["fitfactor_size_within_10pct_of_sbank"] = size_ok
    summary["fitfactor_faster"] = faster
    print()
    print(f"{'':12}{'templates':>10}{'wall s':>10}{'cpu s':>10}")
    for name in ("sbank", "fitfactor"):
        s = summary[name]
        print(f"{name:12}{s['templates']:>10}{s['wall_s']:>10.1f}{s['cpu_s']:>10.1f}")
        if "verify" in s:
            v = s["verify"]
            print(f"{'':12}verify: {100 * v['fraction_above']:.2f} % >= {args.min_match}, FF min {v['ff_min']:.4f}, "
                  f"1 % {v['ff_p01']:.4f}, 5 % {v['ff_p05']:.4f}, median {v['ff_median']:.4f}")
    print(f"size ratio fitfactor/sbank = {ff_n / sb_n:.3f} (target <= 1.10: {'ok' if size_ok else 'NOT MET'}); "
          f"speed-up (wall) = {sb_wall / ff_wall:.1f}x ({'ok' if faster else 'NOT MET'})")
    for path in [w("summary.json")] + ([args.summary_out] if args.summary_out else []):
        with open(path, "w") as f:
            json.dump(summary, f, indent=1)
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
