//! Template banks: quasi-circular, aligned-spin templates (mass1, mass2, spin1z, spin2z) covering a
//! region of parameter space, their native file, and the builders and checks around them.
//!
//! - [`Region`]: the parameter space, with sbank's constraints (component-mass, total-mass and
//!   mass-ratio ranges, m₁ ≥ m₂, spin ranges, and separate spin limits for components lighter than a
//!   neutron-star mass threshold).
//! - [`grid`]: a regular grid in (m₁, m₂), (𝓜, η) or chirp-time (τ₀, τ₃) coordinates × (χ₁z, χ₂z).
//! - [`stochastic`]: sbank-style stochastic placement with a guaranteed minimal match,
//!   deterministic for a seed whatever the thread count, checkpointed and resumable.
//! - [`verify`]: fitting factors of random points in the region against a bank.
//! - [`mod@format`]: CSV export/import; [`hash`]: PyCBC's `template_hash`; `hdf5` (cargo feature
//!   `hdf5`): PyCBC's and sbank's HDF5 bank layouts.
//! - [`matcher`]: the match between two quasi-circular templates on one analysis grid.
//!
//! ## The bank file
//!
//! A native file ([`crate::io::native`]) of kind `"bank"`, schema version [`BANK_SCHEMA_VERSION`],
//! whose payload is a [`Bank`]: format version, approximant, f_lower, PSD (spec and label), the
//! match settings (sample rate, f_upper), the minimal match, the region, the builder with its
//! effective arguments, the RNG seed, and the parameter table. Nothing in it depends on the clock, the
//! paths or the thread count, so the same command and seed give a byte-identical file.

pub mod format;
pub mod grid;
pub mod hash;
#[cfg(feature = "hdf5")]
pub mod hdf5;
pub mod matcher;
pub mod stochastic;
pub mod verify;

use std::path::Path;

use thiserror::Error;

use crate::constants::MTSUN_SI;
use crate::error::{FilterError, FormatError, PsdError, WaveformError};
use crate::io::native;
use crate::psd::PsdSpec;
use crate::rng::Xoshiro256StarStar;
use crate::waveform::params::{chirp_mass, eta, Approximant, BinaryParams};

/// Native file kind of a bank.
pub const BANK_KIND: &str = "bank";
/// Schema version of the [`Bank`] payload.
pub const BANK_SCHEMA_VERSION: u32 = 1;
/// The bank format version recorded inside the payload (equal to the schema version).
pub const BANK_FORMAT_VERSION: u32 = 1;
/// Native file kind of a stochastic-build checkpoint.
pub const CHECKPOINT_KIND: &str = "bank-ckpt";
/// Schema version of the checkpoint payload.
pub const CHECKPOINT_SCHEMA_VERSION: u32 = 1;

/// Default minimal match of a bank.
pub const DEFAULT_MIN_MATCH: f64 = 0.97;
pub use crate::waveform::conditioning::DEFAULT_SAMPLE_RATE_HZ;

