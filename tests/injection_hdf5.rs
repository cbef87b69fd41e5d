//! PyCBC-style HDF5 injection files (feature `hdf5`): a file written by PyCBC itself
//! (`pycbc.inject.InjectionSet.write`, from `tests/fixtures/make_pycbc_fixtures.py`) is read, and
//! `fitfactor inject … --out X.hdf` / `fitfactor scan --injections X.hdf` pick the format by
//! extension and give the same results as the CSV route.
#![cfg(feature = "hdf5")]

use std::path::{Path, PathBuf};
use std::process::Command;

use fitfactor::injection::{InjectionBuilder, InjectionSet};

const BIN: &str = env!("CARGO_BIN_EXE_fitfactor");

/// The tests of this file run one at a time: HDF5 opens files without close-on-exec, so a child
/// `fitfactor` spawned by one test while another test has a file open inherits that descriptor and
/// its lock, and the other test's next open of the file fails with EAGAIN (seen once in CI).
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ff-injhdf5-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn a_file_written_by_pycbc_is_read() {
    let _one_at_a_time = serial();
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/pycbc_injections.hdf");
    let set = InjectionSet::read(&p).unwrap();
    assert_eq!(set.len(), 6);
    assert_eq!((set.meta.approximant.as_str(), set.meta.f_lower_hz, set.meta.f_ecc_hz), ("ax", 15.0, 14.0));
    assert!(matches!(set.meta.builder, InjectionBuilder::Imported { .. }));
    let i = &set.injections[3];
    assert_eq!((i.mass1, i.mass2, i.eccentricity, i.mean_per_ano), (20.0, 10.0, 0.15, 3.0));
    assert_eq!((i.coa_phase, i.inclination, i.polarization), (1.0, 0.7, 1.1));
    assert!(set.injections.iter().all(|i| i.theta_det.is_none() && i.phi_det.is_none()));
    // and written back by fitfactor, read back identically
    let q = tmp("pycbc").join("again.hdf5");
    set.write_hdf5(&q).unwrap();
    assert_eq!(InjectionSet::read(&q).unwrap(), set);
}

#[test]
fn inject_and_scan_take_hdf5_by_extension() {
    let _one_at_a_time = serial();
    let dir = tmp("cli");
    let mut bank = String::from("mass1,mass2,spin1z,spin2z\n");
    for (m1, m2) in [(12.0, 11.0), (13.0, 12.0), (14.0, 12.0), (15.0, 13.0)] {
        bank.push_str(&format!("{m1},{m2},0,0\n"));
    }
    std::fs::write(dir.join("bank.csv"), bank).unwrap();
    for out in ["inj.csv", "inj.hdf"] {
        let st = Command::new(BIN)
            .args(["--quiet", "inject", "grid", "--mass1", "12.5,14.5", "--mass2", "11.5,12.5"])
            .args(["--approximant", "IMRPhenomD", "--f-lower", "20", "--out"])
            .arg(dir.join(out))
            .status()
            .unwrap();
        assert!(st.success(), "inject --out {out}");
    }
    let (csv, hdf) =
        (InjectionSet::read(&dir.join("inj.csv")).unwrap(), InjectionSet::read(&dir.join("inj.hdf")).unwrap());
    assert_eq!(csv.injections, hdf.injections);
    assert!(matches!(hdf.meta.builder, InjectionBuilder::Grid { .. }), "the builder survives in HDF5");
    for inj in ["inj.csv", "inj.hdf"] {
        let st = Command::new(BIN)
            .args(["--quiet", "scan", "--bank"])
            .arg(dir.join("bank.csv"))
            .arg("--injections")
            .arg(dir.join(inj))
            .args(["--f-lower", "20", "--sample-rate", "2048", "--out"])
            .arg(dir.join(format!("run-{inj}")))
            .status()
            .unwrap();
        assert!(st.success(), "scan --injections {inj}");
    }
    assert_eq!(
        std::fs::read(dir.join("run-inj.csv/results.csv")).unwrap(),
        std::fs::read(dir.join("run-inj.hdf/results.csv")).unwrap()
    );
}
