//! Injection sets: the eccentric, non-spinning ax signals a campaign recovers with a quasi-circular
//! bank. Only parameters are stored; waveforms are generated during the scan.
//!
//! Parameter names follow PyCBC's injection files (`pycbc_create_injections`): mass1, mass2,
//! eccentricity, mean_per_ano, coa_phase, inclination, polarization, distance, and the sky
//! position, given one of two ways:
//! - as PyCBC gives it, `ra`, `dec` (rad) and the geocentric GPS time `tc`: the detector's antenna
//!   pattern at tc ([`crate::detector`], LAL's), for the set's first detector (`detectors`, H1 when
//!   none is named);
//! - in the detector frame (θ, ϕ) of Huerta et al. 2017 Eqs. f+/fx, as `theta_det`, `phi_det`.
//!
//! With neither the signal is optimally oriented (F₊ = 1, F× = 0), as in Huerta et al. 2017.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::detector::{AntennaPattern, DetectorName};
use crate::error::FormatError;
use crate::input::{self, InputError};
use crate::io::csv::{CsvTable, CsvWriter};
use crate::io::fmt_f64;
use crate::io::native;
use crate::waveform::ax::inspiral::MAX_ECCENTRICITY;
use crate::waveform::params::{BinaryParams, DEFAULT_F_ECC_HZ};
use crate::waveform::Approximant;

pub mod apply;
#[cfg(feature = "hdf5")]
pub mod hdf5;

/// File names read and written as PyCBC-style HDF5 injection files.
pub fn is_hdf5_name(path: &Path) -> bool {
    path.extension().and_then(|e| e.to_str()).is_some_and(|e| matches!(e, "hdf" | "h5" | "hdf5"))
}

/// Native file kind and schema version of injection sets.
pub const FILE_KIND: &str = "injections";
/// Version 2 appended [`InjectionBuilder::GridAndPairs`]; version 3 added the PyCBC sky position
/// (`ra`, `dec`, `tc`), `distance`, and the set's `f_ref_hz` and `detectors`.
pub const SCHEMA_VERSION: u32 = 3;
/// Schema versions this build reads: a version-1 payload decodes unchanged as version 2, and a
/// version-2 one is converted ([`v2`]).
pub const READABLE_SCHEMA_VERSIONS: &[u32] = &[1, 2, 3];

/// One injection. Angles in rad, masses in M☉ (detector frame).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Injection {
    pub mass1: f64,
    pub mass2: f64,
    /// Orbital eccentricity e₀ at the set's `f_ecc`.
    pub eccentricity: f64,
    /// Mean anomaly l₀ at `f_ecc` (PyCBC's `mean_per_ano`).
    pub mean_per_ano: f64,
    pub coa_phase: f64,
    pub inclination: f64,
    pub polarization: f64,
    /// Detector-frame polar angle θ of the source (Huerta et al. 2017 Eq. f+); `None` with `phi_det`: optimal.
    pub theta_det: Option<f64>,
    /// Detector-frame azimuth ϕ of the source.
    pub phi_det: Option<f64>,
    /// Right ascension in rad (PyCBC's `ra`); with `dec`, the sky position PyCBC uses.
    #[serde(default)]
    pub ra: Option<f64>,
    /// Declination in rad (PyCBC's `dec`).
    #[serde(default)]
    pub dec: Option<f64>,
    /// Geocentric GPS time of coalescence in s (PyCBC's `tc`).
    #[serde(default)]
    pub tc: Option<f64>,
    /// Luminosity distance in Mpc (PyCBC's `distance`; the fitting factor does not depend on it).
    #[serde(default)]
    pub distance: Option<f64>,
}

impl Injection {
    /// A face-on, optimally oriented injection.
    pub fn optimal(mass1: f64, mass2: f64, eccentricity: f64) -> Self {
        Self {
            mass1,
            mass2,
            eccentricity,
            mean_per_ano: 0.0,
            coa_phase: 0.0,
            inclination: 0.0,
            polarization: 0.0,
            theta_det: None,
            phi_det: None,
            ra: None,
            dec: None,
            tc: None,
            distance: None,
        }
    }

    /// The fields' ranges for a signal of `approximant`: masses positive, 0 ≤ e₀ ≤ the ax model's
    /// limit (0 for a quasi-circular family), finite angles, a sky position given whole or not at all.
    pub fn validate(&self, approximant: Approximant) -> Result<(), InputError> {
        input::positive("mass1", self.mass1)?;
        input::positive("mass2", self.mass2)?;
        let e_max = if approximant.is_eccentric() { MAX_ECCENTRICITY } else { 0.0 };
        input::in_range("eccentricity", self.eccentricity, 0.0, e_max)?;
        for (name, v) in [
            ("mean_per_ano", self.mean_per_ano),
            ("coa_phase", self.coa_phase),
            ("inclination", self.inclination),
            ("polarization", self.polarization),
        ] {
            input::finite(name, v)?;
        }
        match (self.theta_det, self.phi_det) {
            (Some(t), Some(p)) => {
                input::finite("theta_det", t)?;
                input::finite("phi_det", p)?;
            }
            (None, None) => {}
            _ => {
                return Err(InputError::invalid(
                    "theta_det, phi_det",
                    format!("{:?}, {:?}", self.theta_det, self.phi_det),
                    "give both angles of the sky position or neither (optimal orientation)",
                ))
            }
        }
        match (self.ra, self.dec) {
            (Some(ra), Some(dec)) => {
                input::finite("ra", ra)?;
                input::in_range("dec", dec, -std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2)?;
                if self.theta_det.is_some() {
                    return Err(InputError::invalid(
                        "ra, dec",
                        format!("{ra}, {dec}"),
                        "the sky position is given twice (also as theta_det, phi_det): give one",
                    ));
                }
            }
            (None, None) => {}
            _ => {
                return Err(InputError::invalid(
                    "ra, dec",
                    format!("{:?}, {:?}", self.ra, self.dec),
                    "give both or neither (optimal orientation)",
                ))
            }
        }
        if let Some(tc) = self.tc {
            input::finite("tc (GPS s)", tc)?;
            // LAL's GPS times are 32-bit seconds, and its leap-second table starts at GPS 0
            input::in_range("tc (GPS s)", tc, 0.0, i32::MAX as f64)?;
        }
        if self.ra.is_some() && self.tc.is_none() {
            return Err(InputError::invalid(
                "tc",
                "missing",
                "a sky position as ra/dec needs the GPS time tc (the antenna pattern turns with the Earth)",
            ));
        }
        if let Some(d) = self.distance {
            input::positive("distance (Mpc)", d)?;
        }
        Ok(())
    }