/// Faults of bank building, reading and checking.
#[derive(Debug, Error)]
pub enum BankError {
    #[error("invalid bank region: {0}")]
    Region(String),
    #[error("invalid bank settings: {0}")]
    Settings(String),
    #[error(transparent)]
    Format(#[from] FormatError),
    #[error(transparent)]
    Waveform(#[from] WaveformError),
    #[error(transparent)]
    Filter(#[from] FilterError),
    #[error(transparent)]
    Psd(#[from] PsdError),
    #[error("checkpoint {path}: {message}")]
    Checkpoint { path: String, message: String },
    #[error(transparent)]
    Input(#[from] crate::input::InputError),
    #[error("{path}: {message}")]
    Import { path: String, message: String },
}

/// The templates a scan filters, from a native bank file, a CSV table or (feature `hdf5`) a
/// PyCBC or sbank HDF5 bank, with what the file says about how to generate each one.
#[derive(Debug, Clone, PartialEq)]
pub struct BankInput {
    pub templates: Vec<Template>,
    /// Each template's approximant name as the file records it (empty when it records none: a
    /// CSV table or HDF5 file without the column). A native bank records one for all. Names are
    /// parsed when the scan resolves the families (an override may replace one fitfactor cannot
    /// generate).
    pub approximant_per_template: Vec<String>,
    /// Each template's f_lower in Hz as the file records it (empty when it records none).
    pub f_lower_per_template_hz: Vec<f64>,
    /// What was read: "native bank", "CSV", "PyCBC HDF5", "sbank HDF5".
    pub source_format: String,
}

/// Columns that mark a table as something other than a bank (a scan's results.csv, an injection
/// table): such a file passed as a bank is refused instead of being read as templates.
const NOT_BANK_COLUMNS: &[&str] = &["fitting_factor", "injection_index", "eccentricity", "mean_per_ano"];

/// Read a bank for a scan: `.csv` as a CSV table (see [`format`]; every row validated, with its
/// line), anything else as a native bank file.
pub fn read_bank_input(path: &Path) -> Result<BankInput, BankError> {
    let p = path.display().to_string();
    if path.extension().is_some_and(|e| e == "csv") {
        let text = crate::io::read_input_text(path)?;
        if let Some(header) = text.lines().find(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#')) {
            if let Some(c) = header.split(',').map(str::trim).find(|c| NOT_BANK_COLUMNS.contains(c)) {
                return Err(BankError::Import {
                    path: p,
                    message: format!(
                        "the header has a '{c}' column: this is not a template bank (a scan's results table or an \
                         injection table?)"
                    ),
                });
            }
        }
        return Ok(BankInput::from(format::parse_csv(&text, &p)?));
    }
    if is_hdf5_path(path) {
        #[cfg(feature = "hdf5")]
        return Ok(BankInput::from(hdf5::read(path)?));
        #[cfg(not(feature = "hdf5"))]
        return Err(BankError::Import {
            path: p,
            message: "HDF5 banks need fitfactor built with `--features hdf5` (Debian: libhdf5-dev pkg-config)".into(),
        });
    }
    let bank = Bank::read(path)?;
    let n = bank.templates.len();
    Ok(BankInput {
        approximant_per_template: vec![bank.settings.approximant.name().to_string(); n],
        f_lower_per_template_hz: vec![bank.settings.f_lower_hz; n],
        templates: bank.templates,
        source_format: "native bank".into(),
    })
}

/// `.hdf`, `.h5`, `.hdf5`: PyCBC's and sbank's bank file names.
pub fn is_hdf5_path(path: &Path) -> bool {
    path.extension().and_then(|e| e.to_str()).is_some_and(|e| matches!(e, "hdf" | "h5" | "hdf5"))
}

impl From<format::ImportedTable> for BankInput {
    fn from(t: format::ImportedTable) -> Self {
        Self {
            templates: t.templates,
            approximant_per_template: t.approximant_per_template,
            f_lower_per_template_hz: t.f_lower_per_template_hz,
            source_format: t.source_format,
        }
    }
}

/// One template: component masses in M☉ (detector frame) and aligned spins.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Template {
    pub mass1: f64,
    pub mass2: f64,
    pub spin1z: f64,
    pub spin2z: f64,
}

impl Template {
    pub fn new(mass1: f64, mass2: f64, spin1z: f64, spin2z: f64) -> Self {
        Self { mass1, mass2, spin1z, spin2z }
    }

    /// Positive, finite masses and |χ_i| ≤ 1 (the Kerr bound; a model may allow less).
    pub fn validate(&self) -> Result<(), crate::input::InputError> {
        crate::input::positive("mass1", self.mass1)?;
        crate::input::positive("mass2", self.mass2)?;
        crate::input::in_range("spin1z", self.spin1z, -1.0, 1.0)?;
        crate::input::in_range("spin2z", self.spin2z, -1.0, 1.0)?;
        Ok(())
    }

    /// The waveform parameters at f_lower (face-on, 1 Mpc, zero phase; f_ref = f_lower).
    pub fn params(&self, f_lower_hz: f64) -> BinaryParams {
        BinaryParams::new(self.mass1, self.mass2).with_spins(self.spin1z, self.spin2z).with_f_lower(f_lower_hz)
    }

    /// Chirp times (τ₀, τ₃) at `f_lower_hz`, [`chirp_times`].
    pub fn chirp_times(&self, f_lower_hz: f64) -> (f64, f64) {
        chirp_times(self.mass1, self.mass2, f_lower_hz)
    }

    pub fn total_mass(&self) -> f64 {
        self.mass1 + self.mass2
    }
}

/// Newtonian and 1.5PN chirp times in s (Sathyaprakash 1994; sbank's `m1m2_to_tau0tau3`, arXiv:0706.4437
/// Eq. B4): τ₀ = 5/(256 π f η)(π M f)^{−5/3}, τ₃ = 1/(8 f η)(π M f)^{−2/3}, M in s.
pub fn chirp_times(m1: f64, m2: f64, f_lower_hz: f64) -> (f64, f64) {
    let pi = std::f64::consts::PI;
    let m_s = (m1 + m2) * MTSUN_SI;
    let eta = eta(m1, m2);
    let x = pi * m_s * f_lower_hz;
    (5.0 / (256.0 * pi * f_lower_hz * eta) * x.powf(-5.0 / 3.0), 1.0 / (8.0 * f_lower_hz * eta) * x.powf(-2.0 / 3.0))
}

/// Component masses (m₁ ≥ m₂, M☉) from chirp times at f_lower; `None` when they give η > 1/4 or are
/// not positive.
pub fn masses_from_chirp_times(tau0: f64, tau3: f64, f_lower_hz: f64) -> Option<(f64, f64)> {
    if !(tau0 > 0.0 && tau3 > 0.0) {
        return None;
    }
    let pi = std::f64::consts::PI;
    let m_s = 5.0 / (32.0 * pi * pi * f_lower_hz) * tau3 / tau0;
    let eta = 5.0 / (256.0 * pi * f_lower_hz * tau0) * (pi * m_s * f_lower_hz).powf(-5.0 / 3.0);
    masses_from_total_eta(m_s / MTSUN_SI, eta)
}

/// Component masses (m₁ ≥ m₂) from the total mass and η; `None` for η ∉ (0, 1/4].
pub fn masses_from_total_eta(m_total: f64, eta: f64) -> Option<(f64, f64)> {
    if !(eta > 0.0 && eta <= 0.25 && m_total > 0.0) {
        return None;
    }
    let m1 = m_total * (0.5 + (0.25 - eta).sqrt());
    Some((m1, m_total - m1))
}

/// Component masses (m₁ ≥ m₂) from the chirp mass and η; `None` for η ∉ (0, 1/4].
pub fn masses_from_mchirp_eta(mchirp: f64, eta: f64) -> Option<(f64, f64)> {
    if !(eta > 0.0 && eta <= 0.25 && mchirp > 0.0) {
        return None;
    }
    masses_from_total_eta(mchirp / eta.powf(0.6), eta)
}

/// f_lower used where only mass extents are needed.
const DEFAULT_F_LOWER_FOR_EXTENTS: f64 = 15.0;

/// Ranges of derived mass coordinates over a region ([`Region::extents`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Extents {
    pub mtotal: Interval,
    pub mchirp: Interval,
    pub eta: Interval,
    /// s, at the f_lower asked for.
    pub tau0: Interval,
    pub tau3: Interval,
}

/// A closed interval [min, max].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Interval {
    pub min: f64,
    pub max: f64,
}

impl Interval {
    pub fn new(min: f64, max: f64) -> Self {
        Self { min, max }
    }
    /// Whether x ∈ [min − tol, max + tol] with tol = 1e-12·max(1, |bounds|) (so grid end points
    /// computed in other coordinates are kept).
    pub fn contains(&self, x: f64) -> bool {
        let tol = 1e-12 * self.min.abs().max(self.max.abs()).max(1.0);
        x >= self.min - tol && x <= self.max + tol
    }
    pub fn width(&self) -> f64 {
        self.max - self.min
    }
}

/// An interval with optional ends.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Limits {
    pub min: Option<f64>,
    pub max: Option<f64>,
}

impl Limits {
    pub fn contains(&self, x: f64) -> bool {
        let tol = |b: f64| 1e-12 * b.abs().max(1.0);
        let above_min = match self.min {
            Some(lo) => x >= lo - tol(lo),
            None => !x.is_nan(),
        };
        let below_max = match self.max {
            Some(hi) => x <= hi + tol(hi),
            None => !x.is_nan(),
        };
        above_min && below_max
    }
}

/// Spin limits for neutron stars: components lighter than `boundary_mass` (M☉) take `spin` instead
/// of the region's spin1z/spin2z ranges (sbank's `--ns-bh-boundary-mass`, `--ns-spin-min/max`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NeutronStarSpins {
    pub boundary_mass: f64,
    pub spin: Interval,
}

