//! IMRPhenomD, IMRPhenomXAS and TaylorF2 templates (via waveformrs) against LAL's
//! `XLALSimInspiralChooseFDWaveform` fixtures (lalsuite 8.0.2: lal 8.0.1.1, lalsimulation 7.0.1.1),
//! validity refusals, and the χ_eff helpers.

#[path = "common/fixtures.rs"]
mod fixtures;

use fitfactor::error::Bound;
use fitfactor::filter::{Band, MatchedFilter, NoiseWeighting, PeakRefinement};
use fitfactor::psd::ZdhpPsd;
use fitfactor::waveform::quasicircular::{lal_nonzero_bins, model_end_frequency_hz, FdGrid, QuasiCircularGenerator};
use fitfactor::waveform::{chi_eff_mass_weighted, chi_pn, Approximant, BinaryParams};
use fitfactor::WaveformError;
use fixtures::{fd_cases, FdCase};
use num_complex::Complex64;

/// Worst agreement of one case.
#[derive(Debug, Clone, Copy)]
struct Agreement {
    /// max |ours − LAL|/|LAL| over bins with |LAL| > 1e-3 of its peak, h₊ and h×.
    per_bin: f64,
    /// Overlap of ours with LAL's, maximised over t_c and φ_c (min over h₊, h×).
    matched: f64,
    /// Bins where exactly one of ours and LAL's is zero.
    zero_mismatches: usize,
}

fn compare(case: &FdCase) -> Agreement {
    let p = &case.params;
    let df = case.delta_f;
    // 1. Per bin, on a grid covering every LAL bin 1 … k_hi_requested − 1 (so the zero pattern below
    //    k_start and above the stored range is checked too).
    let n = case.k_hi_requested.max(case.k_end() + 1);
    let grid = FdGrid::new(df, n, Band { k_lower: 1, k_upper: n }).unwrap();
    let gen = QuasiCircularGenerator::new(case.approximant, &grid).unwrap().with_f_max(case.f_max).unwrap();
    let (hp, hc) = gen.generate_full(p).unwrap();
    assert_eq!(hp.data.len(), n);
    let mut per_bin = 0.0f64;
    let mut zero_mismatches = 0;
    for (plus, ours) in [(true, &hp.data), (false, &hc.data)] {
        let peak = (case.k_start..case.k_end()).map(|k| case.lal_at(plus, k).norm()).fold(0.0, f64::max);
        for (k, o) in ours.iter().enumerate().skip(1) {
            let lal = case.lal_at(plus, k);
            if (lal == Complex64::new(0.0, 0.0)) != (*o == Complex64::new(0.0, 0.0)) {
                zero_mismatches += 1;
                if zero_mismatches <= 5 {
                    eprintln!("{}: bin {k} ({} Hz) ours {o} LAL {lal}", case.name, k as f64 * df);
                }
                continue;
            }
            if lal.norm() > 1e-3 * peak {
                per_bin = per_bin.max((o - lal).norm() / lal.norm());
            }
        }
    }
    // 2. The match, with fitfactor's filter on the band [15 Hz, top stored bin], the template
    //    generated on the filter's own grid.
    let k_top = case.k_end() - 1;
    let w = NoiseWeighting::new(&ZdhpPsd, df, k_top + 2, 15.0, Some((k_top + 1) as f64 * df)).unwrap();
    assert_eq!(w.band().k_upper, k_top + 1);
    let grid = w.fd_grid();
    let gen = QuasiCircularGenerator::new(case.approximant, &grid).unwrap().with_f_max(case.f_max).unwrap();
    let band = w.band();
    let zero = Complex64::new(0.0, 0.0);
    let (mut tp, mut tc) = (vec![zero; band.len()], vec![zero; band.len()]);
    gen.generate_band(p, &mut tp, &mut tc).unwrap();
    let mf = MatchedFilter::new(w);
    let mut matched = f64::INFINITY;
    for (plus, template) in [(true, &tp), (false, &tc)] {
        let signal: Vec<Complex64> = band.range().map(|k| case.lal_at(plus, k)).collect();
        if signal.iter().all(|s| *s == zero) {
            continue; // h× of an edge-on binary
        }
        let mut sf = mf.with_signal_band(&signal).unwrap();
        let o = sf.overlap_band(template, PeakRefinement::Exact).unwrap();
        matched = matched.min(o.overlap);
    }
    Agreement { per_bin, matched, zero_mismatches }
}