    /// F₊, F× for this injection in the set's first detector (H1 when `meta` names none): LAL's
    /// antenna pattern at tc for a sky position given as ra/dec ([`crate::detector`]), Huerta et
    /// al. 2017 Eqs. f+/fx for one given as theta_det/phi_det, optimal when none is given.
    pub fn antenna(&self, meta: &InjectionMeta) -> Result<AntennaPattern, crate::DetectorError> {
        match (self.ra, self.dec, self.theta_det, self.phi_det) {
            (Some(ra), Some(dec), _, _) => {
                let detector = meta.detectors.first().copied().unwrap_or(DetectorName::H1).detector();
                let tc = crate::detector::GpsTime::from_seconds(self.tc.unwrap_or(0.0))?;
                detector.antenna_response_at(ra, dec, self.polarization, tc)
            }
            (_, _, Some(t), Some(p)) => Ok(AntennaPattern::from_angles(t, p, self.polarization)),
            _ => Ok(AntennaPattern::OPTIMAL),
        }
    }

    /// Waveform parameters for the ax model with the set's frequencies.
    pub fn binary_params(&self, meta: &InjectionMeta) -> BinaryParams {
        let mut p = BinaryParams::new(self.mass1, self.mass2);
        p.eccentricity = self.eccentricity;
        p.mean_per_ano = self.mean_per_ano;
        p.coa_phase = self.coa_phase;
        p.inclination = self.inclination;
        p.f_lower = meta.f_lower_hz;
        p.f_ecc = meta.f_ecc_hz;
        p.f_ref = meta.f_lower_hz;
        p
    }
}

#[cfg(not(feature = "hdf5"))]
fn no_hdf5(path: &Path) -> FormatError {
    FormatError::Invalid {
        path: path.display().to_string(),
        message: "HDF5 injection files need fitfactor built with `--features hdf5` (and the system libhdf5)".into(),
    }
}

/// How a set was made (recorded in the file so it can be reproduced).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum InjectionBuilder {
    Grid {
        mass1: Vec<f64>,
        mass2: Vec<f64>,
        eccentricity: Vec<f64>,
    },
    Random {
        spec: RandomSpec,
        seed: u64,
    },
    Imported {
        source: String,
    },
    /// The grid's pairs followed by listed (m₁, m₂) pairs in M☉ (e.g. named events), each at every
    /// eccentricity (schema version 2).
    GridAndPairs {
        mass1: Vec<f64>,
        mass2: Vec<f64>,
        pairs: Vec<[f64; 2]>,
        eccentricity: Vec<f64>,
    },
}

/// Static arguments of a set (PyCBC's `attrs['static_args']`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InjectionMeta {
    pub approximant: String,
    /// Starting GW frequency of the signals, in Hz.
    pub f_lower_hz: f64,
    /// GW frequency at which e₀ and l₀ are given, in Hz (14 Hz in the paper).
    pub f_ecc_hz: f64,
    pub builder: InjectionBuilder,
    /// PyCBC's `f_ref` in Hz, as the file gave it (the reference frequency of the phase, and of
    /// the eccentricity when a file has no `f_ecc`).
    #[serde(default)]
    pub f_ref_hz: Option<f64>,
    /// The detectors whose data the set is for (PyCBC picks them when it applies a set; here the
    /// first gives the antenna pattern of ra/dec sky positions, H1 when none is named).
    #[serde(default)]
    pub detectors: Vec<DetectorName>,
}

impl InjectionMeta {
    /// Static arguments with no f_ref and no detectors named.
    pub fn new(approximant: &str, f_lower_hz: f64, f_ecc_hz: f64, builder: InjectionBuilder) -> Self {
        Self { approximant: approximant.into(), f_lower_hz, f_ecc_hz, builder, f_ref_hz: None, detectors: Vec::new() }
    }
}

