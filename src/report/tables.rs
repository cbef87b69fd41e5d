//! The report's numbers, computed from the result records alone (nothing is recomputed): groups by
//! e0, per-e0 and per-mass-bin summaries (signal recovery fraction and effective FF through
//! [`Summary::of`]), the systems Huerta et al. 2017 discusses in words, FF distributions and the skipped
//! injections. Everything here is serialised to `tables.json`.

use std::collections::HashMap;

use serde::{Deserialize, Serialize};

use super::RunData;
use crate::campaign::results::{InjectionResult, Outcome, Summary};

/// Schema tag of `tables.json`.
pub const TABLES_SCHEMA: &str = "fitfactor-report-tables/5";

/// The eccentricities at 14 Hz Huerta et al. 2017 discusses (Figs. nice_fig_v1–v3); the report uses
/// those present in the run.
pub const E0_LIST: [f64; 6] = [0.0, 0.05, 0.1, 0.15, 0.2, 0.3];

/// FF thresholds of the "largest e0" statements and of the cumulative fractions.
pub const FF_THRESHOLDS: [f64; 3] = [0.97, 0.95, 0.90];

/// Largest-e0 statements are made for these thresholds.
pub const LARGEST_E0_THRESHOLDS: [f64; 2] = [0.97, 0.95];

/// Default total-mass bin edges in M☉ (the last bin is open).
pub const DEFAULT_MASS_BINS: [f64; 6] = [0.0, 15.0, 30.0, 45.0, 70.0, 100.0];

/// More distinct e0 values than this and the e0 axis is binned (centred bins of width 0.05).
pub const MAX_EXACT_E0_GROUPS: usize = 10;

/// Width of the e0 bins for continuous e0 distributions.
pub const E0_BIN_WIDTH: f64 = 0.05;

/// Width of the FF histogram bins.
pub const FF_BIN_WIDTH: f64 = 0.01;

/// A nearest injection farther than this fraction of the target's total mass is flagged as "not
/// near" (its numbers are still reported).
pub const NEAR_RELATIVE_DISTANCE: f64 = 0.1;

/// A comparison counts an injection's FF as raised by this run's bank when it gains more than this
/// over the other run's FF.
pub const COMPARISON_GAIN_THRESHOLD: f64 = 0.005;

/// What kind of statement a system comes with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SystemKind {
    /// A detected event's masses: FF against e0 and the largest e0 with FF above the thresholds.
    Event,
    /// A system for which the paper quotes FF values at e0 = 0.1 and 0.2.
    SeedQuoted,
}

/// A system Huerta et al. 2017 discusses in words.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SystemSpec {
    pub name: &'static str,
    pub kind: SystemKind,
    pub mass1: f64,
    pub mass2: f64,
    /// (e0, FF) the paper quotes.
    pub paper_ff: &'static [(f64, f64)],
}

/// GW150914-like, GW151226-like (Huerta et al. 2017 Fig. nice_fig_v1's stars), the equal-mass 10 + 10 M☉ BBH and
/// the 10 M☉, q = 8 NSBH (8.89 + 1.11 M☉) whose FF the paper quotes at e0 = 0.1 and 0.2.
pub const SYSTEMS: [SystemSpec; 5] = [
    SystemSpec { name: "GW150914-like", kind: SystemKind::Event, mass1: 36.0, mass2: 29.0, paper_ff: &[] },
    SystemSpec { name: "GW151226-like", kind: SystemKind::Event, mass1: 14.2, mass2: 7.5, paper_ff: &[] },
    // the seed's "equal-mass 10 M☉ BBH" read as M = 10, as its "10 M☉ NSBH with q = 8" is
    SystemSpec {
        name: "BBH 5+5",
        kind: SystemKind::SeedQuoted,
        mass1: 5.0,
        mass2: 5.0,
        paper_ff: &[(0.1, 0.90), (0.2, 0.81)],
    },
    SystemSpec {
        name: "BBH 10+10",
        kind: SystemKind::SeedQuoted,
        mass1: 10.0,
        mass2: 10.0,
        paper_ff: &[(0.1, 0.90), (0.2, 0.81)],
    },
    SystemSpec {
        name: "NSBH M=10 q=8",
        kind: SystemKind::SeedQuoted,
        mass1: 80.0 / 9.0,
        mass2: 10.0 / 9.0,
        paper_ff: &[(0.1, 0.86), (0.2, 0.73)],
    },
];

/// A group of injections sharing (or binned by) e0.
#[derive(Debug, Clone, PartialEq)]
pub struct E0Group {
    pub label: String,
    /// The group's e0 (its value, or the bin centre).
    pub e0: f64,
    pub e0_min: f64,
    pub e0_max: f64,
    /// One e0 value (not a bin).
    pub exact: bool,
    /// Indices into the results.
    pub members: Vec<usize>,
}

fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

/// e0 for labels: the shortest form, with at least two decimals for values below 1 (0.05, 0.10, 0.15).
pub fn fmt_e0(e0: f64) -> String {
    let short = format!("{e0:.2}");
    if short.parse::<f64>().is_ok_and(|v| v == e0) {
        short
    } else {
        format!("{e0}")
    }
}

