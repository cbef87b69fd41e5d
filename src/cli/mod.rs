//! Command definitions (clap) with PyCBC/LAL parameter names.

mod ax;
mod bank;
mod bench;
mod campaign;
mod campaign_run;
mod matching;
mod model_maps;
mod overlap;
mod psd;
mod report;
mod strain;
mod submit;
mod waveform;

use std::path::PathBuf;

use anyhow::Result;
use clap::{Args, CommandFactory, Parser, Subcommand};
use fitfactor::psd::{PsdModel, PsdSpec};

#[derive(Parser, Debug)]
#[command(
    name = "fitfactor",
    version,
    about = "Fitting factors of eccentric compact binaries against quasi-circular template banks"
)]
pub struct Cli {
    /// Print nothing but errors (no progress bars, no tables).
    #[arg(long, global = true)]
    pub quiet: bool,
    /// Print one JSON object instead of human-readable text.
    #[arg(long, global = true)]
    pub json: bool,
    /// Replace outputs that already exist (an output file, or an earlier run's outputs in a run
    /// directory; other files there are left alone). Inputs are never overwritten, with or without it.
    #[arg(long, global = true)]
    pub force: bool,
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Evaluate a noise PSD on a frequency grid: two columns `f S_n(f)`.
    Psd(psd::PsdCmd),
    /// Overlap of two time series (`t h` text files), maximised over t_c and phi_c.
    Overlap(overlap::OverlapCmd),
    /// Generate a waveform: frequency-domain columns `f re_hp im_hp re_hc im_hc`, or `t hp hc`.
    Waveform(waveform::WaveformCmd),
    /// Overlap of a signal and a template, maximised over t_c and phi_c.
    Match(matching::MatchCmd),
    /// Write an injection set (eccentric ax signals by default).
    Inject(campaign::InjectCmd),
    /// An injection set (with sky positions) in one detector's data, as PyCBC's InjectionSet.apply: columns `t h`.
    Strain(strain::StrainCmd),
    /// Fitting factors of every injection against a bank (resumable, shardable).
    Scan(campaign::ScanCmd),
    /// Combine the results of a run's shards exactly.
    Merge(campaign::MergeCmd),
    /// Template banks: grid and stochastic (sbank-style) builders, verification, info, export/import.
    Bank(bank::BankCmd),
    /// Scale a scan out: a Slurm job array + merge, or an HTCondor DAG.
    Submit(submit::SubmitCmd),
    /// HTML/Markdown report of a finished scan: FF and chi_eff maps, per-e0 tables, the paper's statements.
    Report(report::ReportCmd),
    /// Rebuild the ax model's attachment-point (t*_opt) map against IMRPhenomD.
    AxAttachMap(ax::AttachMapCmd),
    /// The ax model at zero eccentricity against IMRPhenomD over a mass grid.
    AxValidate(ax::ValidateCmd),
    /// Residual eccentricity at the ISCO over (m1, m2) for e0 at 15 Hz (Huerta et al. 2017 Fig. mer_ecc_15hz_3pn).
    EccMap(model_maps::EccMapCmd),
    /// GW cycles to the ISCO of the 3.5PN and 6PN radiative orders over (m1, m2) (Huerta et al. 2017 Fig. cycles_15hz).
    Cycles(model_maps::CyclesCmd),
    /// Bank → injections → scan → report from a configuration or a shipped preset (resumable).
    Campaign(campaign_run::CampaignCmd),
    /// Performance comparisons against a baseline measured in the same run.
    Bench(bench::BenchCmd),
}

/// The (m1, m2) pairs with m1 ≥ m2 of a mass list (each unordered pair once, in list order).
pub(crate) fn mass_pairs(masses: &[f64]) -> Vec<(f64, f64)> {
    masses.iter().enumerate().flat_map(|(i, &a)| masses[..=i].iter().map(move |&b| (a, b))).collect()
}