impl InjectionMeta {
    /// A known signal approximant and positive, finite f_lower and f_ecc.
    pub fn validate(&self) -> Result<Approximant, InputError> {
        let approximant: Approximant = self
            .approximant
            .parse()
            .map_err(|e: crate::WaveformError| InputError::invalid("approximant", &self.approximant, e.to_string()))?;
        input::positive("f_lower (Hz)", self.f_lower_hz)?;
        input::positive("f_ecc (Hz)", self.f_ecc_hz)?;
        if let Some(f) = self.f_ref_hz {
            input::at_least("f_ref (Hz)", f, 0.0)?;
        }
        if let Some((i, d)) = self.detectors.iter().enumerate().find(|(i, d)| self.detectors[..*i].contains(d)) {
            return Err(InputError::invalid("detectors", d.prefix(), format!("listed twice (entry {})", i + 1)));
        }
        Ok(approximant)
    }
}

/// An injection set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InjectionSet {
    pub meta: InjectionMeta,
    pub injections: Vec<Injection>,
}

/// Seeded random draws.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RandomSpec {
    pub n: usize,
    pub mass1_min: f64,
    pub mass1_max: f64,
    pub mass2_min: f64,
    pub mass2_max: f64,
    /// Draw uniformly in (M, q) instead of (m₁, m₂).
    pub uniform_in_mtotal_q: bool,
    pub mtotal_min: f64,
    pub mtotal_max: f64,
    pub q_max: f64,
    pub eccentricity_min: f64,
    pub eccentricity_max: f64,
    /// Draw the mean anomaly uniformly in [0, 2π) (else 0).
    pub random_mean_anomaly: bool,
    /// Draw isotropic orientations (else optimally oriented).
    pub random_orientation: bool,
}

impl RandomSpec {
    /// Refuse a draw that cannot work before drawing: n in 1 … what memory holds, positive finite
    /// mass bounds with min ≤ max (component masses, total mass), q_max ≥ 1, 0 ≤ e_min ≤ e_max < 1.
    /// The component-mass bounds hold in both sampling modes.
    pub fn validate(&self) -> Result<(), InputError> {
        if self.n == 0 {
            return Err(InputError::invalid("n", 0, "at least one injection"));
        }
        input::check_memory(
            "the injection set",
            self.n as u128,
            std::mem::size_of::<Injection>() as u64,
            "; lower --n or split the set",
        )?;
        for (lo_name, lo, hi_name, hi) in [
            ("mass1_min", self.mass1_min, "mass1_max", self.mass1_max),
            ("mass2_min", self.mass2_min, "mass2_max", self.mass2_max),
            ("mtotal_min", self.mtotal_min, "mtotal_max", self.mtotal_max),
        ] {
            input::at_least(lo_name, lo, 0.0)?;
            input::positive(hi_name, hi)?;
            input::ordered(lo_name, lo, hi_name, hi)?;
        }
        input::positive("mass1_min", self.mass1_min)?;
        input::positive("mass2_min", self.mass2_min)?;
        input::at_least("mratio_max", self.q_max, 1.0)?;
        input::at_least("eccentricity_min", self.eccentricity_min, 0.0)?;
        input::below("eccentricity_max", self.eccentricity_max, "a bound orbit's limit", 1.0)?;
        input::ordered("eccentricity_min", self.eccentricity_min, "eccentricity_max", self.eccentricity_max)
    }
}

