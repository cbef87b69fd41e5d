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
pub mod profile;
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
    /// How that maximisation evaluates overlaps while it searches (the FF it reports is always
    /// an exact overlap).
    pub refine_method: refine::RefineMethod,
    /// The precision of the screening stage's products and inverse FFTs (every reported
    /// overlap is the exact f64 one).
    pub screen_precision: ScreenPrecision,
}

/// The arithmetic of the screening stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum ScreenPrecision {
    /// complex64 products and inverse FFTs, as PyCBC filters ([`crate::filter::ScreenFilter`]):
    /// overlaps within [`crate::filter::screen::SCREEN_OVERLAP_TOLERANCE`] of the f64 ones, used
    /// only to rank candidates.
    #[default]
    Single,
    /// complex128 throughout.
    Double,
}

impl Default for ScanSettings {
    fn default() -> Self {
        Self {
            psd: PsdSpec::AligoZeroDetHighPower,
            f_lower_hz: 15.0,
            f_upper_hz: None,
            sample_rate_hz: crate::waveform::conditioning::DEFAULT_SAMPLE_RATE_HZ,
            template_approximant: Approximant::IMRPhenomD,
            mchirp_window: 0.3,
            exhaustive: false,
            exact_top: 4,
            refine: false,
            refine_method: refine::RefineMethod::RelativeBinning,
            screen_precision: ScreenPrecision::Single,
        }
    }
}

/// How one template is generated: its approximant and its starting frequency in Hz, which is
/// also the lower cutoff of its overlaps. PyCBC and sbank banks record both per template
/// (`approximant` and `f_lower` datasets); PyCBC's filtering takes them from there.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TemplateFamily {
    pub approximant: Approximant,
    pub f_lower_hz: f64,
}

impl std::fmt::Display for TemplateFamily {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} from {} Hz", self.approximant, self.f_lower_hz)
    }
}

/// The templates a scan filters, each with its [`TemplateFamily`]. A bank of one family (every
/// fitfactor-built bank) is [`ScanBank::uniform`]; PyCBC and sbank banks may mix approximants and
/// starting frequencies ([`ScanBank::mixed`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ScanBank {
    pub templates: Vec<Template>,
    /// The distinct families, in the order of their first template.
    families: Vec<TemplateFamily>,
    /// Per template, its index into `families`.
    family_index: Vec<usize>,
}

impl ScanBank {
    /// Every template of one family.
    pub fn uniform(templates: Vec<Template>, family: TemplateFamily) -> Self {
        let family_index = vec![0; templates.len()];
        Self { templates, families: vec![family], family_index }
    }

    /// One family per template (`per_template[i]` is template i's); `None` when the lengths
    /// differ.
    pub fn mixed(templates: Vec<Template>, per_template: &[TemplateFamily]) -> Option<Self> {
        if per_template.len() != templates.len() {
            return None;
        }
        let mut families: Vec<TemplateFamily> = Vec::new();
        let mut index_of: std::collections::HashMap<(Approximant, u64), usize> = std::collections::HashMap::new();
        let family_index = per_template
            .iter()
            .map(|f| {
                *index_of.entry((f.approximant, f.f_lower_hz.to_bits())).or_insert_with(|| {
                    families.push(*f);
                    families.len() - 1
                })
            })
            .collect();
        if families.is_empty() {
            return None;
        }
        Some(Self { templates, families, family_index })
    }

    /// The distinct families, in the order of their first template (at least one).
    pub fn families(&self) -> &[TemplateFamily] {
        &self.families
    }

    /// Index into [`Self::families`] of template `i`'s family.
    pub fn family_index(&self, i: usize) -> usize {
        self.family_index[i]
    }

    /// Template `i`'s family.
    pub fn family_of(&self, i: usize) -> TemplateFamily {
        self.families[self.family_index[i]]
    }

    pub fn is_uniform(&self) -> bool {
        self.families.len() == 1
    }

    pub fn len(&self) -> usize {
        self.templates.len()
    }

    pub fn is_empty(&self) -> bool {
        self.templates.is_empty()
    }

    /// The content hash a run records: the templates' alone for a bank of one family (so runs
    /// recorded before banks could mix families keep their identity), the templates' with each
    /// one's family otherwise.
    pub fn content_hash(&self) -> String {
        if self.is_uniform() {
            content_hash(&self.templates)
        } else {
            let per_template: Vec<TemplateFamily> = (0..self.len()).map(|i| self.family_of(i)).collect();
            content_hash(&(&self.templates, per_template))
        }
    }
}

/// f_lower in Hz of templates whose bank file records none and no `--f-lower` is given.
pub const DEFAULT_TEMPLATE_F_LOWER_HZ: f64 = 15.0;

/// How a scan chooses each template's family when it reads a bank file ([`ScanBank::from_input`]):
/// the file's own values, as PyCBC filters a bank, with the user's only where the file has none
/// or where an override is asked for.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FamilyChoice {
    /// `--template-approximant`.
    pub approximant: Option<Approximant>,
    /// `--f-lower` in Hz.
    pub f_lower_hz: Option<f64>,
    /// `--override-approximant`: every template gets `approximant`.
    pub override_approximant: bool,
    /// `--override-f-lower`: every template gets `f_lower_hz`.
    pub override_f_lower: bool,
}