/// Group the results by e0: one group per distinct value when there are at most
/// [`MAX_EXACT_E0_GROUPS`] of them, otherwise centred bins of width [`E0_BIN_WIDTH`].
pub fn e0_groups(results: &[InjectionResult]) -> Vec<E0Group> {
    let mut distinct: Vec<f64> = Vec::new();
    for r in results {
        if !distinct.iter().any(|&d| same(d, r.eccentricity)) {
            distinct.push(r.eccentricity);
        }
    }
    distinct.sort_by(f64::total_cmp);
    if distinct.len() <= MAX_EXACT_E0_GROUPS {
        return distinct
            .iter()
            .map(|&e| E0Group {
                label: format!("e0 = {}", fmt_e0(e)),
                e0: e,
                e0_min: e,
                e0_max: e,
                exact: true,
                members: (0..results.len()).filter(|&i| same(results[i].eccentricity, e)).collect(),
            })
            .collect();
    }
    let key = |e: f64| (e / E0_BIN_WIDTH).round() as i64;
    let mut keys: Vec<i64> = results.iter().map(|r| key(r.eccentricity)).collect();
    keys.sort_unstable();
    keys.dedup();
    keys.iter()
        .map(|&k| {
            let centre = (k as f64 * E0_BIN_WIDTH * 1e9).round() / 1e9;
            let (lo, hi) = ((centre - E0_BIN_WIDTH / 2.0).max(0.0), centre + E0_BIN_WIDTH / 2.0);
            E0Group {
                label: if k == 0 {
                    format!("e0 < {}", E0_BIN_WIDTH / 2.0)
                } else {
                    format!("e0 ≈ {} ± {}", fmt_e0(centre), E0_BIN_WIDTH / 2.0)
                },
                e0: centre,
                e0_min: lo,
                e0_max: hi,
                exact: false,
                members: (0..results.len()).filter(|&i| key(results[i].eccentricity) == k).collect(),
            }
        })
        .collect()
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// The run's metadata (from the identity and summary.json).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metadata {
    pub run: String,
    pub bank_hash: String,
    pub injections_hash: String,
    pub n_templates: usize,
    pub n_injections: usize,
    pub shard: String,
    pub psd: String,
    pub f_lower_hz: f64,
    pub f_upper_hz: Option<f64>,
    pub sample_rate_hz: f64,
    pub template_approximant: String,
    /// The injections' family (ax, axPhenomD, …) as recorded in summary.json; `None` if not.
    #[serde(default)]
    pub injection_family: Option<String>,
    pub mchirp_window: f64,
    pub exhaustive: bool,
    pub exact_top: usize,
    pub refine: bool,
    /// Version of the code that ran the scan.
    pub code_version: String,
    /// Version of the code that wrote this report.
    pub report_code_version: String,
    /// `None`: not recorded (a merged run, or no summary.json).
    pub wall_time_s: Option<f64>,
    pub pairs_per_s: Option<f64>,
    pub n_overlaps: usize,
}

/// Fraction of the recovered injections with FF ≥ threshold.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ThresholdFraction {
    pub threshold: f64,
    pub fraction: Option<f64>,
}

/// Summary of one set of injections (all, or one e0 group).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroupStats {
    pub e0_label: String,
    pub e0: Option<f64>,
    pub e0_min: Option<f64>,
    pub e0_max: Option<f64>,
    pub n_injections: usize,
    pub n_recovered: usize,
    pub n_skipped: usize,
    pub n_widened: usize,
    pub ff_min: Option<f64>,
    /// 10th percentile (nearest rank).
    pub ff_p10: Option<f64>,
    /// As [`Summary::ff_median`] (the upper median).
    pub ff_median: Option<f64>,
    pub ff_p90: Option<f64>,
    pub ff_max: Option<f64>,
    pub ff_mean: Option<f64>,
    /// Σ(FF σ)³ / Σσ³ over the recovered injections.
    pub signal_recovery_fraction: Option<f64>,
    /// The cube root of the signal recovery fraction.
    pub effective_ff: Option<f64>,
    pub fraction_ff_at_least: Vec<ThresholdFraction>,
}

/// Nearest-rank percentile of sorted values.
fn percentile(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let rank = (p / 100.0 * sorted.len() as f64).ceil() as usize;
    Some(sorted[rank.clamp(1, sorted.len()) - 1])
}

fn recovered_ff(results: &[&InjectionResult]) -> Vec<f64> {
    let mut ff: Vec<f64> = results.iter().filter_map(|r| r.recovery()).map(|x| x.reported_fitting_factor()).collect();
    ff.sort_by(f64::total_cmp);
    ff
}

fn chi_pn_abs_mean(members: &[&InjectionResult]) -> Option<f64> {
    let chi: Vec<f64> = members.iter().filter_map(|r| r.recovery()).map(|x| x.reported_chi_pn().abs()).collect();
    mean(&chi)
}

fn mean(x: &[f64]) -> Option<f64> {
    (!x.is_empty()).then(|| x.iter().sum::<f64>() / x.len() as f64)
}