/// SplitMix64 (Steele, Lea & Flood 2014): a counter-based stream, so injection i's parameters
/// depend only on (RNG seed, i) — the same set whatever the order or sharding of its generation.
fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The (m₁, m₂) pairs of a grid with m₁ ≥ m₂, m₁-major (pairs with m₁ < m₂ are skipped, not
/// swapped, so the grid has no duplicates).
fn grid_pairs(mass1: &[f64], mass2: &[f64]) -> Vec<[f64; 2]> {
    mass1.iter().flat_map(|&m1| mass2.iter().filter(move |&&m2| m2 <= m1).map(move |&m2| [m1, m2])).collect()
}

/// Uniform in [0, 1): draw `k` of injection `i` of the stream `seed`.
fn uniform(seed: u64, i: u64, k: u64) -> f64 {
    let z = splitmix64(splitmix64(splitmix64(seed) ^ i.wrapping_mul(0x2545_F491_4F6C_DD1D)) ^ k);
    (z >> 11) as f64 / (1u64 << 53) as f64
}

impl InjectionSet {
    /// Every (m₁, m₂, e₀) combination with m₁ ≥ m₂ (pairs with m₁ < m₂ are skipped, not swapped, so
    /// the set has no duplicates), optimally oriented, l₀ = 0.
    pub fn grid(mass1: &[f64], mass2: &[f64], eccentricity: &[f64], f_lower_hz: f64, f_ecc_hz: f64) -> Self {
        let builder = InjectionBuilder::Grid {
            mass1: mass1.to_vec(),
            mass2: mass2.to_vec(),
            eccentricity: eccentricity.to_vec(),
        };
        Self::of_pairs(&grid_pairs(mass1, mass2), eccentricity, f_lower_hz, f_ecc_hz, builder)
    }

    /// The [`grid`](Self::grid) followed by listed (m₁, m₂) pairs (M☉, m₁ ≥ m₂ > 0) that the grid
    /// does not already hold, each at every eccentricity: a study grid plus named systems such as
    /// GW150914-like masses. With no pairs this is the grid itself. A pair with m₂ > m₁ or a
    /// non-positive or non-finite mass is refused, not swapped.
    pub fn grid_and_pairs(
        mass1: &[f64],
        mass2: &[f64],
        pairs: &[[f64; 2]],
        eccentricity: &[f64],
        f_lower_hz: f64,
        f_ecc_hz: f64,
    ) -> Result<Self, String> {
        if pairs.is_empty() {
            return Ok(Self::grid(mass1, mass2, eccentricity, f_lower_hz, f_ecc_hz));
        }
        let mut all = grid_pairs(mass1, mass2);
        for &[m1, m2] in pairs {
            if !(m1.is_finite() && m2.is_finite() && m2 > 0.0) {
                return Err(format!("pair {m1}:{m2}: masses must be positive and finite"));
            }
            if m2 > m1 {
                return Err(format!("pair {m1}:{m2} has mass2 > mass1: list the heavier body first ({m2}:{m1})"));
            }
            if !all.contains(&[m1, m2]) {
                all.push([m1, m2]);
            }
        }
        let builder = InjectionBuilder::GridAndPairs {
            mass1: mass1.to_vec(),
            mass2: mass2.to_vec(),
            pairs: pairs.to_vec(),
            eccentricity: eccentricity.to_vec(),
        };
        Ok(Self::of_pairs(&all, eccentricity, f_lower_hz, f_ecc_hz, builder))
    }

    /// Every (pair, e₀), pair-major, optimally oriented, l₀ = 0.
    fn of_pairs(
        pairs: &[[f64; 2]],
        eccentricity: &[f64],
        f_lower_hz: f64,
        f_ecc_hz: f64,
        builder: InjectionBuilder,
    ) -> Self {
        let injections = pairs
            .iter()
            .flat_map(|&[m1, m2]| eccentricity.iter().map(move |&e| Injection::optimal(m1, m2, e)))
            .collect();
        Self { meta: InjectionMeta::new("ax", f_lower_hz, f_ecc_hz, builder), injections }
    }

    /// Seeded random draws (rejection sampling on the mass constraints, deterministic per index).
    pub fn random(spec: &RandomSpec, seed: u64, f_lower_hz: f64, f_ecc_hz: f64) -> Result<Self, String> {
        spec.validate().map_err(|e| e.to_string())?;
        let two_pi = 2.0 * std::f64::consts::PI;
        let mut injections = Vec::with_capacity(spec.n);
        for i in 0..spec.n as u64 {
            let mut found = None;
            for attempt in 0..10_000u64 {
                let u = |k: u64| uniform(seed, i, attempt * 16 + k);
                let (m1, m2) = if spec.uniform_in_mtotal_q {
                    let m = spec.mtotal_min + (spec.mtotal_max - spec.mtotal_min) * u(0);
                    let q = 1.0 + (spec.q_max - 1.0) * u(1);
                    (m * q / (1.0 + q), m / (1.0 + q))
                } else {
                    let a = spec.mass1_min + (spec.mass1_max - spec.mass1_min) * u(0);
                    let b = spec.mass2_min + (spec.mass2_max - spec.mass2_min) * u(1);
                    (a.max(b), a.min(b))
                };
                let ok_m1 = (spec.mass1_min..=spec.mass1_max).contains(&m1);
                let ok_m2 = (spec.mass2_min..=spec.mass2_max).contains(&m2);
                if ok_m1 && ok_m2 && m1 / m2 <= spec.q_max && (spec.mtotal_min..=spec.mtotal_max).contains(&(m1 + m2)) {
                    let e = spec.eccentricity_min + (spec.eccentricity_max - spec.eccentricity_min) * u(2);
                    let mut inj = Injection::optimal(m1, m2, e);
                    if spec.random_mean_anomaly {
                        inj.mean_per_ano = two_pi * u(3);
                    }
                    if spec.random_orientation {
                        inj.coa_phase = two_pi * u(4);
                        inj.inclination = (1.0 - 2.0 * u(5)).acos();
                        inj.polarization = two_pi * u(6);
                        inj.theta_det = Some((1.0 - 2.0 * u(7)).acos());
                        inj.phi_det = Some(two_pi * u(8));
                    }
                    found = Some(inj);
                    break;
                }
            }
            injections.push(found.ok_or_else(|| {
                format!("injection {i}: no draw satisfied the mass constraints in 10000 tries (empty region?)")
            })?);
        }
        Ok(Self {
            meta: InjectionMeta::new("ax", f_lower_hz, f_ecc_hz, InjectionBuilder::Random { spec: spec.clone(), seed }),
            injections,
        })
    }

    /// Every field of the set in range ([`InjectionMeta::validate`], [`Injection::validate`]); the
    /// error names the injection's index.
    /// The first injection its signal model refuses (its physical range; the sample rate is the
    /// scan's, so the length check is left out), with the model's error.
    pub fn check_models(&self) -> Result<(), (usize, crate::WaveformError)> {
        let approximant: Approximant = match self.meta.approximant.parse() {
            Ok(a) => a,
            Err(e) => return Err((0, e)),
        };
        for (i, inj) in self.injections.iter().enumerate() {
            crate::waveform::conditioning::check_params(approximant, &inj.binary_params(&self.meta), 1.0)
                .map_err(|e| (i, e))?;
        }
        Ok(())
    }

    pub fn validate(&self) -> Result<(), InputError> {
        let approximant = self.meta.validate()?;
        for (i, inj) in self.injections.iter().enumerate() {
            inj.validate(approximant).map_err(|e| e.at(format!("injection {i}")))?;
        }
        Ok(())
    }

    pub fn len(&self) -> usize {
        self.injections.len()
    }
    pub fn is_empty(&self) -> bool {
        self.injections.is_empty()
    }

    /// Write the native file (versioned header, atomic).
    pub fn write(&self, path: &Path) -> Result<(), FormatError> {
        native::write(path, FILE_KIND, SCHEMA_VERSION, self)
    }

    /// Read a native file, a CSV written by [`Self::write_csv`], or (with the `hdf5` feature) a
    /// PyCBC-style HDF5 file (`.hdf`, `.h5`, `.hdf5`), by extension.
    /// Every set read is validated ([`Self::validate`]): a field out of range is refused with the
    /// file, the injection's index (its line, for CSV) and the limit.
    pub fn read(path: &Path) -> Result<Self, FormatError> {
        Self::read_noting(path).map(|(set, _)| set)
    }

    /// [`Self::read`], with notes on how the file was read for the user (an HDF5 file's f_ecc
    /// taken from PyCBC's f_ref).
    pub fn read_noting(path: &Path) -> Result<(Self, Vec<String>), FormatError> {
        let (set, notes): (Self, Vec<String>) = match path.extension().and_then(|e| e.to_str()) {
            Some("csv") => (Self::read_csv(path)?, Vec::new()),
            _ if is_hdf5_name(path) => {
                #[cfg(feature = "hdf5")]
                {
                    hdf5::read_noting(path)?
                }
                #[cfg(not(feature = "hdf5"))]
                return Err(no_hdf5(path));
            }
            _ => (
                native::read_migrating(path, FILE_KIND, READABLE_SCHEMA_VERSIONS, |version, payload| match version {
                    1 | 2 => native::decode_payload::<v2::InjectionSet>(payload).map(Self::from),
                    _ => native::decode_payload(payload),
                })?,
                Vec::new(),
            ),
        };
        set.validate()
            .map_err(|e| FormatError::Invalid { path: path.display().to_string(), message: e.to_string() })?;
        Ok((set, notes))
    }

    /// Read a PyCBC-style HDF5 injection file (module `hdf5`; needs the `hdf5` feature).
    pub fn read_hdf5(path: &Path) -> Result<Self, FormatError> {
        #[cfg(feature = "hdf5")]
        return hdf5::read(path);
        #[cfg(not(feature = "hdf5"))]
        Err(no_hdf5(path))
    }

    /// Write a PyCBC-style HDF5 injection file (module `hdf5`; needs the `hdf5` feature).
    pub fn write_hdf5(&self, path: &Path) -> Result<(), FormatError> {
        #[cfg(feature = "hdf5")]
        return hdf5::write(self, path);
        #[cfg(not(feature = "hdf5"))]
        {
            let _ = self;
            Err(no_hdf5(path))
        }
    }

    /// CSV columns of [`Self::write_csv`] for a set without PyCBC sky positions.
    pub const CSV_HEADER: &'static str =
        "mass1,mass2,eccentricity,mean_per_ano,coa_phase,inclination,polarization,theta_det,phi_det";
    /// The columns a set with PyCBC sky positions adds (in this order, after [`Self::CSV_HEADER`]).
    pub const CSV_SKY_COLUMNS: &'static str = "ra,dec,tc,distance";

    /// Any injection with a field of schema 3 (ra, dec, tc, distance).
    fn has_sky_fields(&self) -> bool {
        self.injections.iter().any(|i| i.ra.is_some() || i.dec.is_some() || i.tc.is_some() || i.distance.is_some())
    }

    /// One row per injection (`nan` for an absent value), full f64 precision, with the sky
    /// columns when the set has them; the static arguments (f_ref and the detectors when the set
    /// has them) in a `#` comment line.
    pub fn write_csv(&self, path: &Path) -> Result<(), FormatError> {
        let p = path.display().to_string();
        let mut comment = format!(
            "fitfactor injections: approximant={} f_lower={} f_ecc={}",
            self.meta.approximant, self.meta.f_lower_hz, self.meta.f_ecc_hz
        );
        if let Some(f) = self.meta.f_ref_hz {
            comment += &format!(" f_ref={f}");
        }
        if !self.meta.detectors.is_empty() {
            let d: Vec<&str> = self.meta.detectors.iter().map(|d| d.prefix()).collect();
            comment += &format!(" detectors={}", d.join(","));
        }
        let sky = self.has_sky_fields();
        let mut header: Vec<&str> = Self::CSV_HEADER.split(',').collect();
        if sky {
            header.extend(Self::CSV_SKY_COLUMNS.split(','));
        }
        let mut w = CsvWriter::new(&[comment], &header);
        for i in &self.injections {
            let o = |x: Option<f64>| x.map(fmt_f64).unwrap_or_else(|| "nan".into());
            let mut row = vec![
                fmt_f64(i.mass1),
                fmt_f64(i.mass2),
                fmt_f64(i.eccentricity),
                fmt_f64(i.mean_per_ano),
                fmt_f64(i.coa_phase),
                fmt_f64(i.inclination),
                fmt_f64(i.polarization),
                o(i.theta_det),
                o(i.phi_det),
            ];
            if sky {
                row.extend([o(i.ra), o(i.dec), o(i.tc), o(i.distance)]);
            }
            w.row(row);
        }
        native::write_atomic(path, &w.into_bytes())
            .map_err(|e| FormatError::Invalid { path: p, message: e.to_string() })
    }

    /// Read the CSV layout of [`Self::write_csv`] (the header must match).
    pub fn read_csv(path: &Path) -> Result<Self, FormatError> {
        let p = path.display().to_string();
        let textual = crate::io::read_input_text(path)?;
        // the family of `meta.approximant`, parsed where the header comment gives it
        let mut approximant = Approximant::Ax;
        let mut meta = InjectionMeta::new(
            "ax",
            crate::waveform::params::DEFAULT_F_LOWER_HZ,
            DEFAULT_F_ECC_HZ,
            InjectionBuilder::Imported { source: p.clone() },
        );
        // the static arguments, from the `#` comment lines (given once)
        let mut meta_line: Option<usize> = None;
        for (n, line) in textual.lines().enumerate() {
            let Some(c) = line.trim().strip_prefix('#') else { continue };
            let malformed = |message: String| FormatError::Malformed { path: p.clone(), line: n + 1, message };
            if c.split_whitespace().any(|kv| {
                ["f_lower=", "f_ecc=", "approximant=", "f_ref=", "detectors="].iter().any(|k| kv.starts_with(k))
            }) {
                if let Some(first) = meta_line {
                    return Err(malformed(format!(
                        "a second line of static arguments (the first is line {first}): give them once"
                    )));
                }
                meta_line = Some(n + 1);
            }
            let number = |key: &str, v: &str| {
                v.parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite() && *x > 0.0)
                    .ok_or_else(|| malformed(format!("{key}={v}: expected a positive number of Hz")))
            };
            for kv in c.split_whitespace() {
                match kv.split_once('=') {
                    Some(("f_lower", v)) => meta.f_lower_hz = number("f_lower", v)?,
                    Some(("f_ecc", v)) => meta.f_ecc_hz = number("f_ecc", v)?,
                    Some(("f_ref", v)) => meta.f_ref_hz = Some(number("f_ref", v)?),
                    Some(("detectors", v)) => {
                        meta.detectors = v
                            .split(',')
                            .map(|d| d.parse::<DetectorName>())
                            .collect::<Result<_, _>>()
                            .map_err(|e| malformed(e.to_string()))?
                    }
                    Some(("approximant", v)) => {
                        approximant = v.parse().map_err(|e: crate::WaveformError| malformed(e.to_string()))?;
                        meta.approximant = v.to_string()
                    }
                    _ => {}
                }
            }
        }
        let table = CsvTable::parse(&textual, &p)?;
        let with_sky = format!("{},{}", Self::CSV_HEADER, Self::CSV_SKY_COLUMNS);
        let sky = table.header.join(",") == with_sky;
        if !sky && table.header.join(",") != Self::CSV_HEADER {
            return Err(FormatError::Malformed {
                path: p,
                line: table.header_line,
                message: format!("expected the header '{}' or '{with_sky}'", Self::CSV_HEADER),
            });
        }
        let n_columns = table.header.len();
        let mut injections = Vec::with_capacity(table.records.len());
        for (line, fields) in &table.records {
            let malformed = |message: String| FormatError::Malformed { path: p.clone(), line: *line, message };
            if fields.len() != n_columns {
                return Err(malformed(format!("expected {n_columns} columns, found {}", fields.len())));
            }
            let columns = &table.header;
            let v = fields
                .iter()
                .zip(columns.iter())
                .map(|(f, name)| f.parse::<f64>().map_err(|_| malformed(format!("{name} = '{f}' is not a number"))))
                .collect::<Result<Vec<f64>, _>>()?;
            let opt = |x: f64| if x.is_nan() { None } else { Some(x) };
            let inj = Injection {
                mass1: v[0],
                mass2: v[1],
                eccentricity: v[2],
                mean_per_ano: v[3],
                coa_phase: v[4],
                inclination: v[5],
                polarization: v[6],
                theta_det: opt(v[7]),
                phi_det: opt(v[8]),
                ra: if sky { opt(v[9]) } else { None },
                dec: if sky { opt(v[10]) } else { None },
                tc: if sky { opt(v[11]) } else { None },
                distance: if sky { opt(v[12]) } else { None },
            };
            inj.validate(approximant).map_err(|e| malformed(e.to_string()))?;
            injections.push(inj);
        }
        Ok(Self { meta, injections })
    }
}

