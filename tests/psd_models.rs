//! Every PSD model accepted by name against LALSimulation. The numbers come from
//! `tests/fixtures/make_psd_models_fixtures.py` (lal 8.0.1.1, lalsimulation 7.0.1.1, pycbc 2.11),
//! committed as `tests/fixtures/psd_models_lal.json`; this test needs no Python.

use std::collections::BTreeMap;

use fitfactor::error::PsdError;
use fitfactor::psd::{psd_on_bins, PsdSpec, PSD_NAMES};
use serde_json::Value;

/// Largest relative difference from LAL allowed for any model at any frequency.
const TOLERANCE: f64 = 1e-10;

fn fixture() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/psd_models_lal.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The family a name belongs to, for the report of worst differences.
fn family(name: &str, entry: &Value) -> String {
    if entry["kind"] == "table" {
        let file = entry["file"].as_str().unwrap();
        return format!("table {}", &file[..file.find("-v").unwrap()]);
    }
    let family = if name.starts_with("aLIGO") {
        "aLIGO quantum/thermal"
    } else if name.starts_with("iLIGO") || name.starts_with("eLIGO") {
        "iLIGO/eLIGO"
    } else {
        "fits (Virgo, GEO, GEOHF, TAMA, AdvVirgo, KAGRA)"
    };
    format!("analytic {family}")
}

#[test]
fn every_accepted_name_matches_lal() {
    let fx = fixture();
    let models = fx["models"].as_object().unwrap();
    let mut worst: BTreeMap<String, (f64, String)> = BTreeMap::new();
    let mut missing = Vec::new();
    for &name in PSD_NAMES {
        let Some(entry) = models.get(name) else {
            missing.push(name);
            continue;
        };
        let spec = PsdSpec::from_name(name).unwrap();
        let model = spec.load().unwrap();
        let mut update = |rel: f64, f: f64| {
            let w = worst.entry(family(name, entry)).or_insert((0.0, String::new()));
            if rel > w.0 || w.1.is_empty() {
                *w = (rel, format!("{name} at {f} Hz"));
            }
        };
        let points = entry["points"].as_array().unwrap();
        assert!(points.len() >= 40, "{name}: {} points", points.len());
        for p in points {
            let (f, want) = (p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
            let got = model.psd(f).unwrap_or_else(|e| panic!("{name} at {f} Hz: {e}"));
            let rel = (got / want - 1.0).abs();
            assert!(rel <= TOLERANCE, "{name} at {f} Hz: {got:e} vs LAL {want:e} (relative {rel:e})");
            update(rel, f);
        }
        if let Some(grid) = entry.get("pycbc_grid") {
            let df = grid["delta_f"].as_f64().unwrap();
            let bins = grid["bins"].as_array().unwrap();
            let k_lo = bins[0][0].as_u64().unwrap() as usize;
            let k_hi = bins[bins.len() - 1][0].as_u64().unwrap() as usize;
            let ours = psd_on_bins(model.as_ref(), df, k_lo..k_hi + 1).unwrap();
            for b in bins {
                let (k, want) = (b[0].as_u64().unwrap() as usize, b[1].as_f64().unwrap());
                let got = ours[k - k_lo];
                let rel = (got / want - 1.0).abs();
                assert!(rel <= TOLERANCE, "{name} PyCBC bin {k}: {got:e} vs {want:e} (relative {rel:e})");
                update(rel, k as f64 * df);
            }
        }
        for f in entry["out_of_range_hz"].as_array().unwrap() {
            let f = f.as_f64().unwrap();
            match model.psd(f) {
                Err(PsdError::RangeNotCovered { .. }) => {}
                other => panic!("{name} at {f} Hz: expected a range error, got {other:?}"),
            }
        }
    }
    assert!(missing.is_empty(), "names without LAL fixture values: {missing:?}");
    eprintln!("worst relative difference from LAL, per family:");
    for (family, (rel, at)) in &worst {
        eprintln!("  {family:58} {rel:.2e}  ({at})");
    }
}

#[test]
fn every_pycbc_lalsimulation_name_is_accepted() {
    let fx = fixture();
    for name in fx["pycbc_lalsim_names"].as_array().unwrap() {
        let name = name.as_str().unwrap();
        assert!(PSD_NAMES.contains(&name), "{name} is not in PSD_NAMES");
        PsdSpec::from_name(name).unwrap();
    }
    // and nothing is accepted that the fixture does not cover
    let models = fx["models"].as_object().unwrap();
    assert_eq!(models.len(), PSD_NAMES.len());
}

#[test]
fn labels_are_lal_names_and_specs_round_trip() {
    for &name in PSD_NAMES {
        let spec = PsdSpec::from_name(name).unwrap();
        let json = serde_json::to_string(&spec).unwrap();
        let back: PsdSpec = serde_json::from_str(&json).unwrap();
        assert_eq!(back, spec, "{name}: {json}");
        assert_eq!(back.label(), spec.label());
        // an alias labels as the model's current LAL name (legacy variants keep their labels)
        let again = PsdSpec::from_name(&spec.label()).unwrap();
        assert_eq!(again, spec, "{name}");
    }
    let o3 = PsdSpec::from_name("aLIGOaLIGOO3LowT1800545").unwrap();
    assert_eq!(o3.label(), "aLIGOO3LowT1800545");
    assert_eq!(serde_json::to_string(&o3).unwrap(), r#"{"Lal":"aLIGOO3LowT1800545"}"#);
}

#[test]
fn legacy_variants_keep_their_serialisation() {
    for (name, json) in [
        ("aLIGOZeroDetHighPower", r#""AligoZeroDetHighPower""#),
        ("aLIGOZeroDetHighPowerGWINC", r#""AligoZeroDetHighPowerTable""#),
        ("aLIGOZeroDetHighPowerTable", r#""AligoZeroDetHighPowerTable""#),
        ("aLIGOMidHighSensitivityP1200087", r#""AligoMidHighSensitivityP1200087""#),
        ("aLIGOMidLowSensitivityP1200087", r#""AligoMidLowSensitivityP1200087""#),
    ] {
        let spec = PsdSpec::from_name(name).unwrap();
        assert_eq!(serde_json::to_string(&spec).unwrap(), json, "{name}");
        // a hand-written Lal spec of the same model is the same noise curve
        let lal: PsdSpec = serde_json::from_str(&format!(r#"{{"Lal":"{name}"}}"#)).unwrap();
        assert_eq!(lal, spec, "{name}");
    }
    assert_ne!(
        PsdSpec::from_name("aLIGOZeroDetHighPower").unwrap(),
        PsdSpec::from_name("aLIGOZeroDetLowPower").unwrap()
    );
}

#[test]
fn unknown_names_are_typed_errors() {
    match PsdSpec::from_name("aligozerodetlowpower") {
        Err(PsdError::UnknownModel(name, hint)) => {
            assert_eq!(name, "aligozerodetlowpower");
            assert!(hint.contains("aLIGOZeroDetLowPower"), "{hint}");
        }
        other => panic!("expected UnknownModel, got {other:?}"),
    }
    assert!(serde_json::from_str::<PsdSpec>(r#"{"Lal":"NoSuchDetector"}"#).is_err());
}