/// Fraction of `x` for which `pred` holds; `None` for no values.
fn fraction(x: &[f64], pred: impl Fn(f64) -> bool) -> Option<f64> {
    (!x.is_empty()).then(|| x.iter().filter(|&&v| pred(v)).count() as f64 / x.len() as f64)
}

/// Identity of an injection across runs: its index when both runs used the same injection set,
/// else (mass1, mass2, eccentricity, mean anomaly) bit for bit.
type InjectionKey = [u64; 4];

fn injection_key(r: &InjectionResult, same_set: bool) -> InjectionKey {
    if same_set {
        [r.injection_index as u64, 0, 0, 0]
    } else {
        [r.mass1.to_bits(), r.mass2.to_bits(), r.eccentricity.to_bits(), r.mean_per_ano.to_bits()]
    }
}

/// `items` as a map; a key that occurs more than once maps to `None` (ambiguous: e.g. one system
/// at several orientations, which the key does not tell apart).
fn unique_map<K: std::hash::Hash + Eq>(items: impl Iterator<Item = (K, f64)>) -> HashMap<K, Option<f64>> {
    let mut m = HashMap::new();
    for (k, v) in items {
        m.entry(k).and_modify(|x: &mut Option<f64>| *x = None).or_insert(Some(v));
    }
    m
}

/// [`RunComparison`] of `run` against `other`, over `run`'s e0 groups; the gain beyond e0 = 0 is
/// also split over the total-mass bins with edges `mass_bin_edges` (the last bin open).
pub fn compare(run: &RunData, groups: &[E0Group], other: &RunData, mass_bin_edges: &[f64]) -> RunComparison {
    let res = &run.results.results;
    let same_set = other.results.identity.injections_hash == run.results.identity.injections_hash;
    let other_ff = unique_map(
        other
            .results
            .results
            .iter()
            .filter_map(|r| r.recovery().map(|x| (injection_key(r, same_set), x.reported_fitting_factor()))),
    );
    // (FF here, FF there) of every recovered injection with one unambiguous recovered match.
    let pair = |r: &InjectionResult| -> Option<(f64, f64)> {
        let f = r.recovery()?.reported_fitting_factor();
        other_ff.get(&injection_key(r, same_set)).copied().flatten().map(|g| (f, g))
    };
    // Each system's gain at e0 = 0 (whatever the e0 grouping), by (m₁, m₂, l₀).
    let system = |r: &InjectionResult| [r.mass1.to_bits(), r.mass2.to_bits(), r.mean_per_ano.to_bits()];
    let zero_gain = unique_map(
        res.iter().filter(|r| same(r.eccentricity, 0.0)).filter_map(|r| pair(r).map(|(f, g)| (system(r), f - g))),
    );
    let n_unmatched = res.iter().filter(|r| r.recovery().is_some() && pair(r).is_none()).count();
    let rows = groups
        .iter()
        .map(|g| {
            let (mut ff, mut oth, mut gain, mut beyond) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
            let mut beyond_by_mass: Vec<Vec<f64>> = vec![Vec::new(); mass_bin_edges.len()];
            for r in g.members.iter().map(|&i| &res[i]) {
                let Some((f, o)) = pair(r) else { continue };
                let d = f - o;
                ff.push(f);
                oth.push(o);
                gain.push(d);
                if let Some(z) = zero_gain.get(&system(r)).copied().flatten() {
                    beyond.push(d - z);
                    if let Some(k) = mass_bin(mass_bin_edges, r.mass1 + r.mass2) {
                        beyond_by_mass[k].push(d - z);
                    }
                }
            }
            let (ff_mean, other_ff_mean) = (mean(&ff), mean(&oth));
            ComparisonRow {
                e0_label: g.label.clone(),
                e0: g.e0,
                n_pairs: ff.len(),
                ff_mean,
                other_ff_mean,
                mismatch_recovered: ff_mean.zip(other_ff_mean).and_then(|(f, o)| mismatch_recovered(f, o)),
                gain_mean: mean(&gain),
                gain_max: gain.iter().copied().reduce(f64::max),
                fraction_gained: fraction(&gain, |d| d > COMPARISON_GAIN_THRESHOLD),
                gain_beyond_e0_zero_mean: mean(&beyond),
                n_with_e0_zero: beyond.len(),
                gain_beyond_e0_zero_by_mass: beyond_by_mass
                    .iter()
                    .enumerate()
                    .map(|(k, v)| MassBinGain {
                        mtotal_min: mass_bin_edges[k],
                        mtotal_max: mass_bin_edges.get(k + 1).copied(),
                        n_systems: v.len(),
                        mean: mean(v),
                    })
                    .collect(),
            }
        })
        .collect();
    RunComparison {
        other_run: other.dir.display().to_string(),
        other_n_templates: other.results.identity.n_templates,
        other_template_approximant: other.results.identity.settings.template_approximant.to_string(),
        same_injections: same_set,
        other_injection_family: other.injection_approximant.clone(),
        n_unmatched,
        rows,
        other_systems: system_tables(&other.results.results, &e0_groups(&other.results.results)),
    }
}

/// Index k of the total-mass bin `[edges[k], edges[k + 1])` holding `total_mass` (the last bin
/// open); `None` below the first edge.
fn mass_bin(edges: &[f64], total_mass: f64) -> Option<usize> {
    edges.iter().rposition(|&lo| total_mass >= lo)
}