/// The region of parameter space a bank covers. Masses in M☉; q = m₁/m₂ ≥ 1 (m₁ ≥ m₂ always).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Region {
    pub mass1: Interval,
    pub mass2: Interval,
    pub mtotal: Limits,
    pub mratio: Limits,
    pub mchirp: Limits,
    pub spin1z: Interval,
    pub spin2z: Interval,
    pub ns_spins: Option<NeutronStarSpins>,
}

impl Region {
    /// Component-mass ranges, no further mass constraints, spins in the given ranges.
    pub fn new(mass1: Interval, mass2: Interval, spin1z: Interval, spin2z: Interval) -> Self {
        Self {
            mass1,
            mass2,
            mtotal: Limits::default(),
            mratio: Limits::default(),
            mchirp: Limits::default(),
            spin1z,
            spin2z,
            ns_spins: None,
        }
    }

    /// Check ranges: positive masses, min ≤ max, spins within [−1, 1], some allowed mass pair.
    pub fn validate(&self) -> Result<(), BankError> {
        let bad = |m: String| Err(BankError::Region(m));
        for (name, iv) in [("mass1", self.mass1), ("mass2", self.mass2)] {
            if !(iv.min > 0.0 && iv.min <= iv.max && iv.max.is_finite()) {
                return bad(format!("{name} range [{}, {}] must satisfy 0 < min ≤ max < ∞", iv.min, iv.max));
            }
        }
        let mut spins = vec![("spin1z", self.spin1z), ("spin2z", self.spin2z)];
        if let Some(ns) = self.ns_spins {
            spins.push(("ns spin", ns.spin));
            if !(ns.boundary_mass > 0.0 && ns.boundary_mass.is_finite()) {
                return bad(format!("neutron-star boundary mass {} must be positive", ns.boundary_mass));
            }
        }
        for (name, iv) in spins {
            if !(iv.min >= -1.0 && iv.min <= iv.max && iv.max <= 1.0) {
                return bad(format!("{name} range [{}, {}] must satisfy −1 ≤ min ≤ max ≤ 1", iv.min, iv.max));
            }
        }
        for (name, l) in [("mtotal", self.mtotal), ("mratio", self.mratio), ("mchirp", self.mchirp)] {
            if let (Some(lo), Some(hi)) = (l.min, l.max) {
                if !(lo <= hi) {
                    return bad(format!("{name} range [{lo}, {hi}] is empty"));
                }
            }
            for v in [l.min, l.max].into_iter().flatten() {
                if !(v > 0.0 && v.is_finite()) {
                    return bad(format!("{name} limit {v} must be positive and finite"));
                }
                if name == "mratio" && v < 1.0 {
                    return bad(format!("mratio limit {v} is below 1: the mass ratio is m1/m2 ≥ 1"));
                }
            }
        }
        if self.mass1.max < self.mass2.min {
            return bad(format!(
                "mass1 ≤ {} < mass2 ≥ {}: no pair with m1 ≥ m2 (mass1 is the heavier body)",
                self.mass1.max, self.mass2.min
            ));
        }
        if self.boundary_samples(64).is_empty() {
            return bad("no mass pair satisfies all the mass constraints".into());
        }
        Ok(())
    }

