//! sbank-style stochastic template placement (Harry, Allen & Sathyaprakash 2009; Ajith et al. 2014;
//! Privitera et al. 2014, the `sbank` code).
//!
//! Proposals are drawn from the seeded [`Xoshiro256StarStar`] with sbank's distribution
//! ([`Region::propose`]: uniform in the chirp times (τ₀, τ₃), then sbank's aligned-spin draw). A
//! proposal is **kept** when no template already kept (within the τ₀/τ₃ neighbourhood, see
//! [`super::matcher`]) matches it at the minimal match or above; so every proposal, kept or not, is
//! covered at the minimal match by the bank that results, and every rejected proposal was covered by
//! an earlier template.
//!
//! **Determinism.** The decision for proposal n depends only on the proposals before it: the match
//! of a pair is computed on one analysis grid for the whole bank, and a proposal is kept iff none of
//! the templates kept before it (within the window) covers it. Batches of proposals are screened in
//! parallel against the templates kept before the batch, then decided sequentially in proposal order
//! (checking, in addition, the templates kept earlier in the same batch), so the bank is the same for
//! any batch size and thread count. Checkpoints are written between batches and hold the generator
//! state, the proposal counter, the templates and the convergence state, so a resumed build continues
//! the exact same sequence and ends with the same bank, byte for byte.
//!
//! **Stopping** ([`Convergence`], any criterion met stops): sbank's `--convergence-threshold N`
//! (stop when (k + Σ kᵢ)/10 ≥ N, where kᵢ are the numbers of proposals it took for each of the last
//! ten acceptances, initially 1, and k the proposals since the last acceptance; checked before each
//! proposal, as sbank does), K consecutive rejections, the acceptance rate over the last K proposals
//! falling below r, a maximum number of templates (sbank's `--max-new-templates`) or of proposals.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use num_complex::Complex64;
use rayon::prelude::*;

use super::matcher::{covers, MatchCounters, MatchEngine, TemplateStore, Window};
use super::{
    fmt_f64, region_arguments, settings_arguments, Bank, BankError, Builder, Interval, MatchSettings, Region, Template,
    CHECKPOINT_KIND, CHECKPOINT_SCHEMA_VERSION,
};
use crate::io::native;
use crate::progress::Observer;
use crate::rng::Xoshiro256StarStar;

/// sbank's default `--convergence-threshold`.
pub const SBANK_DEFAULT_CONVERGENCE_THRESHOLD: f64 = 1000.0;
/// sbank's default seed.
pub const SBANK_DEFAULT_SEED: u64 = 1729;
/// Number of recent acceptances in sbank's convergence average.
const SBANK_HISTORY: usize = 10;

/// When a stochastic build stops (the first criterion met).
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Convergence {
    /// sbank's `--convergence-threshold N`: stop when the mean number of proposals per acceptance
    /// over the last ten acceptances (counting the current run of rejections) reaches N.
    pub sbank_threshold: Option<f64>,
    /// Stop after this many consecutive rejected proposals.
    pub max_consecutive_rejects: Option<u64>,
    /// Stop when the acceptance rate over the last `window` proposals falls below `rate` (checked
    /// once `window` proposals have been made).
    pub min_acceptance_rate: Option<(f64, u64)>,
    /// Stop when the bank holds this many templates (sbank's `--max-new-templates`).
    pub max_templates: Option<usize>,
    /// Stop after this many proposals.
    pub max_proposals: Option<u64>,
}

impl Convergence {
    /// sbank's default criterion, `--convergence-threshold 1000`.
    pub fn sbank(threshold: f64) -> Self {
        Self { sbank_threshold: Some(threshold), ..Self::default() }
    }

    pub fn validate(&self) -> Result<(), BankError> {
        let bad = |m: String| Err(BankError::Settings(m));
        if self.sbank_threshold.is_none()
            && self.max_consecutive_rejects.is_none()
            && self.min_acceptance_rate.is_none()
            && self.max_templates.is_none()
            && self.max_proposals.is_none()
        {
            return bad("no stopping criterion: set a convergence threshold, a rejection count, an acceptance rate or a maximum".into());
        }
        if let Some(n) = self.sbank_threshold {
            if !(n >= 1.0 && n.is_finite()) {
                return bad(format!("convergence threshold {n} must be ≥ 1"));
            }
        }
        if let Some((r, k)) = self.min_acceptance_rate {
            if !(r > 0.0 && r < 1.0) || k == 0 {
                return bad(format!("acceptance rate {r} must lie in (0, 1) over a window of ≥ 1 proposals ({k})"));
            }
        }
        Ok(())
    }
}