/// Share of the other run's mean mismatch 1 − F̄_other that this run's mean FF F̄ recovers,
/// (F̄ − F̄_other)/(1 − F̄_other): 1 when this run recovers everything the other loses, 0 when it
/// gains nothing. A gain of 0.03 is most of the loss at FF 0.95 but a small part of it at FF 0.75;
/// this is the number that tells the two apart. `None` when the other run loses nothing.
pub fn mismatch_recovered(ff_mean: f64, other_ff_mean: f64) -> Option<f64> {
    let loss = 1.0 - other_ff_mean;
    (loss > 0.0).then(|| (ff_mean - other_ff_mean) / loss)
}

fn group_stats(label: String, group: Option<&E0Group>, members: &[&InjectionResult]) -> GroupStats {
    let owned: Vec<InjectionResult> = members.iter().map(|r| (*r).clone()).collect();
    let s = Summary::of(&owned);
    let ff = recovered_ff(members);
    GroupStats {
        e0_label: label,
        e0: group.map(|g| g.e0),
        e0_min: group.map(|g| g.e0_min),
        e0_max: group.map(|g| g.e0_max),
        n_injections: s.n_injections,
        n_recovered: s.n_recovered,
        n_skipped: s.n_skipped,
        n_widened: s.n_widened,
        ff_min: finite(s.ff_min),
        ff_p10: percentile(&ff, 10.0),
        ff_median: finite(s.ff_median),
        ff_p90: percentile(&ff, 90.0),
        ff_max: ff.last().copied(),
        ff_mean: finite(s.ff_mean),
        signal_recovery_fraction: finite(s.signal_recovery_fraction),
        effective_ff: finite(s.effective_ff),
        fraction_ff_at_least: FF_THRESHOLDS
            .iter()
            .map(|&t| ThresholdFraction { threshold: t, fraction: fraction(&ff, |f| f >= t) })
            .collect(),
    }
}

/// Summary of one (e0 group, total-mass bin) cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MassBinStats {
    pub e0_label: String,
    pub e0: f64,
    pub mtotal_min: f64,
    /// `None`: open bin.
    pub mtotal_max: Option<f64>,
    pub n_injections: usize,
    pub n_recovered: usize,
    pub n_skipped: usize,
    pub ff_min: Option<f64>,
    pub ff_mean: Option<f64>,
    pub signal_recovery_fraction: Option<f64>,
    pub effective_ff: Option<f64>,
    /// Mean |χ_eff| (Huerta et al. 2017 Eq. chi_eff) of the reported best templates of the recovered injections.
    #[serde(rename = "chi_eff_seed_abs_mean")] // the key of earlier versions
    pub chi_pn_abs_mean: Option<f64>,
}

/// One e0 group of a [`RunComparison`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ComparisonRow {
    pub e0_label: String,
    pub e0: f64,
    /// Injections of the group recovered in both runs.
    pub n_pairs: usize,
    pub ff_mean: Option<f64>,
    pub other_ff_mean: Option<f64>,
    /// Share of the other run's mean mismatch that this run recovers ([`mismatch_recovered`] of
    /// the two means).
    pub mismatch_recovered: Option<f64>,
    /// Gain: this run's FF − the other run's, per injection.
    pub gain_mean: Option<f64>,
    pub gain_max: Option<f64>,
    /// Fraction of the pairs whose gain exceeds [`COMPARISON_GAIN_THRESHOLD`].
    pub fraction_gained: Option<f64>,
    /// Mean of (gain − the gain of the same (m₁, m₂, l₀) at e0 = 0) over the pairs that have such an
    /// e0 = 0 pair: the part of the gain that comes with eccentricity rather than with the signal
    /// model's quasi-circular limit.
    pub gain_beyond_e0_zero_mean: Option<f64>,
    pub n_with_e0_zero: usize,
    /// [`Self::gain_beyond_e0_zero_mean`] per total-mass bin (the paper finds aligned spins
    /// helping eccentric signals only at low total mass).
    pub gain_beyond_e0_zero_by_mass: Vec<MassBinGain>,
}

/// The mean gain beyond e0 = 0 of the systems in one total-mass bin.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MassBinGain {
    pub mtotal_min: f64,
    /// `None`: open bin.
    pub mtotal_max: Option<f64>,
    pub n_systems: usize,
    pub mean: Option<f64>,
}

/// This run against another run of the same injections (e.g. an aligned-spin bank against a
/// non-spinning one), injection by injection: matched by injection index when both runs used the
/// same injection set, else on (mass1, mass2, eccentricity, mean anomaly), leaving out parameters
/// that occur more than once in the other run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunComparison {
    pub other_run: String,
    pub other_n_templates: usize,
    pub other_template_approximant: String,
    /// The two runs' injection sets have the same hash.
    pub same_injections: bool,
    /// The other run's injection family (recorded, or as the report was told).
    #[serde(default)]
    pub other_injection_family: Option<String>,
    /// Recovered injections of this run with no (unambiguous) recovered match in the other.
    pub n_unmatched: usize,
    pub rows: Vec<ComparisonRow>,
    /// The other run's FF against e0 for the systems the seed discusses.
    #[serde(default)]
    pub other_systems: Vec<SystemTable>,
}

