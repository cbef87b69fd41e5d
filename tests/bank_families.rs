//! Banks whose templates carry their own approximant and f_lower, as PyCBC and sbank banks do: a
//! bank made by sbank itself from 20 Hz, a PyCBC bank of IMRPhenomD and TaylorF2 templates, and
//! one whose templates start from 15, 20 and 25 Hz and compete for the same injections
//! (`tests/fixtures/make_bank_family_fixtures.py`, committed as `tests/fixtures/bank/*.hdf` and
//! `tests/fixtures/bank_families_pycbc.json`). The scan filters each template with its own
//! approximant from its own f_lower, and every overlap — hence the FF and the best template —
//! equals PyCBC's `optimized_match` to 1e-6. The same banks are read as CSV tables here (no HDF5
//! needed) and, with the `hdf5` feature, from the HDF5 files themselves.

use std::path::{Path, PathBuf};
use std::process::Command;

use fitfactor::bank::{read_bank_input, Template};
use fitfactor::campaign::results::ScanResults;
use fitfactor::campaign::scan::{run_scan_bank, ScanControl, ScanEnd};
use fitfactor::campaign::{FamilyChoice, ScanBank, ScanSettings, Shard, TemplateFamily};
use fitfactor::detector::AntennaPattern;
use fitfactor::filter::{MatchedFilter, NoiseWeighting, PeakRefinement};
use fitfactor::injection::InjectionSet;
use fitfactor::psd::ZdhpPsd;
use fitfactor::waveform::conditioning::strain_band;
use fitfactor::waveform::quasicircular::QuasiCircularGenerator;
use fitfactor::waveform::{Approximant, BinaryParams};
use num_complex::Complex64;
use serde_json::Value;

const BIN: &str = env!("CARGO_BIN_EXE_fitfactor");

/// The acceptance tolerance on |FF − optimized_match|.
const TOLERANCE: f64 = 1e-6;

fn fixture() -> Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/bank_families_pycbc.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

