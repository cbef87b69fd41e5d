//! `inject`, `scan` and `merge`.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use fitfactor::campaign::scan::{merge_runs, run_scan_bank, ScanControl, ScanEnd, RESULTS_FILE, RUN_FILES};
use fitfactor::campaign::{FamilyChoice, ScanBank, ScanSettings, Shard, TemplateFamily};
use fitfactor::detector::DetectorName;
use fitfactor::injection::{InjectionSet, RandomSpec, SkyPlacement, SkySettings};
use fitfactor::waveform::conditioning::DEFAULT_SAMPLE_RATE_HZ;
use fitfactor::waveform::Approximant;

use super::{Output, PsdArgs};

#[derive(Args, Debug)]
pub struct InjectCmd {
    #[command(subcommand)]
    pub how: InjectHow,
}

#[derive(Args, Debug, Clone)]
pub struct InjectCommon {
    /// Signal approximant: an eccentric family (ax, the seed's model; axPhenomD, whose e0 = 0 limit
    /// is IMRPhenomD) or a quasi-circular one.
    #[arg(long, default_value = "ax")]
    pub approximant: String,
    /// GW frequency at which eccentricity and mean anomaly are given, Hz.
    #[arg(long, default_value_t = 14.0)]
    pub f_ecc: f64,
    /// Starting GW frequency of the signals, Hz.
    #[arg(long, default_value_t = 15.0)]
    pub f_lower: f64,
    /// Output file: `.csv` for CSV, `.hdf`/`.h5`/`.hdf5` for a PyCBC-style HDF5 injection file
    /// (needs the `hdf5` feature), anything else for the native format.
    #[arg(long, visible_aliases = ["output-file"])]
    pub out: PathBuf,
    /// Place every injection on the sky as PyCBC does: right ascension in rad (with --dec and --tc).
    #[arg(long, allow_negative_numbers = true, requires_all = ["dec", "tc"])]
    pub ra: Option<f64>,
    /// Declination in rad.
    #[arg(long, allow_negative_numbers = true, requires = "ra")]
    pub dec: Option<f64>,
    /// Isotropic sky positions and uniform polarizations, drawn with this RNG seed (with --tc).
    #[arg(long, value_name = "SEED", conflicts_with = "ra", requires = "tc")]
    pub random_sky: Option<u64>,
    /// Geocentric GPS time of coalescence of every injection, s (PyCBC's tc).
    #[arg(long)]
    pub tc: Option<f64>,
    /// Luminosity distance of the injections placed on the sky, Mpc.
    #[arg(long, default_value_t = 100.0, requires = "tc")]
    pub distance: f64,
    /// The detectors the set is for, comma-separated (H1, L1, V1); the first gives the scan's
    /// antenna pattern (default H1).
    #[arg(long, value_delimiter = ',', requires = "tc")]
    pub detectors: Vec<String>,
}

impl InjectCommon {
    /// The sky settings these options give (`None`: no sky position, optimal orientation).
    fn sky(&self) -> Result<Option<SkySettings>> {
        let Some(tc) = self.tc else { return Ok(None) };
        let placement = match (self.ra, self.dec, self.random_sky) {
            (Some(ra_rad), Some(dec_rad), None) => SkyPlacement::Fixed { ra_rad, dec_rad },
            (None, None, Some(seed)) => SkyPlacement::Isotropic { seed },
            _ => bail!("--tc places the injections on the sky: give --ra and --dec, or --random-sky SEED"),
        };
        let detectors = self.detectors.iter().map(|d| d.parse()).collect::<Result<Vec<DetectorName>, _>>()?;
        Ok(Some(SkySettings { placement, tc_gps_s: tc, distance_mpc: self.distance, detectors }))
    }
}