/// The nearest injection to a system at one e0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SystemRow {
    /// The e0 of the group (one of [`E0_LIST`]).
    pub e0: f64,
    pub injection_index: usize,
    pub injection_mass1: f64,
    pub injection_mass2: f64,
    pub injection_e0: f64,
    /// Euclidean distance in (m₁, m₂) (both ordered m₁ ≥ m₂), M☉.
    pub distance_msun: f64,
    /// The distance over the system's total mass.
    pub relative_distance: f64,
    /// Within [`NEAR_RELATIVE_DISTANCE`].
    pub near: bool,
    /// "ok" or "skipped".
    pub status: String,
    pub fitting_factor: Option<f64>,
    pub skip_reason: Option<String>,
    /// FF(e0) − FF(0) of the same system in the same run: the loss that eccentricity alone causes
    /// (`None` without both FFs, or where the rows are not of the same injection's masses).
    #[serde(default)]
    pub loss_from_eccentricity: Option<f64>,
}

/// The largest e0 with FF ≥ threshold there and at every smaller e0 of the list present.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LargestE0 {
    pub threshold: f64,
    /// `None`: FF is below the threshold (or unknown) already at the smallest e0 present.
    pub e0: Option<f64>,
}

/// FF against e0 for one system the paper discusses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SystemTable {
    pub name: String,
    pub kind: SystemKind,
    pub target_mass1: f64,
    pub target_mass2: f64,
    pub rows: Vec<SystemRow>,
    pub largest_e0_with_ff_at_least: Vec<LargestE0>,
}

/// One FF the paper quotes next to this run's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PaperComparison {
    pub system: String,
    pub target_mass1: f64,
    pub target_mass2: f64,
    pub e0: f64,
    #[serde(rename = "seed_ff")] // the key of earlier versions
    pub paper_ff: f64,
    /// `None` when the run has no injection at this e0.
    pub row: Option<SystemRow>,
    /// This run's FF minus the paper's (`None` unless the row's injection is near the system).
    pub difference: Option<f64>,
}

/// FF histogram and cumulative fractions of one e0 group.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Distribution {
    pub e0_label: String,
    pub e0: f64,
    pub n_recovered: usize,
    /// Bin edges, width [`FF_BIN_WIDTH`], up to 1; the last bin also holds FF ≥ its upper edge.
    pub bin_edges: Vec<f64>,
    pub counts: Vec<usize>,
    /// Fraction of the recovered injections with FF < the bin's upper edge (≤ for the last: 1).
    pub cumulative_fraction: Vec<f64>,
}

/// A skipped injection and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SkippedRow {
    pub injection_index: usize,
    pub mass1: f64,
    pub mass2: f64,
    pub eccentricity: f64,
    pub mean_per_ano: f64,
    pub reason: String,
}

/// How many injections one cause of skipping took.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SkipCause {
    /// [`crate::campaign::results::SkipReason::cause`].
    pub cause: String,
    pub count: usize,
}

/// Every table of the report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tables {
    pub schema: String,
    pub metadata: Metadata,
    pub overall: GroupStats,
    pub per_e0: Vec<GroupStats>,
    pub per_mass_bin: Vec<MassBinStats>,
    pub mass_bin_edges: Vec<f64>,
    pub systems: Vec<SystemTable>,
    #[serde(rename = "seed_comparison")] // the key of earlier versions
    pub paper_comparison: Vec<PaperComparison>,
    pub ff_distribution: Vec<Distribution>,
    pub skipped: Vec<SkippedRow>,
    /// Skips grouped by cause, most frequent first (empty for results that record reasons as
    /// text only, schema version 1).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub skip_causes: Vec<SkipCause>,
    /// Against the run given with `--compare`, if any.
    pub comparison: Option<RunComparison>,
    /// Definitions and caveats, in words.
    pub notes: Vec<String>,
}

impl Tables {
    /// The per-e0 row of the group with this e0.
    pub fn per_e0_at(&self, e0: f64) -> Option<&GroupStats> {
        self.per_e0.iter().find(|g| g.e0.is_some_and(|x| same(x, e0)))
    }
    pub fn system(&self, name: &str) -> Option<&SystemTable> {
        self.systems.iter().find(|s| s.name == name)
    }
}

fn ordered(m1: f64, m2: f64) -> (f64, f64) {
    if m1 >= m2 {
        (m1, m2)
    } else {
        (m2, m1)
    }
}

/// The injection of `group` nearest to (m1, m2) in the (m₁ ≥ m₂) plane; ties go to the lower index.
pub fn nearest(results: &[InjectionResult], group: &E0Group, m1: f64, m2: f64) -> Option<(usize, f64)> {
    let (a, b) = ordered(m1, m2);
    group
        .members
        .iter()
        .map(|&i| {
            let (x, y) = ordered(results[i].mass1, results[i].mass2);
            (i, ((x - a).powi(2) + (y - b).powi(2)).sqrt())
        })
        .min_by(|p, q| p.1.total_cmp(&q.1).then(p.0.cmp(&q.0)))
}