/// Which PSD: a model name, or a two-column file.
#[derive(Args, Debug, Clone)]
pub struct PsdArgs {
    /// PSD model, by LAL's/PyCBC's name (`fitfactor psd --list` lists all): e.g.
    /// aLIGOZeroDetHighPower (LAL's analytic model), aLIGOZeroDetHighPowerGWINC (the LIGO-T0900288-v3
    /// table, alias aLIGOZeroDetHighPowerTable), aLIGOMidHighSensitivityP1200087 or
    /// aLIGOMidLowSensitivityP1200087 (the "mid aLIGO" curves), aLIGOO3LowT1800545, iLIGOSRD.
    /// (PyCBC's `--psd-model` and sbank's `--noise-model` are the same option.)
    #[arg(
        long = "psd",
        visible_aliases = ["model", "psd-model", "noise-model"],
        default_value = "aLIGOZeroDetHighPower"
    )]
    pub psd: String,
    /// Read the PSD from a two-column text file `f value` instead (log-log interpolation).
    #[arg(long, conflicts_with = "asd_file")]
    pub psd_file: Option<PathBuf>,
    /// The file's second column is the ASD (1/sqrt(Hz)), not the PSD.
    #[arg(long, requires = "psd_file")]
    pub asd: bool,
    /// Read the noise from a two-column ASD file `f asd` (PyCBC's `--asd-file`; the same as
    /// `--psd-file FILE --asd`).
    #[arg(long, conflicts_with = "psd")]
    pub asd_file: Option<PathBuf>,
}

impl PsdArgs {
    /// The input files these arguments name (the PSD file, when one is given), for the check that
    /// no output overwrites them.
    pub fn input_files(&self) -> Vec<&std::path::Path> {
        self.psd_file.iter().chain(&self.asd_file).map(PathBuf::as_path).collect()
    }

    pub fn spec(&self) -> Result<PsdSpec> {
        Ok(match &self.psd_file {
            Some(path) => PsdSpec::from_file(path, self.asd)?,
            None => match &self.asd_file {
                Some(path) => PsdSpec::from_file(path, true)?,
                None => PsdSpec::from_name(&self.psd)?,
            },
        })
    }
    pub fn load(&self) -> Result<(PsdSpec, std::sync::Arc<dyn PsdModel>)> {
        let spec = self.spec()?;
        let model = spec.load()?;
        Ok((spec, model))
    }
}

/// Output settings shared by every command.
#[derive(Debug, Clone, Copy)]
pub struct Output {
    pub quiet: bool,
    pub json: bool,
    /// `--force`: replace existing outputs.
    pub force: bool,
}

/// Check an output file before any work: it is none of `inputs` (the same file under any spelling
/// or link), not a directory, and does not exist yet unless `--force` (as `pycbc_create_injections`).
/// Devices and pipes (`/dev/stdout`) are always allowed.
pub fn check_output_file(out_path: &std::path::Path, inputs: &[&std::path::Path], out: Output) -> Result<()> {
    fitfactor::io::output::refuse_overwriting_inputs(out_path, &[], inputs)?;
    if out_path.is_dir() {
        anyhow::bail!("{} is a directory: --out names a file here", out_path.display());
    }
    if out_path.is_file() && !out.force {
        anyhow::bail!("{} exists: pass --force to replace it, or choose another --out", out_path.display());
    }
    Ok(())
}

/// The flag a SIGINT/SIGTERM sets: long runs poll it, checkpoint what is done and return. The
/// handler is installed once per process (a campaign's stages share it); the first signal prints a
/// notice, a second one ends the process at once (exit 130), losing only the work in progress since
/// the last checkpoint.
pub fn interrupt_flag() -> std::sync::Arc<std::sync::atomic::AtomicBool> {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::{Arc, OnceLock};
    static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
    FLAG.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        let f = flag.clone();
        let _ = ctrlc::set_handler(move || {
            if f.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
            eprintln!("stopping: checkpointing the work in progress (a second signal exits at once)...");
        });
        flag
    })
    .clone()
}

/// The command tree with the settings every option shares, applied once here instead of on each
/// field:
/// - negative numbers in the space form (`--spin1z -0.5`, `--eccentricity -0.1,0.2`), as PyCBC's
///   argparse tools take them;
/// - every floating-point option parsed as a *finite* number, so `nan` or `inf` is refused with the
///   option's name before any work starts.
pub fn command() -> clap::Command {
    with_shared_arg_settings(Cli::command())
}