/// Mixed into the RNG seed of sky draws, so they never share a stream with the mass draws.
const SKY_STREAM_SALT: u64 = 0x5EED_0F5C_7000_0001;

/// How [`InjectionSet::place_on_sky`] places the injections.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SkyPlacement {
    /// Every injection at (ra, dec) in rad, with its own polarization kept.
    Fixed { ra_rad: f64, dec_rad: f64 },
    /// Isotropic: ra uniform in [0, 2π), sin(dec) uniform in [−1, 1], polarization uniform in
    /// [0, 2π), drawn per injection index from the RNG seed (the same whatever the order).
    Isotropic { seed: u64 },
}

/// Where a set's injections are in detector data ([`InjectionSet::place_on_sky`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SkySettings {
    pub placement: SkyPlacement,
    /// Geocentric GPS time of coalescence of every injection, s (PyCBC's `tc`).
    pub tc_gps_s: f64,
    /// Luminosity distance in Mpc.
    pub distance_mpc: f64,
    /// The detectors the set is for (the first gives the scan's antenna pattern).
    pub detectors: Vec<DetectorName>,
}

impl InjectionSet {
    /// Give every injection a sky position as PyCBC does (ra, dec, tc, distance), replacing a
    /// detector-frame one; the result is validated (tc a GPS time LAL handles, |dec| ≤ π/2).
    pub fn place_on_sky(&mut self, sky: &SkySettings) -> Result<(), InputError> {
        let two_pi = 2.0 * std::f64::consts::PI;
        for (i, inj) in self.injections.iter_mut().enumerate() {
            let (ra, dec) = match sky.placement {
                SkyPlacement::Fixed { ra_rad, dec_rad } => (ra_rad, dec_rad),
                SkyPlacement::Isotropic { seed } => {
                    // a stream of its own: not one the mass draws of `random` use with the same seed
                    let u = |k: u64| uniform(seed ^ SKY_STREAM_SALT, i as u64, k);
                    inj.polarization = two_pi * u(2);
                    (two_pi * u(0), (2.0 * u(1) - 1.0).asin())
                }
            };
            inj.ra = Some(ra);
            inj.dec = Some(dec);
            inj.theta_det = None;
            inj.phi_det = None;
            inj.tc = Some(sky.tc_gps_s);
            inj.distance = Some(sky.distance_mpc);
        }
        self.meta.detectors = sky.detectors.clone();
        self.validate()
    }

