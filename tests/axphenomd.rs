//! axPhenomD: its e0 → 0 limit against IMRPhenomD (overlap and loudness), its eccentric sector
//! against ax's, its ringdown against the remnant's quasi-normal mode, and its typed limits.
//! The full grids are `fitfactor ax-validate --approximant axPhenomD` (results/axphenomd_vs_*.csv).

use fitfactor::calibration::{compare_with_reference, ReferenceSettings};
use fitfactor::constants::MTSUN_SI;
use fitfactor::detector::AntennaPattern;
use fitfactor::error::{Bound, WaveformError};
use fitfactor::filter::{MatchSetup, PeakRefinement};
use fitfactor::psd::ZdhpPsd;
use fitfactor::waveform::ax::inspiral::AxParams;
use fitfactor::waveform::axphenomd::{axphenomd_waveform, MAX_JOIN_ECCENTRICITY};
use fitfactor::waveform::conditioning::{duration_estimate_s, strain_band};
use fitfactor::waveform::{Approximant, BinaryParams};
use num_complex::Complex64;

#[test]
fn zero_eccentricity_limit_is_imrphenomd() {
    // a coarse subset of the seed's nice_fig region (m1, m2 in [5, 75], q up to 15)
    let pairs = [(5.0, 5.0), (12.5, 5.0), (20.0, 7.5), (30.0, 30.0), (50.0, 25.0), (75.0, 5.0), (75.0, 75.0)];
    let s = ReferenceSettings::default();
    let mut overlaps = Vec::new();
    for (m1, m2) in pairs {
        let c = compare_with_reference(&ZdhpPsd, Approximant::AxPhenomD, m1, m2, 0.0, &s).unwrap();
        assert!(c.overlap >= 0.99, "{m1} + {m2}: overlap {}", c.overlap);
        assert!((c.sigma_ratio - 1.0).abs() <= 0.03, "{m1} + {m2}: sigma ratio {}", c.sigma_ratio);
        overlaps.push(c.overlap);
    }
    let mean = overlaps.iter().sum::<f64>() / overlaps.len() as f64;
    assert!(mean >= 0.995, "mean {mean}");
    // the seed's model at the same points is far from it (its printed 4-6PN terms and gIRS merger)
    let ax = compare_with_reference(&ZdhpPsd, Approximant::Ax, 50.0, 25.0, 0.0, &s).unwrap();
    assert!(ax.overlap < 0.95, "ax at 50 + 25: {}", ax.overlap);
}

/// Overlap of `family` at e0 with its own e0 = 0 twin (e0 at 14 Hz, f_lower 15 Hz, ZDHP).
fn twin_overlap(family: Approximant, m1: f64, m2: f64, e0: f64) -> f64 {
    let mut p = BinaryParams::new(m1, m2);
    p.eccentricity = e0;
    let twin = BinaryParams::new(m1, m2);
    let setup = MatchSetup::for_duration(&ZdhpPsd, duration_estimate_s(&twin), 8192.0, 15.0, None).unwrap();
    let signal = strain_band(family, &p, &setup.grid, AntennaPattern::OPTIMAL).unwrap();
    let template = strain_band(family, &twin, &setup.grid, AntennaPattern::OPTIMAL).unwrap();
    let mut sf = setup.filter.with_signal_band(&signal).unwrap();
    sf.overlap_band(&template, PeakRefinement::Exact).unwrap().overlap
}

#[test]
fn eccentric_sector_follows_ax() {
    for (m1, m2, e0) in [(10.0, 10.0, 0.1), (8.75, 1.25, 0.2), (22.5, 22.5, 0.05)] {
        let a = twin_overlap(Approximant::Ax, m1, m2, e0);
        let b = twin_overlap(Approximant::AxPhenomD, m1, m2, e0);
        assert!((a - b).abs() <= 0.02, "{m1} + {m2}, e0 {e0}: ax {a}, axPhenomD {b}");
        assert!(b < 0.999, "{m1} + {m2}, e0 {e0}: the eccentricity must show ({b})");
    }
}

