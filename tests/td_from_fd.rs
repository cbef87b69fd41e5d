//! The time-domain IMRPhenomD of `waveform::td_from_fd` against LAL's `XLALSimInspiralTD`
//! (`XLALSimInspiralTDFromFD`), and the duration bounds against LALSimInspiral.c, from the fixture
//! `tests/fixtures/td_from_fd_lal.json` (written by `tests/fixtures/make_td_from_fd_fixtures.py`).

use fitfactor::waveform::td_from_fd::{
    chirp_start_frequency_bound_hz, chirp_time_bound_s, face_on_time_domain, final_spin_upper_bound,
    merge_time_bound_s, ringdown_time_bound_s,
};
use fitfactor::waveform::{Approximant, BinaryParams};
use serde_json::Value;

fn fixture() -> Value {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/td_from_fd_lal.json");
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs()
}

#[test]
fn duration_bounds_equal_lal() {
    for b in fixture()["bounds"].as_array().unwrap() {
        let g = |k: &str| b[k].as_f64().unwrap();
        let (m1, m2, s1, s2) = (g("mass1"), g("mass2"), g("spin1z"), g("spin2z"));
        let tchirp = chirp_time_bound_s(g("f_hz"), m1, m2, s1, s2);
        assert!(close(tchirp, g("chirp_time_bound_s"), 1e-12), "{b}: {tchirp}");
        assert!(close(merge_time_bound_s(m1, m2), g("merge_time_bound_s"), 1e-12), "{b}");
        let s = final_spin_upper_bound(s1, s2);
        assert!(close(s, g("final_spin_bound"), 1e-15), "{b}");
        assert!(close(ringdown_time_bound_s(m1 + m2, s), g("ringdown_time_bound_s"), 1e-12), "{b}");
        let f = chirp_start_frequency_bound_hz(tchirp, m1, m2);
        assert!(close(f, g("chirp_start_frequency_bound_hz"), 1e-12), "{b}: {f}");
    }
}

#[test]
fn time_domain_imrphenomd_equals_lal_near_merger() {
    for case in fixture()["imrphenomd_td"].as_array().unwrap() {
        let g = |k: &str| case[k].as_f64().unwrap();
        let mut p = BinaryParams::new(g("mass1"), g("mass2"));
        p.f_ref = g("f_min_hz"); // the fixture's f_ref
        let rate = g("sample_rate_hz");
        let s = face_on_time_domain(Approximant::IMRPhenomD, &p, g("f_min_hz"), rate, 0.0).unwrap();
        let dt = 1.0 / rate;
        let lal_t0 = g("epoch_s") + case["k_start"].as_f64().unwrap() * dt;
        let offset = (lal_t0 - s.epoch_s) / dt;
        assert!((offset - offset.round()).abs() < 1e-3, "sample times differ by {} samples", offset - offset.round());
        let k0 = offset.round() as usize;
        // the same segment: LAL's length and epoch (a GPS time, to the nanosecond)
        assert_eq!(s.h.len(), case["length"].as_u64().unwrap() as usize);
        assert!((s.epoch_s - g("epoch_s")).abs() < 2e-9, "epoch {} vs {}", s.epoch_s, g("epoch_s"));
        let hp: Vec<f64> = case["hplus"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        let hc: Vec<f64> = case["hcross"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        let peak = hp.iter().zip(&hc).map(|(a, b)| a.hypot(*b)).fold(0.0, f64::max);
        let mut worst: f64 = 0.0;
        for (j, (a, b)) in hp.iter().zip(&hc).enumerate() {
            let h = s.h[k0 + j];
            worst = worst.max((h.re - a).abs().max((-h.im - b).abs()) / peak);
        }
        // LAL's Butterworth high-pass at f_min, not applied here, is what is left near the merger
        assert!(worst < 1e-5, "{} + {}: largest difference {worst:e} of the peak", g("mass1"), g("mass2"));
    }
}