#[derive(Subcommand, Debug)]
pub enum InjectHow {
    /// Every (mass1, mass2, eccentricity) combination with mass1 ≥ mass2, optimally oriented, then
    /// the listed --pairs at every eccentricity.
    Grid {
        /// Component masses of body 1, M☉, comma-separated.
        #[arg(long, value_delimiter = ',', required_unless_present = "pairs", requires = "mass2")]
        mass1: Vec<f64>,
        /// Component masses of body 2, M☉, comma-separated.
        #[arg(long, value_delimiter = ',', required_unless_present = "pairs", requires = "mass1")]
        mass2: Vec<f64>,
        /// Extra (mass1, mass2) pairs in M☉ as MASS1:MASS2, comma-separated, heavier first (e.g.
        /// named systems: 36:29,14.2:7.5); each is injected at every eccentricity after the grid.
        #[arg(long, value_delimiter = ',', value_parser = parse_mass_pair)]
        pairs: Vec<[f64; 2]>,
        /// Eccentricities at f_ecc, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "0")]
        eccentricity: Vec<f64>,
        #[command(flatten)]
        common: InjectCommon,
    },
    /// Seeded random draws.
    Random {
        #[arg(long)]
        n: usize,
        #[arg(long, default_value_t = 5.0)]
        mass1_min: f64,
        #[arg(long, default_value_t = 50.0)]
        mass1_max: f64,
        #[arg(long, default_value_t = 5.0)]
        mass2_min: f64,
        #[arg(long, default_value_t = 50.0)]
        mass2_max: f64,
        #[arg(long, default_value_t = 0.0)]
        mtotal_min: f64,
        #[arg(long, default_value_t = 1e9)]
        mtotal_max: f64,
        #[arg(long, default_value_t = 1e9)]
        mratio_max: f64,
        /// Draw uniformly in total mass and mass ratio instead of in the component masses.
        #[arg(long)]
        uniform_in_mtotal_q: bool,
        #[arg(long, default_value_t = 0.0)]
        eccentricity_min: f64,
        #[arg(long, default_value_t = 0.2)]
        eccentricity_max: f64,
        /// Uniform mean anomaly in [0, 2π) (default 0).
        #[arg(long)]
        random_mean_anomaly: bool,
        /// Isotropic orientation and sky position (default: optimally oriented, F+ = 1).
        #[arg(long)]
        random_orientation: bool,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        #[command(flatten)]
        common: InjectCommon,
    },
}

/// `MASS1:MASS2` in M☉.
fn parse_mass_pair(text: &str) -> Result<[f64; 2], String> {
    let (a, b) = text.split_once(':').ok_or_else(|| format!("'{text}': write a pair as MASS1:MASS2"))?;
    let mass = |t: &str| t.trim().parse::<f64>().map_err(|e| format!("'{t}' in '{text}': {e}"));
    Ok([mass(a)?, mass(b)?])
}

fn write_set(set: &InjectionSet, common: &InjectCommon, out: Output) -> Result<()> {
    if common.out.extension().is_some_and(|e| e == "csv") {
        set.write_csv(&common.out)?;
    } else if fitfactor::injection::is_hdf5_name(&common.out) {
        set.write_hdf5(&common.out)?;
    } else {
        set.write(&common.out)?;
    }
    if out.json {
        println!("{}", serde_json::json!({"n_injections": set.len(), "out": common.out}));
    } else if !out.quiet {
        eprintln!("wrote {} injections to {}", set.len(), common.out.display());
    }
    Ok(())
}

impl InjectCmd {
    /// The injection set this command writes, validated (a campaign builds it before any stage
    /// runs, to check it).
    pub fn build_set(&self) -> Result<InjectionSet> {
        let approximant: Approximant = self.common().approximant.parse()?;
        let (mut set, common) = match &self.how {
            InjectHow::Grid { mass1, mass2, pairs, eccentricity, common } => {
                let set = InjectionSet::grid_and_pairs(mass1, mass2, pairs, eccentricity, common.f_lower, common.f_ecc)
                    .map_err(anyhow::Error::msg)?;
                if set.is_empty() {
                    bail!("the grid is empty: every mass2 exceeds every mass1");
                }
                (set, common)
            }
            InjectHow::Random {
                n,
                mass1_min,
                mass1_max,
                mass2_min,
                mass2_max,
                mtotal_min,
                mtotal_max,
                mratio_max,
                uniform_in_mtotal_q,
                eccentricity_min,
                eccentricity_max,
                random_mean_anomaly,
                random_orientation,
                seed,
                common,
            } => {
                let uniform_in_mtotal_q = *uniform_in_mtotal_q;
                let spec = RandomSpec {
                    n: *n,
                    mass1_min: *mass1_min,
                    mass1_max: *mass1_max,
                    mass2_min: *mass2_min,
                    mass2_max: *mass2_max,
                    uniform_in_mtotal_q,
                    mtotal_min: *mtotal_min,
                    mtotal_max: if uniform_in_mtotal_q && *mtotal_max >= 1e9 {
                        mass1_max + mass2_max
                    } else {
                        *mtotal_max
                    },
                    q_max: if uniform_in_mtotal_q && *mratio_max >= 1e9 { mass1_max / mass2_min } else { *mratio_max },
                    eccentricity_min: *eccentricity_min,
                    eccentricity_max: *eccentricity_max,
                    random_mean_anomaly: *random_mean_anomaly,
                    random_orientation: *random_orientation,
                };
                if approximant.is_eccentric() {
                    fitfactor::input::at_most(
                        "--eccentricity-max (the ax inspiral's limit)",
                        *eccentricity_max,
                        fitfactor::waveform::ax::inspiral::MAX_ECCENTRICITY,
                    )?;
                }
                let set =
                    InjectionSet::random(&spec, *seed, common.f_lower, common.f_ecc).map_err(anyhow::Error::msg)?;
                (set, common)
            }
        };
        set.meta.approximant = common.approximant.clone();
        if let Some(sky) = common.sky()? {
            set.place_on_sky(&sky)?;
        }
        set.validate()?;
        if let Err((i, e)) = set.check_models() {
            let inj = &set.injections[i];
            return Err(
                anyhow::Error::new(e).context(format!("injection {i} (mass1 {}, mass2 {})", inj.mass1, inj.mass2))
            );
        }
        Ok(set)
    }

