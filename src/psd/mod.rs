//! Detector noise power spectral densities S_n(f), one-sided, in 1/Hz.
//!
//! - Every model LALSimulation makes from what the lalsuite wheel ships, by LAL's (= PyCBC's) names
//!   ([`PSD_NAMES`], [`LalPsd`]): its analytic formulas ([`AnalyticPsd`], built from the component
//!   noises of [`noise`]) and the LIGO documents' ASD tables it reads (embedded from `data/psd/`).
//! - [`ZdhpPsd`]: LAL's analytic aLIGO Zero-Detuned High-Power model (`aLIGOZeroDetHighPower`).
//! - [`TabulatedPsd`]: the tables, read as LAL reads them (the T0900288-v3 ZDHP design table as
//!   LAL's `aLIGOZeroDetHighPowerGWINC`, the LIGO-P1200087-v18 "mid aLIGO" curves of the paper's
//!   Fig. nice_fig, right panel; the paper does not say whether the high or low curve, so both are
//!   offered), and user PSD/ASD files.
//!
//! The analytic model and the table are **not interchangeable**: the table/analytic ratio is 2.86
//! at 10 Hz, 0.84 at 15 Hz and ≈ 1.07 above 100 Hz (docs/equations.md §2.2), which moves
//! mismatches by ~10 % relative. Runs record which one they used.

mod analytic;
mod lal;
pub mod noise;
mod table;

use std::path::PathBuf;
use std::sync::Arc;

pub use analytic::{AligoConfiguration, AnalyticPsd, NamedAnalyticPsd, ZdhpPsd};
pub use lal::{LalModel, LalPsd, LalSource, LAL_MODELS};
pub use table::{Interpolation, TabulatedPsd};

use crate::error::PsdError;

/// A one-sided noise PSD model.
pub trait PsdModel: Send + Sync {
    /// A name users recognise (LAL/PyCBC's, or the file path).
    fn name(&self) -> String;
    /// The closed range [f_min, f_max] in Hz over which the model is defined.
    fn frequency_range_hz(&self) -> (f64, f64);
    /// S_n(f) in 1/Hz without the range check.
    fn psd_unchecked(&self, f_hz: f64) -> f64;

    /// S_n(f) in 1/Hz; an error outside [`Self::frequency_range_hz`].
    fn psd(&self, f_hz: f64) -> Result<f64, PsdError> {
        let (lo, hi) = self.frequency_range_hz();
        if !(f_hz >= lo && f_hz <= hi) {
            return Err(PsdError::RangeNotCovered {
                source_name: self.name(),
                f_min_hz: lo,
                f_max_hz: hi,
                f_lower_hz: f_hz,
                f_upper_hz: f_hz,
            });
        }
        checked_value(self, f_hz, self.psd_unchecked(f_hz))
    }

    /// Check that [f_lower, f_upper] lies inside the model's range.
    fn check_covers(&self, f_lower_hz: f64, f_upper_hz: f64) -> Result<(), PsdError> {
        let (lo, hi) = self.frequency_range_hz();
        if f_lower_hz < lo || f_upper_hz > hi {
            return Err(PsdError::RangeNotCovered {
                source_name: self.name(),
                f_min_hz: lo,
                f_max_hz: hi,
                f_lower_hz,
                f_upper_hz,
            });
        }
        Ok(())
    }
}

/// A value of `model` at `f_hz`, refused unless positive and finite (LAL's analytic formulas
/// underflow or overflow far outside the band they describe; 0 or NaN is never a noise level).
fn checked_value<M: PsdModel + ?Sized>(model: &M, f_hz: f64, value: f64) -> Result<f64, PsdError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(PsdError::NotPositive { source_name: model.name(), f_hz, value })
    }
}