fn system_row(results: &[InjectionResult], group: &E0Group, spec: &SystemSpec) -> Option<SystemRow> {
    let (i, d) = nearest(results, group, spec.mass1, spec.mass2)?;
    let r = &results[i];
    let rel = d / (spec.mass1 + spec.mass2);
    let (status, ff, reason) = match &r.outcome {
        Outcome::Recovered(x) => ("ok", Some(x.reported_fitting_factor()), None),
        Outcome::Skipped { reason } => ("skipped", None, Some(reason.to_string())),
    };
    Some(SystemRow {
        e0: group.e0,
        injection_index: r.injection_index,
        injection_mass1: r.mass1,
        injection_mass2: r.mass2,
        injection_e0: r.eccentricity,
        distance_msun: d,
        relative_distance: rel,
        near: rel <= NEAR_RELATIVE_DISTANCE,
        status: status.into(),
        fitting_factor: ff,
        skip_reason: reason,
        loss_from_eccentricity: None,
    })
}

/// FF against e0 for each of [`SYSTEMS`] the run has an injection near to (within
/// [`NEAR_RELATIVE_DISTANCE`] at some e0; a system with none is left out): the injection nearest
/// to it at each e0 of [`E0_LIST`] present, with FF(e0) − FF(0) where the e0 = 0 row is of the
/// same masses.
fn system_tables(res: &[InjectionResult], groups: &[E0Group]) -> Vec<SystemTable> {
    let listed: Vec<&E0Group> = E0_LIST.iter().filter_map(|&e| groups.iter().find(|g| same(g.e0, e))).collect();
    SYSTEMS
        .iter()
        .filter_map(|spec| {
            let mut rows: Vec<SystemRow> = listed.iter().filter_map(|g| system_row(res, g, spec)).collect();
            let zero = rows.iter().find(|r| same(r.e0, 0.0)).cloned();
            for r in &mut rows {
                r.loss_from_eccentricity = zero.as_ref().and_then(|z| {
                    let same_masses =
                        same(z.injection_mass1, r.injection_mass1) && same(z.injection_mass2, r.injection_mass2);
                    same_masses.then_some(r.fitting_factor? - z.fitting_factor?)
                });
            }
            if !rows.iter().any(|r| r.near) {
                return None;
            }
            Some(SystemTable {
                name: spec.name.into(),
                kind: spec.kind,
                target_mass1: spec.mass1,
                target_mass2: spec.mass2,
                largest_e0_with_ff_at_least: LARGEST_E0_THRESHOLDS
                    .iter()
                    .map(|&t| LargestE0 { threshold: t, e0: largest_e0(&rows, t) })
                    .collect(),
                rows,
            })
        })
        .collect()
}

/// The largest e0 (rows in increasing e0) up to which every FF is ≥ threshold.
pub fn largest_e0(rows: &[SystemRow], threshold: f64) -> Option<f64> {
    let mut best = None;
    for row in rows {
        match row.fitting_factor {
            Some(ff) if ff >= threshold => best = Some(row.e0),
            _ => break,
        }
    }
    best
}

fn histogram(ff: &[f64], lo: f64) -> (Vec<f64>, Vec<usize>, Vec<f64>) {
    let n_bins = (((1.0 - lo) / FF_BIN_WIDTH).round() as usize).max(1);
    let edges: Vec<f64> = (0..=n_bins).map(|k| lo + k as f64 * (1.0 - lo) / n_bins as f64).collect();
    let mut counts = vec![0usize; n_bins];
    for &f in ff {
        let k = edges[1..].iter().position(|&e| f < e).unwrap_or(n_bins - 1);
        counts[k] += 1;
    }
    let mut acc = 0usize;
    let cumulative = counts
        .iter()
        .map(|&c| {
            acc += c;
            if ff.is_empty() {
                0.0
            } else {
                acc as f64 / ff.len() as f64
            }
        })
        .collect();
    (edges, counts, cumulative)
}

/// The lower end of the FF axes: the lowest recovered FF rounded down to a multiple of 0.05, at most
/// 0.95 (1 when there is nothing).
pub fn ff_axis_floor(results: &[InjectionResult]) -> f64 {
    let min =
        results.iter().filter_map(|r| r.recovery()).map(|x| x.reported_fitting_factor()).fold(f64::INFINITY, f64::min);
    if !min.is_finite() {
        return 0.9;
    }
    ((min / 0.05 + 1e-9).floor() * 0.05).clamp(0.0, 0.95)
}