/// Why a build stopped.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum StopReason {
    /// sbank's criterion: the mean proposals per acceptance reached the threshold.
    Converged {
        proposals_per_acceptance: f64,
    },
    ConsecutiveRejects(u64),
    AcceptanceRate {
        rate: f64,
        window: u64,
    },
    MaxTemplates(usize),
    MaxProposals(u64),
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Converged { proposals_per_acceptance } => {
                write!(f, "converged: {proposals_per_acceptance:.1} proposals per acceptance (sbank criterion)")
            }
            Self::ConsecutiveRejects(k) => write!(f, "{k} consecutive rejections"),
            Self::AcceptanceRate { rate, window } => write!(f, "acceptance rate {rate:.3e} over {window} proposals"),
            Self::MaxTemplates(n) => write!(f, "reached {n} templates"),
            Self::MaxProposals(n) => write!(f, "reached {n} proposals"),
        }
    }
}

/// Everything that determines a stochastic bank (and nothing else: a checkpoint is resumed only
/// with an equal configuration).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StochasticConfig {
    pub region: Region,
    pub settings: MatchSettings,
    pub min_match: f64,
    pub seed: u64,
    pub convergence: Convergence,
    pub window: Window,
}

impl StochasticConfig {
    /// Equal in everything but the stopping criteria, so that both draw and keep the same proposals
    /// (one bank is a prefix of the other).
    pub fn same_bank_as(&self, other: &Self) -> bool {
        self.region == other.region
            && self.settings == other.settings
            && self.min_match == other.min_match
            && self.seed == other.seed
            && self.window == other.window
    }

    pub fn validate(&self) -> Result<(), BankError> {
        self.region.validate()?;
        self.settings.validate()?;
        self.convergence.validate()?;
        self.window.validate()?;
        if !(self.min_match > 0.0 && self.min_match < 1.0) {
            return Err(BankError::Settings(format!("minimal match {} must lie in (0, 1)", self.min_match)));
        }
        self.region.check_sampleable(self.settings.f_lower_hz)
    }

    /// The builder record: every setting that determines the bank, in a fixed order.
    pub fn builder(&self) -> Builder {
        let mut a = region_arguments(&self.region);
        a.extend(settings_arguments(&self.settings));
        a.push(("min-match".into(), fmt_f64(self.min_match)));
        a.push(("seed".into(), self.seed.to_string()));
        let c = &self.convergence;
        if let Some(n) = c.sbank_threshold {
            a.push(("convergence-threshold".into(), fmt_f64(n)));
        }
        if let Some(k) = c.max_consecutive_rejects {
            a.push(("max-consecutive-rejects".into(), k.to_string()));
        }
        if let Some((r, k)) = c.min_acceptance_rate {
            a.push(("min-acceptance-rate".into(), fmt_f64(r)));
            a.push(("acceptance-window".into(), k.to_string()));
        }
        if let Some(n) = c.max_templates {
            a.push(("max-new-templates".into(), n.to_string()));
        }
        if let Some(n) = c.max_proposals {
            a.push(("max-proposals".into(), n.to_string()));
        }
        a.push(("tau0-window".into(), fmt_f64(self.window.tau0_s)));
        if let Some(w) = self.window.tau3_s {
            a.push(("tau3-window".into(), fmt_f64(w)));
        }
        Builder::new("stochastic", a)
    }
}

/// The builder arguments of the stopping criteria ([`StochasticConfig::builder`]): the only ones
/// that may differ between a build and its resumption or extension.
const CONVERGENCE_ARGUMENTS: [&str; 6] = [
    "convergence-threshold",
    "max-consecutive-rejects",
    "min-acceptance-rate",
    "acceptance-window",
    "max-new-templates",
    "max-proposals",
];

/// The convergence bookkeeping (part of a checkpoint).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
struct ConvergenceState {
    /// Proposals it took for each of the last ten acceptances (sbank's `ks`, initially ten 1s).
    ks: VecDeque<u64>,
    /// Proposals since the last acceptance (sbank's `k`).
    since_accept: u64,
    /// Outcomes of the last proposals (for the acceptance-rate criterion), and their sum.
    recent: VecDeque<bool>,
    recent_accepted: u64,
}