    /// The content hash a run records for this set: that of its schema-2 form when it has none of
    /// the fields schema 3 added (so the runs recorded before keep their identity), of the set
    /// itself otherwise.
    pub fn content_hash(&self) -> String {
        match v2::InjectionSet::try_from(self) {
            Ok(old) => crate::campaign::content_hash(&old),
            Err(()) => crate::campaign::content_hash(self),
        }
    }

    /// Every injection with a sky position given as ra/dec (and tc).
    pub fn has_sky_positions(&self) -> bool {
        !self.injections.is_empty() && self.injections.iter().all(|i| i.ra.is_some())
    }
}

/// The schema-2 layout (also what schema 1 decodes as), read and converted.
pub mod v2 {
    use serde::{Deserialize, Serialize};

    use super::InjectionBuilder;

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct Injection {
        pub mass1: f64,
        pub mass2: f64,
        pub eccentricity: f64,
        pub mean_per_ano: f64,
        pub coa_phase: f64,
        pub inclination: f64,
        pub polarization: f64,
        pub theta_det: Option<f64>,
        pub phi_det: Option<f64>,
    }

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct InjectionMeta {
        pub approximant: String,
        pub f_lower_hz: f64,
        pub f_ecc_hz: f64,
        pub builder: InjectionBuilder,
    }

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct InjectionSet {
        pub meta: InjectionMeta,
        pub injections: Vec<Injection>,
    }