/// Build every table of the report.
pub fn build(run: &RunData, mass_bin_edges: &[f64], other: Option<&RunData>) -> Tables {
    let res = &run.results.results;
    let id = &run.results.identity;
    let groups = e0_groups(res);
    let all: Vec<&InjectionResult> = res.iter().collect();
    let metadata = Metadata {
        run: run.dir.display().to_string(),
        bank_hash: id.bank_hash.clone(),
        injections_hash: id.injections_hash.clone(),
        n_templates: id.n_templates,
        n_injections: id.n_injections,
        shard: format!("{}/{}", id.shard.index, id.shard.count),
        psd: id.settings.psd.label(),
        f_lower_hz: id.settings.f_lower_hz,
        f_upper_hz: id.settings.f_upper_hz,
        sample_rate_hz: id.settings.sample_rate_hz,
        // a bank mixing families is labelled with all of them, not with its first template's
        template_approximant: if run.template_families.len() > 1 {
            format!("mixed: {}", run.template_families.join(", "))
        } else {
            id.settings.template_approximant.to_string()
        },
        injection_family: run.injection_approximant.clone(),
        mchirp_window: id.settings.mchirp_window,
        exhaustive: id.settings.exhaustive,
        exact_top: id.settings.exact_top,
        refine: id.settings.refine,
        code_version: id.code_version.clone(),
        report_code_version: env!("CARGO_PKG_VERSION").to_string(),
        wall_time_s: run.wall_time_s.and_then(finite),
        pairs_per_s: run.pairs_per_s.and_then(finite),
        n_overlaps: res.iter().map(|r| r.n_overlaps).sum(),
    };
    let members = |g: &E0Group| -> Vec<&InjectionResult> { g.members.iter().map(|&i| &res[i]).collect() };
    let per_e0: Vec<GroupStats> = groups.iter().map(|g| group_stats(g.label.clone(), Some(g), &members(g))).collect();

    let mut per_mass_bin = Vec::new();
    for g in &groups {
        let in_group = members(g);
        for (k, &lo) in mass_bin_edges.iter().enumerate() {
            let hi = mass_bin_edges.get(k + 1).copied();
            let cell: Vec<&InjectionResult> =
                in_group.iter().copied().filter(|r| mass_bin(mass_bin_edges, r.mass1 + r.mass2) == Some(k)).collect();
            if cell.is_empty() {
                continue;
            }
            let s = group_stats(String::new(), Some(g), &cell);
            per_mass_bin.push(MassBinStats {
                e0_label: g.label.clone(),
                e0: g.e0,
                mtotal_min: lo,
                mtotal_max: hi,
                n_injections: s.n_injections,
                n_recovered: s.n_recovered,
                n_skipped: s.n_skipped,
                ff_min: s.ff_min,
                ff_mean: s.ff_mean,
                signal_recovery_fraction: s.signal_recovery_fraction,
                effective_ff: s.effective_ff,
                chi_pn_abs_mean: chi_pn_abs_mean(&cell),
            });
        }
    }

    let systems = system_tables(res, &groups);
    let mut paper_comparison = Vec::new();
    for table in &systems {
        let spec = SYSTEMS.iter().find(|s| s.name == table.name).expect("a table per listed system");
        for &(e0, paper_ff) in spec.paper_ff {
            let row = table.rows.iter().find(|r| same(r.e0, e0)).cloned();
            // a difference only against an injection near the system
            let difference = row.as_ref().filter(|r| r.near).and_then(|r| r.fitting_factor).map(|f| f - paper_ff);
            paper_comparison.push(PaperComparison {
                system: spec.name.into(),
                target_mass1: spec.mass1,
                target_mass2: spec.mass2,
                e0,
                paper_ff,
                row,
                difference,
            });
        }
    }

    let lo = ff_axis_floor(res);
    let ff_distribution = groups
        .iter()
        .map(|g| {
            let ff = recovered_ff(&members(g));
            let (bin_edges, counts, cumulative_fraction) = histogram(&ff, lo);
            Distribution {
                e0_label: g.label.clone(),
                e0: g.e0,
                n_recovered: ff.len(),
                bin_edges,
                counts,
                cumulative_fraction,
            }
        })
        .collect();

    let skipped = res
        .iter()
        .filter_map(|r| match &r.outcome {
            Outcome::Skipped { reason } => Some(SkippedRow {
                injection_index: r.injection_index,
                mass1: r.mass1,
                mass2: r.mass2,
                eccentricity: r.eccentricity,
                mean_per_ano: r.mean_per_ano,
                reason: reason.to_string(),
            }),
            Outcome::Recovered(_) => None,
        })
        .collect();
    let mut skip_causes: Vec<SkipCause> = Vec::new();
    for cause in res.iter().filter_map(|r| match &r.outcome {
        Outcome::Skipped { reason } => reason.cause(),
        Outcome::Recovered(_) => None,
    }) {
        match skip_causes.iter_mut().find(|c| c.cause == cause) {
            Some(c) => c.count += 1,
            None => skip_causes.push(SkipCause { cause, count: 1 }),
        }
    }
    skip_causes.sort_by(|a, b| b.count.cmp(&a.count).then_with(|| a.cause.cmp(&b.cause)));

    let mut notes = vec![
        "Signal recovery fraction: Σ(FF σ)³ / Σσ³ over the recovered injections of a group; effective FF: its \
         cube root (Buonanno, Chen & Vallisneri 2003; pycbc_banksim). Skipped injections enter neither."
            .to_string(),
        format!(
            "Systems: the injection nearest in (m1, m2) (both ordered m1 ≥ m2) at each e0 of {{0, 0.05, 0.1, 0.15, \
             0.2, 0.3}} present; one farther than {:.0} % of the system's total mass is marked 'not near' and gets \
             no difference against the seed's value; a system with no near injection at any e0 is left out.",
            NEAR_RELATIVE_DISTANCE * 100.0
        ),
        "Largest e0 with FF ≥ X: the largest listed e0 such that the nearest injection has FF ≥ X there and at \
         every smaller listed e0 present (a skipped injection ends the run of e0 values)."
            .to_string(),
        "The seed's 'equal-mass 10 M☉ BBH' is read as 10 + 10 M☉ and its '10 M☉ NSBH with q = 8' as \
         80/9 + 10/9 M☉; the seed's FFs come from SEOBNRv2 banks, so differences are expected."
            .to_string(),
        "FF percentiles: nearest rank; the median is Summary's upper median.".to_string(),
    ];
    let n_refined = res.iter().filter_map(|r| r.recovery()).filter(|x| x.fitting_factor_refined.is_some()).count();
    if n_refined > 0 {
        notes.push(format!(
            "FF and χ_eff are those of the refined (bank-independent, --refine) maximum for the {n_refined} \
             injections that have one, never below the bank's FF."
        ));
    }
    let recovered = || res.iter().filter_map(|r| r.recovery());
    if recovered().next().is_some() && recovered().all(|x| x.reported_chi_eff() == 0.0 && x.reported_chi_pn() == 0.0) {
        notes.push(
            "Every best template is non-spinning (a non-spinning bank): χ_eff is 0 throughout, so no χ_eff map is \
             drawn."
                .to_string(),
        );
    }
    if groups.iter().any(|g| !g.exact) {
        notes.push(format!(
            "More than {MAX_EXACT_E0_GROUPS} distinct e0 values: e0 is binned in centred bins of width \
             {E0_BIN_WIDTH}; a system's row uses the injection nearest in (m1, m2) within the bin."
        ));
    }
    Tables {
        schema: TABLES_SCHEMA.into(),
        metadata,
        overall: group_stats("all".into(), None, &all),
        per_e0,
        per_mass_bin,
        mass_bin_edges: mass_bin_edges.to_vec(),
        systems,
        paper_comparison,
        ff_distribution,
        skipped,
        skip_causes,
        comparison: other.map(|o| compare(run, &groups, o, mass_bin_edges)),
        notes,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::results::SkipReason;

    #[test]
    fn e0_labels_and_percentiles() {
        assert_eq!(fmt_e0(0.0), "0.00");
        assert_eq!(fmt_e0(0.1), "0.10");
        assert_eq!(fmt_e0(0.05), "0.05");
        assert_eq!(fmt_e0(0.125), "0.125");
        let v = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0];
        assert_eq!(percentile(&v, 10.0), Some(1.0));
        assert_eq!(percentile(&v, 90.0), Some(9.0));
        assert_eq!(percentile(&[], 50.0), None);
    }

    /// The same gain is most of a small loss and a small part of a large one; nothing to recover
    /// when the other run loses nothing.
    #[test]
    fn share_of_the_loss_recovered() {
        assert!((mismatch_recovered(0.98, 0.95).unwrap() - 0.6).abs() < 1e-12);
        assert!((mismatch_recovered(0.78, 0.75).unwrap() - 0.12).abs() < 1e-12);
        assert!((mismatch_recovered(0.95, 0.96).unwrap() + 0.25).abs() < 1e-12, "a loss is negative");
        assert_eq!(mismatch_recovered(1.0, 1.0), None);
    }

    /// A run without injections near a system leaves the system out (no FF against e0, no
    /// difference against the seed's value from a far injection); near ones stay.
    #[test]
    fn systems_without_a_near_injection_are_left_out() {
        let skipped = |i: usize, m1: f64, m2: f64, e0: f64| InjectionResult {
            injection_index: i,
            mass1: m1,
            mass2: m2,
            eccentricity: e0,
            mean_per_ano: 0.0,
            outcome: Outcome::Skipped { reason: SkipReason::Recorded { message: "test".into() } },
            n_overlaps: 0,
        };
        let res: Vec<InjectionResult> = [(36.0, 29.0), (10.0, 10.0)]
            .iter()
            .enumerate()
            .flat_map(|(k, &(m1, m2))| [0.0, 0.1].into_iter().enumerate().map(move |(j, e)| (2 * k + j, m1, m2, e)))
            .map(|(i, m1, m2, e)| skipped(i, m1, m2, e))
            .collect();
        let names: Vec<String> = system_tables(&res, &e0_groups(&res)).into_iter().map(|t| t.name).collect();
        assert_eq!(names, vec!["GW150914-like", "BBH 10+10"], "GW151226-like, 5+5 and the NSBH have none near");
    }

    #[test]
    fn histogram_counts_everything() {
        let ff = [0.85, 0.9, 0.95, 0.999, 1.0];
        let (edges, counts, cum) = histogram(&ff, 0.85);
        assert_eq!(edges.len(), counts.len() + 1);
        assert_eq!(counts.iter().sum::<usize>(), 5);
        assert_eq!(counts[0], 1);
        assert_eq!(*counts.last().unwrap(), 2);
        assert!((cum.last().unwrap() - 1.0).abs() < 1e-15);
    }
}