impl ConvergenceState {
    fn new() -> Self {
        Self {
            ks: VecDeque::from(vec![1; SBANK_HISTORY]),
            since_accept: 0,
            recent: VecDeque::new(),
            recent_accepted: 0,
        }
    }

    /// sbank's (k + Σ kᵢ)/10.
    fn proposals_per_acceptance(&self) -> f64 {
        (self.since_accept + self.ks.iter().sum::<u64>()) as f64 / self.ks.len() as f64
    }

    /// Checked before each proposal.
    fn stop(&self, c: &Convergence, templates: usize, proposals: u64) -> Option<StopReason> {
        if let Some(n) = c.sbank_threshold {
            let r = self.proposals_per_acceptance();
            if !(r < n) {
                return Some(StopReason::Converged { proposals_per_acceptance: r });
            }
        }
        if let Some(n) = c.max_templates {
            if templates >= n {
                return Some(StopReason::MaxTemplates(n));
            }
        }
        if let Some(k) = c.max_consecutive_rejects {
            if self.since_accept >= k {
                return Some(StopReason::ConsecutiveRejects(k));
            }
        }
        if let Some((rate, window)) = c.min_acceptance_rate {
            if self.recent.len() as u64 >= window {
                let r = self.recent_accepted as f64 / window as f64;
                if r < rate {
                    return Some(StopReason::AcceptanceRate { rate: r, window });
                }
            }
        }
        if let Some(n) = c.max_proposals {
            if proposals >= n {
                return Some(StopReason::MaxProposals(n));
            }
        }
        None
    }

    fn record(&mut self, accepted: bool, c: &Convergence) {
        self.since_accept += 1;
        if accepted {
            self.ks.push_back(self.since_accept);
            if self.ks.len() > SBANK_HISTORY {
                self.ks.pop_front();
            }
            self.since_accept = 0;
        }
        if let Some((_, window)) = c.min_acceptance_rate {
            self.recent.push_back(accepted);
            self.recent_accepted += accepted as u64;
            while self.recent.len() as u64 > window {
                if self.recent.pop_front() == Some(true) {
                    self.recent_accepted -= 1;
                }
            }
        }
    }
}

/// A resumable snapshot of a build, taken between batches.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Checkpoint {
    config: StochasticConfig,
    rng: Xoshiro256StarStar,
    proposals: u64,
    templates: Vec<Template>,
    state: ConvergenceState,
    counters: MatchCounters,
}

impl Checkpoint {
    /// The accept/reject record of every proposal so far, recovered without a single match: the
    /// proposals are redrawn from the RNG seed, and the templates are exactly the accepted ones, in
    /// order. Also checks that the redrawn generator ends in the checkpoint's state.
    pub fn replay_outcomes(&self) -> Result<Vec<bool>, String> {
        let f_lower = self.config.settings.f_lower_hz;
        let tau_box = self.config.region.chirp_time_box(f_lower);
        let mut rng = Xoshiro256StarStar::seed_from_u64(self.config.seed);
        let mut next = self.templates.iter().peekable();
        let mut outcomes = Vec::with_capacity(self.proposals as usize);
        for _ in 0..self.proposals {
            let p = self.config.region.propose(&mut rng, f_lower, &tau_box);
            let accepted = next.peek().is_some_and(|t| **t == p);
            if accepted {
                next.next();
            }
            outcomes.push(accepted);
        }
        if next.next().is_some() || rng != self.rng {
            return Err(format!(
                "its templates are not the accepted proposals of seed {} (inconsistent checkpoint)",
                self.config.seed
            ));
        }
        Ok(outcomes)
    }