fn num(v: &Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or_else(|| panic!("'{k}' missing in {v}"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ff-bankfam-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// (template, family) rows of a fixture bank.
fn templates(bank: &Value) -> Vec<(Template, TemplateFamily)> {
    bank["templates"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| {
            let template = Template::new(num(t, "mass1"), num(t, "mass2"), num(t, "spin1z"), num(t, "spin2z"));
            let approximant: Approximant = t["approximant"].as_str().unwrap().parse().unwrap();
            (template, TemplateFamily { approximant, f_lower_hz: num(t, "f_lower") })
        })
        .collect()
}

/// The bank as a CSV table with per-template f_lower and approximant columns (Rust's shortest
/// round-trip floats: the same values as the fixture's).
fn write_csv(bank: &Value, path: &Path) {
    let mut text = String::from("mass1,mass2,spin1z,spin2z,f_lower,approximant\n");
    for (t, f) in templates(bank) {
        text += &format!("{},{},{},{},{},{}\n", t.mass1, t.mass2, t.spin1z, t.spin2z, f.f_lower_hz, f.approximant);
    }
    std::fs::write(path, text).unwrap();
}

fn injection_set(doc: &Value, inj: &Value) -> InjectionSet {
    let signal = &doc["signal"];
    let mut set = InjectionSet::grid(
        &[num(inj, "mass1")],
        &[num(inj, "mass2")],
        &[0.0],
        num(signal, "f_lower"),
        num(signal, "f_ecc"),
    );
    set.meta.approximant = signal["approximant"].as_str().unwrap().to_string();
    set
}

/// Scan settings for `bank` as `fitfactor scan --mchirp-window 10 --exact-top 100` sets them.
fn settings(doc: &Value, bank: &ScanBank) -> ScanSettings {
    let first = bank.families()[0];
    ScanSettings {
        f_lower_hz: first.f_lower_hz,
        template_approximant: first.approximant,
        sample_rate_hz: num(doc, "sample_rate"),
        mchirp_window: 10.0,
        exact_top: 100,
        ..ScanSettings::default()
    }
}

#[test]
fn each_template_is_filtered_with_its_own_approximant_and_f_lower() {
    let doc = fixture();
    let banks = doc["banks"].as_array().unwrap();
    assert_eq!(banks.len(), 3);
    let mut worst = 0.0f64;
    for bank_doc in banks {
        let name = bank_doc["file"].as_str().unwrap();
        let dir = tmp(&name.replace('.', "-"));
        let csv = dir.join("bank.csv");
        write_csv(bank_doc, &csv);
        let input = read_bank_input(&csv).unwrap();
        let bank = ScanBank::from_input(input, &FamilyChoice::default()).unwrap();
        let rows = templates(bank_doc);
        for (i, (_, family)) in rows.iter().enumerate() {
            assert_eq!(bank.family_of(i), *family, "{name}: template {i}'s family");
        }
        match name {
            "sbank_flow20.hdf" => assert_eq!(
                bank.families(),
                &[TemplateFamily { approximant: Approximant::IMRPhenomD, f_lower_hz: 20.0 }],
                "sbank's bank: one family, from 20 Hz"
            ),
            "pycbc_two_approximants.hdf" => assert_eq!(bank.families().len(), 2, "{name}: IMRPhenomD and TaylorF2"),
            _ => assert_eq!(bank.families().len(), 5, "{name}: two approximants from 15, 20 and 25 Hz"),
        }
        for (k, inj) in bank_doc["injections"].as_array().unwrap().iter().enumerate() {
            let set = injection_set(&doc, inj);
            let (delta_f, n_bins) = (num(inj, "delta_f"), inj["n_bins"].as_u64().unwrap() as usize);
            let want: Vec<f64> =
                inj["optimized_match"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
            assert_eq!(want.len(), rows.len());

            // every template, as the scan sets it up: its family's band, generator and f_lower
            let params: BinaryParams = set.injections[0].binary_params(&set.meta);
            for (i, (t, family)) in rows.iter().enumerate() {
                let w = NoiseWeighting::new(&ZdhpPsd, delta_f, n_bins, family.f_lower_hz, None).unwrap();
                let grid = w.fd_grid();
                let signal = strain_band(Approximant::IMRPhenomD, &params, &grid, AntennaPattern::OPTIMAL).unwrap();
                let mut sf = MatchedFilter::new(w).with_signal_band(&signal).unwrap();
                let generator = QuasiCircularGenerator::new(family.approximant, &grid).unwrap();
                let mut buf = vec![Complex64::new(0.0, 0.0); grid.band.len()];
                generator.plus_band(&t.params(family.f_lower_hz), &mut buf).unwrap();
                let overlap = sf.overlap_band(&buf, PeakRefinement::Exact).unwrap().overlap;
                let dev = (overlap - want[i]).abs();
                worst = worst.max(dev);
                assert!(
                    dev <= TOLERANCE,
                    "{name}, injection {k}, template {i} ({family}): overlap {overlap} vs optimized_match {} (|Δ| {dev:.2e})",
                    want[i]
                );
            }

            // the scan: the FF, the best template and the grid
            let out = dir.join(format!("run{k}"));
            let end = run_scan_bank(&bank, &set, &settings(&doc, &bank), Shard::WHOLE, &out, &ScanControl::default())
                .unwrap();
            let ScanEnd::Finished { results, .. } = end else { panic!("{name}: the scan did not finish") };
            let r = results.results[0].recovery().expect("recovered");
            assert_eq!(r.delta_f_hz, Some(delta_f), "{name}, injection {k}: the grid");
            assert_eq!(r.template_index as u64, inj["best_template"].as_u64().unwrap(), "{name}, injection {k}");
            let dev = (r.fitting_factor - num(inj, "fitting_factor")).abs();
            eprintln!(
                "{name} injection {k}: FF {:.10} PyCBC {:.10} |Δ| {dev:.2e}, template {}",
                r.fitting_factor,
                num(inj, "fitting_factor"),
                r.template_index
            );
            assert!(dev <= TOLERANCE, "{name}, injection {k}: FF {} (|Δ| {dev:.2e})", r.fitting_factor);
        }
    }
    eprintln!("worst |overlap − optimized_match| over every template: {worst:.2e}");
}

#[test]
fn pycbc_template_hashes_are_reproduced() {
    let doc = fixture();
    let bank = doc["banks"].as_array().unwrap().iter().find(|b| b["file"] == "pycbc_two_approximants.hdf").unwrap();
    let hashes: Vec<i64> = bank["template_hash"].as_array().unwrap().iter().map(|h| h.as_i64().unwrap()).collect();
    let ours: Vec<i64> = templates(bank).iter().map(|(t, _)| fitfactor::bank::hash::template_hash(t)).collect();
    assert_eq!(ours, hashes, "PyCBC's TemplateBank.ensure_hash over mass1, mass2, spin1z, spin2z");
}

fn scan_cli(bank: &Path, injections: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    Command::new(BIN)
        .args(["--quiet", "scan", "--bank"])
        .arg(bank)
        .arg("--injections")
        .arg(injections)
        .arg("--out")
        .arg(out)
        .args(["--sample-rate", "4096", "--mchirp-window", "10", "--exact-top", "100"])
        .args(extra)
        .output()
        .unwrap()
}

fn inject_cli(dir: &Path) -> PathBuf {
    let path = dir.join("inj.ffi");
    let out = Command::new(BIN)
        .args(["--quiet", "inject", "grid", "--mass1", "17", "--mass2", "15", "--eccentricity", "0"])
        .args(["--approximant", "IMRPhenomD", "--out"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    path
}

fn summary_families(run: &Path) -> Value {
    let text = std::fs::read_to_string(run.join("summary.json")).unwrap();
    serde_json::from_str::<Value>(&text).unwrap()["template_families"].clone()
}

#[test]
fn contradicting_options_are_refused_unless_overridden() {
    let doc = fixture();
    let dir = tmp("cli");
    let bank_doc = doc["banks"].as_array().unwrap().iter().find(|b| b["file"] == "sbank_flow20.hdf").unwrap();
    let csv = dir.join("sbank.csv");
    write_csv(bank_doc, &csv);
    let inj = inject_cli(&dir);

    // the bank's own family, recorded in summary.json
    let out = scan_cli(&csv, &inj, &dir.join("own"), &[]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let families = summary_families(&dir.join("own"));
    assert_eq!(families, serde_json::json!([{"approximant": "IMRPhenomD", "f_lower_hz": 20.0}]));

    for (args, word) in [
        (&["--template-approximant", "TaylorF2"][..], "--override-approximant"),
        (&["--f-lower", "15"][..], "--override-f-lower"),
    ] {
        let out = scan_cli(&csv, &inj, &dir.join("refused"), args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} must be refused");
        assert!(err.contains("contradicts the bank") && err.contains(word), "{args:?}: {err}");
    }
    // the same value as the bank's is no contradiction
    let out = scan_cli(&csv, &inj, &dir.join("same"), &["--f-lower", "20", "--template-approximant", "IMRPhenomD"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));

    let out = scan_cli(
        &csv,
        &inj,
        &dir.join("overridden"),
        &["--template-approximant", "TaylorF2", "--override-approximant", "--flow", "15", "--override-f-lower"],
    );
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let families = summary_families(&dir.join("overridden"));
    assert_eq!(families, serde_json::json!([{"approximant": "TaylorF2", "f_lower_hz": 15.0}]));
    let own = ScanResults::read(&dir.join("own/results.ffr")).unwrap();
    let overridden = ScanResults::read(&dir.join("overridden/results.ffr")).unwrap();
    assert_ne!(own.identity.bank_hash, "", "recorded");
    assert_ne!(
        own.results[0].recovery().unwrap().fitting_factor,
        overridden.results[0].recovery().unwrap().fitting_factor,
        "another family, another FF"
    );
    // a name fitfactor cannot generate (PyCBC's SPAtmplt) is refused, and can be overridden
    let spa = dir.join("spa.csv");
    std::fs::write(&spa, "mass1,mass2,approximant\n17,15,SPAtmplt\n16,14,SPAtmplt\n").unwrap();
    let out = scan_cli(&spa, &inj, &dir.join("spa"), &[]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("SPAtmplt") && err.contains("--override-approximant"), "{err}");
    let out =
        scan_cli(&spa, &inj, &dir.join("spa2"), &["--template-approximant", "TaylorF2", "--override-approximant"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // an override without the value it overrides with is a usage error
    let out = scan_cli(&csv, &inj, &dir.join("bad"), &["--override-approximant"]);
    assert!(!out.status.success());
}

/// The HDF5 files themselves: scanning the sbank and PyCBC files gives the FFs of the CSV route.
#[cfg(feature = "hdf5")]
#[test]
fn hdf5_banks_scan_with_their_own_families() {
    let doc = fixture();
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/bank");
    for bank_doc in doc["banks"].as_array().unwrap() {
        let name = bank_doc["file"].as_str().unwrap();
        let input = read_bank_input(&fixtures.join(name)).unwrap();
        let bank = ScanBank::from_input(input, &FamilyChoice::default()).unwrap();
        let rows = templates(bank_doc);
        assert_eq!(bank.len(), rows.len());
        for (i, (t, family)) in rows.iter().enumerate() {
            assert_eq!((bank.templates[i], bank.family_of(i)), (*t, *family), "{name}: template {i}");
        }
        let dir = tmp(&format!("h5-{}", name.replace('.', "-")));
        for (k, inj) in bank_doc["injections"].as_array().unwrap().iter().enumerate() {
            let set = injection_set(&doc, inj);
            let out = dir.join(format!("run{k}"));
            let end = run_scan_bank(&bank, &set, &settings(&doc, &bank), Shard::WHOLE, &out, &ScanControl::default())
                .unwrap();
            let ScanEnd::Finished { results, .. } = end else { panic!("{name}: the scan did not finish") };
            let ff = results.results[0].recovery().unwrap().fitting_factor;
            assert!((ff - num(inj, "fitting_factor")).abs() <= TOLERANCE, "{name}, injection {k}: FF {ff}");
        }
    }
}
