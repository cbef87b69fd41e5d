//! The single-precision screen (`ScreenFilter`) against the f64 filter (issue: "the f32 screen
//! loses no injection's best template against the f64 screen"): IMRPhenomD templates against
//! IMRPhenomD and TaylorF2 signals, ZDHP PSD, from 15 Hz, at 4096 and 8192 Hz.

use fitfactor::filter::{MatchSetup, PeakRefinement, SCREEN_OVERLAP_TOLERANCE};
use fitfactor::psd::ZdhpPsd;
use fitfactor::waveform::conditioning::{duration_estimate_s, strain_band};
use fitfactor::waveform::quasicircular::QuasiCircularGenerator;
use fitfactor::waveform::{Approximant, BinaryParams};
use fitfactor::{detector::AntennaPattern, FilterError};
use num_complex::Complex64;

const F_LOWER: f64 = 15.0;

fn params(m1: f64, m2: f64, s1z: f64) -> BinaryParams {
    let mut p = BinaryParams::new(m1, m2).with_spins(s1z, 0.0);
    p.f_lower = F_LOWER;
    p
}

/// A small IMRPhenomD bank around the signal: total mass ×(0.97 … 1.03), mass ratio and spin
/// moved, so the overlaps spread over ~0.5 … 1 and the best is well separated.
fn bank_around(m1: f64, m2: f64) -> Vec<BinaryParams> {
    let mut bank = Vec::new();
    for scale in [0.97, 0.99, 1.0, 1.01, 1.03] {
        for (q_factor, s1z) in [(1.0, 0.0), (0.8, 0.0), (1.0, 0.2), (0.97, 0.1), (0.9, 0.1)] {
            let (a, b) = (m1 * scale, m2 * scale * q_factor);
            bank.push(params(a.max(b), a.min(b), s1z));
        }
    }
    bank
}

/// Per case: the f64 quadratic overlaps and the f32 screen's, template by template.
#[test]
fn screen_matches_the_f64_overlap_and_picks_the_same_best_template() {
    let mut worst = 0.0f64;
    let mut cases = 0;
    for sample_rate in [4096.0, 8192.0] {
        for (signal_approximant, m1, m2) in [
            (Approximant::IMRPhenomD, 5.0, 5.0),
            (Approximant::IMRPhenomD, 30.0, 25.0),
            (Approximant::IMRPhenomD, 12.0, 3.0),
            (Approximant::TaylorF2, 8.0, 6.0),
            (Approximant::TaylorF2, 3.0, 2.0),
        ] {
            let injection = params(m1, m2, 0.1);
            let setup = MatchSetup::for_duration(&ZdhpPsd, duration_estimate_s(&injection), sample_rate, F_LOWER, None)
                .unwrap();
            let signal = strain_band(signal_approximant, &injection, &setup.grid, AntennaPattern::OPTIMAL).unwrap();
            let mut sf = setup.filter.with_signal_band(&signal).unwrap();
            let mut screen = setup.filter.screen_with_signal_band(&signal).unwrap();
            // the other two ways to build a screen give the same bits
            let mut from_signal_filter = sf.screen().unwrap();
            let mut clone = screen.clone();
            let generator = QuasiCircularGenerator::new(Approximant::IMRPhenomD, &setup.grid).unwrap();
            let bank = bank_around(m1, m2);
            let (mut f64_overlaps, mut f32_overlaps) = (Vec::new(), Vec::new());
            for tp in &bank {
                // as a scan calls them: the generator writes into the slot, then overlap_slot
                generator.plus_band(tp, sf.template_slot()).unwrap();
                let exact64 = sf.overlap_slot().unwrap();
                generator.plus_band(tp, screen.template_slot()).unwrap();
                let o32 = screen.overlap_slot().unwrap();
                let d = (o32.overlap - exact64.overlap).abs();
                worst = worst.max(d);
                assert!(
                    d <= SCREEN_OVERLAP_TOLERANCE,
                    "{sample_rate} Hz {} ({m1}, {m2}) vs ({}, {}, {}): f32 {} f64 {} |Δ| {d:.2e}",
                    signal_approximant.name(),
                    tp.mass1,
                    tp.mass2,
                    tp.spin1z,
                    o32.overlap,
                    exact64.overlap
                );
                assert_eq!(o32.sigma_sq_template.to_bits(), exact64.sigma_sq_template.to_bits(), "σ² is the f64 one");
                let lag = sf.lag_spacing_s();
                assert!((o32.t_c_s - exact64.t_c_s).abs() < 0.1 * lag, "t_c {} vs {}", o32.t_c_s, exact64.t_c_s);
                let dphi = (o32.phi_c_rad - exact64.phi_c_rad + std::f64::consts::PI)
                    .rem_euclid(2.0 * std::f64::consts::PI)
                    - std::f64::consts::PI;
                assert!(dphi.abs() < 1e-2, "φ_c off by {dphi}");
                let template = screen.template_slot().to_vec();
                for other in [&mut from_signal_filter, &mut clone] {
                    assert_eq!(other.overlap_band(&template).unwrap(), o32);
                }
                f64_overlaps.push(exact64.overlap);
                f32_overlaps.push(o32.overlap);
            }
            // not trivially passing: the overlaps are proper fractions and spread out
            let (lo, hi) = f64_overlaps.iter().fold((1.0f64, 0.0f64), |(l, h), &o| (l.min(o), h.max(o)));
            assert!(hi < 1.0 && hi > 0.3 && hi - lo > 1e-2, "overlaps span [{lo}, {hi}]");
            let argmax = |v: &[f64]| (0..v.len()).fold(0, |b, k| if v[k] > v[b] { k } else { b });
            let (best64, best32) = (argmax(&f64_overlaps), argmax(&f32_overlaps));
            let mut sorted = f64_overlaps.clone();
            sorted.sort_by(|a, b| b.total_cmp(a));
            eprintln!(
                "{sample_rate} Hz {} ({m1}, {m2}), n_fft {}: best {best64} (f64) {best32} (f32), FF {:.6}, gap to 2nd {:.1e}",
                signal_approximant.name(),
                sf.n_fft(),
                sorted[0],
                sorted[0] - sorted[1]
            );
            assert_eq!(best32, best64, "the f32 screen picks the f64 screen's best template");
            // and the reported value stays the exact f64 overlap of that template
            generator.plus_band(&bank[best32], screen.template_slot()).unwrap();
            let best_template = screen.template_slot().to_vec();
            let exact = sf.overlap_band(&best_template, PeakRefinement::Exact).unwrap();
            assert!(
                (exact.overlap - sorted[0]).abs() < 2e-3 && exact.overlap < 1.0,
                "exact {} vs {}",
                exact.overlap,
                sorted[0]
            );
            cases += 1;
        }
    }
    eprintln!(
        "{cases} cases: max |overlap_f32 − overlap_f64| = {worst:.2e} (tolerance {SCREEN_OVERLAP_TOLERANCE:.0e})"
    );
    assert!(worst > 0.0, "the screen rounds: it cannot equal the f64 path exactly");
}

