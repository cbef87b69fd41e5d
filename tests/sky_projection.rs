//! The sky projection (src/detector/) against LAL and PyCBC 2.11: GMST, F₊/F×, the delay from
//! the geocentre and the cached detectors against lalsuite; the strain `InjectionSet.apply` puts
//! into H1, L1 and V1 data for three TaylorT4 injections against fitfactor's projection of the same
//! h₊, h×, and of fitfactor's own TaylorT4 polarisations. Reference values from
//! `tests/fixtures/make_sky_injection_fixtures.py`.

use fitfactor::detector::{
    greenwich_mean_sidereal_time_rad, time_delay_from_earth_center_s, DetectorName, GpsTime, Polarizations,
    SkyInjection, SkyPosition, TargetGrid,
};
use fitfactor::waveform::taylort4::{taylort4_polarizations, TaylorT4Params};
use serde_json::Value;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures");

struct Fixture {
    doc: Value,
    blob: Vec<f64>,
}

impl Fixture {
    fn load() -> Self {
        let doc: Value =
            serde_json::from_str(&std::fs::read_to_string(format!("{DIR}/sky_injection.json")).unwrap()).unwrap();
        let bytes = std::fs::read(format!("{DIR}/{}", doc["binary"].as_str().unwrap())).unwrap();
        let blob = bytes.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect();
        Self { doc, blob }
    }

    fn array(&self, r: &Value) -> &[f64] {
        let (o, n) = (r[0].as_u64().unwrap() as usize, r[1].as_u64().unwrap() as usize);
        &self.blob[o..o + n]
    }
}

fn gps(v: &Value) -> GpsTime {
    GpsTime::new(v[0].as_i64().unwrap() as i32, v[1].as_i64().unwrap()).unwrap()
}

fn f(v: &Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or_else(|| panic!("{k}"))
}

fn injection(inj: &Value) -> SkyInjection {
    SkyInjection {
        sky: SkyPosition { ra_rad: f(inj, "ra"), dec_rad: f(inj, "dec"), polarization_rad: f(inj, "polarization") },
        tc_gps_s: f(inj, "tc"),
    }
}

