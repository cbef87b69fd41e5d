//! Our TaylorT4 against LALSimulation's: the orbit v(t)
//! and φ(t) from `XLALSimInspiralTaylorT4PNEvolveOrbit`, and the strain from
//! `XLALSimInspiralChooseTDWaveform`, written by `tests/fixtures/make_fixtures.py`.

mod common;

use fitfactor::filter::{MatchedFilter, NoiseWeighting, PeakRefinement};
use fitfactor::psd::ZdhpPsd;
use fitfactor::series::{taper_end, taper_start, Taper, TimeSeries};
use fitfactor::waveform::taylort4::{taylort4_orbit, taylort4_polarizations, TaylorT4Params};
use serde_json::Value;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/quasicircular");

fn cases() -> Vec<Value> {
    let m: Value = serde_json::from_str(&std::fs::read_to_string(format!("{DIR}/manifest.json")).unwrap()).unwrap();
    m["cases"].as_array().unwrap().iter().filter(|c| c["approximant"] == "TaylorT4").cloned().collect()
}

fn read_f64(name: &str) -> Vec<f64> {
    let b = std::fs::read(format!("{DIR}/{name}")).unwrap();
    b.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect()
}

fn read_f32(name: &str) -> Vec<f64> {
    let b = std::fs::read(format!("{DIR}/{name}")).unwrap();
    b.chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().unwrap()) as f64).collect()
}

fn params(c: &Value) -> TaylorT4Params {
    let f = |k: &str| c[k].as_f64().unwrap();
    let mut p = TaylorT4Params::new(f("mass1"), f("mass2"), f("f_lower"), f("delta_t"));
    p.distance_mpc = f("distance_mpc");
    p.inclination_rad = f("inclination");
    p.coa_phase_rad = f("coa_phase");
    p.f_ref_hz = f("f_ref");
    p.amplitude_order = c["amplitude_order"].as_i64().unwrap() as i32;
    p
}

/// Normalised match of two equal-length real series, maximised over time and phase (Exact).
fn match_time_series(a: &[f64], b: &[f64], dt: f64, f_lower: f64) -> f64 {
    let prep = |x: &[f64]| {
        let mut d = x.to_vec();
        let n = d.len();
        taper_start(&mut d, (n / 20).min(4096), Taper::Planck);
        taper_end(&mut d, 64, Taper::Planck);
        TimeSeries::new(d, dt, 0.0).unwrap()
    };
    let n_fft = (2 * a.len()).next_power_of_two();
    let fa = prep(a).to_frequency_series(n_fft).unwrap();
    let fb = prep(b).to_frequency_series(n_fft).unwrap();
    let w = NoiseWeighting::new(&ZdhpPsd, fa.delta_f_hz, fa.data.len(), f_lower, None).unwrap();
    let mf = MatchedFilter::new(w);
    mf.with_signal(&fb.data).unwrap().overlap(&fa.data, PeakRefinement::Exact).unwrap().overlap
}

#[test]
fn orbit_matches_lal() {
    for c in cases() {
        let name = c["name"].as_str().unwrap();
        let mut p = params(&c);
        p.coa_phase_rad = c["orbit_phi_ref"].as_f64().unwrap();
        let orbit = taylort4_orbit(&p).unwrap();
        let n_lal = c["orbit_length"].as_u64().unwrap() as usize;
        assert_eq!(orbit.len(), n_lal, "{name}: sample count");
        assert!((orbit.epoch_s - c["orbit_epoch"].as_f64().unwrap()).abs() < 1e-8, "{name}: epoch");
        let idx = read_f64(c["files"]["orbit_index"].as_str().unwrap());
        let v = read_f64(c["files"]["orbit_v"].as_str().unwrap());
        let phi = read_f64(c["files"]["orbit_phi"].as_str().unwrap());
        // "before the last orbit": stop comparing once fewer than 2π of orbital phase remain
        let phi_end = orbit.phi_orb_rad[n_lal - 1];
        let (mut worst_v, mut worst_phi) = (0.0f64, 0.0f64);
        for ((&k, &v_lal), &phi_lal) in idx.iter().zip(&v).zip(&phi) {
            let k = k as usize;
            if phi_end - orbit.phi_orb_rad[k] < 2.0 * std::f64::consts::PI {
                continue;
            }
            worst_v = worst_v.max((orbit.v[k] / v_lal - 1.0).abs());
            worst_phi = worst_phi.max((orbit.phi_orb_rad[k] - phi_lal).abs());
        }
        // x = v²: a relative error ε in v is 2ε in x
        assert!(2.0 * worst_v < 1e-6, "{name}: worst relative x difference {:e}", 2.0 * worst_v);
        assert!(worst_phi < 1e-6, "{name}: worst phase difference {worst_phi:e} rad");
        eprintln!("{name}: x rel diff {:.1e}, phi diff {:.1e} rad", 2.0 * worst_v, worst_phi);
    }
}

#[test]
fn strain_matches_lal() {
    for c in cases() {
        let name = c["name"].as_str().unwrap();
        let (hp, hc) = taylort4_polarizations(&params(&c)).unwrap();
        assert_eq!(hp.data.len(), c["length"].as_u64().unwrap() as usize, "{name}");
        let off = c["strain_offset"].as_u64().unwrap() as usize;
        let len = c["strain_length"].as_u64().unwrap() as usize;
        let lal_hp = read_f32(c["files"]["hp"].as_str().unwrap());
        let lal_hc = read_f32(c["files"]["hc"].as_str().unwrap());
        let dt = c["delta_t"].as_f64().unwrap();
        let f_lower = c["f_lower"].as_f64().unwrap();
        let m_plus = match_time_series(&hp.data[off..off + len], &lal_hp, dt, f_lower);
        let m_cross = match_time_series(&hc.data[off..off + len], &lal_hc, dt, f_lower);
        eprintln!("{name}: 1 - match: h+ {:.1e}, hx {:.1e}", 1.0 - m_plus, 1.0 - m_cross);
        assert!(m_plus >= 0.9999 && m_cross >= 0.9999, "{name}: {m_plus} {m_cross}");
        // sample-level agreement (float32 fixture: ~1e-7 relative to the peak)
        let peak = lal_hp.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let worst = hp.data[off..off + len].iter().zip(&lal_hp).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-5 * peak, "{name}: worst h+ sample difference {:.2e} of the peak", worst / peak);
    }
}