/// Compare every fixture of `approximant`; returns (worst per-bin, worst match), printing each.
fn compare_all(approximant: Approximant) -> (Agreement, Vec<(String, Agreement)>) {
    let cases = fd_cases(Some(approximant));
    assert!(!cases.is_empty(), "no {approximant} fixtures");
    let mut worst = Agreement { per_bin: 0.0, matched: f64::INFINITY, zero_mismatches: 0 };
    let mut all = Vec::new();
    for case in &cases {
        let a = compare(case);
        eprintln!(
            "{:11} {approximant:12} m=({}, {}) χ=({}, {}) ι={} φ={} f_ref={}: per-bin {:.2e}, 1 − match {:.2e}, zero \
             mismatches {}",
            case.name,
            case.params.mass1,
            case.params.mass2,
            case.params.spin1z,
            case.params.spin2z,
            case.params.inclination,
            case.params.coa_phase,
            case.params.f_ref,
            a.per_bin,
            1.0 - a.matched,
            a.zero_mismatches
        );
        worst.per_bin = worst.per_bin.max(a.per_bin);
        worst.matched = worst.matched.min(a.matched);
        worst.zero_mismatches += a.zero_mismatches;
        all.push((case.name.clone(), a));
    }
    eprintln!(
        "{approximant}: {} cases, worst per-bin relative difference {:.3e}, worst match {:.12} (1 − match {:.2e}), \
         zero mismatches {}",
        cases.len(),
        worst.per_bin,
        worst.matched,
        1.0 - worst.matched,
        worst.zero_mismatches
    );
    (worst, all)
}

fn assert_imr_agrees(approximant: Approximant) {
    let (worst, all) = compare_all(approximant);
    for (name, a) in &all {
        assert_eq!(a.zero_mismatches, 0, "{name}: zero pattern differs from LAL");
        assert!(a.per_bin <= 1e-6, "{name}: per-bin relative difference {:.3e} > 1e-6", a.per_bin);
        assert!(a.matched >= 0.999999, "{name}: match {} < 0.999999", a.matched);
    }
    assert!(worst.matched <= 1.0 + 1e-12);
}

#[test]
fn imrphenomd_agrees_with_lal() {
    assert_imr_agrees(Approximant::IMRPhenomD);
}

#[test]
fn imrphenomxas_agrees_with_lal() {
    assert_imr_agrees(Approximant::IMRPhenomXAS);
}

#[test]
fn taylorf2_agrees_with_lal() {
    let (_, all) = compare_all(Approximant::TaylorF2);
    for (name, a) in &all {
        assert_eq!(a.zero_mismatches, 0, "{name}: zero pattern differs from LAL");
        assert!(a.matched >= 0.99999, "{name}: match {} < 0.99999", a.matched);
        // measured ~1e-10 (LAL's own TaylorF2 agrees with waveformrs to rounding): reported above,
        // checked loosely
        assert!(a.per_bin <= 1e-6, "{name}: per-bin relative difference {:.3e} > 1e-6", a.per_bin);
    }
}

/// With f_max = 0 (the generator's default) TaylorF2 ends at the Schwarzschild ISCO, IMRPhenomD at
/// Mf = 0.2 (upper bin excluded) and IMRPhenomXAS at Mf = 0.3 (included); above, bins are exactly 0.
#[test]
fn default_end_frequencies_zero_the_tail() {
    let df = 0.25;
    let n = 4096 * 4 + 1;
    let grid = FdGrid::new(df, n, Band { k_lower: 60, k_upper: n - 1 }).unwrap();
    let p = BinaryParams::new(30.0, 20.0).with_spins(0.2, 0.1);
    for a in [Approximant::IMRPhenomD, Approximant::IMRPhenomXAS, Approximant::TaylorF2] {
        let gen = QuasiCircularGenerator::new(a, &grid).unwrap();
        let (hp, hc) = gen.generate_full(&p).unwrap();
        let f_end = model_end_frequency_hz(a, &p);
        let range = lal_nonzero_bins(a, &p, df, 0.0);
        let last_nonzero = hp.data.iter().rposition(|h| h.norm() > 0.0).unwrap();
        assert_eq!(last_nonzero + 1, range.end, "{a}");
        assert!(range.end as f64 * df > f_end - df && (range.end - 1) as f64 * df <= f_end, "{a}");
        assert!(hp.data[range.end..].iter().chain(&hc.data[range.end..]).all(|h| *h == Complex64::new(0.0, 0.0)));
        assert_eq!(hp.epoch_s, -1.0 / df);
        eprintln!("{a}: f_end = {f_end:.3} Hz, last non-zero bin {} ({} Hz)", last_nonzero, last_nonzero as f64 * df);
    }
}

