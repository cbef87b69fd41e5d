//! Kill tests through the real binary: SIGKILL a scan at several
//! points, resume, and compare with an uninterrupted run — identical bytes in the results table.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

mod common;
const BIN: &str = env!("CARGO_BIN_EXE_fitfactor");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ff-scancli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn setup(dir: &Path) {
    let mut bank = String::from("mass1,mass2,spin1z,spin2z\n");
    for m1 in [12.0, 13.0, 14.0, 15.0, 16.0, 17.0] {
        for m2 in [11.0, 12.0, 13.0] {
            if m1 >= m2 {
                bank.push_str(&format!("{m1},{m2},0,0\n"));
            }
        }
    }
    std::fs::write(dir.join("bank.csv"), bank).unwrap();
    let st = Command::new(BIN)
        .args(["--quiet", "inject", "grid", "--mass1", "12.5,13.5,14.5,15.5,16.5", "--mass2", "11.5,12.5"])
        .args(["--approximant", "IMRPhenomD", "--f-lower", "20", "--out"])
        .arg(dir.join("inj.csv"))
        .status()
        .unwrap();
    assert!(st.success());
}

fn scan(dir: &Path, out: &str, resume: bool) -> Command {
    let mut c = Command::new(BIN);
    c.args(["--quiet", "scan", "--bank"]).arg(dir.join("bank.csv")).arg("--injections").arg(dir.join("inj.csv"));
    c.args(["--f-lower", "20", "--sample-rate", "2048", "--out"]).arg(dir.join(out));
    if resume {
        c.arg("--resume");
    }
    c
}

fn checkpoint_len(p: &Path) -> u64 {
    std::fs::metadata(p).map(|m| m.len()).unwrap_or(0)
}