    fn common(&self) -> &InjectCommon {
        match &self.how {
            InjectHow::Grid { common, .. } | InjectHow::Random { common, .. } => common,
        }
    }
}

pub fn run_inject(c: InjectCmd, out: Output) -> Result<()> {
    super::check_output_file(&c.common().out, &[], out)?;
    let set = c.build_set()?;
    write_set(&set, c.common(), out)
}

#[derive(Args, Debug)]
pub struct ScanCmd {
    /// Template bank: a native bank file, a CSV table (mass1,mass2[,spin1z,spin2z,f_lower,approximant]),
    /// or (with the `hdf5` feature) a PyCBC or sbank HDF5 bank `.hdf`/`.h5`/`.hdf5`. Each template
    /// is filtered with the approximant and from the f_lower the file records for it.
    #[arg(long, visible_aliases = ["bank-file", "template-file"])]
    pub bank: PathBuf,
    /// Injection set (native, CSV, or PyCBC-style HDF5 `.hdf`/`.h5`/`.hdf5` with the `hdf5` feature).
    #[arg(long, visible_alias = "injection-file")]
    pub injections: PathBuf,
    /// Run directory (results.csv, results.ffr, summary.json, checkpoint.ckpt).
    #[arg(long)]
    pub out: PathBuf,
    /// Continue an interrupted run from its checkpoint. (`--force`: start even though --out holds
    /// other files or an earlier run's outputs; without --resume those outputs, the checkpoint
    /// included, are removed first; other files are kept.)
    #[arg(long)]
    pub resume: bool,
    /// Filter the whole bank (no chirp-mass pre-filter), on the grid the pre-filter would use: the
    /// FF equals the pre-filtered one unless a template outside the window does better.
    #[arg(long)]
    pub exhaustive: bool,
    /// Deterministic partition K/N of the injections (for job arrays).
    #[arg(long, default_value = "0/1")]
    pub shard: String,
    /// Candidates have |Mc_template/Mc_signal − 1| ≤ this (widened ×2 until non-empty).
    #[arg(long, default_value_t = 0.3)]
    pub mchirp_window: f64,
    /// Continue from the best two bank templates with a continuous (Nelder–Mead, restarted while a
    /// round gains ≥ 1e-5, at most 4 rounds) maximisation over the template masses (and spins, for
    /// a spinning bank): the bank-independent FF.
    #[arg(long)]
    pub refine: bool,
    /// How --refine evaluates overlaps while it searches: `relative-binning` (Zackay, Dai &
    /// Venumadhav 2018: the overlap on a few hundred frequency bins around a reference template
    /// that follows the search, each search's optimum evaluated exactly; exact evaluations where
    /// the two disagree, and for TaylorF2) or `exact` (every evaluation on the full grid). The FF
    /// reported is an exact overlap either way.
    #[arg(long, value_enum, default_value = "relative-binning", requires = "refine")]
    pub refine_method: RefineMethodArg,
    /// Precision of the screening stage's products and inverse FFTs: `single` (complex64, as
    /// PyCBC filters; overlaps within 1e-5 of double, used only to rank the candidates) or
    /// `double`. Every reported overlap is the exact double-precision one either way.
    #[arg(long, value_enum, default_value = "single")]
    pub screen_precision: ScreenPrecisionArg,
    /// Best screened candidates re-evaluated with the exact peak refinement.
    #[arg(long, default_value_t = 4)]
    pub exact_top: usize,
    #[command(flatten)]
    pub psd: PsdArgs,
    /// Templates' starting frequency and the overlaps' lower cutoff, Hz (default: each
    /// template's own, as the bank file records it; 15 Hz for a table without an f_lower column).
    /// One that contradicts the bank is refused unless --override-f-lower.
    #[arg(long, visible_aliases = ["low-frequency-cutoff", "flow"])]
    pub f_lower: Option<f64>,
    /// Use --f-lower for every template, whatever the bank records.
    #[arg(long, requires = "f_lower")]
    pub override_f_lower: bool,
    /// Upper cutoff, Hz (default: Nyquist).
    #[arg(long, visible_alias = "high-frequency-cutoff")]
    pub f_upper: Option<f64>,
    /// Sample rate of the analysis grid, Hz.
    #[arg(long, default_value_t = DEFAULT_SAMPLE_RATE_HZ)]
    pub sample_rate: f64,
    /// Template approximant (default: each template's own, as the bank file records it;
    /// IMRPhenomD for a table without an approximant column). One that contradicts the bank is
    /// refused unless --override-approximant.
    #[arg(long)]
    pub template_approximant: Option<String>,
    /// Use --template-approximant for every template, whatever the bank records.
    #[arg(long, requires = "template_approximant")]
    pub override_approximant: bool,
    /// Stop starting new injections after this many seconds (then exit with --checkpoint-exit-code).
    #[arg(long)]
    pub max_time: Option<f64>,
    /// Exit code after a --max-time or signal stop (HTCondor self-checkpointing uses 85).
    #[arg(long, default_value_t = 0)]
    pub checkpoint_exit_code: i32,
    /// Stop after this many new injections.
    #[arg(long)]
    pub max_injections: Option<usize>,
    /// Print where the time went: thread time per stage (signal, screen, exact stage,
    /// refinement, checkpoint), summed over threads, against wall time × threads (always
    /// recorded in summary.json).
    #[arg(long)]
    pub profile: bool,
}