/// The non-zero bin ranges of `XLALSimInspiralChooseFDWaveform` for (m₁, m₂, χ₁, χ₂) = (12, 7, 0.3,
/// −0.2), observed with the lalsuite 8.0.2 wheel (first and last non-zero bin of h̃₊), at f_min not a
/// multiple of Δf (IMRPhenomD/XAS start at ⌊f_min/Δf⌋, TaylorF2 at ⌈f_min/Δf⌉) and with f_max = 0
/// (model cutoff), 4096 and 300 Hz.
#[test]
fn nonzero_bin_rules_match_lal() {
    use Approximant::{IMRPhenomD as D, IMRPhenomXAS as X, TaylorF2 as F2};
    // (approximant, f_min, Δf, f_max, first, last) from LAL
    let observed = [
        (D, 15.3, 0.5, 0.0, 30, 4273),
        (D, 15.3, 0.5, 4096.0, 30, 4273),
        (D, 15.3, 0.5, 300.0, 30, 599),
        (D, 20.1, 0.3, 0.0, 67, 7122),
        (D, 20.1, 0.3, 4096.0, 67, 7122),
        (D, 20.1, 0.3, 300.0, 67, 999),
        (X, 15.3, 0.5, 0.0, 30, 6411),
        (X, 15.3, 0.5, 300.0, 30, 600),
        (X, 20.1, 0.3, 0.0, 67, 10685),
        (X, 20.1, 0.3, 300.0, 67, 1000),
        (F2, 15.3, 0.5, 0.0, 31, 462),
        (F2, 15.3, 0.5, 4096.0, 31, 8192),
        (F2, 15.3, 0.5, 300.0, 31, 600),
        (F2, 15.0, 0.5, 0.0, 30, 462),
        (F2, 20.1, 0.3, 0.0, 68, 771),
        (F2, 20.1, 0.3, 4096.0, 68, 13653),
        (F2, 20.1, 0.3, 300.0, 68, 1000),
    ];
    for (a, f_min, df, f_max, first, last) in observed {
        let p = BinaryParams::new(12.0, 7.0).with_spins(0.3, -0.2).with_f_lower(f_min);
        assert_eq!(lal_nonzero_bins(a, &p, df, f_max), first..last + 1, "{a} f_min {f_min} Δf {df} f_max {f_max}");
        // and the generator's output has exactly that support
        let n = last + 3;
        let grid = FdGrid::new(df, n, Band { k_lower: 1, k_upper: n }).unwrap();
        let gen = QuasiCircularGenerator::new(a, &grid).unwrap().with_f_max(f_max).unwrap();
        let (hp, _) = gen.generate_full(&p).unwrap();
        let nz: Vec<usize> = (0..n).filter(|&k| hp.data[k] != Complex64::new(0.0, 0.0)).collect();
        assert_eq!((nz[0], *nz.last().unwrap(), nz.len()), (first, last, last + 1 - first), "{a}");
    }
}

fn out_of_range(e: WaveformError) -> (&'static str, &'static str, f64, f64, Bound) {
    match e {
        WaveformError::OutOfRange { model, parameter, value, limit, bound } => (model, parameter, value, limit, bound),
        other => panic!("expected OutOfRange, got {other:?}"),
    }
}