    /// The state of a build of `config` right after the last template of `bank` (a finished
    /// stochastic bank of the same settings) was kept, recovered without a single match: the
    /// proposals are redrawn from the RNG seed up to the one that is the bank's last template. Its
    /// stopping criterion is that point itself, so that [`build`] resuming from it under
    /// `config`'s criteria replays the record under them (cutting the bank back where they stop
    /// earlier) and otherwise goes on: the result is the bank a fresh build with `config` gives.
    /// The proposals the finished build rejected after its last template are redrawn and
    /// rejected again. The match counters start at zero (the bank file does not keep them).
    pub fn from_finished_bank(config: &StochasticConfig, bank: &Bank) -> Result<Self, BankError> {
        let refuse = |m: String| Err(BankError::Settings(format!("cannot extend this bank: {m}")));
        let settings_args = |b: &Builder| -> Vec<(String, String)> {
            b.arguments.iter().filter(|(k, _)| !CONVERGENCE_ARGUMENTS.contains(&k.as_str())).cloned().collect()
        };
        if bank.builder.name != "stochastic" {
            return refuse(format!("it was made by the {} builder, not the stochastic one", bank.builder.name));
        }
        if settings_args(&bank.builder) != settings_args(&config.builder())
            || bank.settings != config.settings
            || bank.region != config.region
            || bank.min_match != Some(config.min_match)
            || bank.seed != Some(config.seed)
        {
            return refuse("it was built with other settings (only the stopping criteria may change); use its builder arguments (`bank info`)".into());
        }
        let f_lower = config.settings.f_lower_hz;
        let tau_box = config.region.chirp_time_box(f_lower);
        let mut rng = Xoshiro256StarStar::seed_from_u64(config.seed);
        // A finished build makes at most sbank-threshold-many proposals per template on average;
        // far beyond that the templates cannot be this RNG seed's proposals.
        let limit = 1_000_000u64.max(10_000 * bank.templates.len() as u64);
        let mut proposals = 0u64;
        for t in &bank.templates {
            loop {
                let p = config.region.propose(&mut rng, f_lower, &tau_box);
                proposals += 1;
                if p == *t {
                    break;
                }
                if proposals >= limit {
                    return refuse(format!(
                        "its templates are not the proposals of seed {} ({limit} redrawn)",
                        config.seed
                    ));
                }
            }
        }
        let mut placeholder = config.clone();
        placeholder.convergence = Convergence { max_proposals: Some(proposals), ..Convergence::default() };
        let mut ck = Self {
            config: placeholder,
            rng,
            proposals,
            templates: bank.templates.clone(),
            state: ConvergenceState::new(),
            counters: MatchCounters::default(),
        };
        for accepted in ck.replay_outcomes().map_err(BankError::Settings)? {
            ck.state.record(accepted, &ck.config.convergence);
        }
        Ok(ck)
    }

    /// Write the checkpoint (as a build does between batches).
    pub fn write_to(&self, path: &Path) -> Result<(), BankError> {
        self.write(path)
    }

    /// sbank's mean proposals per acceptance over the last ten acceptances, at the checkpoint.
    pub fn proposals_per_acceptance(&self) -> f64 {
        self.state.proposals_per_acceptance()
    }

    pub fn proposals(&self) -> u64 {
        self.proposals
    }
    /// The work done so far (all runs of the build).
    pub fn counters(&self) -> MatchCounters {
        self.counters
    }
    pub fn templates(&self) -> &[Template] {
        &self.templates
    }
    pub fn config(&self) -> &StochasticConfig {
        &self.config
    }

    pub fn read(path: &Path) -> Result<Self, BankError> {
        Ok(native::read(path, CHECKPOINT_KIND, CHECKPOINT_SCHEMA_VERSION)?)
    }

    fn write(&self, path: &Path) -> Result<(), BankError> {
        native::write(path, CHECKPOINT_KIND, CHECKPOINT_SCHEMA_VERSION, self)?;
        Ok(())
    }
}

/// Progress of a build, reported after each batch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BuildProgress {
    pub proposals: u64,
    pub templates: usize,
    /// sbank's mean proposals per acceptance over the last ten acceptances.
    pub proposals_per_acceptance: f64,
    pub counters: MatchCounters,
    pub elapsed_s: f64,
}

/// Most proposals one parallel batch may screen.
pub const MAX_BATCH_SIZE: usize = 1 << 20;

/// A batch size of 1 … [`MAX_BATCH_SIZE`] proposals (`None`: chosen by the build).
pub fn check_batch_size(name: &str, b: Option<usize>) -> Result<(), crate::input::InputError> {
    match b {
        Some(n) if n == 0 || n > MAX_BATCH_SIZE => {
            Err(crate::input::InputError::invalid(name, n, format!("give 1 … {MAX_BATCH_SIZE} proposals")))
        }
        _ => Ok(()),
    }
}

/// A template-cache budget the machine's memory can hold.
pub fn check_cache_budget(name: &str, bytes: usize) -> Result<(), crate::input::InputError> {
    crate::input::check_memory(format_args!("{name} (the template cache)"), bytes as u128, 1, "; lower it")
}

