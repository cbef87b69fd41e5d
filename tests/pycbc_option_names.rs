//! PyCBC's and sbank's option names are accepted as aliases and mean the same as fitfactor's:
//! the same command with either spelling gives byte-identical output.

use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_fitfactor");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ff-optnames-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> Vec<u8> {
    let out = Command::new(BIN).args(args).output().unwrap();
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    out.stdout
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn psd_model_names() {
    let grid = ["--f-lower", "20", "--f-upper", "30", "--delta-f", "1"];
    let want = run(&[&["psd", "--psd", "aLIGOZeroDetHighPower"][..], &grid].concat());
    for alias in ["--psd-model", "--noise-model", "--model"] {
        assert_eq!(run(&[&["psd", alias, "aLIGOZeroDetHighPower"][..], &grid].concat()), want, "{alias}");
    }
}

#[test]
fn asd_file_is_psd_file_with_asd() {
    let dir = tmp("asd");
    let asd = dir.join("asd.txt");
    std::fs::write(&asd, "10 1e-22\n100 4e-24\n1000 1e-23\n").unwrap();
    let a = asd.to_str().unwrap();
    let grid = ["--f-lower", "20", "--f-upper", "900", "--delta-f", "10"];
    let want = run(&[&["psd", "--psd-file", a, "--asd"][..], &grid].concat());
    assert_eq!(run(&[&["psd", "--asd-file", a][..], &grid].concat()), want);
}

#[test]
fn bank_and_scan_options_by_pycbc_and_sbank_names() {
    let dir = tmp("bank");
    let (a, b) = (dir.join("a.ffb"), dir.join("b.ffb"));
    let common = ["--mass2-min", "10", "--mass2-max", "12", "--mass1-points", "2", "--mass2-points", "2"];
    run(&[
        &["--quiet", "bank", "grid", "--mass1-min", "10", "--mass1-max", "12", "--f-lower", "20", "--f-upper", "1024"]
            [..],
        &common,
        &["--out", a.to_str().unwrap()],
    ]
    .concat());
    run(&[
        &[
            "--quiet",
            "bank",
            "grid",
            "--min-mass1",
            "10",
            "--max-mass1",
            "12",
            "--low-frequency-cutoff",
            "20",
            "--high-frequency-cutoff",
            "1024",
        ][..],
        &common,
        &["--output-file", b.to_str().unwrap()],
    ]
    .concat());
    assert_eq!(read(&a), read(&b), "bank grid: PyCBC's option names");

    let inj = dir.join("inj.ffi");
    run(&[
        "--quiet",
        "inject",
        "grid",
        "--mass1",
        "11",
        "--mass2",
        "10.5",
        "--eccentricity",
        "0",
        "--approximant",
        "IMRPhenomD",
        "--output-file",
        inj.to_str().unwrap(),
    ]);
    let (r1, r2) = (dir.join("r1"), dir.join("r2"));
    let scan = |bank: &str, injections: &str, out: &Path, names: [&str; 4]| {
        run(&[
            "--quiet",
            "scan",
            names[0],
            bank,
            names[1],
            injections,
            "--out",
            out.to_str().unwrap(),
            names[2],
            "aLIGOZeroDetHighPower",
            names[3],
            "20",
            "--sample-rate",
            "4096",
        ])
    };
    scan(a.to_str().unwrap(), inj.to_str().unwrap(), &r1, ["--bank", "--injections", "--psd", "--f-lower"]);
    scan(
        a.to_str().unwrap(),
        inj.to_str().unwrap(),
        &r2,
        ["--bank-file", "--injection-file", "--psd-model", "--low-frequency-cutoff"],
    );
    assert_eq!(read(&r1.join("results.csv")), read(&r2.join("results.csv")), "scan: PyCBC's option names");
}