#[test]
fn bad_parameters_are_refused_naming_the_limit() {
    let grid = FdGrid::new(0.25, 8193, Band { k_lower: 60, k_upper: 8192 }).unwrap();
    let zero = Complex64::new(0.0, 0.0);
    let n = grid.band.len();
    let refuse = |a: Approximant, p: &BinaryParams| {
        let gen = QuasiCircularGenerator::new(a, &grid).unwrap();
        let (mut hp, mut hc) = (vec![zero; n], vec![zero; n]);
        let e = gen.generate_band(p, &mut hp, &mut hc).unwrap_err();
        let mut plus = vec![zero; n];
        assert_eq!(gen.plus_band(p, &mut plus).unwrap_err(), e);
        eprintln!("{a}: {e}");
        out_of_range(e)
    };
    let d = Approximant::IMRPhenomD;
    // q > 18
    let (model, parameter, value, limit, bound) = refuse(d, &BinaryParams::new(38.0, 2.0));
    assert_eq!((model, parameter, value, limit, bound), ("IMRPhenomD", "mass_ratio", 19.0, 18.0, Bound::Above));
    let msg = refuse_message(d, &BinaryParams::new(2.0, 38.0), &grid);
    assert!(msg.contains("mass_ratio") && msg.contains("18"), "{msg}");
    assert!(refuse_ok(d, &BinaryParams::new(54.0, 3.0), &grid), "q = 18 is inside");
    // |χ| > 0.99
    let r = refuse(d, &BinaryParams::new(20.0, 10.0).with_spins(0.995, 0.0));
    assert_eq!((r.1, r.3, r.4), ("spin1z", 0.99, Bound::Above));
    let r = refuse(d, &BinaryParams::new(20.0, 10.0).with_spins(0.0, -0.999));
    assert_eq!((r.1, r.3, r.4), ("spin2z", -0.99, Bound::Below));
    assert!(refuse_ok(d, &BinaryParams::new(20.0, 10.0).with_spins(0.99, -0.99), &grid));
    // negative / zero mass
    let r = refuse(d, &BinaryParams::new(-5.0, 10.0));
    assert_eq!((r.1, r.2, r.3, r.4), ("mass1", -5.0, 0.0, Bound::Below));
    let r = refuse(Approximant::TaylorF2, &BinaryParams::new(5.0, 0.0));
    assert_eq!((r.1, r.3, r.4), ("mass2", 0.0, Bound::Below));
    // f_lower above the end frequency
    let p = BinaryParams::new(150.0, 150.0).with_f_lower(140.0);
    let r = refuse(d, &p);
    assert_eq!((r.1, r.2, r.4), ("f_lower", 140.0, Bound::Above));
    assert!((r.3 - model_end_frequency_hz(d, &p)).abs() < 1e-9 && (r.3 - 135.35).abs() < 0.05, "{}", r.3);
    let p = BinaryParams::new(30.0, 30.0).with_f_lower(80.0); // ISCO 73.3 Hz
    let r = refuse(Approximant::TaylorF2, &p);
    assert_eq!((r.1, r.4), ("f_lower", Bound::Above));
    assert!((r.3 - 73.28).abs() < 0.05, "{}", r.3);
    let r = refuse(Approximant::IMRPhenomXAS, &BinaryParams::new(300.0, 300.0).with_f_lower(110.0));
    assert_eq!((r.1, r.4), ("f_lower", Bound::Above)); // 0.3/M_s = 101.5 Hz
    let r = refuse(d, &BinaryParams::new(10.0, 10.0).with_f_lower(0.0));
    assert_eq!((r.1, r.3, r.4), ("f_lower", 0.0, Bound::Below));
    // IMRPhenomXAS: q ≤ 1000, |χ| ≤ 1
    let xas = Approximant::IMRPhenomXAS;
    let r = refuse(xas, &BinaryParams::new(1001.0, 1.0).with_f_lower(1.0));
    assert_eq!((r.1, r.3, r.4), ("mass_ratio", 1000.0, Bound::Above));
    let r = refuse(xas, &BinaryParams::new(20.0, 10.0).with_spins(1.01, 0.0));
    assert_eq!((r.1, r.3, r.4), ("spin1z", 1.0, Bound::Above));
    assert!(refuse_ok(xas, &BinaryParams::new(40.0, 2.0).with_spins(0.99, 0.5), &grid), "q = 20 is fine for XAS");
    // TaylorF2: |χ| ≤ 1
    let r = refuse(Approximant::TaylorF2, &BinaryParams::new(2.0, 1.4).with_spins(0.0, -1.5));
    assert_eq!((r.1, r.3, r.4), ("spin2z", -1.0, Bound::Below));
    // eccentric parameters for a quasi-circular model
    let mut p = BinaryParams::new(10.0, 10.0);
    p.eccentricity = 0.1;
    assert_eq!(refuse(d, &p).1, "eccentricity");
    // time-domain approximants have no frequency-domain generator
    assert!(QuasiCircularGenerator::new(Approximant::TaylorT4, &grid).is_err());
}