    /// Whether the masses satisfy every mass constraint (m₁ ≥ m₂ included).
    pub fn masses_allowed(&self, m1: f64, m2: f64) -> bool {
        m1 >= m2
            && self.mass1.contains(m1)
            && self.mass2.contains(m2)
            && self.mtotal.contains(m1 + m2)
            && self.mratio.contains(m1 / m2)
            && self.mchirp.contains(chirp_mass(m1, m2))
    }

    /// Spin range of a component of mass `m` whose default range is `default`: the neutron-star
    /// range when m < the boundary mass.
    pub fn spin_interval(&self, m: f64, default: Interval) -> Interval {
        match self.ns_spins {
            Some(ns) if m < ns.boundary_mass => ns.spin,
            _ => default,
        }
    }

    /// Spin ranges of both components for the masses.
    pub fn spin_intervals(&self, m1: f64, m2: f64) -> (Interval, Interval) {
        (self.spin_interval(m1, self.spin1z), self.spin_interval(m2, self.spin2z))
    }

    /// Whether the template lies in the region.
    pub fn contains(&self, t: &Template) -> bool {
        if !self.masses_allowed(t.mass1, t.mass2) {
            return false;
        }
        let (s1, s2) = self.spin_intervals(t.mass1, t.mass2);
        s1.contains(t.spin1z) && s2.contains(t.spin2z)
    }

    /// Allowed mass pairs on the edges of the component-mass box and on the constraint curves, `n`
    /// points per curve: where the extremes of τ₀, τ₃, 𝓜, η and M lie (all are monotonic in m₁, m₂
    /// inside the allowed region, so their extremes lie on its boundary).
    pub fn boundary_samples(&self, n: usize) -> Vec<(f64, f64)> {
        let (m1, m2) = (self.mass1, self.mass2);
        let lin = |a: f64, b: f64| (0..n).map(move |i| a + (b - a) * i as f64 / (n - 1).max(1) as f64);
        let mut pts = Vec::new();
        for x in lin(m1.min, m1.max) {
            pts.push((x, m2.min));
            pts.push((x, m2.max));
            pts.push((x, x)); // the equal-mass line
        }
        for y in lin(m2.min, m2.max) {
            pts.push((m1.min, y));
            pts.push((m1.max, y));
        }
        for mt in [self.mtotal.min, self.mtotal.max].into_iter().flatten() {
            for x in lin(m1.min, m1.max) {
                pts.push((x, mt - x));
            }
        }
        for q in [self.mratio.min, self.mratio.max].into_iter().flatten() {
            for x in lin(m1.min, m1.max) {
                pts.push((x, x / q));
            }
        }
        for mc in [self.mchirp.min, self.mchirp.max].into_iter().flatten() {
            for e in lin(0.01, 0.25) {
                if let Some(p) = masses_from_mchirp_eta(mc, e) {
                    pts.push(p);
                }
            }
        }
        pts.retain(|&(a, b)| a > 0.0 && b > 0.0 && self.masses_allowed(a, b));
        pts
    }

