//! Detector noise power spectral densities S_n(f), one-sided, in 1/Hz.
//!
//! - [`ZdhpPsd`]: LAL's analytic aLIGO Zero-Detuned High-Power model (`aLIGOZeroDetHighPower`).
//! - [`TabulatedPsd`]: the LIGO-T0900288-v3 ZDHP design table shipped in `data/` (read as LAL's
//!   `aLIGOZeroDetHighPowerGWINC` does), the LIGO-P1200087-v18 "mid aLIGO" curves of the paper
//!   paper's Fig. nice_fig (right panel; the paper does not say whether the high or low curve, so
//!   both are offered), and user PSD/ASD files.
//!
//! The analytic model and the table are **not interchangeable**: the table/analytic ratio is 2.86
//! at 10 Hz, 0.84 at 15 Hz and ≈ 1.07 above 100 Hz (docs/equations.md §2.2), which moves
//! mismatches by ~10 % relative. Runs record which one they used.

mod table;
mod zdhp;

use std::path::PathBuf;
use std::sync::Arc;

pub use table::{Interpolation, TabulatedPsd};
pub use zdhp::ZdhpPsd;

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
        Ok(self.psd_unchecked(f_hz))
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

/// LIGO-T0900288-v3 `ZERO_DET_high_P.txt` (ASD, 9–8192 Hz, 3000 log-spaced rows), as shipped in the
/// lalsuite wheel (md5 99345f63e07233a22a9659fb6a472c48).
pub const ZDHP_TABLE_T0900288: &str = include_str!("../../data/LIGO-T0900288-v3-ZERO_DET_high_P.txt");

/// LIGO-P1200087-v18 `aLIGO_MID_HIGH.txt` (ASD, 9–8000 Hz): the "mid aLIGO" (2016–17) high curve of
/// the observing-scenarios paper (Living Rev. Rel. 19, 1 (2016)) that the paper's Fig. nice_fig (right
/// panel) uses as an O2/O3 proxy, as shipped in the lalsuite wheel.
pub const MID_HIGH_TABLE_P1200087: &str = include_str!("../../data/LIGO-P1200087-v18-aLIGO_MID_HIGH.txt");
/// LIGO-P1200087-v18 `aLIGO_MID_LOW.txt` (ASD, 9–8000 Hz): the "mid aLIGO" low curve.
pub const MID_LOW_TABLE_P1200087: &str = include_str!("../../data/LIGO-P1200087-v18-aLIGO_MID_LOW.txt");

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
}

/// Two specs are the same noise curve when they name the same model, or hold files of the same
/// content (a [`PsdSpec::HashedFile`]'s path is where it was read, not what it is: a run resumed
/// from another directory, or a shard whose copy of the file lies elsewhere, is the same run).
impl PartialEq for PsdSpec {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (
                Self::HashedFile { is_asd: a, content_hash: h, .. },
                Self::HashedFile { is_asd: b, content_hash: k, .. },
            ) => a == b && h == k,
            (Self::File { path: p, is_asd: a }, Self::File { path: q, is_asd: b }) => p == q && a == b,
            _ => std::mem::discriminant(self) == std::mem::discriminant(other),
        }
    }
}

/// Names accepted by [`PsdSpec::from_name`].
pub const PSD_NAMES: &[&str] = &[
    "aLIGOZeroDetHighPower",
    "aLIGOZeroDetHighPowerTable",
    "aLIGOZeroDetHighPowerGWINC",
    "aLIGOMidHighSensitivityP1200087",
    "aLIGOMidLowSensitivityP1200087",
];

impl PsdSpec {
    /// Parse a model name (LAL/PyCBC spelling).
    pub fn from_name(name: &str) -> Result<Self, PsdError> {
        match name {
            "aLIGOZeroDetHighPower" => Ok(Self::AligoZeroDetHighPower),
            "aLIGOZeroDetHighPowerTable" | "aLIGOZeroDetHighPowerGWINC" => Ok(Self::AligoZeroDetHighPowerTable),
            "aLIGOMidHighSensitivityP1200087" => Ok(Self::AligoMidHighSensitivityP1200087),
            "aLIGOMidLowSensitivityP1200087" => Ok(Self::AligoMidLowSensitivityP1200087),
            other => Err(PsdError::UnknownModel(other.to_string(), PSD_NAMES.join(", "))),
        }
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
            Self::File { path, is_asd } | Self::HashedFile { path, is_asd, .. } => {
                format!("{}:{}", if *is_asd { "asd" } else { "psd" }, path.display())
            }
        }
    }

    /// Build the model.
    pub fn load(&self) -> Result<Arc<dyn PsdModel>, PsdError> {
        Ok(match self {
            Self::AligoZeroDetHighPower => Arc::new(ZdhpPsd),
            Self::AligoZeroDetHighPowerTable => Arc::new(TabulatedPsd::parse(
                ZDHP_TABLE_T0900288,
                "aLIGOZeroDetHighPowerTable (LIGO-T0900288-v3)",
                true,
                Interpolation::LalLinearFrequencyLogAsd,
            )?),
            Self::AligoMidHighSensitivityP1200087 => Arc::new(TabulatedPsd::parse(
                MID_HIGH_TABLE_P1200087,
                "aLIGOMidHighSensitivityP1200087 (LIGO-P1200087-v18)",
                true,
                Interpolation::LalLinearFrequencyLogAsd,
            )?),
            Self::AligoMidLowSensitivityP1200087 => Arc::new(TabulatedPsd::parse(
                MID_LOW_TABLE_P1200087,
                "aLIGOMidLowSensitivityP1200087 (LIGO-P1200087-v18)",
                true,
                Interpolation::LalLinearFrequencyLogAsd,
            )?),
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
    Ok(bins.map(|k| model.psd_unchecked(k as f64 * delta_f_hz)).collect())
}