impl ScanCmd {
    /// The run-wide settings, the shard and the time limit, validated (with the exit code), for
    /// a bank whose first template is of `family`.
    pub fn settings(&self, family: TemplateFamily) -> Result<(ScanSettings, Shard, Option<std::time::Duration>)> {
        let c = self;
        if !(0..=255).contains(&c.checkpoint_exit_code) || c.checkpoint_exit_code == 101 {
            bail!(
                "--checkpoint-exit-code {}: give 0 … 255 (an exit status), not 101 (a panic's)",
                c.checkpoint_exit_code
            );
        }
        let max_time = match c.max_time {
            Some(t) if !(0.0..=1e9).contains(&t) => bail!("--max-time {t}: give a number of seconds in 0 … 1e9"),
            t => t.map(std::time::Duration::from_secs_f64),
        };
        let settings = ScanSettings {
            psd: c.psd.spec()?,
            f_lower_hz: family.f_lower_hz,
            f_upper_hz: c.f_upper,
            sample_rate_hz: c.sample_rate,
            template_approximant: family.approximant,
            mchirp_window: c.mchirp_window,
            exhaustive: c.exhaustive,
            exact_top: c.exact_top,
            refine: c.refine,
            refine_method: c.refine_method.into(),
            screen_precision: match c.screen_precision {
                ScreenPrecisionArg::Single => fitfactor::campaign::ScreenPrecision::Single,
                ScreenPrecisionArg::Double => fitfactor::campaign::ScreenPrecision::Double,
            },
        };
        settings.validate()?;
        let shard = Shard::parse(&c.shard)?;
        Ok((settings, shard, max_time))
    }

    /// How the templates' families are chosen: the bank's own, with these options where it
    /// records none or where an override is asked for.
    pub(super) fn family_choice(&self) -> Result<FamilyChoice> {
        Ok(FamilyChoice {
            approximant: self.template_approximant.as_deref().map(str::parse).transpose()?,
            f_lower_hz: self.f_lower,
            override_approximant: self.override_approximant,
            override_f_lower: self.override_f_lower,
        })
    }
}