/// Which PSD to use, as named on the command line and recorded in run metadata.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub enum PsdSpec {
    /// LAL's analytic ZDHP model (`aLIGOZeroDetHighPower`).
    AligoZeroDetHighPower,
    /// The T0900288-v3 table, interpolated as LAL's `aLIGOZeroDetHighPowerGWINC`.
    AligoZeroDetHighPowerTable,
    /// LAL's `aLIGOMidHighSensitivityP1200087` (the P1200087 mid-high table, LAL's interpolation).
    AligoMidHighSensitivityP1200087,
    /// LAL's `aLIGOMidLowSensitivityP1200087`.
    AligoMidLowSensitivityP1200087,
    /// A two-column file; `is_asd` when its second column is the ASD (read by path: files written
    /// before [`Self::HashedFile`] existed).
    File { path: PathBuf, is_asd: bool },
    /// A two-column file identified by its content: `content_hash` is the FNV-1a hash (hex) of its
    /// bytes, so a file changed between a run and its resume, or between shards, gives a
    /// different run identity and is refused ([`Self::from_file`], [`Self::load`]).
    HashedFile { path: PathBuf, is_asd: bool, content_hash: String },
    /// Any other LALSimulation model, by LAL's name ([`LalPsd`]; serialised as the name). Last, so
    /// that the variants above keep their indices in binary checkpoints.
    Lal(LalPsd),
}

/// Two specs are the same noise curve when they name the same model (a legacy variant and the
/// [`PsdSpec::Lal`] of the same LAL model are equal), or hold files of the same content (a [`PsdSpec::HashedFile`]'s path is where it was read, not what it is: a run resumed
/// from another directory, or a shard whose copy of the file lies elsewhere, is the same run).
impl PartialEq for PsdSpec {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (
                Self::HashedFile { is_asd: a, content_hash: h, .. },
                Self::HashedFile { is_asd: b, content_hash: k, .. },
            ) => a == b && h == k,
            (Self::File { path: p, is_asd: a }, Self::File { path: q, is_asd: b }) => p == q && a == b,
            _ => match (self.lal_model(), other.lal_model()) {
                (Some(a), Some(b)) => a == b,
                _ => std::mem::discriminant(self) == std::mem::discriminant(other),
            },
        }
    }
}

/// Names accepted by [`PsdSpec::from_name`]: every LALSimulation model PyCBC lists
/// (`pycbc.psd.analytical.get_lalsim_psd_list()`), by LAL's names, LAL's deprecated spellings of
/// them, and `aLIGOZeroDetHighPowerTable` (fitfactor's older name of `aLIGOZeroDetHighPowerGWINC`).
pub const PSD_NAMES: &[&str] = lal::LAL_NAMES;

impl PsdSpec {
    /// Parse a model name (LAL/PyCBC spelling). The four models fitfactor knew first keep their
    /// own variants (run files name them so); every other name gives [`PsdSpec::Lal`].
    pub fn from_name(name: &str) -> Result<Self, PsdError> {
        match name {
            "aLIGOZeroDetHighPower" => Ok(Self::AligoZeroDetHighPower),
            "aLIGOZeroDetHighPowerTable" | "aLIGOZeroDetHighPowerGWINC" => Ok(Self::AligoZeroDetHighPowerTable),
            "aLIGOMidHighSensitivityP1200087" => Ok(Self::AligoMidHighSensitivityP1200087),
            "aLIGOMidLowSensitivityP1200087" => Ok(Self::AligoMidLowSensitivityP1200087),
            other => LalPsd::from_name(other).map(Self::Lal),
        }
    }

    /// The LAL model a named spec stands for (`None` for files).
    pub fn lal_model(&self) -> Option<LalPsd> {
        let name = match self {
            Self::AligoZeroDetHighPower => "aLIGOZeroDetHighPower",
            Self::AligoZeroDetHighPowerTable => "aLIGOZeroDetHighPowerGWINC",
            Self::AligoMidHighSensitivityP1200087 => "aLIGOMidHighSensitivityP1200087",
            Self::AligoMidLowSensitivityP1200087 => "aLIGOMidLowSensitivityP1200087",
            Self::Lal(p) => return Some(*p),
            Self::File { .. } | Self::HashedFile { .. } => return None,
        };
        LalPsd::from_name(name).ok()
    }

