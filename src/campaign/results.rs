//! Scan results: one record per injection, the results table, summary statistics, and the exact
//! merge of shards.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{RunIdentity, Shard, Template};
use crate::error::{Bound, FormatError, WaveformError};
use crate::io::csv::CsvWriter;
use crate::io::fmt_f64;
use crate::io::native;
use crate::waveform::{chi_eff_mass_weighted, chi_pn};

/// Native file kind and schema version of a results file. Version 2 added the analysis grid's
/// frequency spacing to each recovery and typed skip reasons; version 3 the refinement method and
/// the screen's precision to the run's settings. Files of versions 1 and 2 are still read (their
/// runs refined with exact evaluations and screened in f64).
pub const FILE_KIND: &str = "scan-results";
pub const SCHEMA_VERSION: u32 = 3;

/// The best template found for one injection.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Recovery {
    /// Huerta et al. 2017 Eq. ff: max over bank templates of the overlap maximised over t_c, φ_c.
    pub fitting_factor: f64,
    /// Index of the best template in the bank.
    pub template_index: usize,
    pub template: Template,
    /// χ_eff = (m₁χ₁ + m₂χ₂)/M of the best template.
    pub chi_eff: f64,
    /// The paper's χ_eff (Eq. chi_eff, with the −38η/113 term) of the best template.
    #[serde(rename = "chi_eff_seed")] // the key of earlier versions
    pub chi_pn: f64,
    /// Time shift of the best template, s.
    pub t_c_s: f64,
    /// Phase rotation of the best template, rad.
    pub phi_c_rad: f64,
    /// σ of the signal, √(s|s) (strain normalisation at the set's distance).
    pub sigma_signal: f64,
    /// Exact overlap of the runner-up template (0 when only one candidate).
    pub runner_up_overlap: f64,
    /// Number of templates filtered.
    pub n_candidates: usize,
    /// Frequency spacing of the analysis grid the overlaps were computed on, Hz (`None` in files
    /// of schema version 1): `fitfactor match --delta-f` with it reproduces the FF.
    pub delta_f_hz: Option<f64>,
    /// The chirp-mass window used (after any widening); `None` for an exhaustive scan.
    pub mchirp_window_used: Option<f64>,
    /// The window had to be widened to find a candidate.
    pub widened: bool,
    /// With `--refine`: the bank-independent maximum from a continuous search.
    pub fitting_factor_refined: Option<f64>,
    pub template_refined: Option<Template>,
}

impl Recovery {
    /// The fitting factor to report: the refined, bank-independent one when the scan ran with
    /// `--refine` (never below the bank's), else the bank's.
    pub fn reported_fitting_factor(&self) -> f64 {
        self.fitting_factor_refined.map_or(self.fitting_factor, |r| r.max(self.fitting_factor))
    }

    /// The template behind [`Self::reported_fitting_factor`].
    pub fn reported_template(&self) -> Template {
        match (self.fitting_factor_refined, self.template_refined) {
            (Some(r), Some(t)) if r >= self.fitting_factor => t,
            _ => self.template,
        }
    }

    /// χ_eff (mass-weighted) of [`Self::reported_template`].
    pub fn reported_chi_eff(&self) -> f64 {
        let t = self.reported_template();
        chi_eff_mass_weighted(t.mass1, t.mass2, t.spin1z, t.spin2z)
    }

    /// The paper's χ_eff (Eq. chi_eff) of [`Self::reported_template`].
    pub fn reported_chi_pn(&self) -> f64 {
        let t = self.reported_template();
        chi_pn(t.mass1, t.mass2, t.spin1z, t.spin2z)
    }
}

/// What happened to one injection.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Outcome {
    Recovered(Recovery),
    /// The injection could not be analysed (e.g. eccentricity at attachment above 0.05): why,
    /// never a silent FF of 0.
    Skipped {
        reason: SkipReason,
    },
}