    /// Ranges of the derived mass coordinates over the allowed masses (from [`Self::boundary_samples`]).
    pub fn extents(&self, f_lower_hz: f64) -> Extents {
        let empty = Interval::new(f64::INFINITY, f64::NEG_INFINITY);
        let mut e = Extents { mtotal: empty, mchirp: empty, eta: empty, tau0: empty, tau3: empty };
        let grow = |iv: &mut Interval, x: f64| {
            iv.min = iv.min.min(x);
            iv.max = iv.max.max(x);
        };
        for (a, b) in self.boundary_samples(2000) {
            let (t0, t3) = chirp_times(a, b, f_lower_hz);
            grow(&mut e.mtotal, a + b);
            grow(&mut e.mchirp, chirp_mass(a, b));
            grow(&mut e.eta, eta(a, b));
            grow(&mut e.tau0, t0);
            grow(&mut e.tau3, t3);
        }
        e
    }

    /// A box \[τ₀\] × \[τ₃\] (s, at f_lower) containing the allowed masses: their extents widened by 1 %
    /// on each side (proposals outside the region are rejected anyway).
    pub fn chirp_time_box(&self, f_lower_hz: f64) -> (Interval, Interval) {
        let e = self.extents(f_lower_hz);
        let widen = |iv: Interval| {
            let d = 0.01 * iv.width().max(1e-6 * iv.max.abs());
            Interval::new((iv.min - d).max(0.0), iv.max + d)
        };
        (widen(e.tau0), widen(e.tau3))
    }

    /// The longest Newtonian chirp time τ₀ (s) of the region at f_lower (its lightest chirp mass).
    pub fn longest_chirp_time_s(&self, f_lower_hz: f64) -> f64 {
        self.extents(f_lower_hz).tau0.max
    }

    /// The smallest total mass of the region (M☉).
    pub fn min_total_mass(&self) -> f64 {
        self.extents(DEFAULT_F_LOWER_FOR_EXTENTS).mtotal.min
    }

    /// The bounding box of a set of templates, as a region (for imported banks).
    pub fn bounding(templates: &[Template]) -> Option<Self> {
        let first = templates.first()?;
        let mut r = Self::new(
            Interval::new(first.mass1, first.mass1),
            Interval::new(first.mass2, first.mass2),
            Interval::new(first.spin1z, first.spin1z),
            Interval::new(first.spin2z, first.spin2z),
        );
        let grow = |iv: &mut Interval, x: f64| {
            iv.min = iv.min.min(x);
            iv.max = iv.max.max(x);
        };
        for t in templates {
            grow(&mut r.mass1, t.mass1.max(t.mass2));
            grow(&mut r.mass2, t.mass1.min(t.mass2));
            grow(&mut r.spin1z, t.spin1z);
            grow(&mut r.spin2z, t.spin2z);
        }
        Some(r)
    }

    /// sbank's proposal distribution (`aligned_spin_param_generator`): masses uniform in the
    /// chirp-time box (τ₀, τ₃), rejected until they satisfy the mass constraints; then the
    /// mass-weighted spin χ_s = (m₁χ₁ + m₂χ₂)/M uniform in its allowed range, χ₂ uniform in the
    /// range compatible with χ_s, and χ₁ from χ_s. Draws from `rng` only.
    pub fn propose(&self, rng: &mut Xoshiro256StarStar, f_lower_hz: f64, tau_box: &(Interval, Interval)) -> Template {
        let (t0, t3) = tau_box;
        loop {
            let tau0 = rng.uniform_in(t0.min, t0.max);
            let tau3 = rng.uniform_in(t3.min, t3.max);
            let Some((m1, m2)) = masses_from_chirp_times(tau0, tau3, f_lower_hz) else {
                continue;
            };
            if !self.masses_allowed(m1, m2) {
                continue;
            }
            let (s1, s2) = self.spin_intervals(m1, m2);
            let (spin1z, spin2z) = draw_spins(rng, m1, m2, s1, s2);
            return Template::new(m1, m2, spin1z, spin2z);
        }
    }

