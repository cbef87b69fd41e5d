//! Injection files with sky positions (ra, dec, polarization, tc), as PyCBC writes and applies
//! them:
//! - a file PyCBC wrote (`tests/fixtures/sky_injections.hdf`, from
//!   `make_sky_injection_fixtures.py`) is read, and `injection::apply::apply` puts into H1, L1
//!   and V1 data what PyCBC's `InjectionSet.apply` put there, to 1e-6 of the peak;
//! - a file fitfactor writes (`inject grid --tc --random-sky`) is the one PyCBC applied in
//!   `make_fitfactor_injection_apply_fixture.py`, and fitfactor's strain of it equals PyCBC's;
//! - a scan of sky-placed injections uses the detector's antenna pattern at tc, and for a
//!   quasi-circular (2,2) signal the FF does not depend on it.

use std::path::PathBuf;
use std::process::Command;

use fitfactor::campaign::scan::{run_scan, ScanControl, ScanEnd};
use fitfactor::campaign::{ScanSettings, Shard, Template};
use fitfactor::detector::{DetectorName, GpsTime};
use fitfactor::injection::{InjectionSet, SkyPlacement, SkySettings};

const BIN: &str = env!("CARGO_BIN_EXE_fitfactor");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ff-skyinj-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn sky_placed_quasicircular_injections_keep_their_fitting_factor() {
    let optimal = InjectionSet::grid(&[20.0, 14.0], &[10.0], &[0.0], 15.0, 14.0);
    let mut optimal = optimal;
    optimal.meta.approximant = "IMRPhenomD".into();
    let mut placed = optimal.clone();
    let sky = SkySettings {
        placement: SkyPlacement::Isotropic { seed: 11 },
        tc_gps_s: 1_126_259_462.4,
        distance_mpc: 410.0,
        detectors: vec![DetectorName::L1],
    };
    placed.place_on_sky(&sky).unwrap();
    for inj in &placed.injections {
        let a = inj.antenna(&placed.meta).unwrap();
        let want = DetectorName::L1
            .detector()
            .antenna_response_at(
                inj.ra.unwrap(),
                inj.dec.unwrap(),
                inj.polarization,
                GpsTime::from_seconds(1_126_259_462.4).unwrap(),
            )
            .unwrap();
        assert_eq!(a, want, "the first detector's pattern at tc");
        assert!(a.f_plus.abs() < 1.0 && a.f_cross != 0.0);
    }
    let templates = [Template::new(19.0, 10.5, 0.0, 0.0), Template::new(14.5, 9.5, 0.0, 0.0)];
    let settings = ScanSettings { sample_rate_hz: 4096.0, ..ScanSettings::default() };
    let ff = |set: &InjectionSet, name: &str| -> Vec<f64> {
        let end = run_scan(&templates, set, &settings, Shard::WHOLE, &tmp(name), &ScanControl::default()).unwrap();
        let ScanEnd::Finished { results, .. } = end else { panic!("unfinished") };
        results.results.iter().map(|r| r.recovery().unwrap().fitting_factor).collect()
    };
    let (a, b) = (ff(&optimal, "optimal"), ff(&placed, "placed"));
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() < 1e-9, "FF {x} optimal vs {y} on the sky: a (2,2) signal's FF has no sky dependence");
    }
    // a native file keeps the sky position, and an earlier run's identity is not that of the placed set
    let p = tmp("native").join("placed.ffi");
    placed.write(&p).unwrap();
    assert_eq!(InjectionSet::read(&p).unwrap(), placed);
    let c = tmp("csv").join("placed.csv");
    placed.write_csv(&c).unwrap();
    let mut back = InjectionSet::read(&c).unwrap();
    back.meta.builder = placed.meta.builder.clone(); // a CSV records no builder
    assert_eq!(back, placed, "CSV keeps ra, dec, tc, distance, f_ref and the detectors");
    assert_ne!(placed.content_hash(), optimal.content_hash());
}