/// Why an injection was skipped: the typed error behind it, in a form that files can hold
/// (reports group skips by [`SkipReason::cause`]). `Display` gives the full message.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum SkipReason {
    /// No bank template within the chirp-mass window, widened as far as it goes.
    NoTemplateInWindow {
        /// The relative window after widening.
        window: f64,
        /// The signal's chirp mass, M☉.
        signal_mchirp_msun: f64,
    },
    /// The signal model refused a parameter outside its validity range
    /// ([`WaveformError::OutOfRange`]).
    OutOfRange { model: String, parameter: String, value: f64, limit: f64, bound: Bound },
    /// The signal model failed otherwise (invalid input, numerical failure, backend).
    Signal { message: String },
    /// The analysis grid or the filter could not be set up for this injection.
    Analysis { message: String },
    /// No candidate template could be generated.
    NoTemplateGenerated { n_candidates: usize },
    /// A reason recorded as text only (results files of schema version 1).
    Recorded { message: String },
}

impl SkipReason {
    /// The signal model's error.
    pub fn from_signal(e: &WaveformError) -> Self {
        match e {
            WaveformError::OutOfRange { model, parameter, value, limit, bound } => SkipReason::OutOfRange {
                model: model.to_string(),
                parameter: parameter.to_string(),
                value: *value,
                limit: *limit,
                bound: *bound,
            },
            other => SkipReason::Signal { message: other.to_string() },
        }
    }

    /// The cause without the injection's numbers, for grouping skips: e.g. "ax: eccentricity at
    /// attachment above the maximum 0.05". `None` for a reason recorded as text only.
    pub fn cause(&self) -> Option<String> {
        Some(match self {
            SkipReason::NoTemplateInWindow { .. } => "no template within the chirp-mass window".into(),
            SkipReason::OutOfRange { model, parameter, limit, bound, .. } => {
                format!("{model}: {parameter} {bound} {limit}")
            }
            SkipReason::Signal { .. } => "the signal could not be generated".into(),
            SkipReason::Analysis { .. } => "the analysis could not be set up".into(),
            SkipReason::NoTemplateGenerated { .. } => "no candidate template could be generated".into(),
            SkipReason::Recorded { .. } => return None,
        })
    }
}

impl std::fmt::Display for SkipReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SkipReason::NoTemplateInWindow { window, signal_mchirp_msun } => write!(
                f,
                "no template within a chirp-mass window of ±{window} (relative) of the signal's {signal_mchirp_msun:.4} M☉"
            ),
            SkipReason::OutOfRange { model, parameter, value, limit, bound } => {
                f.write_str(&crate::error::out_of_range_message(model, parameter, *value, *limit, *bound))
            }
            SkipReason::Signal { message } | SkipReason::Analysis { message } | SkipReason::Recorded { message } => {
                f.write_str(message)
            }
            SkipReason::NoTemplateGenerated { n_candidates } => {
                write!(f, "no template of the {n_candidates} candidates could be generated")
            }
        }
    }
}

/// One injection's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InjectionResult {
    /// Index of the injection in its set.
    pub injection_index: usize,
    pub mass1: f64,
    pub mass2: f64,
    pub eccentricity: f64,
    pub mean_per_ano: f64,
    pub outcome: Outcome,
    /// Overlaps computed for this injection (screening and exact), for pairs/s.
    pub n_overlaps: usize,
}

impl InjectionResult {
    pub fn recovery(&self) -> Option<&Recovery> {
        match &self.outcome {
            Outcome::Recovered(r) => Some(r),
            Outcome::Skipped { .. } => None,
        }
    }
}

/// A finished (or merged) scan: identity plus every injection's result, sorted by index.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScanResults {
    pub identity: RunIdentity,
    pub results: Vec<InjectionResult>,
}

/// Columns of `results.csv`.
pub const CSV_HEADER: &str = "injection_index,mass1,mass2,eccentricity,mean_per_ano,status,fitting_factor,\
template_index,template_mass1,template_mass2,template_spin1z,template_spin2z,chi_eff,chi_pn,tc,phic,sigma,\
runner_up_overlap,n_candidates,mchirp_window,widened,fitting_factor_refined,skip_reason,delta_f";