#[test]
fn sigkill_at_several_points_then_resume_gives_identical_bytes() {
    let dir = tmp("kill");
    setup(&dir);
    assert!(scan(&dir, "whole", false).status().unwrap().success());
    let want = std::fs::read(dir.join("whole/results.csv")).unwrap();

    let ckpt = dir.join("killed/checkpoint.ckpt");
    let mut kills = 0;
    for round in 0..6 {
        let before = checkpoint_len(&ckpt);
        let mut child = scan(&dir, "killed", round > 0).spawn().unwrap();
        // wait until at least one more record lands (or the run ends), then SIGKILL
        let t0 = Instant::now();
        loop {
            if child.try_wait().unwrap().is_some() {
                break;
            }
            if checkpoint_len(&ckpt) > before && t0.elapsed() > Duration::from_millis(50 * round as u64) {
                child.kill().unwrap(); // SIGKILL
                let _ = child.wait();
                kills += 1;
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        if dir.join("killed/results.csv").exists() {
            break;
        }
    }
    if !dir.join("killed/results.csv").exists() {
        assert!(scan(&dir, "killed", true).status().unwrap().success());
    }
    assert!(kills >= 1, "the scan was never killed mid-run");
    assert_eq!(std::fs::read(dir.join("killed/results.csv")).unwrap(), want);
}

#[test]
fn max_time_exits_with_the_checkpoint_code_and_resumes() {
    let dir = tmp("maxtime");
    setup(&dir);
    let st = scan(&dir, "run", false).args(["--max-injections", "3", "--checkpoint-exit-code", "85"]).status().unwrap();
    assert_eq!(st.code(), Some(85));
    assert!(scan(&dir, "run", true).status().unwrap().success());
    assert!(scan(&dir, "whole", false).status().unwrap().success());
    assert_eq!(
        std::fs::read(dir.join("run/results.csv")).unwrap(),
        std::fs::read(dir.join("whole/results.csv")).unwrap()
    );
}

#[test]
fn a_corrupted_checkpoint_tail_is_detected_and_only_that_record_redone() {
    let dir = tmp("corrupt");
    setup(&dir);
    assert!(scan(&dir, "whole", false).status().unwrap().success());
    let want = std::fs::read(dir.join("whole/results.csv")).unwrap();
    let st = scan(&dir, "run", false).args(["--max-injections", "4"]).status().unwrap();
    assert!(st.success());
    // flip a byte inside the last record's payload (its CRC no longer matches)
    let ckpt = dir.join("run/checkpoint.ckpt");
    let mut bytes = std::fs::read(&ckpt).unwrap();
    let n = bytes.len();
    bytes[n - 3] ^= 0x5a;
    std::fs::write(&ckpt, &bytes).unwrap();
    // the damaged record is dropped, the three before it kept: one more injection makes four done
    let quiet_json = |c: &mut Command| {
        let out = c.arg("--json").output().unwrap();
        assert!(out.status.success());
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    let partial = quiet_json(scan(&dir, "run", true).args(["--max-injections", "1"]));
    assert_eq!((partial["done"].as_u64(), partial["remaining"].as_u64()), (Some(4), Some(6)), "{partial}");
    let done = quiet_json(&mut scan(&dir, "run", true));
    assert_eq!(done["finished"], true);
    assert_eq!(std::fs::read(dir.join("run/results.csv")).unwrap(), want);
}

/// A scheduler's SIGTERM: the scan stops within seconds, with every finished injection
/// checkpointed, and `--resume` completes it to the same bytes.
#[test]
fn sigterm_stops_within_seconds_and_resumes_to_identical_bytes() {
    let dir = tmp("sigterm");
    setup(&dir);
    assert!(scan(&dir, "whole", false).status().unwrap().success());
    let want = std::fs::read(dir.join("whole/results.csv")).unwrap();
    let ckpt = dir.join("run/checkpoint.ckpt");
    let mut child = scan(&dir, "run", false).spawn().unwrap();
    let t0 = Instant::now();
    while checkpoint_len(&ckpt) == 0 && child.try_wait().unwrap().is_none() && t0.elapsed() < Duration::from_secs(30) {
        std::thread::sleep(Duration::from_millis(5));
    }
    let status = common::sigterm_and_wait(&mut child, Duration::from_secs(10));
    assert!(status.code().is_some(), "exited, not killed by the signal: {status:?}");
    if !dir.join("run/results.csv").exists() {
        assert!(scan(&dir, "run", true).status().unwrap().success());
    }
    assert_eq!(std::fs::read(dir.join("run/results.csv")).unwrap(), want);
}

/// `fitfactor match` on a scan's injection and its best template, on the grid the scan recorded
/// (`delta_f`), reproduces the scan's fitting factor: one way to set up a match (e0 given at
/// 19 Hz, f_lower 20 Hz, 1024 Hz: the template's length is taken as the scan takes it).
#[test]
fn match_reproduces_the_scan_fitting_factor() {
    let dir = tmp("match");
    let mut bank = String::from("mass1,mass2,spin1z,spin2z\n");
    for (m1, m2, s1) in [(12.0, 10.0, 0.0), (13.0, 10.5, 0.2), (14.0, 11.0, -0.1), (12.5, 12.0, 0.0)] {
        bank.push_str(&format!("{m1},{m2},{s1},0\n"));
    }
    std::fs::write(dir.join("bank.csv"), bank).unwrap();
    let st = Command::new(BIN)
        .args(["--quiet", "inject", "grid", "--mass1", "12.7,13.3", "--mass2", "10.8", "--eccentricity", "0,0.1"])
        .args(["--f-ecc", "19", "--f-lower", "20", "--out"])
        .arg(dir.join("inj.csv"))
        .status()
        .unwrap();
    assert!(st.success());
    let st = Command::new(BIN)
        .args(["--quiet", "scan", "--bank"])
        .arg(dir.join("bank.csv"))
        .arg("--injections")
        .arg(dir.join("inj.csv"))
        .args(["--f-lower", "20", "--sample-rate", "1024", "--mchirp-window", "0.5", "--out"])
        .arg(dir.join("run"))
        .status()
        .unwrap();
    assert!(st.success());
    let table = std::fs::read_to_string(dir.join("run/results.csv")).unwrap();
    let mut lines = table.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name}"));
    let mut checked = 0;
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f[col("status")], "ok", "{line}");
        let ff: f64 = f[col("fitting_factor")].parse().unwrap();
        let signal = format!(
            "approximant=ax,mass1={},mass2={},eccentricity={},mean_per_ano={},f_ecc=19,f_lower=20",
            f[col("mass1")],
            f[col("mass2")],
            f[col("eccentricity")],
            f[col("mean_per_ano")]
        );
        let template = format!(
            "approximant=IMRPhenomD,mass1={},mass2={},spin1z={},spin2z={}",
            f[col("template_mass1")],
            f[col("template_mass2")],
            f[col("template_spin1z")],
            f[col("template_spin2z")]
        );
        let out = Command::new(BIN)
            .args(["match", "--json", "--signal", &signal, "--template", &template, "--f-lower", "20"])
            .args(["--sample-rate", "1024", "--delta-f", f[col("delta_f")]])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let m = v["match"].as_f64().unwrap();
        assert!((m - ff).abs() <= 1e-12, "match {m} vs scan FF {ff} ({line})");
        checked += 1;
    }
    assert_eq!(checked, 4);
    // a spacing the scan could not have used is refused by name
    let out = Command::new(BIN)
        .args(["match", "--signal", "approximant=TaylorT4,mass1=10,mass2=10", "--template"])
        .args(["approximant=IMRPhenomD,mass1=10,mass2=10", "--delta-f", "0.3"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a power of two"));
}