#[test]
fn incomplete_sky_positions_are_refused() {
    let mut set = InjectionSet::grid(&[20.0], &[10.0], &[0.0], 15.0, 14.0);
    set.injections[0].ra = Some(1.0);
    set.injections[0].dec = Some(0.3);
    let e = set.validate().unwrap_err().to_string();
    assert!(e.contains("tc"), "{e}");
    set.injections[0].tc = Some(1e9);
    set.validate().unwrap();
    set.injections[0].dec = Some(2.0);
    assert!(set.validate().unwrap_err().to_string().contains("dec"));
    set.injections[0].dec = Some(0.3);
    set.injections[0].theta_det = Some(0.1);
    set.injections[0].phi_det = Some(0.1);
    assert!(set.validate().unwrap_err().to_string().contains("given twice"));

    let dir = tmp("cli");
    let out = Command::new(BIN)
        .args(["--quiet", "inject", "grid", "--mass1", "20", "--mass2", "10", "--tc", "1e9", "--out"])
        .arg(dir.join("x.ffi"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--random-sky"));
}

#[cfg(feature = "hdf5")]
mod hdf5 {
    use super::*;
    use std::path::Path;

    use serde_json::Value;

    const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures");

    fn peak(x: &[f64]) -> f64 {
        x.iter().fold(0.0f64, |m, v| m.max(v.abs()))
    }

    /// max |a − b| over the peak of b.
    fn worst(a: &[f64], b: &[f64]) -> f64 {
        assert_eq!(a.len(), b.len());
        a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / peak(b)
    }

    use fitfactor::detector::TargetGrid;
    use fitfactor::injection::apply::{apply, target_grid};

    fn json(name: &str) -> Value {
        serde_json::from_str(&std::fs::read_to_string(Path::new(DIR).join(name)).unwrap()).unwrap()
    }

    #[test]
    fn a_pycbc_written_file_is_applied_as_pycbc_applies_it() {
        let doc = json("sky_injection.json");
        let bytes = std::fs::read(Path::new(DIR).join(doc["binary"].as_str().unwrap())).unwrap();
        let blob: Vec<f64> = bytes.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect();
        let set = InjectionSet::read(&Path::new(DIR).join("sky_injections.hdf")).unwrap();
        assert_eq!(set.meta.approximant, "TaylorT4");
        assert!(set.has_sky_positions());
        for s in doc["strains"].as_array().unwrap() {
            let d: DetectorName = s["detector"].as_str().unwrap().parse().unwrap();
            let e = &s["epoch_gps"];
            let grid = TargetGrid {
                start: GpsTime::new(e[0].as_i64().unwrap() as i32, e[1].as_i64().unwrap()).unwrap(),
                delta_t_s: s["delta_t"].as_f64().unwrap(),
                length: s["length"].as_u64().unwrap() as usize,
            };
            let mut want = vec![0.0; grid.length];
            for run in s["runs"].as_array().unwrap() {
                let k = run["start_index"].as_u64().unwrap() as usize;
                let (o, n) = (run["data"][0].as_u64().unwrap() as usize, run["data"][1].as_u64().unwrap() as usize);
                want[k..k + n].copy_from_slice(&blob[o..o + n]);
            }
            let ours = apply(&set, d, &grid).unwrap();
            let w = worst(&ours, &want);
            eprintln!("{d} from {:?}: max |Δh| / peak = {w:.2e}", e);
            assert!(w <= 1e-6, "{d}: {w:e}");
        }
    }

    #[test]
    fn a_fitfactor_written_file_is_the_one_pycbc_applied() {
        let doc = json("fitfactor_injections_sky.json");
        let dir = tmp("written");
        let path = dir.join("sky.hdf");
        let args: Vec<&str> = doc["inject_args"].as_array().unwrap().iter().map(|a| a.as_str().unwrap()).collect();
        let out =
            Command::new(BIN).args(["--quiet", "inject", "grid"]).args(&args).arg("--out").arg(&path).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let ours = InjectionSet::read(&path).unwrap();
        let committed = InjectionSet::read(&Path::new(DIR).join("fitfactor_injections_sky.hdf")).unwrap();
        assert_eq!(ours, committed, "fitfactor writes the file PyCBC applied");
        assert_eq!(ours.meta.detectors, vec![DetectorName::H1, DetectorName::L1]);

        let f = |k: &str| doc[k].as_f64().unwrap();
        let grid = target_grid(f("gps_start_time"), f("duration"), f("sample_rate")).unwrap();
        for s in doc["strains"].as_array().unwrap() {
            let d: DetectorName = s["detector"].as_str().unwrap().parse().unwrap();
            let mut want = vec![0.0; doc["length"].as_u64().unwrap() as usize];
            let k = s["start_index"].as_u64().unwrap() as usize;
            let data: Vec<f64> = s["data"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
            want[k..k + data.len()].copy_from_slice(&data);
            let got = apply(&ours, d, &grid).unwrap();
            let w = worst(&got, &want);
            eprintln!("{d}: fitfactor's strain of its own file against PyCBC's: max |Δh| / peak = {w:.2e}");
            assert!(w <= 1e-6, "{d}: {w:e}");
        }

        // the command line: `fitfactor strain` writes the same numbers as columns
        let out = Command::new(BIN)
            .args(["--quiet", "strain", "--injections"])
            .arg(&path)
            .args(["--detector", "L1", "--gps-start-time", "1187008872", "--duration", "16", "--sample-rate", "2048"])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let text = String::from_utf8(out.stdout).unwrap();
        let rows: Vec<Vec<f64>> = text
            .lines()
            .filter(|l| !l.starts_with('#'))
            .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
            .collect();
        assert_eq!(rows.len(), 16 * 2048);
        let l1 = apply(&ours, DetectorName::L1, &grid).unwrap();
        assert!(rows.iter().zip(&l1).all(|(r, h)| r[1] == *h), "the columns are the library's strain");
    }
}