pub fn run_scan_cmd(c: ScanCmd, out: Output) -> Result<i32> {
    let input = fitfactor::bank::read_bank_input(&c.bank)?;
    let (injections, notes) = InjectionSet::read_noting(&c.injections)?;
    if !out.quiet && !out.json {
        notes.iter().for_each(|n| eprintln!("note: {n}"));
    }
    let bank =
        ScanBank::from_input(input, &c.family_choice()?).with_context(|| format!("the bank {}", c.bank.display()))?;
    // (the settings include the checkpoint exit code's check)
    let (settings, shard, max_time) = c.settings(bank.families()[0])?;
    let (bar, progress) = super::scan_progress_bar(!out.quiet && !out.json);
    let control = ScanControl {
        resume: c.resume,
        max_time,
        stop: super::interrupt_flag(),
        max_injections: c.max_injections,
        progress,
        force: out.force,
    };
    let mut inputs = c.psd.input_files();
    inputs.extend([c.bank.as_path(), c.injections.as_path()]);
    fitfactor::io::output::refuse_overwriting_inputs(&c.out, RUN_FILES, &inputs)?;
    let end = run_scan_bank(&bank, &injections, &settings, shard, &c.out, &control);
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let end = end?;
    let resumed = match &end {
        ScanEnd::Finished { resumed, .. } | ScanEnd::Interrupted { resumed, .. } => *resumed,
    };
    if let Some(r) = resumed.filter(|_| !out.quiet && !out.json) {
        eprintln!("resumed: {} injections from the checkpoint", r.records);
        if r.damaged_records > 0 {
            eprintln!(
                "checkpoint: {} damaged stretch(es), {} bytes, skipped; those injections are redone",
                r.damaged_records, r.damaged_bytes
            );
        }
        if r.duplicates_dropped > 0 {
            eprintln!("checkpoint: {} duplicate record(s) dropped (the first of each kept)", r.duplicates_dropped);
        }
    }
    let profile = match &end {
        ScanEnd::Finished { profile, .. } | ScanEnd::Interrupted { profile, .. } => profile.clone(),
    };
    if c.profile && !out.quiet && !out.json {
        eprint!("{}", render_profile(&profile));
    }
    match end {
        ScanEnd::Finished { results, wall_time_s, pairs_per_s, .. } => {
            let s = fitfactor::campaign::results::Summary::of(&results.results);
            if out.json {
                let mut v = serde_json::json!({"finished": true, "summary": s, "wall_time_s": wall_time_s,
                        "pairs_per_s": pairs_per_s, "out": c.out});
                if c.profile {
                    v["profile"] = serde_json::to_value(&profile)?;
                }
                println!("{v}");
            } else if !out.quiet {
                println!(
                    "{} injections ({} skipped): FF min {:.4}, median {:.4}; effective FF {:.4}; {:.1} s, {:.0} pairs/s",
                    s.n_injections, s.n_skipped, s.ff_min, s.ff_median, s.effective_ff, wall_time_s, pairs_per_s
                );
                println!("results in {}", c.out.display());
            }
            Ok(0)
        }
        ScanEnd::Interrupted { done, remaining, .. } => {
            if out.json {
                println!("{}", serde_json::json!({"finished": false, "done": done, "remaining": remaining}));
            } else if !out.quiet {
                eprintln!("checkpointed {done} injections, {remaining} to go: rerun with --resume");
            }
            Ok(c.checkpoint_exit_code)
        }
    }
}

/// The `--profile` table: thread time per stage, its share, and the steps it counted.
fn render_profile(p: &fitfactor::campaign::profile::ProfileReport) -> String {
    let budget = p.wall_time_s * p.threads as f64;
    let mut s = format!(
        "profile: {:.2} s wall x {} threads = {:.2} thread-s; timed stages {:.2} thread-s\n",
        p.wall_time_s,
        p.threads,
        budget,
        p.timed_s()
    );
    s += &format!("  {:<44} {:>12} {:>8} {:>10}\n", "stage", "thread-s", "share", "steps");
    for st in &p.stages {
        let share = if budget > 0.0 { 100.0 * st.thread_time_s / budget } else { 0.0 };
        s += &format!("  {:<44} {:>12.3} {:>7.1}% {:>10}\n", st.stage, st.thread_time_s, share, st.steps);
    }
    s
}

#[derive(Args, Debug)]
pub struct MergeCmd {
    /// Shard run directories (or their results.ffr files).
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// Directory for the merged results.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run_merge(c: MergeCmd, out: Output) -> Result<()> {
    let files: Vec<PathBuf> =
        c.parts.iter().map(|p| if p.is_dir() { p.join(RESULTS_FILE) } else { p.clone() }).collect();
    let merged = merge_runs(&files, &c.out, out.force)?;
    if out.json {
        println!("{}", serde_json::json!({"n_injections": merged.results.len(), "out": c.out}));
    } else if !out.quiet {
        println!("merged {} shards, {} injections, into {}", files.len(), merged.results.len(), c.out.display());
    }
    Ok(())
}

/// `--refine-method` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RefineMethodArg {
    RelativeBinning,
    Exact,
}

impl From<RefineMethodArg> for fitfactor::campaign::refine::RefineMethod {
    fn from(m: RefineMethodArg) -> Self {
        match m {
            RefineMethodArg::RelativeBinning => Self::RelativeBinning,
            RefineMethodArg::Exact => Self::Exact,
        }
    }
}

/// `--screen-precision` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ScreenPrecisionArg {
    Single,
    Double,
}