/// One per-template column resolved: the file's values, the user's value where the file has
/// none (or with `force`), else `fallback`; a given value that contradicts the file is refused.
fn resolve_column<T: Copy + PartialEq + std::fmt::Display>(
    recorded: &[T],
    n: usize,
    given: Option<T>,
    force: bool,
    fallback: T,
    names: (&str, &str),
) -> Result<Vec<T>, InputError> {
    let (option, override_flag) = names;
    if force {
        let v = given.ok_or_else(|| InputError::invalid(override_flag, "set", format!("needs {option}")))?;
        return Ok(vec![v; n]);
    }
    if recorded.is_empty() {
        return Ok(vec![given.unwrap_or(fallback); n]);
    }
    if let Some(g) = given {
        if let Some(other) = recorded.iter().find(|&&r| r != g) {
            let count = recorded.iter().filter(|&&r| r == *other).count();
            return Err(InputError::invalid(
                option,
                g,
                format!(
                    "contradicts the bank, whose file gives {other} for {count} of its {} templates: omit {option} to \
                     use the bank's own values (as PyCBC does), or pass {override_flag} to use {g} for every template",
                    recorded.len()
                ),
            ));
        }
    }
    Ok(recorded.to_vec())
}

impl FamilyChoice {
    /// The family of a bank whose templates are all of `recorded` (a campaign's bank stage).
    pub fn resolve(&self, recorded: TemplateFamily) -> Result<TemplateFamily, InputError> {
        let (approximants, f_lowers) = self.resolve_columns(&[recorded.approximant], &[recorded.f_lower_hz], 1)?;
        Ok(TemplateFamily { approximant: approximants[0], f_lower_hz: f_lowers[0] })
    }

    /// The approximant and f_lower of each of `n` templates from the file's columns (empty:
    /// not recorded) and these options.
    fn resolve_columns(
        &self,
        approximants: &[Approximant],
        f_lowers_hz: &[f64],
        n: usize,
    ) -> Result<(Vec<Approximant>, Vec<f64>), InputError> {
        let approximants = resolve_column(
            approximants,
            n,
            self.approximant,
            self.override_approximant,
            Approximant::IMRPhenomD,
            ("--template-approximant", "--override-approximant"),
        )?;
        let f_lowers = resolve_column(
            f_lowers_hz,
            n,
            self.f_lower_hz,
            self.override_f_lower,
            DEFAULT_TEMPLATE_F_LOWER_HZ,
            ("--f-lower", "--override-f-lower"),
        )?;
        Ok((approximants, f_lowers))
    }
}

impl ScanBank {
    /// The templates of a bank file, each with the family the file records for it, completed and
    /// checked by `choice` ([`FamilyChoice`]).
    pub fn from_input(input: crate::bank::BankInput, choice: &FamilyChoice) -> Result<Self, InputError> {
        let n = input.templates.len();
        // the file's names, parsed unless every template gets the override
        let recorded: Vec<Approximant> = if choice.override_approximant {
            Vec::new()
        } else {
            input
                .approximant_per_template
                .iter()
                .enumerate()
                .map(|(i, name)| {
                    name.parse::<Approximant>().map_err(|e| {
                        InputError::invalid(
                            format!("template {i}'s approximant"),
                            name,
                            format!("{e}; give --template-approximant A --override-approximant to filter with A"),
                        )
                    })
                })
                .collect::<Result<_, _>>()?
        };
        let (approximants, f_lowers) = choice.resolve_columns(&recorded, &input.f_lower_per_template_hz, n)?;
        let per_template: Vec<TemplateFamily> = approximants
            .into_iter()
            .zip(f_lowers)
            .map(|(approximant, f_lower_hz)| TemplateFamily { approximant, f_lower_hz })
            .collect();
        Self::mixed(input.templates, &per_template)
            .ok_or_else(|| InputError::invalid("bank", format!("{n} templates"), "the bank has no templates"))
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

    /// Refuse a bank these settings cannot filter: its first template's family must be the
    /// settings' (`template_approximant` from `f_lower_hz`, what the run records), and every
    /// family must be a quasi-circular frequency-domain model starting below the band's top.
    pub fn check_bank(&self, bank: &ScanBank) -> Result<(), InputError> {
        let first = bank.families()[0];
        if first.approximant != self.template_approximant || first.f_lower_hz != self.f_lower_hz {
            return Err(InputError::invalid(
                "template family",
                format!("{} from {} Hz", self.template_approximant, self.f_lower_hz),
                format!("the settings must name the bank's first template's family ({first})"),
            ));
        }
        for family in bank.families() {
            let mut s = self.clone();
            s.template_approximant = family.approximant;
            s.f_lower_hz = family.f_lower_hz;
            s.validate().map_err(|e| {
                InputError::invalid("template family", family, format!("the bank's templates of this family: {e}"))
            })?;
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