impl ScanResults {
    pub fn write(&self, path: &Path) -> Result<(), FormatError> {
        native::write(path, FILE_KIND, SCHEMA_VERSION, self)
    }

    /// Read a results file of the current schema, of version 2 (converted: the exact refinement
    /// and the f64 screen those runs used) or of version 1 (also: no grid spacing, reasons as
    /// recorded text).
    pub fn read(path: &Path) -> Result<Self, FormatError> {
        native::read_migrating(path, FILE_KIND, &[1, 2, SCHEMA_VERSION], |version, payload| match version {
            1 => native::decode_payload::<v1::ScanResults>(payload).map(ScanResults::from),
            2 => native::decode_payload::<v2::ScanResults>(payload).map(ScanResults::from),
            _ => native::decode_payload(payload),
        })
    }

    /// The per-injection table: full f64 precision (Rust's shortest round-trip form), one row per
    /// injection in index order.
    pub fn to_csv(&self) -> String {
        let header: Vec<&str> = CSV_HEADER.split(',').collect();
        let mut w = CsvWriter::new::<&str>(&[], &header);
        let opt = |x: Option<f64>| x.map(fmt_f64).unwrap_or_default();
        for r in &self.results {
            let mut row = vec![
                r.injection_index.to_string(),
                fmt_f64(r.mass1),
                fmt_f64(r.mass2),
                fmt_f64(r.eccentricity),
                fmt_f64(r.mean_per_ano),
            ];
            match &r.outcome {
                Outcome::Recovered(x) => row.extend([
                    "ok".to_string(),
                    fmt_f64(x.fitting_factor),
                    x.template_index.to_string(),
                    fmt_f64(x.template.mass1),
                    fmt_f64(x.template.mass2),
                    fmt_f64(x.template.spin1z),
                    fmt_f64(x.template.spin2z),
                    fmt_f64(x.chi_eff),
                    fmt_f64(x.chi_pn),
                    fmt_f64(x.t_c_s),
                    fmt_f64(x.phi_c_rad),
                    fmt_f64(x.sigma_signal),
                    fmt_f64(x.runner_up_overlap),
                    x.n_candidates.to_string(),
                    opt(x.mchirp_window_used),
                    x.widened.to_string(),
                    opt(x.fitting_factor_refined),
                    String::new(),
                    opt(x.delta_f_hz),
                ]),
                Outcome::Skipped { reason } => {
                    row.push("skipped".into());
                    row.extend(std::iter::repeat_n(String::new(), 16));
                    row.extend([reason.to_string(), String::new()]);
                }
            }
            w.row(row);
        }
        w.into_string()
    }

    /// Merge shards of one run: identical settings, bank and injections; every injection exactly
    /// once. The merged identity is that of the whole run (shard 0/1).
    pub fn merge(parts: Vec<ScanResults>) -> Result<ScanResults, MergeError> {
        let first_identity = parts.first().ok_or(MergeError::Nothing)?.identity.clone();
        let shard_count = first_identity.shard.count;
        let mut identity = first_identity;
        identity.shard = Shard::WHOLE;
        let mut seen_shards = Vec::new();
        let mut all = Vec::new();
        for p in parts {
            let mut id = p.identity.clone();
            if id.shard.count != shard_count {
                return Err(MergeError::ShardCounts { found: id.shard.count, first: shard_count });
            }
            seen_shards.push(id.shard.index);
            id.shard = Shard::WHOLE;
            if id != identity {
                return Err(MergeError::DifferentRuns { first: Box::new(identity), other: Box::new(id) });
            }
            all.extend(p.results);
        }
        seen_shards.sort_unstable();
        let want: Vec<usize> = (0..shard_count).collect();
        if seen_shards != want {
            return Err(MergeError::Shards { given: seen_shards, want });
        }
        all.sort_by_key(|r| r.injection_index);
        for w in all.windows(2) {
            if w[0].injection_index == w[1].injection_index {
                return Err(MergeError::Twice { injection_index: w[0].injection_index });
            }
        }
        if all.len() != identity.n_injections {
            return Err(MergeError::Count { results: all.len(), injections: identity.n_injections });
        }
        Ok(ScanResults { identity, results: all })
    }
}