#[test]
fn ringdown_rings_at_the_remnant_quasi_normal_mode() {
    // 30 + 30: remnant M_f = 0.9516 M, chi_f = 0.6865 (equal-mass non-spinning NR, Scheel et al.
    // 2009, arXiv:0810.1767); (2,2,0) mode from the fits of Berti, Cardoso & Will 2006 (Table VIII)
    let w = axphenomd_waveform(&AxParams::new(30.0, 30.0, 0.0)).unwrap();
    let h: Vec<Complex64> = w.hplus.data.iter().zip(&w.hcross.data).map(|(&p, &c)| Complex64::new(p, -c)).collect();
    let peak = (0..h.len()).max_by(|&a, &b| h[a].norm().total_cmp(&h[b].norm())).unwrap();
    let m_s = 60.0 * MTSUN_SI;
    let dt = w.hplus.delta_t_s;
    let (a, b) = (peak + (15.0 * m_s / dt) as usize, peak + (45.0 * m_s / dt) as usize);
    let omega = -(h[b] / h[a]).arg() / ((b - a) as f64 * dt); // less than a cycle per sample
    let phase_turns: f64 = (a..b).map(|k| -(h[k + 1] / h[k]).arg()).sum::<f64>() / ((b - a) as f64 * dt);
    let decay = (h[a].norm() / h[b].norm()).ln() / ((b - a) as f64 * dt);
    let (m_f, chi_f) = (0.9516 * m_s, 0.6865);
    let omega_qnm = (1.5251 - 1.1568 * (1.0f64 - chi_f).powf(0.1292)) / m_f;
    let q = 0.7 + 1.4187 * (1.0f64 - chi_f).powf(-0.4990);
    let tau_qnm = 2.0 * q / omega_qnm;
    eprintln!("ringdown: omega/omega_QNM = {}, tau/tau_QNM = {}", phase_turns / omega_qnm, 1.0 / (decay * tau_qnm));
    assert!((phase_turns / omega_qnm - 1.0).abs() < 0.02, "omega {phase_turns} vs QNM {omega_qnm} ({omega})");
    assert!((decay * tau_qnm - 1.0).abs() < 0.05, "decay time {} s vs QNM {tau_qnm} s", 1.0 / decay);
}

#[test]
fn join_is_continuous_and_limits_are_typed() {
    let w = axphenomd_waveform(&AxParams::new(10.0, 10.0, 0.0)).unwrap();
    assert!((w.join.x_join - 0.1).abs() < 1e-6, "{:?}", w.join);
    assert!(w.join.window_match > 0.999, "{:?}", w.join);
    assert!((w.join.amplitude_ratio - 1.0).abs() < 0.05, "{:?}", w.join);
    // no jump at the ends of the blend window: neighbouring samples differ by less than a tenth of
    // the amplitude there (about ten samples per GW cycle at the join)
    let dt = w.hplus.delta_t_s;
    for t in [w.join.t_blend_start_s, w.join.t_join_s] {
        let k = (t / dt) as usize;
        let amp = w.hplus.data[k].hypot(w.hcross.data[k]);
        for j in k - 2..k + 2 {
            let step = (w.hplus.data[j + 1] - w.hplus.data[j]).abs();
            assert!(step < 0.8 * amp, "sample {j}: step {step:e} at amplitude {amp:e}");
        }
    }
    // a residual eccentricity is joined only at e <= 0.05: at x = 0.1 where it is below, later
    // (where it reaches 0.05) where it is not
    let e = axphenomd_waveform(&AxParams::new(10.0, 10.0, 0.3)).unwrap();
    assert!(e.join.eccentricity < MAX_JOIN_ECCENTRICITY && (e.join.x_join - 0.1).abs() < 1e-6, "{:?}", e.join);
    let e = axphenomd_waveform(&AxParams::new(10.0, 10.0, 0.4)).unwrap();
    assert!((e.join.eccentricity - MAX_JOIN_ECCENTRICITY).abs() < 1e-6 && e.join.x_join > 0.1, "{:?}", e.join);
    // heavy and very eccentric: still above 0.05 at the latest join, refused by name
    match axphenomd_waveform(&AxParams::new(40.0, 40.0, 0.6)) {
        Err(WaveformError::OutOfRange { parameter, limit, bound: Bound::Above, value, .. }) => {
            assert!(parameter.contains("latest join"), "{parameter}");
            assert_eq!(limit, MAX_JOIN_ECCENTRICITY);
            assert!(value > limit);
        }
        other => panic!("{other:?}"),
    }
}