    /// Refuse regions that random draws cannot hit (zero area in the mass plane, e.g. fixed masses or
    /// mtotal-min = mtotal-max): of 100 000 trial points of the chirp-time box and of the
    /// component-mass box, at least one must satisfy the mass constraints, or [`Self::propose`] and
    /// [`Self::draw_uniform_masses`] would never return.
    pub fn check_sampleable(&self, f_lower_hz: f64) -> Result<(), BankError> {
        let mut rng = Xoshiro256StarStar::seed_from_u64(0x5eed);
        let (t0, t3) = self.chirp_time_box(f_lower_hz);
        let (mut in_tau, mut in_mass) = (false, false);
        for _ in 0..100_000 {
            if !in_tau {
                let (a, b) = (rng.uniform_in(t0.min, t0.max), rng.uniform_in(t3.min, t3.max));
                in_tau = masses_from_chirp_times(a, b, f_lower_hz).is_some_and(|(m1, m2)| self.masses_allowed(m1, m2));
            }
            if !in_mass {
                let m1 = rng.uniform_in(self.mass1.min, self.mass1.max);
                let m2 = rng.uniform_in(self.mass2.min, self.mass2.max);
                in_mass = self.masses_allowed(m1, m2);
            }
            if in_tau && in_mass {
                return Ok(());
            }
        }
        Err(BankError::Region(
            "the allowed masses have (almost) no area: random placement cannot sample them (use `bank grid` for \
             fixed masses)"
                .into(),
        ))
    }

    /// Points drawn uniformly in (m₁, m₂) over the allowed region (rejection from the component-mass
    /// box), spins uniform in each component's range.
    pub fn draw_uniform_masses(&self, rng: &mut Xoshiro256StarStar) -> Template {
        loop {
            let m1 = rng.uniform_in(self.mass1.min, self.mass1.max);
            let m2 = rng.uniform_in(self.mass2.min, self.mass2.max);
            if !self.masses_allowed(m1, m2) {
                continue;
            }
            let (s1, s2) = self.spin_intervals(m1, m2);
            let spin1z = rng.uniform_in(s1.min, s1.max);
            let spin2z = rng.uniform_in(s2.min, s2.max);
            return Template::new(m1, m2, spin1z, spin2z);
        }
    }
}

/// sbank's aligned-spin draw: χ_s uniform in [(m₁a₁ + m₂a₂)/M, (m₁b₁ + m₂b₂)/M], then χ₂ uniform in
/// the part of [a₂, b₂] compatible with χ_s, and χ₁ = (Mχ_s − m₂χ₂)/m₁ (clamped into [a₁, b₁] against
/// rounding).
fn draw_spins(rng: &mut Xoshiro256StarStar, m1: f64, m2: f64, s1: Interval, s2: Interval) -> (f64, f64) {
    let mt = m1 + m2;
    let chis = rng.uniform_in((m1 * s1.min + m2 * s2.min) / mt, (m1 * s1.max + m2 * s2.max) / mt);
    let lo = s2.min.max((mt * chis - m1 * s1.max) / m2);
    let hi = s2.max.min((mt * chis - m1 * s1.min) / m2);
    let spin2 = rng.uniform_in(lo, hi.max(lo));
    let spin1 = ((chis * mt - m2 * spin2) / m1).clamp(s1.min, s1.max);
    (spin1, spin2)
}

/// How matches between templates are computed: approximant, band and PSD.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MatchSettings {
    pub approximant: Approximant,
    /// Lower cutoff of the overlap integral and starting frequency of the templates, Hz.
    pub f_lower_hz: f64,
    /// Sample rate of the analysis grid, Hz (its Nyquist frequency bounds f_upper).
    pub sample_rate_hz: f64,
    /// Upper cutoff, Hz; `None`: min(Nyquist, the largest end frequency of the approximant in the
    /// region).
    pub f_upper_hz: Option<f64>,
    pub psd: PsdSpec,
}

impl MatchSettings {
    /// IMRPhenomD, f_lower 15 Hz, 4096 Hz, aLIGOZeroDetHighPower.
    pub fn new(approximant: Approximant, f_lower_hz: f64) -> Self {
        Self {
            approximant,
            f_lower_hz,
            sample_rate_hz: DEFAULT_SAMPLE_RATE_HZ,
            f_upper_hz: None,
            psd: PsdSpec::AligoZeroDetHighPower,
        }
    }

    pub fn validate(&self) -> Result<(), BankError> {
        if !self.approximant.is_frequency_domain() {
            return Err(BankError::Settings(format!(
                "approximant {} is not a quasi-circular frequency-domain model (IMRPhenomD, IMRPhenomXAS, TaylorF2)",
                self.approximant
            )));
        }
        if !(self.f_lower_hz > 0.0 && self.f_lower_hz.is_finite()) {
            return Err(BankError::Settings(format!("f_lower = {} Hz must be positive", self.f_lower_hz)));
        }
        if !(self.sample_rate_hz > 2.0 * self.f_lower_hz && self.sample_rate_hz.is_finite()) {
            return Err(BankError::Settings(format!(
                "sample rate {} Hz must exceed 2 f_lower = {} Hz",
                self.sample_rate_hz,
                2.0 * self.f_lower_hz
            )));
        }
        if let Some(f) = self.f_upper_hz {
            if !(f > self.f_lower_hz && f <= self.sample_rate_hz / 2.0) {
                return Err(BankError::Settings(format!(
                    "f_upper = {f} Hz must lie in (f_lower, sample_rate/2] = ({}, {}] Hz",
                    self.f_lower_hz,
                    self.sample_rate_hz / 2.0
                )));
            }
        }
        Ok(())
    }
}

