//! Scan results: one record per injection, the results table, summary statistics, and the exact
//! merge of shards.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{RunIdentity, Shard, Template};
use crate::error::FormatError;
use crate::io::native;
use crate::waveform::{chi_eff_mass_weighted, chi_eff_seed};

/// Native file kind and schema version of a results file.
pub const FILE_KIND: &str = "scan-results";
pub const SCHEMA_VERSION: u32 = 1;

/// The best template found for one injection.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Recovery {
    /// Seed Eq. ff: max over bank templates of the overlap maximised over t_c, φ_c.
    pub fitting_factor: f64,
    /// Index of the best template in the bank.
    pub template_index: usize,
    pub template: Template,
    /// χ_eff = (m₁χ₁ + m₂χ₂)/M of the best template.
    pub chi_eff: f64,
    /// The seed's χ_eff (Eq. chi_eff, with the −38η/113 term) of the best template.
    pub chi_eff_seed: f64,
    /// Time shift of the best template, s.
    pub t_c_s: f64,
    /// Phase rotation of the best template, rad.
    pub phi_c_rad: f64,
    /// σ of the signal, √(s|s) (strain normalisation at the set's distance).
    pub sigma_signal: f64,
    /// Overlap of the runner-up template (0 when only one candidate).
    pub runner_up_overlap: f64,
    /// Number of templates filtered.
    pub n_candidates: usize,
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

    /// The seed's χ_eff (Eq. chi_eff) of [`Self::reported_template`].
    pub fn reported_chi_eff_seed(&self) -> f64 {
        let t = self.reported_template();
        chi_eff_seed(t.mass1, t.mass2, t.spin1z, t.spin2z)
    }
}

/// What happened to one injection.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Outcome {
    Recovered(Recovery),
    /// The signal could not be generated (e.g. eccentricity at attachment above 0.05): the typed
    /// error's message, never a silent FF of 0.
    Skipped {
        reason: String,
    },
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
template_index,template_mass1,template_mass2,template_spin1z,template_spin2z,chi_eff,chi_eff_seed,tc,phic,sigma,\
runner_up_overlap,n_candidates,mchirp_window,widened,fitting_factor_refined,skip_reason";

impl ScanResults {
    pub fn write(&self, path: &Path) -> Result<(), FormatError> {
        native::write(path, FILE_KIND, SCHEMA_VERSION, self)
    }

    pub fn read(path: &Path) -> Result<Self, FormatError> {
        native::read(path, FILE_KIND, SCHEMA_VERSION)
    }

    /// The per-injection table: full f64 precision (Rust's shortest round-trip form), one row per
    /// injection in index order.
    pub fn to_csv(&self) -> String {
        let mut s = String::from(CSV_HEADER);
        s.push('\n');
        for r in &self.results {
            let head =
                format!("{},{:?},{:?},{:?},{:?}", r.injection_index, r.mass1, r.mass2, r.eccentricity, r.mean_per_ano);
            match &r.outcome {
                Outcome::Recovered(x) => s.push_str(&format!(
                    "{head},ok,{:?},{},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{},{},{},{},\n",
                    x.fitting_factor,
                    x.template_index,
                    x.template.mass1,
                    x.template.mass2,
                    x.template.spin1z,
                    x.template.spin2z,
                    x.chi_eff,
                    x.chi_eff_seed,
                    x.t_c_s,
                    x.phi_c_rad,
                    x.sigma_signal,
                    x.runner_up_overlap,
                    x.n_candidates,
                    x.mchirp_window_used.map(|w| format!("{w:?}")).unwrap_or_default(),
                    x.widened,
                    x.fitting_factor_refined.map(|w| format!("{w:?}")).unwrap_or_default(),
                )),
                Outcome::Skipped { reason } => {
                    let reason = reason.replace(['"', '\n', ','], " ");
                    s.push_str(&format!("{head},skipped,,,,,,,,,,,,,,,,,\"{reason}\"\n"));
                }
            }
        }
        s
    }

    /// Merge shards of one run: identical settings, bank and injections; every injection exactly
    /// once. The merged identity is that of the whole run (shard 0/1).
    pub fn merge(parts: Vec<ScanResults>) -> Result<ScanResults, String> {
        let first_identity = parts.first().ok_or("nothing to merge")?.identity.clone();
        let shard_count = first_identity.shard.count;
        let mut identity = first_identity;
        identity.shard = Shard::WHOLE;
        let mut seen_shards = Vec::new();
        let mut all = Vec::new();
        for p in parts {
            let mut id = p.identity.clone();
            if id.shard.count != shard_count {
                return Err(format!("shard counts differ: {} and {shard_count}", id.shard.count));
            }
            seen_shards.push(id.shard.index);
            id.shard = Shard::WHOLE;
            if id != identity {
                return Err(format!(
                    "refusing to merge different runs:\n  {identity:?}\n  {id:?}\n(bank, injections or settings differ)"
                ));
            }
            all.extend(p.results);
        }
        seen_shards.sort_unstable();
        let want: Vec<usize> = (0..shard_count).collect();
        if seen_shards != want {
            return Err(format!("shards {seen_shards:?} given; a complete run needs each of {want:?} once"));
        }
        all.sort_by_key(|r| r.injection_index);
        for w in all.windows(2) {
            if w[0].injection_index == w[1].injection_index {
                return Err(format!("injection {} appears twice", w[0].injection_index));
            }
        }
        if all.len() != identity.n_injections {
            return Err(format!("{} results for {} injections", all.len(), identity.n_injections));
        }
        Ok(ScanResults { identity, results: all })
    }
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