fn with_shared_arg_settings(cmd: clap::Command) -> clap::Command {
    cmd.mut_args(|arg| {
        if arg.is_positional() || !arg.get_action().takes_values() {
            return arg;
        }
        let delimited = arg.get_value_delimiter().is_some();
        let is_f64 = arg.get_value_parser().type_id() == std::any::TypeId::of::<f64>();
        let hyphen_values = delimited || arg.is_allow_hyphen_values_set();
        let arg = arg.allow_negative_numbers(true).allow_hyphen_values(hyphen_values);
        if is_f64 {
            arg.value_parser(parse_finite_f64)
        } else {
            arg
        }
    })
    .mut_subcommands(with_shared_arg_settings)
}

/// A floating-point option value: a number that is finite (NaN and ±∞ are refused).
fn parse_finite_f64(text: &str) -> Result<f64, String> {
    let v: f64 = text.trim().parse().map_err(|_| format!("'{text}' is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("{v} is not a finite number"))
    }
}

/// Writing to a closed standard output (`fitfactor … | head`) ends the process quietly, as it ends
/// `cat` or `grep`, instead of panicking in `println!`. Every output file is written under a
/// temporary name and renamed, so a process ended this way leaves no partial file behind.
pub fn restore_default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: setting the disposition of SIGPIPE to its default is async-signal-safe and done once,
    // before any thread is started.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// Run one command; `Ok` holds the process exit code (0, or a scan's `--checkpoint-exit-code`
/// after a timed or signalled stop, or 130 after an interrupted bank build).
pub fn run(cli: Cli) -> Result<i32> {
    let out = Output { quiet: cli.quiet, json: cli.json, force: cli.force };
    let done = |r: Result<()>| r.map(|()| 0);
    match cli.command {
        Command::Psd(c) => done(psd::run(c, out)),
        Command::Strain(c) => done(strain::run(c, out)),
        Command::Overlap(c) => done(overlap::run(c, out)),
        Command::Waveform(c) => done(waveform::run(c, out)),
        Command::Match(c) => done(matching::run(c, out)),
        Command::Inject(c) => done(campaign::run_inject(c, out)),
        Command::Scan(c) => campaign::run_scan_cmd(c, out),
        Command::Merge(c) => done(campaign::run_merge(c, out)),
        Command::Bank(c) => bank::run(c, out),
        Command::Submit(c) => done(submit::run(c, out)),
        Command::Report(c) => done(report::run(c, out)),
        Command::AxAttachMap(c) => done(ax::run_map(c, out)),
        Command::AxValidate(c) => done(ax::run_validate(c, out)),
        Command::EccMap(c) => done(model_maps::run_ecc_map(c, out)),
        Command::Cycles(c) => done(model_maps::run_cycles(c, out)),
        Command::Campaign(c) => campaign_run::run(c, out),
        Command::Bench(c) => done(bench::run(c, out)),
    }
}

/// A scan's progress bar (`None` when `show` is false: --quiet, --json) and the observer that
/// drives it (for `ScanControl::progress`).
pub(crate) fn scan_progress_bar(
    show: bool,
) -> (
    Option<indicatif::ProgressBar>,
    Option<std::sync::Arc<dyn fitfactor::progress::Observer<fitfactor::progress::ScanProgress>>>,
) {
    use fitfactor::progress::{Observer, ScanProgress};
    let Some(bar) = show.then(|| indicatif::ProgressBar::new(0)) else { return (None, None) };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} injections  {msg}  ETA {eta}")
            .expect("static template"),
    );
    let b = bar.clone();
    let observer: std::sync::Arc<dyn Observer<ScanProgress>> = std::sync::Arc::new(move |p: &ScanProgress| {
        b.set_length(p.total as u64);
        b.set_position(p.done as u64);
        b.set_message(format!("{:.0} pairs/s", p.pairs_per_s));
    });
    (Some(bar), Some(observer))
}