fn peak(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// (max |a − b| / peak|b|, max |a − b|/|b| over samples with |b| > 10⁻³ peak).
fn errors(a: &[f64], b: &[f64]) -> (f64, f64) {
    assert_eq!(a.len(), b.len());
    let p = peak(b);
    let mut worst_abs = 0.0f64;
    let mut worst_rel = 0.0f64;
    for (x, y) in a.iter().zip(b) {
        worst_abs = worst_abs.max((x - y).abs());
        if y.abs() > 1e-3 * p {
            worst_rel = worst_rel.max(((x - y) / y).abs());
        }
    }
    (worst_abs / p, worst_rel)
}

#[test]
fn gmst_matches_lal() {
    let fx = Fixture::load();
    let mut worst = 0.0f64;
    for g in fx.doc["gmst"].as_array().unwrap() {
        let t = gps(&g["gps"]);
        let got = greenwich_mean_sidereal_time_rad(t).unwrap();
        let want = f(g, "gmst_rad");
        worst = worst.max((got - want).abs());
        assert!((got - want).abs() <= 1e-15 * want.abs().max(1.0), "GPS {t:?}: {got} vs LAL {want}");
    }
    eprintln!("GMST: worst |fitfactor − LAL| = {worst:.1e} rad");
    assert!(greenwich_mean_sidereal_time_rad(GpsTime::new(-50000, 0).unwrap()).is_err());
}

#[test]
fn detectors_match_lal_cache() {
    let fx = Fixture::load();
    for d in DetectorName::ALL {
        let r = &fx.doc["detectors"][d.prefix()];
        let det = d.detector();
        for i in 0..3 {
            assert_eq!(det.location_m[i], r["location_m"][i].as_f64().unwrap(), "{d} location");
            for j in 0..3 {
                assert_eq!(det.response[i][j] as f64, r["response"][i][j].as_f64().unwrap(), "{d} response {i}{j}");
            }
        }
        assert_eq!(det.vertex_longitude_rad, f(r, "vertex_longitude_rad"));
        assert_eq!(det.vertex_latitude_rad, f(r, "vertex_latitude_rad"));
        assert_eq!(det.vertex_elevation_m as f64, f(r, "vertex_elevation_m"));
        assert_eq!(det.x_arm_altitude_rad as f64, f(r, "x_arm_altitude_rad"));
        assert_eq!(det.x_arm_azimuth_rad as f64, f(r, "x_arm_azimuth_rad"));
        assert_eq!(det.y_arm_altitude_rad as f64, f(r, "y_arm_altitude_rad"));
        assert_eq!(det.y_arm_azimuth_rad as f64, f(r, "y_arm_azimuth_rad"));
        assert_eq!(det.x_arm_midpoint_m as f64, f(r, "x_arm_midpoint_m"));
        assert_eq!(det.y_arm_midpoint_m as f64, f(r, "y_arm_midpoint_m"));
    }
}

#[test]
fn antenna_response_and_delay_match_lal() {
    let fx = Fixture::load();
    let (mut w_f, mut w_parts, mut w_delay) = (0.0f64, 0.0f64, 0.0f64);
    for r in fx.doc["responses"].as_array().unwrap() {
        let d: DetectorName = r["detector"].as_str().unwrap().parse().unwrap();
        let det = d.detector();
        let (ra, dec, psi) = (f(r, "ra"), f(r, "dec"), f(r, "psi"));
        let t = gps(&r["gps"]);
        let g = greenwich_mean_sidereal_time_rad(t).unwrap();
        assert!((g - f(r, "gmst_rad")).abs() <= 1e-15 * g.abs());
        let a = det.antenna_response(ra, dec, psi, f(r, "gmst_rad"));
        w_f = w_f.max((a.f_plus - f(r, "f_plus")).abs()).max((a.f_cross - f(r, "f_cross")).abs());
        let b = det.antenna_response_at(ra, dec, psi, t).unwrap();
        assert!((b.f_plus - a.f_plus).abs() < 1e-12);
        let p = det.response_parts(ra, dec, psi, f(r, "gmst_rad"));
        // LAL: armlen, xcos, ycos, fxplus, fyplus, fxcross, fycross
        let ours = [
            p.arm_length_m,
            p.x_arm_cos,
            p.y_arm_cos,
            p.x_arm.f_plus,
            p.y_arm.f_plus,
            p.x_arm.f_cross,
            p.y_arm.f_cross,
        ];
        for (k, o) in ours.iter().enumerate() {
            let l = r["parts"][k].as_f64().unwrap();
            w_parts = w_parts.max((o - l).abs() / l.abs().max(1.0));
        }
        let tau = det.time_delay_from_earth_center_s(ra, dec, t).unwrap();
        assert_eq!(tau, time_delay_from_earth_center_s(&det.location_m, ra, dec, t).unwrap());
        w_delay = w_delay.max((tau - f(r, "time_delay_s")).abs());
    }
    eprintln!("F+/Fx: worst {w_f:.1e}; response parts: worst {w_parts:.1e}; delay: worst {w_delay:.1e} s");
    assert!(w_f < 1e-12, "F+/Fx differ by {w_f:e}");
    assert!(w_parts < 1e-12, "response parts differ by {w_parts:e}");
    assert!(w_delay < 1e-15, "delays differ by {w_delay:e} s");
}

/// PyCBC's applied strain, zeros outside the stored runs.
fn pycbc_strain(fx: &Fixture, s: &Value) -> Vec<f64> {
    let mut x = vec![0.0; s["length"].as_u64().unwrap() as usize];
    for run in s["runs"].as_array().unwrap() {
        let k = run["start_index"].as_u64().unwrap() as usize;
        let d = fx.array(&run["data"]);
        x[k..k + d.len()].copy_from_slice(d);
    }
    x
}

/// Apply every injection (h₊, h× from `polarizations`) to a zero series of each fixture strain's
/// grid; return (detector, epoch offset label, our strain, PyCBC's).
fn apply_all(fx: &Fixture, polarizations: &[(Vec<f64>, Vec<f64>, f64)]) -> Vec<(String, Vec<f64>, Vec<f64>)> {
    let injections = fx.doc["injections"].as_array().unwrap();
    let mut out = Vec::new();
    for s in fx.doc["strains"].as_array().unwrap() {
        let d: DetectorName = s["detector"].as_str().unwrap().parse().unwrap();
        let grid = TargetGrid {
            start: gps(&s["epoch_gps"]),
            delta_t_s: f(s, "delta_t"),
            length: s["length"].as_u64().unwrap() as usize,
        };
        let mut ours = vec![0.0; grid.length];
        for (inj, (hp, hc, epoch_s)) in injections.iter().zip(polarizations) {
            let pol = Polarizations { h_plus: hp, h_cross: hc, delta_t_s: f(inj, "delta_t"), epoch_s: *epoch_s };
            injection(inj).add_to(d, &pol, &mut ours, grid.start, grid.delta_t_s).unwrap();
        }
        let label = format!("{d} (epoch {} s {} ns)", s["epoch_gps"][0], s["epoch_gps"][1]);
        out.push((label, ours, pycbc_strain(fx, s)));
    }
    out
}

/// The brief's contract is 1e-6 of the peak; measured: ~2e-14 of the peak, ~1e-11 pointwise where
/// |h| > 1e-3 peak, on every grid, the one 0.3 samples off the integer second (Fourier-domain
/// shift of the add) included. The projection reproduces LAL's roundings (nanosecond GPS
/// arithmetic, PyCBC's float64 epochs, the cached interpolation kernel), so only the Si and FFT
/// round-off remain.
#[test]
fn projection_of_pycbc_polarizations_matches_injection_set_apply() {
    let fx = Fixture::load();
    let pols: Vec<_> = fx.doc["injections"]
        .as_array()
        .unwrap()
        .iter()
        .map(|inj| (fx.array(&inj["hp"]).to_vec(), fx.array(&inj["hc"]).to_vec(), f(inj, "hp_epoch_s")))
        .collect();
    for (label, ours, theirs) in apply_all(&fx, &pols) {
        let (abs, rel) = errors(&ours, &theirs);
        eprintln!("{label}: max |Δh|/peak = {abs:.2e}, max pointwise relative (|h| > 1e-3 peak) = {rel:.2e}");
        assert!(abs <= 1e-6, "{label}: max |Δh| / peak = {abs:e}");
    }
}

#[test]
fn projection_on_the_waveform_grid_matches_pycbc() {
    let fx = Fixture::load();
    for inj in fx.doc["injections"].as_array().unwrap() {
        let (hp, hc) = (fx.array(&inj["hp"]), fx.array(&inj["hc"]));
        let pol =
            Polarizations { h_plus: hp, h_cross: hc, delta_t_s: f(inj, "delta_t"), epoch_s: f(inj, "hp_epoch_s") };
        for d in DetectorName::ALL {
            let want = &inj["signals"][d.prefix()];
            let s = injection(inj).project(d, &pol).unwrap();
            assert_eq!(s.start, gps(&want["epoch_gps"]), "{d}: start");
            let (abs, rel) = errors(&s.data, fx.array(&want["data"]));
            eprintln!("own grid, {d}, tc {}: max |Δh|/peak = {abs:.2e}, pointwise {rel:.2e}", f(inj, "tc"));
            assert!(abs <= 1e-6, "{d}: {abs:e}");
        }
    }
}

/// With fitfactor's TaylorT4 generating h₊, h× from the injection parameters (amplitude order −1
/// and phase order 7, PyCBC's defaults for TaylorT4; f_ref = 0). The same 1e-6 of the peak holds;
/// measured ~1.5e-12 of the peak (~1e-9 pointwise where |h| > 1e-3 peak): the difference is that
/// of the polarisations themselves (fitfactor's TaylorT4 against LAL's, ≤ 1.5e-12 of the peak here),
/// which the linear projection carries through unchanged.
#[test]
fn projection_of_fitfactor_taylort4_matches_injection_set_apply() {
    let fx = Fixture::load();
    let mut pols = Vec::new();
    for inj in fx.doc["injections"].as_array().unwrap() {
        assert_eq!(inj["approximant"], "TaylorT4");
        let mut p = TaylorT4Params::new(f(inj, "mass1"), f(inj, "mass2"), f(inj, "f_lower"), f(inj, "delta_t"));
        p.distance_mpc = f(inj, "distance");
        p.inclination_rad = f(inj, "inclination");
        p.coa_phase_rad = f(inj, "coa_phase");
        p.amplitude_order = -1;
        let (hp, hc) = taylort4_polarizations(&p).unwrap();
        let (lal_hp, lal_hc) = (fx.array(&inj["hp"]), fx.array(&inj["hc"]));
        assert_eq!(hp.data.len(), lal_hp.len(), "sample count");
        assert_eq!(GpsTime::from_seconds(hp.epoch_s).unwrap().to_seconds(), f(inj, "hp_epoch_s"), "epoch");
        let (ap, _) = errors(&hp.data, lal_hp);
        let (ac, _) = errors(&hc.data, lal_hc);
        eprintln!("TaylorT4 tc {}: h+ max |Δ|/peak {ap:.2e}, hx {ac:.2e}", f(inj, "tc"));
        pols.push((hp.data, hc.data, hp.epoch_s));
    }
    for (label, ours, theirs) in apply_all(&fx, &pols) {
        let (abs, rel) = errors(&ours, &theirs);
        eprintln!("TaylorT4, {label}: max |Δh|/peak = {abs:.2e}, pointwise (|h| > 1e-3 peak) = {rel:.2e}");
        assert!(abs <= 1e-6, "{label}: max |Δh| / peak = {abs:e}");
    }
}
