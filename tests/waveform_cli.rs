//! `fitfactor waveform` for the ax model: the inspiral variants and end radius that
//! `benches/studies/ax_hybrid_bound.py` asks for, and their refusals.

use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_fitfactor");

/// `duration_s` printed by `fitfactor waveform --json` for an e0 = 0 (10, 10) M☉ ax inspiral.
fn ax_duration_s(extra: &[&str]) -> Result<f64, String> {
    let out = Command::new(BIN)
        .args(["waveform", "--approximant", "ax", "--mass1", "10", "--mass2", "10", "--f-ecc", "15", "--json"])
        .args(extra)
        .output()
        .unwrap();
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned());
    }
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    Ok(v["duration_s"].as_f64().unwrap())
}

#[test]
fn ax_inspiral_end_radius_and_add_ons_are_selectable() {
    let default_end = ax_duration_s(&["--inspiral-only"]).unwrap();
    let at_8m = ax_duration_s(&["--inspiral-only", "--r-end", "8"]).unwrap();
    assert!(at_8m < default_end, "stopping at r = 8 M ({at_8m} s) must end before r = 4.9 M ({default_end} s)");
    // The paper's 6PN add-ons speed up an equal-mass inspiral (+10 % in ẋ at x = 0.15), so the
    // 3.5PN-only inspiral to the same radius lasts longer.
    let at_8m_35 = ax_duration_s(&["--inspiral-only", "--r-end", "8", "--qc-corrections", "3.5pn"]).unwrap();
    assert!(at_8m_35 > at_8m, "3.5PN {at_8m_35} s vs 6PN {at_8m} s");
    assert_eq!(ax_duration_s(&["--inspiral-only", "--qc-corrections", "6pn"]).unwrap(), default_end);
}

#[test]
fn ax_inspiral_options_are_refused_where_they_do_not_apply() {
    // The end radius only makes sense for the inspiral alone (the IMR model ends at t*).
    assert!(ax_duration_s(&["--r-end", "8"]).unwrap_err().contains("--inspiral-only"));
    let e = ax_duration_s(&["--qc-corrections", "7pn"]).unwrap_err();
    assert!(e.contains("expected 6pn, 3.5pn"), "{e}");
    // ax options given to another model are refused, not ignored.
    let out = Command::new(BIN)
        .args([
            "waveform",
            "--approximant",
            "IMRPhenomD",
            "--mass1",
            "10",
            "--mass2",
            "10",
            "--qc-corrections",
            "3.5pn",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("options of the ax model"));
    // An end radius inside the model's breakdown is a typed error that names the limit.
    let e = ax_duration_s(&["--inspiral-only", "--r-end", "1"]).unwrap_err();
    assert!(e.contains("r_end_m"), "{e}");
}

#[test]
fn axphenomd_reports_its_join_and_refuses_what_does_not_apply() {
    let run = |args: &[&str]| {
        Command::new(BIN)
            .args(["waveform", "--mass1", "10", "--mass2", "10", "--json", "--quiet"])
            .args(args)
            .output()
            .unwrap()
    };
    let out = run(&["--approximant", "axPhenomD", "--eccentricity", "0.1"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["approximant"], "axPhenomD");
    let join = &v["join"];
    assert!(join["eccentricity"].as_f64().unwrap() <= 0.05 && join["x_join"].as_f64().unwrap() >= 0.1 - 1e-6, "{v}");
    // ax's inspiral options fix axPhenomD's family; the ė variant is an option of both families only
    for (args, needle) in [
        (vec!["--approximant", "axPhenomD", "--qc-corrections", "3.5pn"], "options of the ax model"),
        (vec!["--approximant", "IMRPhenomD", "--ecc-variant", "published"], "eccentric families"),
    ] {
        let out = run(&args);
        assert!(!out.status.success());
        let e = String::from_utf8_lossy(&out.stderr);
        assert!(e.contains(needle), "{args:?}: {e}");
    }
}