/// Who built a bank, with the arguments that determine its content.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Builder {
    /// `grid`, `stochastic`, `import`.
    pub name: String,
    /// fitfactor's version.
    pub version: String,
    /// The effective settings as (name, value) pairs, in a fixed order (never paths, thread counts
    /// or checkpoint options, which do not change the content).
    pub arguments: Vec<(String, String)>,
}

impl Builder {
    pub fn new(name: &str, arguments: Vec<(String, String)>) -> Self {
        Self { name: name.to_string(), version: env!("CARGO_PKG_VERSION").to_string(), arguments }
    }
}

/// A template bank: its settings, provenance and parameter table (the payload of the bank file).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Bank {
    /// [`BANK_FORMAT_VERSION`].
    pub format_version: u32,
    pub settings: MatchSettings,
    /// The PSD's label ([`PsdSpec::label`]), for readers that do not decode the spec.
    pub psd_label: String,
    /// The minimal match the bank was built for (`None` for grids and imports).
    pub min_match: Option<f64>,
    /// The region the bank covers (imports: the bounding box of the templates).
    pub region: Region,
    pub builder: Builder,
    pub seed: Option<u64>,
    pub templates: Vec<Template>,
}

impl Bank {
    /// A bank with the current format version.
    pub fn new(
        settings: MatchSettings,
        region: Region,
        builder: Builder,
        min_match: Option<f64>,
        seed: Option<u64>,
        templates: Vec<Template>,
    ) -> Self {
        let psd_label = settings.psd.label();
        Self { format_version: BANK_FORMAT_VERSION, settings, psd_label, min_match, region, builder, seed, templates }
    }

    pub fn len(&self) -> usize {
        self.templates.len()
    }
    pub fn is_empty(&self) -> bool {
        self.templates.is_empty()
    }
    pub fn approximant(&self) -> Approximant {
        self.settings.approximant
    }
    pub fn f_lower_hz(&self) -> f64 {
        self.settings.f_lower_hz
    }

    /// The native file image (deterministic bytes).
    pub fn to_bytes(&self) -> Result<Vec<u8>, BankError> {
        native::to_bytes(BANK_KIND, BANK_SCHEMA_VERSION, self)
            .map_err(|message| BankError::Format(FormatError::Invalid { path: "<bank>".into(), message }))
    }

    /// Write the bank file atomically.
    pub fn write(&self, path: &Path) -> Result<(), BankError> {
        native::write(path, BANK_KIND, BANK_SCHEMA_VERSION, self)?;
        Ok(())
    }

    /// Read a bank file; a truncated, corrupted, foreign or wrong-version file is refused with a
    /// message that says which.
    pub fn read(path: &Path) -> Result<Self, BankError> {
        let bank: Bank = native::read(path, BANK_KIND, BANK_SCHEMA_VERSION)?;
        if let Some((i, e)) = bank.templates.iter().enumerate().find_map(|(i, t)| t.validate().err().map(|e| (i, e))) {
            return Err(BankError::Format(FormatError::Invalid {
                path: path.display().to_string(),
                message: format!("template {i}: {e}"),
            }));
        }
        if bank.format_version != BANK_FORMAT_VERSION {
            return Err(BankError::Format(FormatError::Invalid {
                path: path.display().to_string(),
                message: format!(
                    "bank format version {}, this build reads version {BANK_FORMAT_VERSION}",
                    bank.format_version
                ),
            }));
        }
        Ok(bank)
    }

    /// Ranges of the parameter table: (min, max) of mass1, mass2, spin1z, spin2z, total mass, chirp mass.
    pub fn parameter_ranges(&self) -> Option<[(f64, f64); 6]> {
        let mut r = [(f64::INFINITY, f64::NEG_INFINITY); 6];
        for t in &self.templates {
            let v = [t.mass1, t.mass2, t.spin1z, t.spin2z, t.total_mass(), chirp_mass(t.mass1, t.mass2)];
            for (slot, x) in r.iter_mut().zip(v) {
                *slot = (slot.0.min(x), slot.1.max(x));
            }
        }
        (!self.templates.is_empty()).then_some(r)
    }
}

pub(crate) use crate::io::fmt_f64;