/// Why shards could not be merged.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MergeError {
    #[error("nothing to merge")]
    Nothing,
    #[error("shard counts differ: {found} and {first}")]
    ShardCounts { found: usize, first: usize },
    #[error("refusing to merge different runs:\n  {first:?}\n  {other:?}\n(bank, injections or settings differ)")]
    DifferentRuns { first: Box<RunIdentity>, other: Box<RunIdentity> },
    #[error("shards {given:?} given; a complete run needs each of {want:?} once")]
    Shards { given: Vec<usize>, want: Vec<usize> },
    #[error("injection {injection_index} appears twice")]
    Twice { injection_index: usize },
    #[error("{results} results for {injections} injections")]
    Count { results: usize, injections: usize },
}

/// Summary statistics that banksim users compare across tools.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub n_injections: usize,
    pub n_recovered: usize,
    pub n_skipped: usize,
    pub n_widened: usize,
    pub ff_min: f64,
    pub ff_mean: f64,
    pub ff_median: f64,
    /// Signal recovery fraction Σ(FF σ)³ / Σσ³ (Buonanno, Chen & Vallisneri 2003; pycbc_banksim).
    pub signal_recovery_fraction: f64,
    /// Effective fitting factor, the cube root of the signal recovery fraction.
    pub effective_ff: f64,
    pub n_overlaps: usize,
}

impl Summary {
    pub fn of(results: &[InjectionResult]) -> Self {
        let rec: Vec<&Recovery> = results.iter().filter_map(|r| r.recovery()).collect();
        // the refined FF where the scan ran with --refine (`Recovery::reported_fitting_factor`)
        let mut ff: Vec<f64> = rec.iter().map(|r| r.reported_fitting_factor()).collect();
        ff.sort_by(f64::total_cmp);
        let (num, den) = rec.iter().fold((0.0, 0.0), |(n, d), r| {
            let s3 = r.sigma_signal.powi(3);
            (n + r.reported_fitting_factor().powi(3) * s3, d + s3)
        });
        let srf = if den > 0.0 { num / den } else { f64::NAN };
        Summary {
            n_injections: results.len(),
            n_recovered: rec.len(),
            n_skipped: results.len() - rec.len(),
            n_widened: rec.iter().filter(|r| r.widened).count(),
            ff_min: ff.first().copied().unwrap_or(f64::NAN),
            ff_mean: if ff.is_empty() { f64::NAN } else { ff.iter().sum::<f64>() / ff.len() as f64 },
            ff_median: if ff.is_empty() { f64::NAN } else { ff[ff.len() / 2] },
            signal_recovery_fraction: srf,
            effective_ff: srf.cbrt(),
            n_overlaps: results.iter().map(|r| r.n_overlaps).sum(),
        }
    }
}

/// The payload of schema version 2, read and converted by [`ScanResults::read`]: the settings
/// without the refinement method and the screen's precision.
mod v2 {
    use serde::Deserialize;

    use super::super::refine::RefineMethod;
    use super::super::{ScreenPrecision, Shard};
    use crate::psd::PsdSpec;
    use crate::waveform::Approximant;

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct ScanSettings {
        psd: PsdSpec,
        f_lower_hz: f64,
        f_upper_hz: Option<f64>,
        sample_rate_hz: f64,
        template_approximant: Approximant,
        mchirp_window: f64,
        exhaustive: bool,
        exact_top: usize,
        refine: bool,
    }

    #[derive(Deserialize)]
    pub struct RunIdentity {
        settings: ScanSettings,
        bank_hash: String,
        injections_hash: String,
        n_templates: usize,
        n_injections: usize,
        shard: Shard,
        code_version: String,
    }