/// The screen reports the f64 path's errors (same variant, same bin) and is independent of the
/// template's units.
#[test]
fn screen_errors_match_the_f64_path() {
    let p = params(10.0, 8.0, 0.0);
    let setup = MatchSetup::for_duration(&ZdhpPsd, duration_estimate_s(&p), 4096.0, F_LOWER, None).unwrap();
    let signal = strain_band(Approximant::IMRPhenomD, &p, &setup.grid, AntennaPattern::OPTIMAL).unwrap();
    let mut sf = setup.filter.with_signal_band(&signal).unwrap();
    let mut screen = setup.filter.screen_with_signal_band(&signal).unwrap();
    let band = setup.grid.band;
    let n = band.len();
    let zero = vec![Complex64::new(0.0, 0.0); n];
    let e64 = sf.overlap_band(&zero, PeakRefinement::Quadratic).unwrap_err();
    let e32 = screen.overlap_band(&zero).unwrap_err();
    assert!(matches!(e32, FilterError::ZeroNorm { which: "template", .. }), "{e32:?}");
    assert_eq!(e32, e64);
    let mut bad = signal.clone();
    bad[123] = Complex64::new(f64::NAN, 0.0);
    let e64 = sf.overlap_band(&bad, PeakRefinement::Quadratic).unwrap_err();
    screen.template_slot().copy_from_slice(&bad);
    let e32 = screen.overlap_slot().unwrap_err();
    assert_eq!(e32, FilterError::NonFinite { which: "template", index: 123 + band.k_lower });
    assert_eq!(e32, e64);
    assert!(matches!(screen.overlap_band(&signal[1..]), Err(FilterError::LengthMismatch { .. })));
    assert!(matches!(screen.overlap(&signal), Err(FilterError::LengthMismatch { .. })));
    assert!(matches!(setup.filter.screen_with_signal_band(&zero), Err(FilterError::ZeroNorm { which: "signal", .. })));
    // a template in other units (×2^200, far beyond f32's range unscaled): the screen rescales
    // by a power of two, so the same bits
    let o = screen.overlap_band(&signal).unwrap();
    let huge: Vec<Complex64> = signal.iter().map(|c| c * 200f64.exp2()).collect();
    let o_huge = screen.overlap_band(&huge).unwrap();
    assert_eq!((o_huge.overlap, o_huge.t_c_s, o_huge.phi_c_rad), (o.overlap, o.t_c_s, o.phi_c_rad));
    // and the screen still works after an error
    let o = screen.overlap_band(&signal).unwrap();
    assert!((o.overlap - 1.0).abs() < SCREEN_OVERLAP_TOLERANCE, "self overlap {}", o.overlap);
}