/// How a build runs (none of this changes the bank).
pub struct BuildOptions<'a> {
    /// Where checkpoints go (`None`: no checkpoints).
    pub checkpoint: Option<PathBuf>,
    /// Checkpoint after this many new templates since the last checkpoint …
    pub checkpoint_every_templates: usize,
    /// … or this many seconds, whichever comes first (at the next batch boundary).
    pub checkpoint_every_s: f64,
    /// Continue from the checkpoint when it exists (otherwise start afresh).
    pub resume: bool,
    /// Memory for cached template waveforms, bytes.
    pub cache_budget_bytes: usize,
    /// Proposals per batch (`None`: chosen from the thread count and the acceptance rate).
    pub batch_size: Option<usize>,
    /// Set to stop at the next batch boundary with a checkpoint (e.g. from a SIGINT handler).
    pub interrupt: Option<Arc<AtomicBool>>,
    /// Told after each batch.
    pub progress: Option<&'a dyn Observer<BuildProgress>>,
}

impl Default for BuildOptions<'_> {
    fn default() -> Self {
        Self {
            checkpoint: None,
            checkpoint_every_templates: 100,
            checkpoint_every_s: 30.0,
            resume: false,
            cache_budget_bytes: 2 << 30,
            batch_size: None,
            interrupt: None,
            progress: None,
        }
    }
}

/// Work statistics of a build.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BuildStats {
    pub proposals: u64,
    pub templates: usize,
    pub counters: MatchCounters,
    /// Templates whose waveform was cached at the end.
    pub cached_templates: usize,
    pub cached_bytes: usize,
    /// Wall time of this run (not counting earlier runs of a resumed build), s.
    pub wall_s: f64,
    /// The proposal count this run resumed from (0 for a fresh build).
    pub resumed_from: u64,
    pub delta_f_hz: f64,
    pub f_upper_hz: f64,
    pub band_bins: usize,
}

/// The result of [`build`] (returned once per build, so the unboxed bank costs nothing).
#[derive(Debug)]
#[allow(clippy::large_enum_variant)]
pub enum BuildOutcome {
    /// The build stopped on its criterion; the bank is complete (and the checkpoint removed).
    Finished { bank: Bank, reason: StopReason, stats: BuildStats },
    /// The interrupt flag was set; the state is in the checkpoint (when one is configured).
    Interrupted { checkpoint: Option<PathBuf>, stats: BuildStats },
}

/// What the parallel screen found for one proposal.
enum Screen {
    Covered,
    Open(Vec<Complex64>),
}

/// Screen one proposal against templates [0, n) of the store (the window's nearest first).
fn screen(
    store: &TemplateStore,
    engine: &MatchEngine,
    config: &StochasticConfig,
    proposal: &Template,
    scratch: &mut (Vec<Complex64>, Vec<(f64, usize)>),
    counters: &mut MatchCounters,
) -> Result<Screen, BankError> {
    let band = engine.generate(proposal)?;
    let (wave, cands) = scratch;
    store.candidates(proposal, &config.window, 0, cands);
    if !cands.is_empty() {
        let mut sf = engine.signal(&band)?;
        for &(_, i) in cands.iter() {
            let t = store.waveform(i, engine, wave, counters)?;
            if covers(&mut sf, t, config.min_match, counters)?.0 {
                return Ok(Screen::Covered);
            }
        }
    }
    Ok(Screen::Open(band))
}

fn default_batch(threads: usize, proposals_per_acceptance: f64) -> usize {
    // Early on almost every proposal is kept and the in-batch checks are sequential: small
    // batches. Later almost all are rejected in the parallel screen: large batches.
    let per_thread = if proposals_per_acceptance < 4.0 {
        1
    } else if proposals_per_acceptance < 50.0 {
        4
    } else {
        16
    };
    threads.max(1) * per_thread
}

/// The bank a finished build of `config` with these templates is.
fn finished_bank(config: &StochasticConfig, templates: Vec<Template>) -> Bank {
    Bank::new(
        config.settings.clone(),
        config.region.clone(),
        config.builder(),
        Some(config.min_match),
        Some(config.seed),
        templates,
    )
}

