//! The scan engine: for each injection, generate the signal once, FFT, whiten and normalise it;
//! choose candidates with a chirp-mass window (widened until non-empty, never a silent FF of 0);
//! screen every candidate in parallel with the parabolic peak (in complex64 by default, as PyCBC
//! filters: a ranking only); re-evaluate the best few with the exact f64 overlap and peak; refine
//! if asked; append the result to the checkpoint as soon as it is done. Injections run side by
//! side on the worker threads (each is parallel inside too), so both cores stay busy through the
//! stages that have little parallelism of their own (the exact stage, the refinement's starts).
//! Every stage's thread time is counted ([`super::profile`]).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use num_complex::Complex64;
use rayon::prelude::*;

use super::checkpoint::CheckpointLog;
use super::profile::{ProfileReport, ScanProfile, Stage};
use super::results::{InjectionResult, Outcome, Recovery, ScanResults, SkipReason, Summary};
use super::{RunIdentity, ScanBank, ScanSettings, ScreenPrecision, Shard, Template, TemplateFamily};
use crate::error::FormatError;
use crate::filter::{MatchSetup, MatchedFilter, PeakRefinement, ScreenFilter, SignalFilter};
use crate::injection::{Injection, InjectionSet};
use crate::io::output::{ClaimOptions, RunDirectory};
use crate::progress::{Observer, ScanProgress};
use crate::psd::PsdModel;
use crate::waveform::conditioning::{analysis_grid, duration_estimate_s, newtonian_chirp_time_s, strain_band};
use crate::waveform::quasicircular::{FdGrid, QuasiCircularGenerator};
use crate::waveform::{chi_eff_mass_weighted, chi_pn, Approximant, BinaryParams};