    /// A PSD (or, with `is_asd`, ASD) file, identified by the hash of its content.
    pub fn from_file(path: &std::path::Path, is_asd: bool) -> Result<Self, PsdError> {
        let bytes = read_psd_file(path)?;
        Ok(Self::HashedFile { path: path.to_path_buf(), is_asd, content_hash: crate::io::content_hash_hex(&bytes) })
    }

    /// A short label for metadata and reports.
    pub fn label(&self) -> String {
        match self {
            Self::AligoZeroDetHighPower => "aLIGOZeroDetHighPower".into(),
            Self::AligoZeroDetHighPowerTable => "aLIGOZeroDetHighPowerTable".into(),
            Self::AligoMidHighSensitivityP1200087 => "aLIGOMidHighSensitivityP1200087".into(),
            Self::AligoMidLowSensitivityP1200087 => "aLIGOMidLowSensitivityP1200087".into(),
            Self::Lal(p) => p.name().into(),
            Self::File { path, is_asd } | Self::HashedFile { path, is_asd, .. } => {
                format!("{}:{}", if *is_asd { "asd" } else { "psd" }, path.display())
            }
        }
    }

    /// Build the model.
    pub fn load(&self) -> Result<Arc<dyn PsdModel>, PsdError> {
        Ok(match self {
            Self::AligoZeroDetHighPower => Arc::new(ZdhpPsd),
            Self::AligoZeroDetHighPowerTable => {
                legacy_table("aLIGOZeroDetHighPowerTable (LIGO-T0900288-v3)", "aLIGOZeroDetHighPowerGWINC")?
            }
            Self::AligoMidHighSensitivityP1200087 => {
                legacy_table("aLIGOMidHighSensitivityP1200087 (LIGO-P1200087-v18)", "aLIGOMidHighSensitivityP1200087")?
            }
            Self::AligoMidLowSensitivityP1200087 => {
                legacy_table("aLIGOMidLowSensitivityP1200087 (LIGO-P1200087-v18)", "aLIGOMidLowSensitivityP1200087")?
            }
            Self::Lal(p) => p.load()?,
            Self::File { path, is_asd } => Arc::new(TabulatedPsd::from_file(path, *is_asd, Interpolation::LogLog)?),
            Self::HashedFile { path, is_asd, content_hash } => {
                let bytes = read_psd_file(path)?;
                let now = crate::io::content_hash_hex(&bytes);
                if &now != content_hash {
                    return Err(PsdError::Io {
                        path: path.display().to_string(),
                        message: format!("its content changed (hash {now}, the run was set up with {content_hash})"),
                    });
                }
                let text = crate::io::text_from_bytes(path, bytes)
                    .map_err(|e| PsdError::Io { path: path.display().to_string(), message: e.to_string() })?;
                Arc::new(TabulatedPsd::parse(&text, &path.display().to_string(), *is_asd, Interpolation::LogLog)?)
            }
        })
    }
}

/// A legacy variant's table, under the source name runs have always shown for it.
fn legacy_table(source_name: &str, lal_name: &str) -> Result<Arc<dyn PsdModel>, PsdError> {
    match LalPsd::from_name(lal_name)?.model().source {
        LalSource::Table { file, gz } => Ok(Arc::new(lal::load_table(source_name, file, gz)?)),
        LalSource::Analytic(_) => Err(lal::unknown_model(lal_name)),
    }
}

fn read_psd_file(path: &std::path::Path) -> Result<Vec<u8>, PsdError> {
    crate::io::read_input(path).map_err(|e| PsdError::Io { path: path.display().to_string(), message: e.to_string() })
}

/// S_n at bins k Δf for k in `bins` (a range of bin indices), checking that the model covers them.
pub fn psd_on_bins(model: &dyn PsdModel, delta_f_hz: f64, bins: std::ops::Range<usize>) -> Result<Vec<f64>, PsdError> {
    if bins.is_empty() {
        return Ok(Vec::new());
    }
    let f_lo = bins.start as f64 * delta_f_hz;
    let f_hi = (bins.end - 1) as f64 * delta_f_hz;
    model.check_covers(f_lo, f_hi)?;
    bins.map(|k| {
        let f = k as f64 * delta_f_hz;
        checked_value(model, f, model.psd_unchecked(f))
    })
    .collect()
}
