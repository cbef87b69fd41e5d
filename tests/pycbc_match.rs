//! Fitting factors against PyCBC: for every (signal, template)
//! pair of `tests/fixtures/pycbc_match.json` (written by `tests/fixtures/make_pycbc_fixtures.py`
//! with PyCBC's `optimized_match`, aLIGOZeroDetHighPower, f_lower 15 Hz), the overlap computed by
//! the library — and the FF `run_scan` reports for a one-template bank — equals PyCBC's to 1e-4.
//! The fixture's grid is the one the scan picks for each pair, which is checked too.

use std::path::{Path, PathBuf};

use fitfactor::campaign::scan::{run_scan, ScanControl, ScanEnd};
use fitfactor::campaign::{ScanSettings, Shard, Template};
use fitfactor::detector::AntennaPattern;
use fitfactor::filter::{MatchedFilter, NoiseWeighting, PeakRefinement};
use fitfactor::injection::{Injection, InjectionSet};
use fitfactor::psd::ZdhpPsd;
use fitfactor::waveform::conditioning::{analysis_grid, duration_estimate_s, newtonian_chirp_time_s, strain_band};
use fitfactor::waveform::quasicircular::QuasiCircularGenerator;
use fitfactor::waveform::{Approximant, BinaryParams};
use num_complex::Complex64;
use serde_json::Value;

/// The acceptance tolerance on |FF − optimized_match|.
const TOLERANCE: f64 = 1e-4;

fn fixture() -> Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/pycbc_match.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

fn num(v: &Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or_else(|| panic!("'{k}' missing in {v}"))
}

struct Pair {
    signal_approximant: Approximant,
    injection: Injection,
    template: Template,
    delta_f: f64,
    n_bins: usize,
    optimized_match: f64,
    whole_sample_match: f64,
}

fn pairs(doc: &Value) -> Vec<Pair> {
    doc["pairs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let (s, t) = (&p["signal"], &p["template"]);
            assert_eq!(t["approximant"], "IMRPhenomD");
            Pair {
                signal_approximant: s["approximant"].as_str().unwrap().parse().unwrap(),
                injection: Injection::optimal(num(s, "mass1"), num(s, "mass2"), 0.0),
                template: Template {
                    mass1: num(t, "mass1"),
                    mass2: num(t, "mass2"),
                    spin1z: num(t, "spin1z"),
                    spin2z: num(t, "spin2z"),
                },
                delta_f: num(p, "delta_f"),
                n_bins: p["n_bins"].as_u64().unwrap() as usize,
                optimized_match: num(p, "optimized_match"),
                whole_sample_match: num(p, "match"),
            }
        })
        .collect()
}

fn injection_set(p: &Pair, f_lower: f64, f_ecc: f64) -> InjectionSet {
    let mut set = InjectionSet::grid(&[p.injection.mass1], &[p.injection.mass2], &[0.0], f_lower, f_ecc);
    set.meta.approximant = p.signal_approximant.name().to_string();
    set
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ff-pycbc-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn overlaps_equal_pycbc_optimized_match() {
    let doc = fixture();
    let (f_lower, f_ecc, sample_rate) = (num(&doc, "f_lower"), num(&doc, "f_ecc"), num(&doc, "sample_rate"));
    assert_eq!(f_lower, 15.0);
    let pairs = pairs(&doc);
    assert!(pairs.len() >= 20, "the acceptance needs ≥ 20 pairs, the fixture has {}", pairs.len());
    let settings = ScanSettings { f_lower_hz: f_lower, sample_rate_hz: sample_rate, ..ScanSettings::default() };
    let (mut max_dev, mut max_dev_whole) = (0.0f64, 0.0f64);
    for (n, p) in pairs.iter().enumerate() {
        let set = injection_set(p, f_lower, f_ecc);
        let params: BinaryParams = set.injections[0].binary_params(&set.meta);
        // the fixture's grid is the scan's choice for this pair
        let duration =
            duration_estimate_s(&params).max(newtonian_chirp_time_s(p.template.mass1, p.template.mass2, f_lower));
        assert_eq!(analysis_grid(duration, sample_rate), Ok((p.delta_f, p.n_bins)), "pair {n}: grid");

        // the library, directly
        let w = NoiseWeighting::new(&ZdhpPsd, p.delta_f, p.n_bins, f_lower, None).unwrap();
        let grid = w.fd_grid();
        let mf = MatchedFilter::new(w);
        let signal = strain_band(p.signal_approximant, &params, &grid, AntennaPattern::OPTIMAL).unwrap();
        let mut sf = mf.with_signal_band(&signal).unwrap();
        let generator = QuasiCircularGenerator::new(Approximant::IMRPhenomD, &grid).unwrap();
        let mut tp =
            BinaryParams::new(p.template.mass1, p.template.mass2).with_spins(p.template.spin1z, p.template.spin2z);
        tp.f_lower = f_lower;
        let mut buf = vec![Complex64::new(0.0, 0.0); grid.band.len()];
        generator.plus_band(&tp, &mut buf).unwrap();
        let direct = sf.overlap_band(&buf, PeakRefinement::Exact).unwrap().overlap;

        // the scan, with a one-template bank
        let end =
            run_scan(&[p.template], &set, &settings, Shard::WHOLE, &tmp(&format!("{n}")), &ScanControl::default())
                .unwrap();
        let ScanEnd::Finished { results, .. } = end else { panic!("pair {n}: scan did not finish") };
        let ff = results.results[0].recovery().expect("recovered").fitting_factor;
        assert_eq!(ff, direct, "pair {n}: the scan's FF is the library's overlap");

        let dev = (ff - p.optimized_match).abs();
        let dev_whole = (ff - p.whole_sample_match).abs();
        eprintln!(
            "pair {n:2} {:>12} ({}, {}) vs ({}, {}, {}, {}): FF {ff:.12} optimized_match {:.12} |Δ| {dev:.2e} (match: {dev_whole:.2e})",
            p.signal_approximant.name(),
            p.injection.mass1,
            p.injection.mass2,
            p.template.mass1,
            p.template.mass2,
            p.template.spin1z,
            p.template.spin2z,
            p.optimized_match
        );
        assert!(dev <= TOLERANCE, "pair {n}: FF {ff} vs PyCBC optimized_match {} (|Δ| {dev:.3e})", p.optimized_match);
        max_dev = max_dev.max(dev);
        max_dev_whole = max_dev_whole.max(dev_whole);
    }
    eprintln!("max |FF − optimized_match| = {max_dev:.3e}; max |FF − match| = {max_dev_whole:.3e}");
}