/// Region settings as (name, value) pairs for [`Builder::arguments`].
pub(crate) fn region_arguments(r: &Region) -> Vec<(String, String)> {
    let mut a = vec![
        ("mass1-min".to_string(), fmt_f64(r.mass1.min)),
        ("mass1-max".to_string(), fmt_f64(r.mass1.max)),
        ("mass2-min".to_string(), fmt_f64(r.mass2.min)),
        ("mass2-max".to_string(), fmt_f64(r.mass2.max)),
    ];
    let mut opt = |name: &str, v: Option<f64>| {
        if let Some(v) = v {
            a.push((name.to_string(), fmt_f64(v)));
        }
    };
    opt("mtotal-min", r.mtotal.min);
    opt("mtotal-max", r.mtotal.max);
    opt("mratio-min", r.mratio.min);
    opt("mratio-max", r.mratio.max);
    opt("mchirp-min", r.mchirp.min);
    opt("mchirp-max", r.mchirp.max);
    a.push(("spin1z-min".into(), fmt_f64(r.spin1z.min)));
    a.push(("spin1z-max".into(), fmt_f64(r.spin1z.max)));
    a.push(("spin2z-min".into(), fmt_f64(r.spin2z.min)));
    a.push(("spin2z-max".into(), fmt_f64(r.spin2z.max)));
    if let Some(ns) = r.ns_spins {
        a.push(("ns-bh-boundary-mass".into(), fmt_f64(ns.boundary_mass)));
        a.push(("ns-spin-min".into(), fmt_f64(ns.spin.min)));
        a.push(("ns-spin-max".into(), fmt_f64(ns.spin.max)));
    }
    a
}

/// Match settings as (name, value) pairs for [`Builder::arguments`].
pub(crate) fn settings_arguments(s: &MatchSettings) -> Vec<(String, String)> {
    let mut a = vec![
        ("approximant".to_string(), s.approximant.name().to_string()),
        ("f-lower".to_string(), fmt_f64(s.f_lower_hz)),
        ("sample-rate".to_string(), fmt_f64(s.sample_rate_hz)),
        ("psd".to_string(), s.psd.label()),
    ];
    if let Some(f) = s.f_upper_hz {
        a.push(("f-upper".into(), fmt_f64(f)));
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chirp_times_invert() {
        for (m1, m2) in [(10.0, 5.0), (1.4, 1.3), (30.0, 29.9), (50.0, 3.0)] {
            let (t0, t3) = chirp_times(m1, m2, 15.0);
            let (a, b) = masses_from_chirp_times(t0, t3, 15.0).unwrap();
            assert!((a - m1).abs() < 1e-9 * m1 && (b - m2).abs() < 1e-9 * m1, "{m1} {m2} -> {a} {b}");
        }
        // sbank's tau0 at 40 Hz for 1.4+1.4 (compute_tau0) ≈ 25 s
        let (t0, _) = chirp_times(1.4, 1.4, 40.0);
        assert!((t0 - 25.0).abs() < 1.5);
        let (a, b) = masses_from_mchirp_eta(chirp_mass(8.0, 3.0), eta(8.0, 3.0)).unwrap();
        assert!((a - 8.0).abs() < 1e-12 && (b - 3.0).abs() < 1e-12);
        assert!(masses_from_total_eta(10.0, 0.26).is_none());
    }

    #[test]
    fn region_constraints() {
        let mut r = Region::new(
            Interval::new(1.0, 20.0),
            Interval::new(1.0, 20.0),
            Interval::new(-0.9, 0.9),
            Interval::new(-0.9, 0.9),
        );
        r.ns_spins = Some(NeutronStarSpins { boundary_mass: 3.0, spin: Interval::new(-0.05, 0.05) });
        r.mtotal = Limits { min: Some(5.0), max: Some(25.0) };
        r.mratio.max = Some(8.0);
        r.validate().unwrap();
        assert!(r.contains(&Template::new(10.0, 2.0, 0.8, 0.04)));
        assert!(!r.contains(&Template::new(10.0, 2.0, 0.8, 0.06)), "NS spin limit");
        assert!(!r.contains(&Template::new(2.0, 10.0, 0.0, 0.0)), "m1 ≥ m2");
        assert!(!r.contains(&Template::new(20.0, 2.0, 0.0, 0.0)), "q ≤ 8 and M ≤ 25");
        assert!(!r.contains(&Template::new(2.5, 2.0, 0.0, 0.0)), "M ≥ 5");
        let mut rng = Xoshiro256StarStar::seed_from_u64(3);
        let tb = r.chirp_time_box(15.0);
        for _ in 0..2000 {
            let t = r.propose(&mut rng, 15.0, &tb);
            assert!(r.contains(&t), "{t:?}");
            let u = r.draw_uniform_masses(&mut rng);
            assert!(r.contains(&u), "{u:?}");
        }
        let mut empty = r.clone();
        empty.mtotal = Limits { min: Some(100.0), max: None };
        assert!(empty.validate().is_err());
    }
}