/// Build (or resume) a stochastic bank. Runs on the current rayon pool.
pub fn build(config: &StochasticConfig, options: &BuildOptions) -> Result<BuildOutcome, BankError> {
    config.validate()?;
    let started = Instant::now();
    let engine = MatchEngine::new(&config.settings, &config.region)?;
    let f_lower = config.settings.f_lower_hz;
    let tau_box: (Interval, Interval) = config.region.chirp_time_box(f_lower);

    let mut store = TemplateStore::new(f_lower, options.cache_budget_bytes);
    let mut rng = Xoshiro256StarStar::seed_from_u64(config.seed);
    let mut proposals: u64 = 0;
    let mut state = ConvergenceState::new();
    let mut counters = MatchCounters::default();
    let mut resumed_from = 0;
    if let (true, Some(path)) = (options.resume, &options.checkpoint) {
        if path.exists() {
            let mut ck = Checkpoint::read(path)?;
            if !ck.config.same_bank_as(config) {
                return Err(BankError::Checkpoint {
                    path: path.display().to_string(),
                    message: "written by a build with different settings (only the stopping criteria may change on resume); remove it or use the same arguments".into(),
                });
            }
            if ck.config.convergence != config.convergence {
                // New stopping criteria: replay the checkpoint's acceptance record under them. Where
                // they would have stopped earlier, the bank is the prefix kept up to that proposal —
                // exactly what a fresh build with these criteria gives.
                let outcomes = ck
                    .replay_outcomes()
                    .map_err(|message| BankError::Checkpoint { path: path.display().to_string(), message })?;
                let mut s = ConvergenceState::new();
                let mut kept = 0;
                for (n, &accepted) in outcomes.iter().enumerate() {
                    if let Some(reason) = s.stop(&config.convergence, kept, n as u64) {
                        let stats = BuildStats {
                            proposals: n as u64,
                            templates: kept,
                            counters: ck.counters,
                            cached_templates: 0,
                            cached_bytes: 0,
                            wall_s: started.elapsed().as_secs_f64(),
                            resumed_from: ck.proposals,
                            delta_f_hz: engine.delta_f_hz(),
                            f_upper_hz: engine.f_upper_hz(),
                            band_bins: engine.band_len(),
                        };
                        ck.templates.truncate(kept);
                        let bank = finished_bank(config, ck.templates);
                        let _ = std::fs::remove_file(path);
                        return Ok(BuildOutcome::Finished { bank, reason, stats });
                    }
                    s.record(accepted, &config.convergence);
                    kept += accepted as usize;
                }
                ck.state = s;
            }
            for t in &ck.templates {
                store.push(*t, None);
            }
            store.fill_cache(&engine)?;
            rng = ck.rng;
            proposals = ck.proposals;
            state = ck.state;
            counters = ck.counters;
            resumed_from = proposals;
        }
    }

    let stats = |store: &TemplateStore, proposals: u64, counters: MatchCounters| BuildStats {
        proposals,
        templates: store.len(),
        counters,
        cached_templates: store.cached_count(),
        cached_bytes: store.cached_bytes(),
        wall_s: started.elapsed().as_secs_f64(),
        resumed_from,
        delta_f_hz: engine.delta_f_hz(),
        f_upper_hz: engine.f_upper_hz(),
        band_bins: engine.band_len(),
    };
    let write_checkpoint =
        |store: &TemplateStore, rng: &Xoshiro256StarStar, proposals, state: &ConvergenceState, counters| match &options
            .checkpoint
        {
            Some(path) => Checkpoint {
                config: config.clone(),
                rng: rng.clone(),
                proposals,
                templates: store.templates().to_vec(),
                state: state.clone(),
                counters,
            }
            .write(path),
            None => Ok(()),
        };

    let threads = rayon::current_num_threads();
    let mut last_ck_time = Instant::now();
    let mut last_ck_templates = store.len();
    let mut cands = Vec::new();
    let mut wave = Vec::new();
    let reason = 'outer: loop {
        if options.interrupt.as_ref().is_some_and(|f| f.load(Ordering::SeqCst)) {
            write_checkpoint(&store, &rng, proposals, &state, counters)?;
            return Ok(BuildOutcome::Interrupted {
                checkpoint: options.checkpoint.clone(),
                stats: stats(&store, proposals, counters),
            });
        }
        // Nothing is drawn when the criterion is already met.
        if let Some(r) = state.stop(&config.convergence, store.len(), proposals) {
            break 'outer r;
        }
        let batch_len = options.batch_size.unwrap_or_else(|| default_batch(threads, state.proposals_per_acceptance()));
        let batch: Vec<Template> =
            (0..batch_len.max(1)).map(|_| config.region.propose(&mut rng, f_lower, &tau_box)).collect();
        let n_before = store.len();
        let screened: Vec<(Result<Screen, BankError>, MatchCounters)> = batch
            .par_iter()
            .map_init(
                || (Vec::new(), Vec::new()),
                |scratch, p| {
                    let mut c = MatchCounters::default();
                    let r = screen(&store, &engine, config, p, scratch, &mut c);
                    (r, c)
                },
            )
            .collect();
        for (proposal, (result, c)) in batch.iter().zip(screened) {
            if let Some(r) = state.stop(&config.convergence, store.len(), proposals) {
                break 'outer r;
            }
            counters.add(&c);
            let accepted = match result? {
                Screen::Covered => false,
                Screen::Open(band) => {
                    // the templates kept earlier in this batch
                    store.candidates(proposal, &config.window, n_before, &mut cands);
                    let mut covered = false;
                    if !cands.is_empty() {
                        let mut sf = engine.signal(&band)?;
                        for &(_, i) in &cands {
                            let t = store.waveform(i, &engine, &mut wave, &mut counters)?;
                            if covers(&mut sf, t, config.min_match, &mut counters)?.0 {
                                covered = true;
                                break;
                            }
                        }
                    }
                    if !covered {
                        store.push(*proposal, Some(&band));
                    }
                    !covered
                }
            };
            proposals += 1;
            state.record(accepted, &config.convergence);
        }
        if let Some(observer) = options.progress {
            observer.update(&BuildProgress {
                proposals,
                templates: store.len(),
                proposals_per_acceptance: state.proposals_per_acceptance(),
                counters,
                elapsed_s: started.elapsed().as_secs_f64(),
            });
        }
        if options.checkpoint.is_some()
            && (store.len() >= last_ck_templates + options.checkpoint_every_templates.max(1)
                || last_ck_time.elapsed().as_secs_f64() >= options.checkpoint_every_s)
        {
            write_checkpoint(&store, &rng, proposals, &state, counters)?;
            last_ck_time = Instant::now();
            last_ck_templates = store.len();
        }
    };
    let st = stats(&store, proposals, counters);
    let bank = finished_bank(config, store.into_templates());
    if let Some(path) = &options.checkpoint {
        if path.exists() {
            let _ = std::fs::remove_file(path);
        }
    }
    Ok(BuildOutcome::Finished { bank, reason, stats: st })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sbank_convergence_bookkeeping() {
        let c = Convergence::sbank(3.0);
        let mut s = ConvergenceState::new();
        assert_eq!(s.proposals_per_acceptance(), 1.0);
        assert!(s.stop(&c, 0, 0).is_none());
        // one acceptance after 5 proposals: ks = [1 ×9, 5] → 14/10
        for _ in 0..4 {
            s.record(false, &c);
        }
        s.record(true, &c);
        assert_eq!(s.proposals_per_acceptance(), 1.4);
        // 16 rejections: (16 + 14)/10 = 3.0, which reaches the threshold 3 → stop (not at 15: 2.9)
        for _ in 0..15 {
            s.record(false, &c);
        }
        assert!(s.stop(&c, 1, 20).is_none());
        s.record(false, &c);
        assert!(matches!(s.stop(&c, 1, 21), Some(StopReason::Converged { .. })));
        let k = Convergence { max_consecutive_rejects: Some(16), ..Default::default() };
        assert_eq!(s.stop(&k, 1, 21), Some(StopReason::ConsecutiveRejects(16)));
        let r = Convergence { min_acceptance_rate: Some((0.2, 10)), ..Default::default() };
        let mut s = ConvergenceState::new();
        for i in 0..10 {
            s.record(i % 4 == 0, &r);
        }
        assert!(s.stop(&r, 3, 10).is_none(), "3/10 accepted");
        // the window (last 10) still holds 2 acceptances after 4 more rejections (0.2, not < 0.2)…
        for _ in 0..4 {
            s.record(false, &r);
        }
        assert!(s.stop(&r, 3, 14).is_none(), "2/10 accepted");
        // …and 1/10 after the fifth
        s.record(false, &r);
        assert!(matches!(s.stop(&r, 3, 15), Some(StopReason::AcceptanceRate { .. })));
        assert!(Convergence::default().validate().is_err());
    }
}
