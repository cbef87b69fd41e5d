//! `fitfactor bank …`: build (grid, stochastic), verify, inspect, export and import template banks.
//! Flags follow sbank's names where sbank has them.

use fitfactor::io::csv::CsvWriter;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand, ValueEnum};
use fitfactor::progress::VerifyProgress;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use fitfactor::bank::format::{bank_from_table, read_csv, write_csv, ImportOptions, ImportedTable};
use fitfactor::bank::grid::{Axis, GridSpec, MassAxes, Spacing};
use fitfactor::bank::matcher::{Window, DEFAULT_TAU0_WINDOW_S, DEFAULT_TAU3_WINDOW_S};
use fitfactor::bank::stochastic::{
    build, BuildOptions, BuildOutcome, BuildProgress, Checkpoint, Convergence, StochasticConfig,
    SBANK_DEFAULT_CONVERGENCE_THRESHOLD, SBANK_DEFAULT_SEED,
};
use fitfactor::bank::verify::{verify, PointDistribution, VerifyConfig};
use fitfactor::bank::{
    Bank, Interval, Limits, MatchSettings, NeutronStarSpins, Region, DEFAULT_MIN_MATCH, DEFAULT_SAMPLE_RATE_HZ,
};
use fitfactor::waveform::Approximant;

use super::{Output, PsdArgs};

#[derive(Args, Debug)]
pub struct BankCmd {
    #[command(subcommand)]
    pub what: BankWhat,
}

#[derive(Subcommand, Debug)]
pub enum BankWhat {
    /// A regular grid in (m1, m2), (Mc, eta) or (tau0, tau3) × (spin1z, spin2z), inside the region.
    Grid(Box<GridCmd>),
    /// sbank-style stochastic placement with a minimal match (seeded, parallel, checkpointed, resumable).
    Stochastic(Box<StochasticCmd>),
    /// Fitting factors of random points of the bank's region against the bank.
    Verify(Box<VerifyCmd>),
    /// Size, ranges, approximant, f_lower, PSD, builder and its arguments, seed.
    Info(InfoCmd),
    /// Write a bank as CSV or as a PyCBC-layout HDF5 file.
    Export(Box<ExportCmd>),
    /// Read a PyCBC/sbank HDF5 bank or a CSV table into a native bank file.
    Import(Box<ImportCmd>),
}

/// The region of parameter space (sbank's constraints).
#[derive(Args, Debug, Clone)]
pub struct RegionArgs {
    /// Minimum mass of the heavier component (M☉).
    #[arg(long, visible_aliases = ["min-mass1"])]
    pub mass1_min: f64,
    /// Maximum mass of the heavier component (M☉).
    #[arg(long, visible_aliases = ["max-mass1"])]
    pub mass1_max: f64,
    /// Minimum mass of the lighter component (default: --mass1-min, as sbank).
    #[arg(long, visible_aliases = ["min-mass2"])]
    pub mass2_min: Option<f64>,
    /// Maximum mass of the lighter component (default: --mass1-max, as sbank).
    #[arg(long, visible_aliases = ["max-mass2"])]
    pub mass2_max: Option<f64>,
    #[arg(long, visible_aliases = ["min-total-mass"])]
    pub mtotal_min: Option<f64>,
    #[arg(long, visible_aliases = ["max-total-mass"])]
    pub mtotal_max: Option<f64>,
    /// Minimum mass ratio q = m1/m2 ≥ 1.
    #[arg(long)]
    pub mratio_min: Option<f64>,
    /// Maximum mass ratio q = m1/m2.
    #[arg(long)]
    pub mratio_max: Option<f64>,
    #[arg(long)]
    pub mchirp_min: Option<f64>,
    #[arg(long)]
    pub mchirp_max: Option<f64>,
    /// Minimum aligned spin of component 1 (default 0: non-spinning).
    #[arg(long, visible_alias = "spin1-min", default_value_t = 0.0, allow_negative_numbers = true)]
    pub spin1z_min: f64,
    #[arg(long, visible_alias = "spin1-max", default_value_t = 0.0, allow_negative_numbers = true)]
    pub spin1z_max: f64,
    /// Minimum aligned spin of component 2 (default: the spin1z range, as sbank).
    #[arg(long, visible_alias = "spin2-min", allow_negative_numbers = true)]
    pub spin2z_min: Option<f64>,
    #[arg(long, visible_alias = "spin2-max", allow_negative_numbers = true)]
    pub spin2z_max: Option<f64>,
    /// Components lighter than this mass (M☉) are neutron stars and take the --ns-spin-* limits.
    #[arg(long, requires = "ns_spin_max")]
    pub ns_bh_boundary_mass: Option<f64>,
    /// Minimum neutron-star spin (default: −(--ns-spin-max)).
    #[arg(long, allow_negative_numbers = true, requires = "ns_bh_boundary_mass")]
    pub ns_spin_min: Option<f64>,
    /// Maximum neutron-star spin, e.g. 0.05.
    #[arg(long, allow_negative_numbers = true, requires = "ns_bh_boundary_mass")]
    pub ns_spin_max: Option<f64>,
}

