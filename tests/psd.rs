//! PSDs against LALSimulation. The numbers come from
//! `tests/fixtures/make_fixtures.py` (lalsuite 8.0.2: lal 8.0.1.1, lalsimulation 7.0.1.1), committed
//! as `tests/fixtures/psd_lal.json`; this test needs no Python.

use fitfactor::psd::{PsdModel, PsdSpec, ZdhpPsd};
use serde_json::Value;

fn fixture() -> Value {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/psd_lal.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn pairs(v: &Value) -> Vec<(f64, f64)> {
    v.as_array().unwrap().iter().map(|p| (p[0].as_f64().unwrap(), p[1].as_f64().unwrap())).collect()
}

fn worst_relative(model: &dyn PsdModel, points: &[(f64, f64)]) -> f64 {
    points.iter().map(|&(f, want)| (model.psd(f).unwrap() / want - 1.0).abs()).fold(0.0, f64::max)
}

#[test]
fn analytic_zdhp_matches_lal() {
    let fx = fixture();
    let points = pairs(&fx["analytic"]);
    let in_band = points.iter().filter(|(f, _)| (10.0..=4096.0).contains(f)).count();
    assert!(in_band >= 20, "need ≥ 20 frequencies in 10 Hz – 4 kHz, have {in_band}");
    let worst = worst_relative(&ZdhpPsd, &points);
    assert!(worst < 1e-10, "worst relative difference {worst:e}");
}

#[test]
fn t0900288_table_matches_lal_gwinc_reader() {
    let fx = fixture();
    let t = &fx["table_gwinc"];
    let df = t["delta_f"].as_f64().unwrap();
    let f_low = t["f_low"].as_f64().unwrap();
    let length = t["length"].as_u64().unwrap() as usize;
    let model = PsdSpec::AligoZeroDetHighPowerTable.load().unwrap();
    let mut checked = 0;
    for b in t["bins"].as_array().unwrap() {
        let (k, f, want) = (b[0].as_u64().unwrap() as usize, b[1].as_f64().unwrap(), b[2].as_f64().unwrap());
        if want == 0.0 {
            // LAL zeroes bins below f_low and the last (Nyquist) bin: outside any band we filter
            assert!(f < f_low || k == length - 1, "unexpected zero at {f} Hz");
            continue;
        }
        let got = model.psd(k as f64 * df).unwrap();
        assert!((got / want - 1.0).abs() < 1e-12, "{f} Hz: {got:e} vs {want:e}");
        checked += 1;
    }
    assert!(checked >= 20);
}

#[test]
fn mid_aligo_curves_match_lal() {
    let fx = fixture();
    for (key, spec) in [("mid_high", "aLIGOMidHighSensitivityP1200087"), ("mid_low", "aLIGOMidLowSensitivityP1200087")]
    {
        let model = PsdSpec::from_name(spec).unwrap().load().unwrap();
        let worst = worst_relative(model.as_ref(), &pairs(&fx[key]));
        assert!(worst < 1e-12, "{spec}: worst relative difference {worst:e}");
    }
}

#[test]
fn table_and_analytic_model_differ_as_documented() {
    // docs/equations.md §2.2: table/analytic = 2.858 at 10 Hz, 0.844 at 15 Hz, 1.044 at 100 Hz
    let table = PsdSpec::AligoZeroDetHighPowerTable.load().unwrap();
    for (f, ratio) in [(10.0, 2.858), (15.0, 0.844), (100.0, 1.044), (1000.0, 1.073)] {
        let r = table.psd(f).unwrap() / ZdhpPsd::sn(f);
        assert!((r - ratio).abs() < 2e-3, "{f} Hz: ratio {r}");
    }
}