    impl From<RunIdentity> for super::super::RunIdentity {
        fn from(old: RunIdentity) -> Self {
            let s = old.settings;
            Self {
                settings: super::super::ScanSettings {
                    psd: s.psd,
                    f_lower_hz: s.f_lower_hz,
                    f_upper_hz: s.f_upper_hz,
                    sample_rate_hz: s.sample_rate_hz,
                    template_approximant: s.template_approximant,
                    mchirp_window: s.mchirp_window,
                    exhaustive: s.exhaustive,
                    exact_top: s.exact_top,
                    refine: s.refine,
                    refine_method: RefineMethod::Exact,
                    screen_precision: ScreenPrecision::Double,
                },
                bank_hash: old.bank_hash,
                injections_hash: old.injections_hash,
                n_templates: old.n_templates,
                n_injections: old.n_injections,
                shard: old.shard,
                code_version: old.code_version,
            }
        }
    }

    #[derive(Deserialize)]
    pub struct ScanResults {
        identity: RunIdentity,
        results: Vec<super::InjectionResult>,
    }

    impl From<ScanResults> for super::ScanResults {
        fn from(old: ScanResults) -> Self {
            super::ScanResults { identity: old.identity.into(), results: old.results }
        }
    }
}

/// The payload of schema version 1, read and converted by [`ScanResults::read`].
mod v1 {
    use serde::Deserialize;

    use super::super::Template;
    use super::v2::RunIdentity;

    #[derive(Deserialize)]
    pub struct Recovery {
        fitting_factor: f64,
        template_index: usize,
        template: Template,
        chi_eff: f64,
        chi_pn: f64,
        t_c_s: f64,
        phi_c_rad: f64,
        sigma_signal: f64,
        runner_up_overlap: f64,
        n_candidates: usize,
        mchirp_window_used: Option<f64>,
        widened: bool,
        fitting_factor_refined: Option<f64>,
        template_refined: Option<Template>,
    }

    #[derive(Deserialize)]
    pub enum Outcome {
        Recovered(Recovery),
        Skipped { reason: String },
    }

    #[derive(Deserialize)]
    pub struct InjectionResult {
        injection_index: usize,
        mass1: f64,
        mass2: f64,
        eccentricity: f64,
        mean_per_ano: f64,
        outcome: Outcome,
        n_overlaps: usize,
    }

    #[derive(Deserialize)]
    pub struct ScanResults {
        identity: RunIdentity,
        results: Vec<InjectionResult>,
    }

    impl From<ScanResults> for super::ScanResults {
        fn from(old: ScanResults) -> Self {
            let results = old
                .results
                .into_iter()
                .map(|r| super::InjectionResult {
                    injection_index: r.injection_index,
                    mass1: r.mass1,
                    mass2: r.mass2,
                    eccentricity: r.eccentricity,
                    mean_per_ano: r.mean_per_ano,
                    n_overlaps: r.n_overlaps,
                    outcome: match r.outcome {
                        Outcome::Skipped { reason } => {
                            super::Outcome::Skipped { reason: super::SkipReason::Recorded { message: reason } }
                        }
                        Outcome::Recovered(x) => super::Outcome::Recovered(super::Recovery {
                            fitting_factor: x.fitting_factor,
                            template_index: x.template_index,
                            template: x.template,
                            chi_eff: x.chi_eff,
                            chi_pn: x.chi_pn,
                            t_c_s: x.t_c_s,
                            phi_c_rad: x.phi_c_rad,
                            sigma_signal: x.sigma_signal,
                            runner_up_overlap: x.runner_up_overlap,
                            n_candidates: x.n_candidates,
                            delta_f_hz: None,
                            mchirp_window_used: x.mchirp_window_used,
                            widened: x.widened,
                            fitting_factor_refined: x.fitting_factor_refined,
                            template_refined: x.template_refined,
                        }),
                    },
                })
                .collect();
            super::ScanResults { identity: old.identity.into(), results }
        }
    }
}