impl RegionArgs {
    pub fn region(&self) -> Result<Region> {
        let mass1 = Interval::new(self.mass1_min, self.mass1_max);
        let mass2 = Interval::new(self.mass2_min.unwrap_or(self.mass1_min), self.mass2_max.unwrap_or(self.mass1_max));
        let spin1 = Interval::new(self.spin1z_min, self.spin1z_max);
        let spin2 = Interval::new(self.spin2z_min.unwrap_or(spin1.min), self.spin2z_max.unwrap_or(spin1.max));
        let mut r = Region::new(mass1, mass2, spin1, spin2);
        r.mtotal = Limits { min: self.mtotal_min, max: self.mtotal_max };
        r.mratio = Limits { min: self.mratio_min, max: self.mratio_max };
        r.mchirp = Limits { min: self.mchirp_min, max: self.mchirp_max };
        if let (Some(m), Some(hi)) = (self.ns_bh_boundary_mass, self.ns_spin_max) {
            r.ns_spins =
                Some(NeutronStarSpins { boundary_mass: m, spin: Interval::new(self.ns_spin_min.unwrap_or(-hi), hi) });
        }
        r.validate()?;
        Ok(r)
    }
}

/// How matches are computed.
#[derive(Args, Debug, Clone)]
pub struct MatchArgs {
    /// Template approximant: IMRPhenomD, IMRPhenomXAS or TaylorF2.
    #[arg(long, default_value = "IMRPhenomD")]
    pub approximant: String,
    /// Lower frequency cutoff of the match and start of the templates, Hz (sbank's --flow).
    #[arg(long, visible_aliases = ["flow", "low-frequency-cutoff", "f-low"], default_value_t = 15.0)]
    pub f_lower: f64,
    /// Sample rate of the analysis grid, Hz (f_upper ≤ sample_rate/2).
    #[arg(long, default_value_t = DEFAULT_SAMPLE_RATE_HZ)]
    pub sample_rate: f64,
    /// Upper frequency cutoff, Hz (default: min(sample_rate/2, the approximant's end frequency)).
    #[arg(long, visible_aliases = ["high-frequency-cutoff", "fhigh-max"])]
    pub f_upper: Option<f64>,
    #[command(flatten)]
    pub psd: PsdArgs,
}

