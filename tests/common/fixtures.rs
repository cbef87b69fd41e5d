//! Readers of the LAL reference fixtures in `tests/fixtures/quasicircular/` (written by
//! `tests/fixtures/make_fixtures.py` with the lalsuite 8.0.2 wheel). The manifest documents the
//! layout; the frequency-domain cases are read here.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use fitfactor::waveform::{Approximant, BinaryParams};
use num_complex::Complex64;
use serde_json::Value;

/// The fixture directory.
pub fn quasicircular_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/quasicircular")
}

/// The parsed manifest.
pub fn manifest() -> Value {
    let path = quasicircular_dir().join("manifest.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// One frequency-domain case: `XLALSimInspiralChooseFDWaveform` on the uniform grid kΔf, bins
/// `k_start .. k_start + n_bins` stored; bins from there to `k_hi_requested` were exactly zero.
#[derive(Debug, Clone)]
pub struct FdCase {
    pub name: String,
    pub approximant: Approximant,
    pub params: BinaryParams,
    pub delta_f: f64,
    /// ChooseFDWaveform's f_max argument (Hz).
    pub f_max: f64,
    pub lal_length: usize,
    pub k_start: usize,
    pub k_hi_requested: usize,
    /// h̃₊, h̃× on bins k_start .. k_start + len.
    pub hp: Vec<Complex64>,
    pub hc: Vec<Complex64>,
}

impl FdCase {
    /// One past the last stored bin.
    pub fn k_end(&self) -> usize {
        self.k_start + self.hp.len()
    }

    /// LAL's h̃₊ or h̃× at bin k (0 outside the stored range, as LAL had there).
    pub fn lal_at(&self, which_plus: bool, k: usize) -> Complex64 {
        let d = if which_plus { &self.hp } else { &self.hc };
        if k >= self.k_start && k < self.k_end() {
            d[k - self.k_start]
        } else {
            Complex64::new(0.0, 0.0)
        }
    }
}

fn f(v: &Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("manifest: '{key}' missing or not a number in {v}"))
}

fn u(v: &Value, key: &str) -> usize {
    v[key].as_u64().unwrap_or_else(|| panic!("manifest: '{key}' missing or not an integer in {v}")) as usize
}

/// Interleaved little-endian (re, im) f64 pairs.
pub fn read_complex_f64(path: &Path) -> Vec<Complex64> {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(bytes.len() % 16, 0, "{}: not whole (re, im) f64 pairs", path.display());
    bytes
        .chunks_exact(16)
        .map(|c| {
            let re = f64::from_le_bytes(c[..8].try_into().unwrap());
            let im = f64::from_le_bytes(c[8..].try_into().unwrap());
            Complex64::new(re, im)
        })
        .collect()
}

/// Every frequency-domain case of the manifest (optionally of one approximant).
pub fn fd_cases(only: Option<Approximant>) -> Vec<FdCase> {
    let m = manifest();
    let cases = m["cases"].as_array().expect("manifest: 'cases' array");
    let dir = quasicircular_dir();
    let mut out = Vec::new();
    for c in cases.iter().filter(|c| c["domain"] == "frequency") {
        let approximant: Approximant = c["approximant"].as_str().expect("approximant").parse().unwrap();
        if only.is_some_and(|a| a != approximant) {
            continue;
        }
        let mut params = BinaryParams::new(f(c, "mass1"), f(c, "mass2")).with_spins(f(c, "spin1z"), f(c, "spin2z"));
        params.distance = f(c, "distance_mpc");
        params.inclination = f(c, "inclination");
        params.coa_phase = f(c, "coa_phase");
        params.f_lower = f(c, "f_lower");
        params.f_ref = f(c, "f_ref");
        let files = &c["files"];
        let hp = read_complex_f64(&dir.join(files["hp"].as_str().expect("files.hp")));
        let hc = read_complex_f64(&dir.join(files["hc"].as_str().expect("files.hc")));
        let n_bins = u(c, "n_bins");
        assert_eq!(hp.len(), n_bins, "{c}");
        assert_eq!(hc.len(), n_bins, "{c}");
        assert_eq!(f(c, "lal_f0"), 0.0);
        out.push(FdCase {
            name: c["name"].as_str().expect("name").to_string(),
            approximant,
            params,
            delta_f: f(c, "delta_f"),
            f_max: f(c, "f_max"),
            lal_length: u(c, "lal_length"),
            k_start: u(c, "k_start"),
            k_hi_requested: u(c, "k_hi_requested"),
            hp,
            hc,
        });
    }
    out
}