    impl From<InjectionSet> for super::InjectionSet {
        fn from(s: InjectionSet) -> Self {
            let m = s.meta;
            Self {
                meta: super::InjectionMeta::new(&m.approximant, m.f_lower_hz, m.f_ecc_hz, m.builder),
                injections: s
                    .injections
                    .into_iter()
                    .map(|i| super::Injection {
                        mean_per_ano: i.mean_per_ano,
                        coa_phase: i.coa_phase,
                        inclination: i.inclination,
                        polarization: i.polarization,
                        theta_det: i.theta_det,
                        phi_det: i.phi_det,
                        ..super::Injection::optimal(i.mass1, i.mass2, i.eccentricity)
                    })
                    .collect(),
            }
        }
    }

    /// The schema-2 form of a set that has none of the fields schema 3 added.
    impl TryFrom<&super::InjectionSet> for InjectionSet {
        type Error = ();
        fn try_from(s: &super::InjectionSet) -> Result<Self, ()> {
            let m = &s.meta;
            if m.f_ref_hz.is_some() || !m.detectors.is_empty() {
                return Err(());
            }
            let injections = s
                .injections
                .iter()
                .map(|i| {
                    if i.ra.is_some() || i.dec.is_some() || i.tc.is_some() || i.distance.is_some() {
                        return Err(());
                    }
                    Ok(Injection {
                        mass1: i.mass1,
                        mass2: i.mass2,
                        eccentricity: i.eccentricity,
                        mean_per_ano: i.mean_per_ano,
                        coa_phase: i.coa_phase,
                        inclination: i.inclination,
                        polarization: i.polarization,
                        theta_det: i.theta_det,
                        phi_det: i.phi_det,
                    })
                })
                .collect::<Result<Vec<_>, ()>>()?;
            let meta = InjectionMeta {
                approximant: m.approximant.clone(),
                f_lower_hz: m.f_lower_hz,
                f_ecc_hz: m.f_ecc_hz,
                builder: m.builder.clone(),
            };
            Ok(Self { meta, injections })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_skips_m2_above_m1() {
        let s = InjectionSet::grid(&[5.0, 10.0], &[5.0, 10.0], &[0.0, 0.1, 0.2], 15.0, 14.0);
        assert_eq!(s.len(), 3 * 3);
        assert!(s.injections.iter().all(|i| i.mass1 >= i.mass2));
    }

    #[test]
    fn listed_pairs_follow_the_grid_once_each() {
        let s = InjectionSet::grid_and_pairs(
            &[5.0, 10.0],
            &[5.0, 10.0],
            &[[36.0, 29.0], [10.0, 5.0], [80.0 / 9.0, 10.0 / 9.0]],
            &[0.0, 0.1],
            15.0,
            14.0,
        )
        .unwrap();
        let masses: Vec<[f64; 2]> = s.injections.iter().step_by(2).map(|i| [i.mass1, i.mass2]).collect();
        assert_eq!(masses, vec![[5.0, 5.0], [10.0, 5.0], [10.0, 10.0], [36.0, 29.0], [80.0 / 9.0, 10.0 / 9.0]]);
        assert_eq!(s.len(), 5 * 2);
        assert_eq!(s.injections[7].eccentricity, 0.1);
        let plain = InjectionSet::grid(&[5.0, 10.0], &[5.0, 10.0], &[0.0, 0.1], 15.0, 14.0);
        assert_eq!(s.injections[..6], plain.injections[..]);
        assert_eq!(
            InjectionSet::grid_and_pairs(&[5.0, 10.0], &[5.0, 10.0], &[], &[0.0, 0.1], 15.0, 14.0).unwrap(),
            plain
        );
        let swapped = InjectionSet::grid_and_pairs(&[], &[], &[[1.25, 8.75]], &[0.0], 15.0, 14.0).unwrap_err();
        assert!(swapped.contains("mass2 > mass1") && swapped.contains("8.75:1.25"), "{swapped}");
        assert!(InjectionSet::grid_and_pairs(&[], &[], &[[5.0, 0.0]], &[0.0], 15.0, 14.0).is_err());
        assert!(InjectionSet::grid_and_pairs(&[], &[], &[[f64::NAN, 1.0]], &[0.0], 15.0, 14.0).is_err());
    }

    /// A file written with schema version 1 (before `GridAndPairs`) still reads; a future version
    /// is refused with both readable versions named.
    #[test]
    fn schema_version_one_files_still_read() {
        let dir = std::env::temp_dir().join(format!("ff-inj-v1-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let s = InjectionSet::grid(&[5.0, 10.0], &[5.0], &[0.0, 0.1], 15.0, 14.0);
        let p = dir.join("v1.ffi");
        let old = v2::InjectionSet::try_from(&s).unwrap();
        native::write(&p, FILE_KIND, 1, &old).unwrap();
        assert_eq!(InjectionSet::read(&p).unwrap(), s);
        native::write(&p, FILE_KIND, 2, &old).unwrap();
        assert_eq!(InjectionSet::read(&p).unwrap(), s);
        assert_eq!(s.content_hash(), crate::campaign::content_hash(&old), "the identity of earlier runs kept");
        native::write(&p, FILE_KIND, 4, &s).unwrap();
        let e = InjectionSet::read(&p).unwrap_err().to_string();
        assert!(e.contains("schema version 4"), "{e}");
        let listed = InjectionSet::grid_and_pairs(&[5.0], &[5.0], &[[36.0, 29.0]], &[0.2], 15.0, 14.0).unwrap();
        listed.write(&p).unwrap();
        assert_eq!(InjectionSet::read(&p).unwrap(), listed);
    }

    #[test]
    fn random_draws_are_deterministic_and_constrained() {
        let spec = RandomSpec {
            n: 200,
            mass1_min: 5.0,
            mass1_max: 50.0,
            mass2_min: 5.0,
            mass2_max: 50.0,
            uniform_in_mtotal_q: false,
            mtotal_min: 10.0,
            mtotal_max: 60.0,
            q_max: 8.0,
            eccentricity_min: 0.0,
            eccentricity_max: 0.3,
            random_mean_anomaly: true,
            random_orientation: true,
        };
        let a = InjectionSet::random(&spec, 7, 15.0, 14.0).unwrap();
        let b = InjectionSet::random(&spec, 7, 15.0, 14.0).unwrap();
        let c = InjectionSet::random(&spec, 8, 15.0, 14.0).unwrap();
        assert_eq!(a, b);
        assert_ne!(a, c);
        for i in &a.injections {
            assert!(i.mass1 >= i.mass2 && i.mass1 / i.mass2 <= 8.0 && (10.0..=60.0).contains(&(i.mass1 + i.mass2)));
            assert!((0.0..=0.3).contains(&i.eccentricity));
        }
        // a prefix of a longer set is the shorter set (counter-based stream)
        let short = InjectionSet::random(&RandomSpec { n: 50, ..spec.clone() }, 7, 15.0, 14.0).unwrap();
        assert_eq!(short.injections[..], a.injections[..50]);
    }

    #[test]
    fn native_and_csv_round_trips() {
        let dir = std::env::temp_dir().join(format!("ff-inj-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut s = InjectionSet::grid(&[5.0, 10.0], &[5.0], &[0.0, 0.1], 15.0, 14.0);
        s.injections[1].theta_det = Some(0.3);
        s.injections[1].phi_det = Some(1.1);
        s.injections[1].mean_per_ano = 1.0 / 3.0;
        let p = dir.join("inj.ffi");
        s.write(&p).unwrap();
        assert_eq!(InjectionSet::read(&p).unwrap(), s);
        let c = dir.join("inj.csv");
        s.write_csv(&c).unwrap();
        let back = InjectionSet::read(&c).unwrap();
        assert_eq!(back.injections, s.injections);
        assert_eq!((back.meta.f_lower_hz, back.meta.f_ecc_hz), (15.0, 14.0));
        // a bad row is named by its line in the file, comment lines counted
        let text = std::fs::read_to_string(&c).unwrap();
        let mut lines: Vec<&str> = text.lines().collect();
        assert!(lines[0].starts_with('#') && lines[1] == InjectionSet::CSV_HEADER);
        let bad = lines[4].replacen("10.0", "-10.0", 1);
        lines[4] = &bad;
        std::fs::write(&c, lines.join("\n") + "\n").unwrap();
        let e = InjectionSet::read(&c).unwrap_err().to_string();
        assert!(e.contains("line 5") && e.contains("mass1"), "{e}");
    }
}