impl MatchArgs {
    pub fn settings(&self) -> Result<MatchSettings> {
        let approximant: Approximant = self.approximant.parse()?;
        let mut s = MatchSettings::new(approximant, self.f_lower);
        s.sample_rate_hz = self.sample_rate;
        s.f_upper_hz = self.f_upper;
        s.psd = self.psd.spec()?;
        s.validate()?;
        Ok(s)
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MassCoords {
    /// Component masses (m1, m2): --mass1-points/--mass1-step, --mass2-points/--mass2-step.
    M1m2,
    /// Chirp mass and symmetric mass ratio: --mchirp-points/--mchirp-step, --eta-points/--eta-step.
    McEta,
    /// Chirp times at f_lower: --tau0-points/--tau0-step, --tau3-points/--tau3-step.
    Tau0Tau3,
}

#[derive(Args, Debug)]
pub struct GridCmd {
    #[command(flatten)]
    pub region: RegionArgs,
    #[command(flatten)]
    pub matching: MatchArgs,
    /// Coordinates of the mass grid.
    #[arg(long, value_enum, default_value = "m1m2")]
    pub mass_coords: MassCoords,
    #[arg(long)]
    pub mass1_points: Option<usize>,
    #[arg(long)]
    pub mass1_step: Option<f64>,
    #[arg(long)]
    pub mass2_points: Option<usize>,
    #[arg(long)]
    pub mass2_step: Option<f64>,
    #[arg(long)]
    pub mchirp_points: Option<usize>,
    #[arg(long)]
    pub mchirp_step: Option<f64>,
    /// η range of an mc-eta grid (default: the region's).
    #[arg(long)]
    pub eta_min: Option<f64>,
    #[arg(long)]
    pub eta_max: Option<f64>,
    #[arg(long)]
    pub eta_points: Option<usize>,
    #[arg(long)]
    pub eta_step: Option<f64>,
    /// τ0 range (s at f_lower) of a tau0-tau3 grid (default: the region's).
    #[arg(long)]
    pub tau0_min: Option<f64>,
    #[arg(long)]
    pub tau0_max: Option<f64>,
    #[arg(long)]
    pub tau0_points: Option<usize>,
    #[arg(long)]
    pub tau0_step: Option<f64>,
    #[arg(long)]
    pub tau3_min: Option<f64>,
    #[arg(long)]
    pub tau3_max: Option<f64>,
    #[arg(long)]
    pub tau3_points: Option<usize>,
    #[arg(long)]
    pub tau3_step: Option<f64>,
    /// Points along spin1z (end points included; needed unless the spin1z range is one value).
    #[arg(long)]
    pub spin1z_points: Option<usize>,
    #[arg(long)]
    pub spin1z_step: Option<f64>,
    #[arg(long)]
    pub spin2z_points: Option<usize>,
    #[arg(long)]
    pub spin2z_step: Option<f64>,
    /// Output bank file.
    #[arg(long, visible_aliases = ["output-file", "output-filename"])]
    pub out: PathBuf,
}

fn axis(name: &str, range: Interval, points: Option<usize>, step: Option<f64>) -> Result<Axis> {
    let spacing = match (points, step) {
        (Some(_), Some(_)) => bail!("give --{name}-points or --{name}-step, not both"),
        (Some(n), None) => Spacing::Count(n),
        (None, Some(s)) => Spacing::Step(s),
        (None, None) if range.min == range.max => Spacing::Count(1),
        (None, None) => bail!("the {name} axis needs --{name}-points or --{name}-step"),
    };
    Ok(Axis { range, spacing })
}

fn run_grid(c: GridCmd, out: Output) -> Result<()> {
    super::check_output_file(&c.out, &c.matching.psd.input_files(), out)?;
    let (spec, settings) = c.spec()?;
    let bank = spec.build(&settings)?;
    bank.write(&c.out).with_context(|| format!("writing {}", c.out.display()))?;
    if out.json {
        println!("{}", serde_json::json!({"templates": bank.len(), "out": c.out}));
    } else if !out.quiet {
        println!("grid bank: {} templates -> {}", bank.len(), c.out.display());
    }
    Ok(())
}

impl GridCmd {
    /// The grid's definition and match settings, validated (no template is made).
    pub fn spec(&self) -> Result<(GridSpec, MatchSettings)> {
        let c = self;
        let region = c.region.region()?;
        let settings = c.matching.settings()?;
        let ext = region.extents(settings.f_lower_hz);
        let masses = match c.mass_coords {
            MassCoords::M1m2 => MassAxes::ComponentMasses {
                mass1: axis("mass1", region.mass1, c.mass1_points, c.mass1_step)?,
                mass2: axis("mass2", region.mass2, c.mass2_points, c.mass2_step)?,
            },
            MassCoords::McEta => MassAxes::ChirpMassEta {
                mchirp: axis(
                    "mchirp",
                    Interval::new(
                        region.mchirp.min.unwrap_or(ext.mchirp.min),
                        region.mchirp.max.unwrap_or(ext.mchirp.max),
                    ),
                    c.mchirp_points,
                    c.mchirp_step,
                )?,
                eta: axis(
                    "eta",
                    Interval::new(c.eta_min.unwrap_or(ext.eta.min), c.eta_max.unwrap_or(ext.eta.max)),
                    c.eta_points,
                    c.eta_step,
                )?,
            },
            MassCoords::Tau0Tau3 => MassAxes::ChirpTimes {
                tau0: axis(
                    "tau0",
                    Interval::new(c.tau0_min.unwrap_or(ext.tau0.min), c.tau0_max.unwrap_or(ext.tau0.max)),
                    c.tau0_points,
                    c.tau0_step,
                )?,
                tau3: axis(
                    "tau3",
                    Interval::new(c.tau3_min.unwrap_or(ext.tau3.min), c.tau3_max.unwrap_or(ext.tau3.max)),
                    c.tau3_points,
                    c.tau3_step,
                )?,
            },
        };
        let spec = GridSpec {
            spin1z: axis("spin1z", region.spin1z, c.spin1z_points, c.spin1z_step)?,
            spin2z: axis("spin2z", region.spin2z, c.spin2z_points, c.spin2z_step)?,
            region,
            masses,
        };
        Ok((spec, settings)) // region and settings are validated as they are built
    }
}

#[derive(Args, Debug)]
pub struct StochasticCmd {
    #[command(flatten)]
    pub region: RegionArgs,
    #[command(flatten)]
    pub matching: MatchArgs,
    /// Minimal match: a proposal is kept when its best match against the bank is below it.
    #[arg(long, visible_aliases = ["match-min", "minimal-match"], default_value_t = DEFAULT_MIN_MATCH)]
    pub min_match: f64,
    /// Seed of the proposal generator (sbank's default 1729).
    #[arg(long, default_value_t = SBANK_DEFAULT_SEED)]
    pub seed: u64,
    /// sbank's criterion: stop when there are N proposals per acceptance, averaged over the last ten
    /// acceptances (default 1000 when no other stopping criterion is given).
    #[arg(long)]
    pub convergence_threshold: Option<f64>,
    /// Stop after K consecutive rejected proposals.
    #[arg(long)]
    pub max_consecutive_rejects: Option<u64>,
    /// Stop when the acceptance rate over the last --acceptance-window proposals falls below this.
    #[arg(long)]
    pub min_acceptance_rate: Option<f64>,
    #[arg(long, default_value_t = 10_000)]
    pub acceptance_window: u64,
    /// Stop at this many templates (sbank's --max-new-templates).
    #[arg(long)]
    pub max_new_templates: Option<usize>,
    /// Stop after this many proposals.
    #[arg(long)]
    pub max_proposals: Option<u64>,
    /// Half-width of the τ0 neighbourhood (s at f_lower) a proposal is compared in.
    #[arg(long, default_value_t = DEFAULT_TAU0_WINDOW_S)]
    pub tau0_window: f64,
    /// Half-width of the τ3 neighbourhood (s); 0 disables the τ3 cut.
    #[arg(long, default_value_t = DEFAULT_TAU3_WINDOW_S)]
    pub tau3_window: f64,
    /// Output bank file.
    #[arg(long, visible_aliases = ["output-file", "output-filename"])]
    pub out: PathBuf,
    /// Checkpoint file (default: OUT.ckpt).
    #[arg(long)]
    pub checkpoint: Option<PathBuf>,
    /// Write no checkpoints.
    #[arg(long, conflicts_with_all = ["checkpoint", "resume"])]
    pub no_checkpoint: bool,
    /// Checkpoint after this many new templates …
    #[arg(long, default_value_t = 100)]
    pub checkpoint_every: usize,
    /// … or this many seconds, whichever comes first.
    #[arg(long, default_value_t = 30.0)]
    pub checkpoint_seconds: f64,
    /// Continue from the checkpoint (same arguments); starts afresh when there is none. The stopping
    /// criteria may differ from the checkpointed build's: the record is replayed under the new ones,
    /// so a looser criterion ends where a fresh build would have stopped.
    #[arg(long)]
    pub resume: bool,
    /// Continue a finished stochastic bank (same arguments, new stopping criteria): its build is
    /// recovered from the RNG seed without a match and goes on, giving the bank a fresh build with
    /// these criteria gives. Writes the checkpoint first; with --resume and an existing
    /// checkpoint, that checkpoint is continued instead.
    #[arg(long, value_name = "BANK", conflicts_with = "no_checkpoint")]
    pub extend: Option<PathBuf>,
    /// Memory for cached template waveforms, MiB (templates beyond it are regenerated per match).
    #[arg(long, default_value_t = 2048)]
    pub cache_mb: usize,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Proposals screened per parallel batch (default: from the thread count and acceptance rate;
    /// never changes the bank).
    #[arg(long)]
    pub batch_size: Option<usize>,
}

impl StochasticCmd {
    pub fn config(&self) -> Result<StochasticConfig> {
        let mut convergence = Convergence {
            sbank_threshold: self.convergence_threshold,
            max_consecutive_rejects: self.max_consecutive_rejects,
            min_acceptance_rate: self.min_acceptance_rate.map(|r| (r, self.acceptance_window)),
            max_templates: self.max_new_templates,
            max_proposals: self.max_proposals,
        };
        if convergence.sbank_threshold.is_none()
            && convergence.max_consecutive_rejects.is_none()
            && convergence.min_acceptance_rate.is_none()
        {
            convergence.sbank_threshold = Some(SBANK_DEFAULT_CONVERGENCE_THRESHOLD);
        }
        let config = StochasticConfig {
            region: self.region.region()?,
            settings: self.matching.settings()?,
            min_match: self.min_match,
            seed: self.seed,
            convergence,
            window: Window { tau0_s: self.tau0_window, tau3_s: (self.tau3_window > 0.0).then_some(self.tau3_window) },
        };
        config.validate()?;
        Ok(config)
    }
}

fn with_suffix(path: &Path, suffix: &str) -> PathBuf {
    let mut s = path.as_os_str().to_os_string();
    s.push(suffix);
    PathBuf::from(s)
}

/// `--cache-mb` in bytes, at most the machine's memory.
pub(super) fn cache_bytes(mib: usize) -> Result<usize> {
    fitfactor::input::check_memory("--cache-mb (the template cache)", mib as u128, 1 << 20, "; lower --cache-mb")?;
    Ok(mib << 20)
}

/// `--batch-size`: 1 … [`fitfactor::bank::stochastic::MAX_BATCH_SIZE`].
pub(super) fn batch_size(b: Option<usize>) -> Result<Option<usize>> {
    fitfactor::bank::stochastic::check_batch_size("--batch-size", b)?;
    Ok(b)
}

fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        b = b.num_threads(fitfactor::input::check_threads(n)?);
    }
    b.build().context("starting the worker threads")
}

/// A progress display that appears once a run has lasted 2 s (never with --quiet or --json, nor
/// when stderr is not a terminal).
struct LateProgress {
    bar: ProgressBar,
    shown: AtomicBool,
    enabled: bool,
    started: Instant,
}

impl LateProgress {
    fn new(bar: ProgressBar, out: Output) -> Self {
        bar.set_draw_target(ProgressDrawTarget::hidden());
        Self { bar, shown: AtomicBool::new(false), enabled: !out.quiet && !out.json, started: Instant::now() }
    }
    fn tick(&self) {
        if self.enabled && !self.shown.load(Ordering::Relaxed) && self.started.elapsed().as_secs_f64() > 2.0 {
            self.shown.store(true, Ordering::Relaxed);
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
        }
    }
}

fn run_stochastic(c: StochasticCmd, out: Output) -> Result<i32> {
    let config = c.config()?;
    let checkpoint = (!c.no_checkpoint).then(|| c.checkpoint.clone().unwrap_or_else(|| with_suffix(&c.out, ".ckpt")));
    if let Some(ck) = checkpoint.as_deref().filter(|ck| ck.exists() && !c.resume) {
        bail!(
            "{} holds an earlier build's checkpoint: pass --resume to continue it, or remove it (or choose another \
             --out) to start afresh",
            ck.display()
        );
    }
    // (--out may be the bank being extended: it is read whole before the build and replaced
    // atomically at its end)
    let mut inputs = c.matching.psd.input_files();
    if c.extend.as_ref().is_some_and(|e| fitfactor::io::output::same_file(e, &c.out)) {
        fitfactor::io::output::refuse_overwriting_inputs(&c.out, &[], &inputs)?;
    } else {
        super::check_output_file(&c.out, &inputs, out)?;
    }
    inputs.extend(c.extend.as_deref());
    if let Some(ck) = &checkpoint {
        if ck == &c.out {
            bail!("--checkpoint {} is the output bank: give them different names", ck.display());
        }
        fitfactor::io::output::refuse_overwriting_inputs(ck, &[], &inputs)?;
    }
    // First signal: checkpoint at the next batch boundary and return; a second one exits at once.
    let interrupt = super::interrupt_flag();
    let threshold = config.convergence.sbank_threshold;
    let bar = ProgressBar::new_spinner();
    bar.set_style(ProgressStyle::with_template("{spinner} {elapsed_precise} {msg}").expect("valid template"));
    let late = LateProgress::new(bar, out);
    let last = Mutex::new(None::<BuildProgress>);
    let report = |p: &BuildProgress| {
        late.tick();
        let stop = threshold.map(|t| format!(" (stop at {t})")).unwrap_or_default();
        late.bar.set_message(format!(
            "{} templates, {} proposals, {:.1} proposals/acceptance{stop}, {} matches",
            p.templates, p.proposals, p.proposals_per_acceptance, p.counters.matches
        ));
        late.bar.tick();
        *last.lock().expect("progress lock") = Some(*p);
    };
    let options = BuildOptions {
        checkpoint: checkpoint.clone(),
        checkpoint_every_templates: c.checkpoint_every,
        checkpoint_every_s: fitfactor::input::at_least("--checkpoint-seconds", c.checkpoint_seconds, 0.0)?,
        resume: c.resume,
        cache_budget_bytes: cache_bytes(c.cache_mb)?,
        batch_size: batch_size(c.batch_size)?,
        interrupt: Some(interrupt),
        progress: Some(&report),
    };
    if let (Some(from), Some(ck)) = (&c.extend, &checkpoint) {
        if !(c.resume && ck.exists()) {
            let bank = Bank::read(from).with_context(|| format!("reading {}", from.display()))?;
            let start = Checkpoint::from_finished_bank(&config, &bank)
                .with_context(|| format!("extending {}", from.display()))?;
            start.write_to(ck).with_context(|| format!("writing {}", ck.display()))?;
            if !out.quiet && !out.json {
                eprintln!(
                    "extending {} ({} templates, {} proposals redrawn from seed {}) through {}",
                    from.display(),
                    start.templates().len(),
                    start.proposals(),
                    config.seed,
                    ck.display()
                );
            }
        }
    }
    let options = BuildOptions { resume: c.resume || c.extend.is_some(), ..options };
    let pool = thread_pool(c.threads)?;
    let outcome = pool.install(|| build(&config, &options))?;
    late.bar.finish_and_clear();
    match outcome {
        BuildOutcome::Interrupted { checkpoint, stats } => {
            let where_ = checkpoint.map(|p| format!("checkpoint {}", p.display())).unwrap_or("no checkpoint".into());
            eprintln!(
                "interrupted after {} proposals with {} templates; {where_}; rerun with --resume to continue",
                stats.proposals, stats.templates
            );
            Ok(130)
        }
        BuildOutcome::Finished { bank, reason, stats } => {
            bank.write(&c.out).with_context(|| format!("writing {}", c.out.display()))?;
            if out.json {
                println!(
                    "{}",
                    serde_json::json!({
                        "templates": bank.len(), "out": c.out, "stop_reason": reason.to_string(),
                        "stats": stats,
                    })
                );
            } else if !out.quiet {
                println!("stochastic bank: {} templates -> {}", bank.len(), c.out.display());
                println!("stopped     {reason}");
                println!(
                    "work        {} proposals ({} in earlier runs), {} matches ({} exact), {} waveforms regenerated",
                    stats.proposals,
                    stats.resumed_from,
                    stats.counters.matches,
                    stats.counters.exact,
                    stats.counters.regenerated
                );
                println!(
                    "grid        delta_f {} Hz, f_upper {} Hz, {} bins; cache {} templates ({:.0} MiB)",
                    stats.delta_f_hz,
                    stats.f_upper_hz,
                    stats.band_bins,
                    stats.cached_templates,
                    stats.cached_bytes as f64 / (1u64 << 20) as f64
                );
                println!("wall        {:.2} s", stats.wall_s);
            }
            Ok(0)
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Distribution {
    /// Uniform in the chirp times (τ0, τ3), sbank's spin draw (the stochastic builder's proposals).
    Tau0Tau3,
    /// Uniform in (m1, m2), spins uniform.
    M1m2,
}

#[derive(Args, Debug)]
pub struct VerifyCmd {
    /// The bank file.
    pub bank: PathBuf,
    /// Number of random points.
    #[arg(long = "n", visible_alias = "n-points", default_value_t = 1000)]
    pub n: usize,
    /// Seed of the points.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Threshold of the reported fraction (default: the bank's minimal match, else 0.97).
    #[arg(long, visible_aliases = ["minimal-match"])]
    pub min_match: Option<f64>,
    /// Compare every point with every template (no τ0/τ3 pre-filter).
    #[arg(long)]
    pub exhaustive: bool,
    /// Half-width of the τ0 pre-filter, s.
    #[arg(long, default_value_t = 2.0 * DEFAULT_TAU0_WINDOW_S)]
    pub tau0_window: f64,
    /// Half-width of the τ3 pre-filter, s (0: no τ3 cut).
    #[arg(long, default_value_t = 2.0 * DEFAULT_TAU3_WINDOW_S)]
    pub tau3_window: f64,
    /// Distribution of the points.
    #[arg(long, value_enum, default_value = "tau0-tau3")]
    pub distribution: Distribution,
    /// Memory for cached template waveforms, MiB.
    #[arg(long, default_value_t = 2048)]
    pub cache_mb: usize,
    #[arg(long)]
    pub threads: Option<usize>,
    /// Write every point (parameters, fitting factor, best template) as CSV.
    #[arg(long)]
    pub points_out: Option<PathBuf>,
    /// Draw the points from the region of this bank instead (e.g. to check an imported bank, whose
    /// own region is the bounding box of its templates, on the region another bank was built for).
    #[arg(long)]
    pub region_from: Option<PathBuf>,
}

fn run_verify(c: VerifyCmd, out: Output) -> Result<()> {
    let mut bank = Bank::read(&c.bank)?;
    if let Some(other) = &c.region_from {
        bank.region = Bank::read(other)?.region;
    }
    let config = VerifyConfig {
        n_points: c.n,
        seed: c.seed,
        min_match: c.min_match,
        window: (!c.exhaustive)
            .then_some(Window { tau0_s: c.tau0_window, tau3_s: (c.tau3_window > 0.0).then_some(c.tau3_window) }),
        distribution: match c.distribution {
            Distribution::Tau0Tau3 => PointDistribution::ChirpTimes,
            Distribution::M1m2 => PointDistribution::ComponentMasses,
        },
        cache_budget_bytes: cache_bytes(c.cache_mb)?,
    };
    let bar = ProgressBar::new(c.n as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} points, {elapsed_precise} (eta {eta})")
            .expect("valid template"),
    );
    let late = LateProgress::new(bar, out);
    let progress = |p: &VerifyProgress| {
        late.tick();
        late.bar.set_position(p.done as u64);
    };
    let pool = thread_pool(c.threads)?;
    let report = pool.install(|| verify(&bank, &config, Some(&progress)))?;
    late.bar.finish_and_clear();
    if let Some(path) = &c.points_out {
        let header = ["mass1", "mass2", "spin1z", "spin2z", "fitting_factor", "best_template", "compared"];
        let mut w = CsvWriter::new::<&str>(&[], &header);
        for p in &report.points {
            w.row([
                fitfactor::io::fmt_f64(p.point.mass1),
                fitfactor::io::fmt_f64(p.point.mass2),
                fitfactor::io::fmt_f64(p.point.spin1z),
                fitfactor::io::fmt_f64(p.point.spin2z),
                fitfactor::io::fmt_f64(p.fitting_factor),
                p.best_template.map_or(String::new(), |i| i.to_string()),
                p.compared.to_string(),
            ]);
        }
        fitfactor::io::native::write_atomic(path, &w.into_bytes())?;
    }
    if out.json {
        let mut v = serde_json::to_value(&report)?;
        if let Some(o) = v.as_object_mut() {
            o.remove("points");
            o.insert("bank".into(), serde_json::json!(c.bank));
        }
        println!("{v}");
    } else if !out.quiet {
        let above = (report.fraction_above * report.n_points as f64).round() as usize;
        println!("bank        {} ({} templates)", c.bank.display(), report.bank_size);
        let how = match report.window {
            None => "exhaustive".to_string(),
            Some(w) => match w.tau3_s {
                Some(w3) => format!("window |Δτ0| ≤ {} s, |Δτ3| ≤ {w3} s", w.tau0_s),
                None => format!("window |Δτ0| ≤ {} s", w.tau0_s),
            },
        };
        println!("points      {} (seed {}, {:?}), {how}", report.n_points, report.seed, config.distribution);
        println!("min match   {}", report.min_match);
        println!("above       {:.2} % ({above} / {})", 100.0 * report.fraction_above, report.n_points);
        println!("FF min      {:.5}", report.ff_min);
        println!("FF 1 %      {:.5}", report.ff_p01);
        println!("FF 5 %      {:.5}", report.ff_p05);
        println!("FF median   {:.5}", report.ff_median);
        println!(
            "work        {} matches ({} exact), {} regenerated; {:.2} s",
            report.counters.matches, report.counters.exact, report.counters.regenerated, report.wall_s
        );
    }
    Ok(())
}

#[derive(Args, Debug)]
pub struct InfoCmd {
    /// The bank file.
    pub bank: PathBuf,
}

/// `bank info` on a stochastic build's checkpoint: how far it got and how fast it is converging.
fn run_checkpoint_info(path: &Path, out: Output) -> Result<()> {
    let ck = Checkpoint::read(path)?;
    let outcomes = ck.replay_outcomes().map_err(|m| anyhow::anyhow!("{}: {m}", path.display()))?;
    // acceptance fractions over the last 1000 and 10000 proposals
    let recent = |k: usize| {
        let tail = &outcomes[outcomes.len().saturating_sub(k)..];
        (tail.iter().filter(|&&a| a).count() as f64 / tail.len().max(1) as f64, tail.len())
    };
    let (r1, n1) = recent(1000);
    let (r10, n10) = recent(10_000);
    let args: serde_json::Map<String, serde_json::Value> =
        ck.config().builder().arguments.iter().map(|(k, v)| (k.clone(), serde_json::json!(v))).collect();
    if out.json {
        println!(
            "{}",
            serde_json::json!({
                "file": path, "kind": "stochastic-checkpoint", "proposals": ck.proposals(),
                "templates": ck.templates().len(), "proposals_per_acceptance": ck.proposals_per_acceptance(),
                "acceptance_last_1000": r1, "acceptance_last_10000": r10, "counters": ck.counters(),
                "acceptance_per_1000": outcomes.chunks(1000)
                    .map(|c| c.iter().filter(|&&a| a).count() as f64 / c.len() as f64).collect::<Vec<_>>(),
                "arguments": args,
            })
        );
    } else if !out.quiet {
        println!("file         {} (checkpoint of a stochastic build)", path.display());
        println!("proposals    {}", ck.proposals());
        println!("templates    {}", ck.templates().len());
        println!("sbank ratio  {:.1} proposals per acceptance (last ten)", ck.proposals_per_acceptance());
        println!("acceptance   {r1:.4} over the last {n1}, {r10:.4} over the last {n10} proposals");
        let w = ck.counters();
        println!("work         {} matches ({} exact), {} regenerated", w.matches, w.exact, w.regenerated);
        for (k, v) in &ck.config().builder().arguments {
            println!("  --{k} {v}");
        }
    }
    Ok(())
}

fn run_info(c: InfoCmd, out: Output) -> Result<()> {
    if c.bank.extension().is_some_and(|e| e == "ckpt") {
        return run_checkpoint_info(&c.bank, out);
    }
    let bank = Bank::read(&c.bank)?;
    let ranges = bank.parameter_ranges();
    let names = ["mass1", "mass2", "spin1z", "spin2z", "mtotal", "mchirp"];
    if out.json {
        let r: serde_json::Map<String, serde_json::Value> = ranges
            .map(|r| names.iter().zip(r).map(|(n, (a, b))| (n.to_string(), serde_json::json!([a, b]))).collect())
            .unwrap_or_default();
        let args: serde_json::Map<String, serde_json::Value> =
            bank.builder.arguments.iter().map(|(k, v)| (k.clone(), serde_json::json!(v))).collect();
        println!(
            "{}",
            serde_json::json!({
                "file": c.bank, "format_version": bank.format_version, "templates": bank.len(),
                "approximant": bank.settings.approximant.name(), "f_lower_hz": bank.settings.f_lower_hz,
                "sample_rate_hz": bank.settings.sample_rate_hz, "f_upper_hz": bank.settings.f_upper_hz,
                "psd": bank.psd_label, "min_match": bank.min_match, "seed": bank.seed,
                "builder": bank.builder.name, "builder_version": bank.builder.version, "arguments": args,
                "ranges": r, "region": bank.region,
            })
        );
    } else if !out.quiet {
        println!("file         {}", c.bank.display());
        println!("format       bank v{}", bank.format_version);
        println!("templates    {}", bank.len());
        println!("approximant  {}", bank.settings.approximant.name());
        println!("f_lower      {} Hz", bank.settings.f_lower_hz);
        let f_up = bank.settings.f_upper_hz.map_or("auto".to_string(), |f| format!("{f} Hz"));
        println!("sample rate  {} Hz (f_upper {f_up})", bank.settings.sample_rate_hz);
        println!("psd          {}", bank.psd_label);
        println!("min match    {}", bank.min_match.map_or("-".to_string(), |m| m.to_string()));
        println!("seed         {}", bank.seed.map_or("-".to_string(), |s| s.to_string()));
        println!("builder      {} (fitfactor {})", bank.builder.name, bank.builder.version);
        for (k, v) in &bank.builder.arguments {
            println!("  --{k} {v}");
        }
        if let Some(r) = ranges {
            for (n, (a, b)) in names.iter().zip(r) {
                println!("{n:<12} [{a}, {b}]");
            }
        }
    }
    Ok(())
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ExportFormat {
    Csv,
    Hdf5,
}

#[derive(Args, Debug)]
pub struct ExportCmd {
    /// The bank file.
    pub bank: PathBuf,
    /// csv (header mass1,mass2,spin1z,spin2z,f_lower,approximant,template_hash) or hdf5 (PyCBC's
    /// layout). Default: from the extension of --out.
    #[arg(long, value_enum)]
    pub format: Option<ExportFormat>,
    #[arg(long, visible_aliases = ["output-file", "output-filename"])]
    pub out: PathBuf,
}

fn is_hdf5_name(p: &Path) -> bool {
    p.extension().and_then(|e| e.to_str()).is_some_and(|e| matches!(e, "hdf" | "h5" | "hdf5"))
}

#[cfg(not(feature = "hdf5"))]
fn no_hdf5() -> anyhow::Error {
    anyhow::anyhow!(
        "this fitfactor was built without HDF5 support: rebuild with `cargo build --features hdf5` (needs the \
         system libhdf5, e.g. Debian's libhdf5-dev)"
    )
}

fn run_export(c: ExportCmd, out: Output) -> Result<()> {
    super::check_output_file(&c.out, &[c.bank.as_path()], out)?;
    let bank = Bank::read(&c.bank)?;
    let format = c.format.unwrap_or(if is_hdf5_name(&c.out) { ExportFormat::Hdf5 } else { ExportFormat::Csv });
    match format {
        ExportFormat::Csv => write_csv(&bank, &c.out)?,
        #[cfg(feature = "hdf5")]
        ExportFormat::Hdf5 => fitfactor::bank::hdf5::write_pycbc(&bank, &c.out)?,
        #[cfg(not(feature = "hdf5"))]
        ExportFormat::Hdf5 => return Err(no_hdf5()),
    }
    if out.json {
        println!("{}", serde_json::json!({"templates": bank.len(), "out": c.out}));
    } else if !out.quiet {
        println!("exported {} templates -> {}", bank.len(), c.out.display());
    }
    Ok(())
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ImportFormat {
    /// From the extension (.hdf/.h5/.hdf5: HDF5, otherwise CSV).
    Auto,
    Csv,
    Hdf5,
}

#[derive(Args, Debug)]
pub struct ImportCmd {
    /// A PyCBC or sbank HDF5 bank, or a CSV table with mass1,mass2[,spin1z,spin2z,f_lower,approximant].
    pub file: PathBuf,
    #[arg(long, value_enum, default_value = "auto")]
    pub format: ImportFormat,
    /// Output bank file.
    #[arg(long, visible_aliases = ["output-file", "output-filename"])]
    pub out: PathBuf,
    /// Approximant when the file has none (with --override-metadata: always).
    #[arg(long)]
    pub approximant: Option<String>,
    /// f_lower (Hz) when the file has none (with --override-metadata: always).
    #[arg(long, visible_aliases = ["low-frequency-cutoff", "f-low"])]
    pub f_lower: Option<f64>,
    /// Sample rate of the analysis grid for later matches, Hz.
    #[arg(long, default_value_t = DEFAULT_SAMPLE_RATE_HZ)]
    pub sample_rate: f64,
    #[arg(long, visible_aliases = ["high-frequency-cutoff", "fhigh-max"])]
    pub f_upper: Option<f64>,
    #[command(flatten)]
    pub psd: PsdArgs,
    /// Use the command-line approximant, f_lower and PSD even where the file has its own (or carries
    /// fitfactor metadata).
    #[arg(long)]
    pub override_metadata: bool,
}

fn run_import(c: ImportCmd, out: Output) -> Result<()> {
    let mut inputs = c.psd.input_files();
    inputs.push(c.file.as_path());
    super::check_output_file(&c.out, &inputs, out)?;
    let hdf5 = match c.format {
        ImportFormat::Auto => is_hdf5_name(&c.file),
        ImportFormat::Csv => false,
        ImportFormat::Hdf5 => true,
    };
    let table: ImportedTable = if hdf5 {
        #[cfg(feature = "hdf5")]
        {
            fitfactor::bank::hdf5::read(&c.file)?
        }
        #[cfg(not(feature = "hdf5"))]
        {
            return Err(no_hdf5());
        }
    } else {
        read_csv(&c.file)?
    };
    let approximant: Approximant = c.approximant.as_deref().unwrap_or("IMRPhenomD").parse()?;
    let mut settings = MatchSettings::new(approximant, c.f_lower.unwrap_or(15.0));
    settings.sample_rate_hz = c.sample_rate;
    settings.f_upper_hz = c.f_upper;
    settings.psd = c.psd.spec()?;
    if !c.override_metadata
        && table.metadata.is_none()
        && table.approximant_per_template.is_empty()
        && c.approximant.is_none()
    {
        bail!("{} has no approximant column: give --approximant", c.file.display());
    }
    if !c.override_metadata
        && table.f_lower_per_template_hz.is_empty()
        && c.f_lower.is_none()
        && table.metadata.is_none()
    {
        bail!("{} has no f_lower column: give --f-lower", c.file.display());
    }
    let name = c.file.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let bank = bank_from_table(table, &ImportOptions { settings, force: c.override_metadata }, &name)?;
    bank.write(&c.out).with_context(|| format!("writing {}", c.out.display()))?;
    if out.json {
        println!("{}", serde_json::json!({"templates": bank.len(), "out": c.out}));
    } else if !out.quiet {
        println!("imported {} templates -> {}", bank.len(), c.out.display());
    }
    Ok(())
}

/// `fitfactor bank …`; `Ok` holds the exit code (130 after an interrupted stochastic build).
pub fn run(c: BankCmd, out: Output) -> Result<i32> {
    let done = |r: Result<()>| r.map(|()| 0);
    match c.what {
        BankWhat::Grid(c) => done(run_grid(*c, out)),
        BankWhat::Stochastic(c) => run_stochastic(*c, out),
        BankWhat::Verify(c) => done(run_verify(*c, out)),
        BankWhat::Info(c) => done(run_info(c, out)),
        BankWhat::Export(c) => done(run_export(*c, out)),
        BankWhat::Import(c) => done(run_import(*c, out)),
    }
}
