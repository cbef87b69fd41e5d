//! Campaigns: every injection of a set against a quasi-circular bank, each yielding its fitting
//! factor (Huerta et al. 2017 Eq. ff), the best template and its χ_eff (Huerta et al. 2017 Eq. chi_eff), t_c, φ_c and σ — with
//! checkpoints that survive any interruption, deterministic shards, and exact merges.
//!
//! - [`scan`]: the engine ([`scan::run_scan`]).
//! - [`checkpoint`]: the append-only, checksummed record log.
//! - [`refine`]: the continuous maximisation beyond the bank (`--refine`).
//! - [`results`]: result records, the results table (CSV), summary statistics and the merge.

pub mod checkpoint;
pub mod config;
pub mod refine;
pub mod results;
pub mod scan;

use serde::{Deserialize, Serialize};

use crate::input::{self, InputError};
use crate::psd::PsdSpec;
use crate::waveform::Approximant;

/// The bank's template type: component masses in M☉ and aligned spins.
pub use crate::bank::Template;

/// A deterministic partition of the injections: shard `index` of `count` takes injections i with
/// i mod count = index.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Parse `K/N` (0 ≤ K < N).
    pub fn parse(s: &str) -> Result<Self, InputError> {
        let bad = |message: String| InputError::invalid("--shard", s, message);
        let (k, n) = s.split_once('/').ok_or_else(|| bad("not of the form K/N".into()))?;
        let index: usize = k.trim().parse().map_err(|_| bad(format!("the shard index '{k}' is not an integer")))?;
        let count: usize = n.trim().parse().map_err(|_| bad(format!("the shard count '{n}' is not an integer")))?;
        if count == 0 || index >= count {
            return Err(bad("need 0 ≤ K < N".into()));
        }
        Ok(Self { index, count })
    }

    pub fn contains(&self, injection_index: usize) -> bool {
        injection_index % self.count == self.index
    }
}

/// Everything that determines a scan's numbers (recorded in checkpoints and results; merges refuse
/// to combine runs whose settings differ).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScanSettings {
    pub psd: PsdSpec,
    /// Lower cutoff of the overlap integral in Hz.
    pub f_lower_hz: f64,
    /// Upper cutoff in Hz (`None`: Nyquist).
    pub f_upper_hz: Option<f64>,
    /// Sample rate of the analysis grid in Hz.
    pub sample_rate_hz: f64,
    /// Template approximant.
    pub template_approximant: Approximant,
    /// Pre-filter: candidates have |𝓜_t/𝓜_s − 1| ≤ this (widened ×2 until a candidate is found).
    pub mchirp_window: f64,
    /// Filter the whole bank (no pre-filter). The analysis grid is still set by the pre-filter's
    /// window, and the window's best screened templates are among those re-evaluated exactly, so an
    /// exhaustive FF differs from the pre-filtered one only where a template outside the window wins.
    pub exhaustive: bool,
    /// Number of best screened candidates re-evaluated with the exact peak refinement.
    pub exact_top: usize,
    /// Continue from the best templates with a continuous maximisation over (m₁, m₂, χ₁, χ₂).
    pub refine: bool,
}

impl Default for ScanSettings {
    fn default() -> Self {
        Self {
            psd: PsdSpec::AligoZeroDetHighPower,
            f_lower_hz: 15.0,
            f_upper_hz: None,
            sample_rate_hz: 8192.0,
            template_approximant: Approximant::IMRPhenomD,
            mchirp_window: 0.3,
            exhaustive: false,
            exact_top: 4,
            refine: false,
        }
    }
}

/// Highest analysis sample rate, Hz (2¹⁸: sixteen times LIGO's 16 384 Hz data).
pub const MAX_SAMPLE_RATE_HZ: f64 = 262_144.0;

/// Most candidates re-evaluated exactly per injection (`exact_top`).
pub const MAX_EXACT_TOP: usize = 10_000;

impl ScanSettings {
    /// Refuse run-wide settings that cannot work, before any injection is attempted: f_lower and
    /// the sample rate positive, f_lower below f_upper, f_upper at or below Nyquist, a
    /// quasi-circular frequency-domain template family, a positive chirp-mass window, and
    /// 1 ≤ exact_top ≤ [`MAX_EXACT_TOP`].
    pub fn validate(&self) -> Result<(), InputError> {
        input::positive("f_lower (Hz)", self.f_lower_hz)?;
        let nyquist = input::positive("sample_rate (Hz)", self.sample_rate_hz)? / 2.0;
        input::at_most("sample_rate (Hz)", self.sample_rate_hz, MAX_SAMPLE_RATE_HZ)?;
        match self.f_upper_hz {
            Some(f) => {
                input::positive("f_upper (Hz)", f)?;
                if f > nyquist {
                    return Err(InputError::invalid(
                        "f_upper (Hz)",
                        input::number(f),
                        format!("must be at most Nyquist = sample_rate/2 = {}", input::number(nyquist)),
                    ));
                }
                input::below("f_lower (Hz)", self.f_lower_hz, "f_upper", f)?;
            }
            None => {
                input::below("f_lower (Hz)", self.f_lower_hz, "Nyquist = sample_rate/2", nyquist)?;
            }
        }
        if !self.template_approximant.is_frequency_domain() {
            return Err(InputError::invalid(
                "template_approximant",
                self.template_approximant,
                "templates must come from a quasi-circular frequency-domain model (IMRPhenomD, IMRPhenomXAS, TaylorF2)",
            ));
        }
        input::positive("mchirp_window", self.mchirp_window)?;
        if self.exact_top == 0 || self.exact_top > MAX_EXACT_TOP {
            return Err(InputError::invalid("exact_top", self.exact_top, format!("must be in 1 … {MAX_EXACT_TOP}")));
        }
        Ok(())
    }
}

/// The identity of a run: its settings and the content hashes of its inputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunIdentity {
    pub settings: ScanSettings,
    /// FNV-1a 64-bit hash of the encoded bank templates, hex.
    pub bank_hash: String,
    /// FNV-1a 64-bit hash of the encoded injection set, hex.
    pub injections_hash: String,
    pub n_templates: usize,
    pub n_injections: usize,
    pub shard: Shard,
    pub code_version: String,
}

pub use crate::io::fnv1a64;

/// Hex content hash of any serialisable value (through the native payload encoding).
pub fn content_hash<T: Serialize>(value: &T) -> String {
    let bytes = crate::io::native::encode_payload(value).expect("in-memory encoding cannot fail");
    crate::io::content_hash_hex(&bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_injections() {
        let shards: Vec<Shard> = (0..4).map(|k| Shard::parse(&format!("{k}/4")).unwrap()).collect();
        for i in 0..100 {
            assert_eq!(shards.iter().filter(|s| s.contains(i)).count(), 1);
        }
        assert!(Shard::parse("4/4").is_err() && Shard::parse("1/0").is_err() && Shard::parse("x").is_err());
    }

    #[test]
    fn fnv_reference_value() {
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
    }
}