fn refuse_message(a: Approximant, p: &BinaryParams, grid: &FdGrid) -> String {
    let gen = QuasiCircularGenerator::new(a, grid).unwrap();
    gen.generate_full(p).unwrap_err().to_string()
}

fn refuse_ok(a: Approximant, p: &BinaryParams, grid: &FdGrid) -> bool {
    QuasiCircularGenerator::new(a, grid).unwrap().generate_full(p).is_ok()
}

#[test]
fn generator_refuses_wrong_buffer_lengths() {
    let grid = FdGrid::new(0.25, 8193, Band { k_lower: 60, k_upper: 8192 }).unwrap();
    let gen = QuasiCircularGenerator::new(Approximant::IMRPhenomD, &grid).unwrap();
    let zero = Complex64::new(0.0, 0.0);
    let (mut hp, mut hc) = (vec![zero; 10], vec![zero; grid.band.len()]);
    assert!(matches!(
        gen.generate_band(&BinaryParams::new(10.0, 10.0), &mut hp, &mut hc),
        Err(WaveformError::Filter(_))
    ));
}

#[test]
fn chi_eff_helpers_on_known_values() {
    // equal masses, equal spins: χ_eff = χ; Huerta et al. 2017 (χ_PN): χ (1 − 76η/113) with η = 1/4 → χ · 94/113
    assert!((chi_eff_mass_weighted(10.0, 10.0, 0.5, 0.5) - 0.5).abs() < 1e-15);
    assert!((chi_pn(10.0, 10.0, 0.5, 0.5) - 0.5 * 94.0 / 113.0).abs() < 1e-15);
    // GW150914-like: (36, 29, 0.3, −0.2): χ_eff = (10.8 − 5.8)/65 = 1/13
    let m = chi_eff_mass_weighted(36.0, 29.0, 0.3, -0.2);
    assert!((m - 1.0 / 13.0).abs() < 1e-15, "{m}");
    let eta = 36.0 * 29.0 / 65.0f64.powi(2);
    let reduced = chi_pn(36.0, 29.0, 0.3, -0.2);
    assert!((reduced - (1.0 / 13.0 - 38.0 * eta / 113.0 * 0.1)).abs() < 1e-15, "{reduced}");
    // the paper's χ_eff is χ_PN of 1107.1267 Eq. 5.9: ½[(χ1 + χ2)(1 − 76η/113) + δ(χ1 − χ2)]
    let (m1, m2, s1, s2) = (8.75, 1.25, 0.7, -0.4);
    let eta = m1 * m2 / (m1 + m2) / (m1 + m2);
    let delta = (m1 - m2) / (m1 + m2);
    let want = 0.5 * ((s1 + s2) * (1.0 - 76.0 * eta / 113.0) + delta * (s1 - s2));
    assert!((chi_pn(m1, m2, s1, s2) - want).abs() < 1e-15);
    // non-spinning: both zero; symmetric under relabelling
    assert_eq!(chi_pn(5.0, 3.0, 0.0, 0.0), 0.0);
    assert!((chi_pn(m1, m2, s1, s2) - chi_pn(m2, m1, s2, s1)).abs() < 1e-15);
    let p = BinaryParams::new(36.0, 29.0).with_spins(0.3, -0.2);
    assert_eq!(p.chi_eff(), m);
}

#[test]
fn kv_parser_feeds_the_generator() {
    let (a, p) = BinaryParams::parse_kv("approximant=IMRPhenomXAS,mass1=36,mass2=29,spin1z=0.3,f_lower=20").unwrap();
    assert_eq!(a, Approximant::IMRPhenomXAS);
    let w = NoiseWeighting::new(&ZdhpPsd, 0.25, 8193, 20.0, Some(1024.0)).unwrap();
    let gen = QuasiCircularGenerator::new(a, &w.fd_grid()).unwrap();
    let (hp, _) = gen.generate_full(&p).unwrap();
    assert!(w.sigma(&hp.data).unwrap() > 0.0);
}