/// Faults that stop a scan (as opposed to a skipped injection, which is recorded).
#[derive(Debug, thiserror::Error)]
pub enum ScanError {
    #[error(transparent)]
    Format(#[from] FormatError),
    #[error(transparent)]
    Input(#[from] crate::input::InputError),
    #[error("the injection set: {0}")]
    Injections(#[source] crate::input::InputError),
    #[error("the bank has no templates")]
    EmptyBank,
    #[error("bank template {index} cannot be generated: {source}")]
    Template { index: usize, source: crate::WaveformError },
    #[error(transparent)]
    SignalModel(crate::WaveformError),
    #[error(transparent)]
    Psd(#[from] crate::PsdError),
    #[error(transparent)]
    Merge(#[from] super::results::MergeError),
}

/// How a scan ended (returned once per run, so the size of the `Finished` variant does not matter).
#[derive(Debug)]
#[allow(clippy::large_enum_variant)]
pub enum ScanEnd {
    /// Every injection of the shard is done; the results are written.
    Finished {
        results: ScanResults,
        wall_time_s: f64,
        pairs_per_s: f64,
        resumed: Option<Resumed>,
        profile: ProfileReport,
    },
    /// Stopped early (SIGINT, `--max-time`); everything finished so far is in the checkpoint.
    Interrupted { done: usize, remaining: usize, resumed: Option<Resumed>, profile: ProfileReport },
}

/// What a resumed scan found in its checkpoint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Resumed {
    /// Intact records taken over (one per injection).
    pub records: usize,
    /// Damaged stretches skipped (their injections are redone) and the bytes they held.
    pub damaged_records: usize,
    pub damaged_bytes: u64,
    /// Records of an injection already recorded, dropped (the first one is kept).
    pub duplicates_dropped: usize,
}

/// Run-time controls that do not change the numbers.
#[derive(Clone)]
pub struct ScanControl {
    /// Continue from an existing checkpoint in the output directory.
    pub resume: bool,
    /// Stop starting new injections after this long.
    pub max_time: Option<Duration>,
    /// Set (e.g. by a SIGINT handler) to stop after the injection in progress.
    pub stop: Arc<AtomicBool>,
    /// Stop after this many new injections (a checkpoint-sized unit of work for batch systems).
    pub max_injections: Option<usize>,
    /// Told after each injection.
    pub progress: Option<Arc<dyn Observer<ScanProgress>>>,
    /// Start in an output directory that holds other files or an earlier run's outputs (those
    /// outputs are removed first; other files are left alone).
    pub force: bool,
}

impl Default for ScanControl {
    fn default() -> Self {
        Self {
            resume: false,
            max_time: None,
            stop: Arc::new(AtomicBool::new(false)),
            max_injections: None,
            progress: None,
            force: false,
        }
    }
}

/// File names inside a run directory.
pub const CHECKPOINT_FILE: &str = "checkpoint.ckpt";
pub const RESULTS_FILE: &str = "results.ffr";
pub const RESULTS_CSV: &str = "results.csv";
pub const SUMMARY_JSON: &str = "summary.json";
/// Every file a scan writes into its run directory.
pub const RUN_FILES: &[&str] = &[CHECKPOINT_FILE, RESULTS_FILE, RESULTS_CSV, SUMMARY_JSON];

/// The identity of a scan of `bank` × `injections`.
pub fn run_identity(bank: &ScanBank, injections: &InjectionSet, settings: &ScanSettings, shard: Shard) -> RunIdentity {
    RunIdentity {
        settings: settings.clone(),
        bank_hash: bank.content_hash(),
        injections_hash: injections.content_hash(),
        n_templates: bank.len(),
        n_injections: injections.len(),
        shard,
        code_version: env!("CARGO_PKG_VERSION").to_string(),
    }
}

/// One analysis grid's filter and template generator, shared by all injections that use it.
struct GridTools {
    filter: MatchedFilter,
    generator: QuasiCircularGenerator,
    grid: FdGrid,
}

/// At most this many (grid, template family) filters are kept between injections.
const MAX_CACHED_GRIDS: usize = 64;

/// The scan state shared across injections.
struct Engine<'a> {
    bank: &'a ScanBank,
    templates: &'a [Template],
    template_mchirp: Vec<f64>,
    settings: &'a ScanSettings,
    psd: Arc<dyn PsdModel>,
    signal_approximant: Approximant,
    /// Per (FFT bins, template family index).
    grids: Mutex<HashMap<(usize, usize), Arc<GridTools>>>,
    /// Any template has a spin: `--refine` then searches the spins too.
    bank_has_spins: bool,
    profile: &'a ScanProfile,
}

fn chirp_mass(m1: f64, m2: f64) -> f64 {
    crate::waveform::params::chirp_mass(m1, m2)
}

impl<'a> Engine<'a> {
    /// The filter and generator of template family `family` on the grid of a `duration_s` signal.
    fn grid_tools(&self, duration_s: f64, family: usize) -> Result<Arc<GridTools>, String> {
        let s = self.settings;
        let TemplateFamily { approximant, f_lower_hz } = self.bank.families()[family];
        let (_, n_bins) = analysis_grid(duration_s, s.sample_rate_hz).map_err(|e| e.to_string())?;
        let mut cache = self.grids.lock().expect("grid cache lock");
        if let Some(t) = cache.get(&(n_bins, family)) {
            return Ok(t.clone());
        }
        let MatchSetup { filter, grid } =
            MatchSetup::for_duration(self.psd.as_ref(), duration_s, s.sample_rate_hz, f_lower_hz, s.f_upper_hz)
                .map_err(|e| e.to_string())?;
        let generator = QuasiCircularGenerator::new(approximant, &grid).map_err(|e| e.to_string())?;
        let tools = Arc::new(GridTools { filter, generator, grid });
        // a bank with a family per template (PyCBC's duration-capped f_lower) would otherwise
        // keep a filter per family and grid for the whole scan: the cache is bounded
        if cache.len() >= MAX_CACHED_GRIDS {
            cache.clear();
        }
        cache.insert((n_bins, family), tools.clone());
        Ok(tools)
    }

    /// The chirp-mass window's candidates (widened ×2 until non-empty), the window used and
    /// whether it was widened. An exhaustive scan filters the whole bank but still computes this
    /// set: it fixes the analysis grid (so both modes filter on the same grid) and the exact
    /// re-evaluation includes the window's best screened templates (so an exhaustive FF differs
    /// from the pre-filtered one only when a template outside the window does better).
    fn window_candidates(&self, mchirp_signal: f64) -> (Vec<usize>, f64, bool) {
        let mut window = self.settings.mchirp_window;
        let mut widened = false;
        loop {
            let c: Vec<usize> = (0..self.templates.len())
                .filter(|&i| (self.template_mchirp[i] / mchirp_signal - 1.0).abs() <= window)
                .collect();
            if !c.is_empty() || window > 1e3 {
                return (c, window, widened);
            }
            window *= 2.0;
            widened = true;
        }
    }

    /// Template `index`'s parameters, from its family's f_lower.
    fn template_params(&self, index: usize) -> BinaryParams {
        self.templates[index].params(self.bank.family_of(index).f_lower_hz)
    }

    /// Screen one candidate: the generator writes the template straight into the filter's
    /// template slot, parabolic peak, in the settings' precision.
    fn screen_one(&self, tools: &GridTools, sf: &mut Screen, index: usize) -> Option<crate::filter::Overlap> {
        let p = self.template_params(index);
        let profile = self.profile;
        let slot = match sf {
            Screen::Single(s) => s.template_slot(),
            Screen::Double(s) => s.template_slot(),
        };
        profile.time(Stage::ScreenTemplates, || tools.generator.plus_band(&p, slot)).ok()?;
        profile
            .time(Stage::ScreenFilter, || match sf {
                Screen::Single(s) => s.overlap_slot(),
                Screen::Double(s) => s.overlap_slot(),
            })
            .ok()
    }

    /// Re-evaluate one candidate with the exact peak refinement.
    fn exact_one(
        &self,
        tools: &GridTools,
        sf: &mut SignalFilter,
        buf: &mut [Complex64],
        index: usize,
    ) -> Option<crate::filter::Overlap> {
        let p = self.template_params(index);
        let profile = self.profile;
        profile.time(Stage::ExactTemplates, || tools.generator.plus_band(&p, buf)).ok()?;
        profile.time(Stage::ExactFilter, || sf.overlap_band(buf, PeakRefinement::Exact)).ok()
    }

    fn scan_one(&self, index: usize, inj: &Injection, set: &InjectionSet) -> InjectionResult {
        let mut result = InjectionResult {
            injection_index: index,
            mass1: inj.mass1,
            mass2: inj.mass2,
            eccentricity: inj.eccentricity,
            mean_per_ano: inj.mean_per_ano,
            outcome: Outcome::Skipped { reason: SkipReason::Recorded { message: String::new() } },
            n_overlaps: 0,
        };
        let skip = |mut r: InjectionResult, reason: SkipReason| {
            r.outcome = Outcome::Skipped { reason };
            r
        };
        let params = inj.binary_params(&set.meta);
        let (in_window, window, widened) = self.window_candidates(chirp_mass(inj.mass1, inj.mass2));
        if in_window.is_empty() {
            return skip(
                result,
                SkipReason::NoTemplateInWindow { window, signal_mchirp_msun: chirp_mass(inj.mass1, inj.mass2) },
            );
        }
        // the grid is set by the window's candidates in both modes (see `window_candidates`), each
        // template's length counted from its own f_lower
        let longest_template = in_window
            .iter()
            .map(|&i| {
                let t = &self.templates[i];
                newtonian_chirp_time_s(t.mass1, t.mass2, self.bank.family_of(i).f_lower_hz)
            })
            .fold(0.0, f64::max);
        let (candidates, window, widened) = if self.settings.exhaustive {
            ((0..self.templates.len()).collect::<Vec<usize>>(), None, false)
        } else {
            (in_window.clone(), Some(window), widened)
        };
        // per template family among the candidates: its filter on the common grid, and the signal
        // whitened and normalised over that family's band
        let mut per_family: Vec<Option<(Arc<GridTools>, SignalFilter)>> = vec![None; self.bank.families().len()];
        for &i in &candidates {
            let k = self.bank.family_index(i);
            if per_family[k].is_some() {
                continue;
            }
            let tools = match self.grid_tools(duration_estimate_s(&params).max(longest_template), k) {
                Ok(t) => t,
                Err(message) => return skip(result, SkipReason::Analysis { message }),
            };
            let antenna = match inj.antenna(&set.meta) {
                Ok(a) => a,
                Err(e) => return skip(result, SkipReason::Analysis { message: e.to_string() }),
            };
            let signal_start = Instant::now();
            let signal = match strain_band(self.signal_approximant, &params, &tools.grid, antenna) {
                Ok(s) => s,
                Err(e) => return skip(result, SkipReason::from_signal(&e)),
            };
            let sf = match tools.filter.with_signal_band(&signal) {
                Ok(s) => s,
                Err(e) => return skip(result, SkipReason::Analysis { message: e.to_string() }),
            };
            self.profile.add(Stage::Signal, signal_start.elapsed());
            per_family[k] = Some((tools, sf));
        }
        let family =
            |i: usize| per_family[self.bank.family_index(i)].as_ref().expect("every candidate's family set up");
        // each worker thread's own copy of every family's signal filter
        let thread_filters = || per_family.iter().map(|f| f.as_ref().map(|(_, sf)| sf.clone())).collect::<Vec<_>>();
        let screens: Vec<Option<Screen>> = match per_family
            .iter()
            .map(|f| {
                f.as_ref()
                    .map(|(_, sf)| match self.settings.screen_precision {
                        ScreenPrecision::Single => sf.screen().map(Screen::Single),
                        ScreenPrecision::Double => Ok(Screen::Double(sf.clone())),
                    })
                    .transpose()
            })
            .collect::<Result<Vec<_>, _>>()
        {
            Ok(s) => s,
            Err(e) => return skip(result, SkipReason::Analysis { message: e.to_string() }),
        };
        let mut screened: Vec<(usize, crate::filter::Overlap)> = candidates
            .par_iter()
            .map_init(
                || screens.clone(),
                |sfs, &i| {
                    let sf = sfs[self.bank.family_index(i)].as_mut().expect("every candidate's family set up");
                    self.screen_one(&family(i).0, sf, i).map(|o| (i, o))
                },
            )
            .flatten()
            .collect();
        // best first; ties by template index, so the order never depends on thread scheduling
        screened.sort_by(|a, b| b.1.overlap.total_cmp(&a.1.overlap).then(a.0.cmp(&b.0)));
        let n_exact = self.settings.exact_top.max(1);
        let mut top: Vec<usize> = screened.iter().take(n_exact).map(|x| x.0).collect();
        if self.settings.exhaustive {
            // also the window's best screened templates: the exact set is then a superset of the
            // pre-filtered scan's, and the FF can differ only where the window loses something
            let mut is_in_window = vec![false; self.templates.len()];
            in_window.iter().for_each(|&i| is_in_window[i] = true);
            for &(i, _) in screened.iter().filter(|x| is_in_window[x.0]).take(n_exact) {
                if !top.contains(&i) {
                    top.push(i);
                }
            }
        }
        let mut exact: Vec<(usize, crate::filter::Overlap)> = top
            .par_iter()
            .map_init(
                || (thread_filters(), Vec::new()),
                |(sfs, buf), &i| {
                    let sf = sfs[self.bank.family_index(i)].as_mut().expect("every candidate's family set up");
                    buf.clear();
                    buf.resize(family(i).0.grid.band.len(), Complex64::new(0.0, 0.0));
                    self.exact_one(&family(i).0, sf, buf, i).map(|o| (i, o))
                },
            )
            .flatten()
            .collect();
        exact.sort_by(|a, b| b.1.overlap.total_cmp(&a.1.overlap).then(a.0.cmp(&b.0)));
        result.n_overlaps = screened.len() + exact.len();
        let Some(&(best_index, best)) = exact.first() else {
            return skip(result, SkipReason::NoTemplateGenerated { n_candidates: candidates.len() });
        };
        // the runner-up's exact overlap: the second exact one, or (with exact_top = 1) the second
        // screened template's, evaluated exactly (a screen value may be single precision)
        let runner_up = exact.get(1).map(|x| x.1.overlap).or_else(|| {
            let &(i, _) = screened.iter().find(|x| x.0 != best_index)?;
            let mut sf = family(i).1.clone();
            let mut buf = vec![Complex64::new(0.0, 0.0); family(i).0.grid.band.len()];
            let o = self.exact_one(&family(i).0, &mut sf, &mut buf, i)?;
            result.n_overlaps += 1;
            Some(o.overlap)
        });
        let t = self.templates[best_index];
        // the best template's family: its σ, and the family the refinement searches
        let best_family = self.bank.family_index(best_index);
        let (tools, sf) = family(best_index);
        let refined = if self.settings.refine {
            let starts: Vec<super::refine::Start> = exact
                .iter()
                .filter(|&&(i, _)| self.bank.family_index(i) == best_family)
                .take(2)
                .map(|&(i, o)| super::refine::Start { template: self.templates[i], overlap: o })
                .collect();
            let options = super::refine::RefineOptions {
                f_lower_hz: self.bank.families()[best_family].f_lower_hz,
                spin_max: 0.99,
                spins: self.bank_has_spins,
                method: self.settings.refine_method,
            };
            let r = super::refine::refine(&starts, &tools.generator, sf, options, self.profile);
            if let Some(r) = &r {
                result.n_overlaps += r.evaluations;
            }
            r
        } else {
            None
        };
        result.outcome = Outcome::Recovered(Recovery {
            fitting_factor: best.overlap,
            template_index: best_index,
            template: t,
            chi_eff: chi_eff_mass_weighted(t.mass1, t.mass2, t.spin1z, t.spin2z),
            chi_pn: chi_pn(t.mass1, t.mass2, t.spin1z, t.spin2z),
            t_c_s: best.t_c_s,
            phi_c_rad: best.phi_c_rad,
            sigma_signal: sf.sigma_sq_signal().sqrt(),
            runner_up_overlap: runner_up.unwrap_or(0.0),
            n_candidates: candidates.len(),
            delta_f_hz: Some(tools.grid.delta_f_hz),
            mchirp_window_used: window,
            widened,
            fitting_factor_refined: refined.as_ref().map(|r| r.fitting_factor),
            template_refined: refined.as_ref().map(|r| r.template),
        });
        result
    }
}

/// What `summary.json` records beside the results' summary.
struct SummaryExtras<'a> {
    wall_time_s: f64,
    pairs_per_s: f64,
    injection_approximant: Option<&'a str>,
    template_families: Option<&'a [TemplateFamily]>,
    profile: Option<&'a ProfileReport>,
}

/// Write the finished run's files: native results, CSV table, summary JSON.
fn write_outputs(out_dir: &Path, results: &ScanResults, extras: &SummaryExtras) -> Result<(), FormatError> {
    results.write(&out_dir.join(RESULTS_FILE))?;
    crate::io::native::write_atomic(&out_dir.join(RESULTS_CSV), results.to_csv().as_bytes())?;
    let summary = Summary::of(&results.results);
    let json = serde_json::json!({
        "identity": results.identity,
        "summary": summary,
        "wall_time_s": extras.wall_time_s,
        "pairs_per_s": extras.pairs_per_s,
        "injection_approximant": extras.injection_approximant,
        "template_families": extras.template_families,
        "profile": extras.profile,
    });
    crate::io::native::write_atomic(
        &out_dir.join(SUMMARY_JSON),
        serde_json::to_string_pretty(&json).expect("JSON of plain data").as_bytes(),
    )
}

/// Scan `templates` × the injections of `shard`, writing into `out_dir`: every template of the
/// settings' family (`template_approximant` from `f_lower_hz`).
pub fn run_scan(
    templates: &[Template],
    injections: &InjectionSet,
    settings: &ScanSettings,
    shard: Shard,
    out_dir: &Path,
    control: &ScanControl,
) -> Result<ScanEnd, ScanError> {
    let family = TemplateFamily { approximant: settings.template_approximant, f_lower_hz: settings.f_lower_hz };
    run_scan_bank(&ScanBank::uniform(templates.to_vec(), family), injections, settings, shard, out_dir, control)
}

/// Scan `bank` × the injections of `shard`, writing into `out_dir`, each template generated by
/// its own family and filtered from its own f_lower. The settings' `template_approximant` and
/// `f_lower_hz` must be the family of the bank's first template ([`ScanSettings::check_bank`]).
pub fn run_scan_bank(
    bank: &ScanBank,
    injections: &InjectionSet,
    settings: &ScanSettings,
    shard: Shard,
    out_dir: &Path,
    control: &ScanControl,
) -> Result<ScanEnd, ScanError> {
    let start = Instant::now();
    let templates = bank.templates.as_slice();
    settings.validate()?;
    injections.validate().map_err(ScanError::Injections)?;
    if templates.is_empty() {
        return Err(ScanError::EmptyBank);
    }
    settings.check_bank(bank)?;
    for (i, t) in templates.iter().enumerate() {
        let family = bank.family_of(i);
        crate::waveform::quasicircular::validate(family.approximant, &t.params(family.f_lower_hz))
            .map_err(|source| ScanError::Template { index: i, source })?;
    }
    let signal_approximant: Approximant = injections.meta.approximant.parse().map_err(ScanError::SignalModel)?;
    let claim = ClaimOptions { resume: control.resume, force: control.force };
    let _run_dir = RunDirectory::claim(out_dir, RUN_FILES, &[CHECKPOINT_FILE], claim)?;
    let identity = run_identity(bank, injections, settings, shard);
    let ckpt_path: PathBuf = out_dir.join(CHECKPOINT_FILE);
    let mut resumed = None;
    let (log, done): (CheckpointLog, Vec<InjectionResult>) = if ckpt_path.exists() {
        let (log, rec) = CheckpointLog::open::<_, InjectionResult>(&ckpt_path, &identity)?;
        let mut seen = std::collections::HashSet::new();
        let n_read = rec.records.len();
        let records: Vec<InjectionResult> = rec
            .records
            .into_iter()
            .filter(|r| r.injection_index < injections.len() && shard.contains(r.injection_index))
            .filter(|r| seen.insert(r.injection_index))
            .collect();
        resumed = Some(Resumed {
            records: records.len(),
            damaged_records: rec.damaged_records,
            damaged_bytes: rec.damaged_bytes,
            duplicates_dropped: n_read - records.len(),
        });
        (log, records)
    } else {
        (CheckpointLog::create(&ckpt_path, &identity)?, Vec::new())
    };
    let psd = settings.psd.load()?;
    let profile = ScanProfile::default();
    let engine = Engine {
        bank,
        templates,
        template_mchirp: templates.iter().map(|t| chirp_mass(t.mass1, t.mass2)).collect(),
        settings,
        psd,
        signal_approximant,
        grids: Mutex::new(HashMap::new()),
        bank_has_spins: templates.iter().any(|t| t.spin1z != 0.0 || t.spin2z != 0.0),
        profile: &profile,
    };
    let done_set: std::collections::HashSet<usize> = done.iter().map(|r| r.injection_index).collect();
    let todo: Vec<usize> = (0..injections.len()).filter(|&i| shard.contains(i) && !done_set.contains(&i)).collect();
    let threads = rayon::current_num_threads();
    // Injections run side by side (each worker thread takes the next one; each is parallel
    // inside too), and each result is appended to the checkpoint as soon as it is done, so an
    // interruption loses only the injections in progress.
    let state = Mutex::new(Progress { log, done, pairs: 0, n_new: 0, failure: None });
    let started = AtomicUsize::new(0);
    let stop_starting = AtomicBool::new(false);
    todo.par_iter().with_max_len(1).for_each(|&i| {
        // the first `max_injections` tasks run (the count alone decides: a flag set by a later
        // task must not stop an earlier one); a stop, the time limit or a failure stops the rest
        let n = started.fetch_add(1, Ordering::SeqCst);
        if control.max_injections.is_some_and(|m| n >= m) {
            return;
        }
        if stop_starting.load(Ordering::SeqCst)
            || control.stop.load(Ordering::SeqCst)
            || control.max_time.is_some_and(|t| start.elapsed() >= t)
        {
            stop_starting.store(true, Ordering::SeqCst);
            return;
        }
        let r = engine.scan_one(i, &injections.injections[i], injections);
        let mut guard = state.lock().expect("scan state lock");
        let g = &mut *guard;
        if g.failure.is_some() {
            return;
        }
        if let Err(e) = profile.time(Stage::Checkpoint, || g.log.append(&r)) {
            g.failure = Some(e);
            stop_starting.store(true, Ordering::SeqCst);
            return;
        }
        g.pairs += r.n_overlaps;
        g.n_new += 1;
        g.done.push(r);
        if let Some(p) = &control.progress {
            let pairs_per_s = g.pairs as f64 / start.elapsed().as_secs_f64();
            p.update(&ScanProgress { done: g.n_new, total: todo.len(), pairs_per_s });
        }
    });
    let Progress { mut done, pairs, n_new, failure, .. } = state.into_inner().expect("scan state lock");
    if let Some(e) = failure {
        return Err(e.into());
    }
    let wall = start.elapsed().as_secs_f64();
    let profile = profile.report(wall, threads);
    if n_new < todo.len() {
        return Ok(ScanEnd::Interrupted { done: done.len(), remaining: todo.len() - n_new, resumed, profile });
    }
    done.sort_by_key(|r| r.injection_index);
    let results = ScanResults { identity, results: done };
    let pairs_per_s = pairs as f64 / wall.max(1e-9);
    let summary = SummaryExtras {
        wall_time_s: wall,
        pairs_per_s,
        injection_approximant: Some(signal_approximant.name()),
        template_families: Some(bank.families()),
        profile: Some(&profile),
    };
    write_outputs(out_dir, &results, &summary)?;
    Ok(ScanEnd::Finished { results, wall_time_s: wall, pairs_per_s, resumed, profile })
}

/// A screening filter of either precision.
#[derive(Clone)]
enum Screen {
    Single(ScreenFilter),
    Double(SignalFilter),
}

/// A scan's state shared by the worker threads: the checkpoint, the results so far, the counts,
/// and the first checkpoint failure (which stops the run).
struct Progress {
    log: CheckpointLog,
    done: Vec<InjectionResult>,
    pairs: usize,
    n_new: usize,
    failure: Option<FormatError>,
}

/// What a part's `summary.json` (beside its results file) records that the results file does
/// not: the injection family and the template families (`None` where it is absent or unreadable).
fn recorded_families(results_file: &Path) -> (Option<String>, Option<Vec<TemplateFamily>>) {
    let summary = results_file.parent().map(|d| d.join(SUMMARY_JSON));
    let value: Option<serde_json::Value> =
        summary.and_then(|p| crate::io::read_input_text(&p).ok()).and_then(|text| serde_json::from_str(&text).ok());
    let Some(v) = value else { return (None, None) };
    let injection = v.get("injection_approximant").and_then(|a| a.as_str()).map(str::to_string);
    let templates = v.get("template_families").and_then(|f| serde_json::from_value(f.clone()).ok());
    (injection, templates)
}

/// The value every part records, or `None` when one records none or they differ.
fn common_record<T: Clone + PartialEq>(values: &[Option<T>]) -> Option<T> {
    let first = values.first()?.as_ref()?;
    values.iter().all(|v| v.as_ref() == Some(first)).then(|| first.clone())
}

/// Merge the results files of a run's shards into `out_dir` (native, CSV, summary). The merged
/// summary keeps the injection and template families when every part's `summary.json` records
/// the same. `force` as for a scan's output directory ([`ScanControl::force`]); a part inside
/// `out_dir` under a name the merge writes is refused.
pub fn merge_runs(parts: &[PathBuf], out_dir: &Path, force: bool) -> Result<ScanResults, ScanError> {
    let inputs: Vec<&Path> = parts.iter().map(PathBuf::as_path).collect();
    crate::io::output::refuse_overwriting_inputs(out_dir, RUN_FILES, &inputs)?;
    let loaded: Result<Vec<ScanResults>, FormatError> = parts.iter().map(|p| ScanResults::read(p)).collect();
    let merged = ScanResults::merge(loaded?)?;
    let (injection, templates): (Vec<_>, Vec<_>) = parts.iter().map(|p| recorded_families(p)).unzip();
    let (injection, templates) = (common_record(&injection), common_record(&templates));
    let _out = RunDirectory::claim(out_dir, RUN_FILES, &[], ClaimOptions { resume: false, force })?;
    let extras = SummaryExtras {
        wall_time_s: f64::NAN,
        pairs_per_s: f64::NAN,
        injection_approximant: injection.as_deref(),
        template_families: templates.as_deref(),
        profile: None,
    };
    write_outputs(out_dir, &merged, &extras)?;
    Ok(merged)
}
