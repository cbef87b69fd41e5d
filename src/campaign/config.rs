//! A whole campaign, typed: the bank to build, the injection set, the scan's settings and the
//! report's options, checked together before anything runs ([`Campaign::validate`]), then run
//! stage by stage in this process ([`run_campaign`]). A stage whose output exists is skipped, so an
//! interrupted campaign resumes at the stage it was in (a stochastic bank and the scan from their
//! checkpoints).
//!
//! A campaign directory holds `bank.ffb`, `injections.ffi`, `run/` (the scan) and `report/`, and
//! `campaign.toml`: the typed configuration it ran with, every default resolved, which
//! `fitfactor campaign` reads back as it reads the argument-list form of `campaigns/*.toml`.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::results::Summary;
use super::scan::{run_scan, ScanControl, ScanEnd, ScanError, RESULTS_FILE};
use super::{ScanSettings, Shard};
use crate::bank::grid::GridSpec;
use crate::bank::stochastic::{build, BuildOptions, BuildOutcome, BuildProgress, StochasticConfig};
use crate::bank::{Bank, BankError, MatchSettings};
use crate::injection::{InjectionBuilder, InjectionMeta, InjectionSet};
use crate::progress::{Observer, ScanProgress};
use crate::report::{ReportError, ReportOptions, INDEX_HTML};
use crate::waveform::Approximant;

/// Where a campaign in a directory keeps each stage's output.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StagePaths {
    pub bank: PathBuf,
    pub bank_checkpoint: PathBuf,
    pub injections: PathBuf,
    pub run: PathBuf,
    pub report: PathBuf,
    /// The typed configuration the campaign ran with.
    pub config: PathBuf,
}

impl StagePaths {
    pub fn in_dir(dir: &Path) -> Self {
        Self {
            bank: dir.join("bank.ffb"),
            bank_checkpoint: dir.join("bank.ffb.ckpt"),
            injections: dir.join("injections.ffi"),
            run: dir.join("run"),
            report: dir.join("report"),
            config: dir.join(CONFIG_FILE),
        }
    }
}

/// The typed configuration a campaign directory records.
pub const CONFIG_FILE: &str = "campaign.toml";

/// The bank a campaign builds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum BankStage {
    /// A grid (`fitfactor bank grid`).
    Grid { spec: GridSpec, settings: MatchSettings },
    /// Stochastic placement (`fitfactor bank stochastic`), checkpointed beside the bank.
    Stochastic {
        config: StochasticConfig,
        /// Memory for cached template waveforms, bytes.
        cache_budget_bytes: usize,
        /// Proposals per batch (`None`: chosen by the build).
        batch_size: Option<usize>,
        /// Checkpoint after this many new templates or seconds, whichever comes first.
        checkpoint_every_templates: usize,
        checkpoint_every_s: f64,
    },
}

impl BankStage {
    /// The template family of the bank.
    pub fn approximant(&self) -> Approximant {
        match self {
            BankStage::Grid { settings, .. } => settings.approximant,
            BankStage::Stochastic { config, .. } => config.settings.approximant,
        }
    }

    /// The bank's templates' family: approximant and f_lower.
    pub fn template_family(&self) -> super::TemplateFamily {
        let settings = match self {
            BankStage::Grid { settings, .. } => settings,
            BankStage::Stochastic { config, .. } => &config.settings,
        };
        super::TemplateFamily { approximant: settings.approximant, f_lower_hz: settings.f_lower_hz }
    }
}

/// The injection set a campaign makes: its static arguments and how it is drawn (a grid with
/// listed pairs, or seeded random draws).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InjectionStage {
    pub meta: InjectionMeta,
}

impl InjectionStage {
    /// The stage that makes `set` (which must come from a grid or random builder).
    pub fn of(set: &InjectionSet) -> Self {
        Self { meta: set.meta.clone() }
    }

    /// Draw the set.
    pub fn build(&self) -> Result<InjectionSet, CampaignError> {
        let m = &self.meta;
        let bad = |message: String| CampaignError::Injections(message);
        let mut set = match &m.builder {
            InjectionBuilder::Grid { mass1, mass2, eccentricity } => {
                InjectionSet::grid_and_pairs(mass1, mass2, &[], eccentricity, m.f_lower_hz, m.f_ecc_hz).map_err(bad)?
            }
            InjectionBuilder::GridAndPairs { mass1, mass2, pairs, eccentricity } => {
                InjectionSet::grid_and_pairs(mass1, mass2, pairs, eccentricity, m.f_lower_hz, m.f_ecc_hz)
                    .map_err(bad)?
            }
            InjectionBuilder::Random { spec, seed } => {
                InjectionSet::random(spec, *seed, m.f_lower_hz, m.f_ecc_hz).map_err(bad)?
            }
            InjectionBuilder::Imported { source } => {
                return Err(bad(format!("an imported set ({source}) cannot be redrawn: give a grid or random builder")))
            }
        };
        if set.is_empty() {
            return Err(bad("the set is empty (every mass2 exceeds every mass1?)".into()));
        }
        set.meta.approximant = m.approximant.clone();
        Ok(set)
    }
}

/// A whole campaign.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Campaign {
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub bank: BankStage,
    pub injections: InjectionStage,
    pub scan: ScanSettings,
    #[serde(default)]
    pub report: ReportOptions,
}

/// Why a campaign was refused or failed, by stage.
#[derive(Debug, thiserror::Error)]
pub enum CampaignError {
    #[error("the campaign's name '{0}' must be a plain file name (letters, digits, '-', '_', '.')")]
    Name(String),
    #[error("the bank stage: {0}")]
    Bank(#[from] BankError),
    #[error("the injections stage: {0}")]
    Injections(String),
    #[error("the injections stage: {0}")]
    InjectionInput(#[from] crate::input::InputError),
    #[error("the injections stage: injection {index} (mass1 {mass1}, mass2 {mass2}): {source}")]
    InjectionModel { index: usize, mass1: f64, mass2: f64, source: crate::WaveformError },
    #[error("the scan stage: templates of the bank are {bank}, the scan's are {scan}")]
    TemplateFamily { bank: Approximant, scan: Approximant },
    #[error("the scan stage: {0}")]
    Scan(#[from] ScanError),
    #[error("the report stage: {0}")]
    Report(#[from] ReportError),
    #[error(
        "{dir}: its {stage} stage's outputs were made by {why}; rerun with --force to replace them (and the \
         later stages' outputs), or choose another directory"
    )]
    Changed { dir: String, stage: Stage, why: String },
    #[error("{path}: {message}")]
    Io { path: String, message: String },
}

impl Campaign {
    /// Check every stage (the bank's region and settings, the injection set against its model,
    /// the scan's settings against the bank's template family, the report's options) without
    /// building anything; returns the injection set it drew.
    pub fn validate(&self) -> Result<InjectionSet, CampaignError> {
        let plain = |c: char| c.is_ascii_alphanumeric() || "-_.".contains(c);
        if self.name.is_empty() || !self.name.chars().all(plain) || self.name.starts_with('.') {
            return Err(CampaignError::Name(self.name.clone()));
        }
        match &self.bank {
            BankStage::Grid { spec, settings } => {
                settings.validate()?;
                // every axis and the region (a grid's templates are cheap; their count is checked
                // against memory first)
                spec.templates(settings.f_lower_hz)?;
            }
            BankStage::Stochastic { config, checkpoint_every_s, cache_budget_bytes, batch_size, .. } => {
                config.validate()?;
                crate::input::at_least("checkpoint_every_s", *checkpoint_every_s, 0.0)?;
                crate::bank::stochastic::check_batch_size("batch_size", *batch_size)?;
                crate::bank::stochastic::check_cache_budget("cache_budget_bytes", *cache_budget_bytes)?;
                recordable_seed("the stochastic bank's seed", config.seed)?;
            }
        }
        if let InjectionBuilder::Random { seed, .. } = &self.injections.meta.builder {
            recordable_seed("the random injections' seed", *seed)?;
        }
        let set = self.injections.build()?;
        set.validate()?;
        set.check_models().map_err(|(index, source)| {
            let inj = &set.injections[index];
            CampaignError::InjectionModel { index, mass1: inj.mass1, mass2: inj.mass2, source }
        })?;
        self.scan.validate().map_err(ScanError::from)?;
        // a PSD file recorded by content hash must still hold that content
        self.scan.psd.load().map_err(ScanError::from)?;
        if self.scan.template_approximant != self.bank.approximant() {
            return Err(CampaignError::TemplateFamily {
                bank: self.bank.approximant(),
                scan: self.scan.template_approximant,
            });
        }
        self.report.validate()?;
        Ok(set)
    }

    /// The first stage whose configuration differs from `other`'s (the name, the description and
    /// how a report is run do not count).
    pub fn first_difference(&self, other: &Campaign) -> Option<Stage> {
        let report = |c: &Campaign| ReportOptions { force: false, ..c.report.clone() };
        if self.bank != other.bank {
            Some(Stage::Bank)
        } else if self.injections != other.injections {
            Some(Stage::Injections)
        } else if self.scan != other.scan {
            Some(Stage::Scan)
        } else if report(self) != report(other) {
            Some(Stage::Report)
        } else {
            None
        }
    }

    /// The typed configuration as TOML (what [`CONFIG_FILE`] holds).
    pub fn to_toml(&self) -> Result<String, CampaignError> {
        toml::to_string(self).map_err(|e| CampaignError::Io { path: CONFIG_FILE.into(), message: e.to_string() })
    }
}

/// Seeds are recorded in TOML, whose integers are signed 64-bit.
fn recordable_seed(name: &str, seed: u64) -> Result<(), crate::input::InputError> {
    if seed > i64::MAX as u64 {
        return Err(crate::input::InputError::invalid(
            name,
            seed,
            format!("a campaign records its seeds in campaign.toml, which holds at most {}", i64::MAX),
        ));
    }
    Ok(())
}

/// The stages, in order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    Bank,
    Injections,
    Scan,
    Report,
}

impl std::fmt::Display for Stage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Stage::Bank => "bank",
            Stage::Injections => "injections",
            Stage::Scan => "scan",
            Stage::Report => "report",
        })
    }
}

/// What a campaign tells its observer as it goes.
#[derive(Debug, Clone, PartialEq)]
pub enum CampaignEvent {
    /// A stage starts (stages whose output exists are skipped without an event).
    Started(Stage),
    /// The bank is written: its template count.
    BankWritten { templates: usize },
    /// The injection set is written.
    InjectionsWritten { injections: usize },
    /// The scan finished.
    ScanFinished { summary: Summary, wall_time_s: f64 },
    /// The report is written: its index page.
    ReportWritten { index_html: PathBuf },
}

/// How a campaign runs (none of this changes its numbers).
#[derive(Clone, Default)]
pub struct CampaignControl<'a> {
    /// Set (e.g. by a SIGINT handler) to stop: the running stage checkpoints and returns.
    pub stop: Arc<AtomicBool>,
    /// Replace outputs of an earlier campaign in the directory (as `--force`).
    pub force: bool,
    pub events: Option<&'a dyn Observer<CampaignEvent>>,
    pub bank_progress: Option<&'a dyn Observer<BuildProgress>>,
    pub scan_progress: Option<Arc<dyn Observer<ScanProgress>>>,
}

/// How a campaign ended.
#[derive(Debug, Clone, PartialEq)]
pub enum CampaignEnd {
    /// Every stage is done; the report's index page.
    Finished { index_html: PathBuf },
    /// Stopped in this stage with its work checkpointed: run the campaign again to resume.
    Interrupted(Stage),
}

/// Run a campaign in `dir`: validate it whole, record it as [`CONFIG_FILE`] (refusing a directory
/// whose recorded campaign differs, unless `force`), then run each stage whose output is missing.
pub fn run_campaign(c: &Campaign, dir: &Path, control: &CampaignControl) -> Result<CampaignEnd, CampaignError> {
    let set = c.validate()?;
    let paths = StagePaths::in_dir(dir);
    let io = |path: &Path, e: &dyn std::fmt::Display| CampaignError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    std::fs::create_dir_all(dir).map_err(|e| io(dir, &e))?;
    let toml = c.to_toml()?;
    // Which stage's existing outputs were made by another configuration: compare with the recorded
    // one; outputs with no record (an earlier fitfactor, or a removed campaign.toml) count as
    // another configuration's.
    let recorded: Option<Result<Campaign, String>> = paths.config.exists().then(|| {
        crate::io::read_input_text(&paths.config)
            .map_err(|e| e.to_string())
            .and_then(|t| toml::from_str::<Campaign>(&t).map_err(|e| e.to_string()))
    });
    let has_outputs = |stage: Stage| match stage {
        Stage::Bank => paths.bank.exists() || paths.bank_checkpoint.exists(),
        Stage::Injections => paths.injections.exists(),
        Stage::Scan => crate::campaign::scan::RUN_FILES.iter().any(|f| paths.run.join(f).exists()),
        Stage::Report => report_files(&paths.report).next().is_some(),
    };
    let stages = [Stage::Bank, Stage::Injections, Stage::Scan, Stage::Report];
    // what the record says (the report's options are known only from it)
    let by_record = match &recorded {
        Some(Ok(r)) => {
            c.first_difference(r).map(|s| (s, "a different campaign (its recorded configuration differs)".to_string()))
        }
        Some(Err(_)) => Some((Stage::Report, "a campaign whose recorded campaign.toml cannot be read".to_string())),
        None => Some((Stage::Report, "a campaign that recorded no configuration".to_string())),
    };
    // what the outputs themselves say (a record edited by hand, a file replaced, a PSD file changed)
    let by_content = stale_outputs(c, &set, &paths);
    let stale = match (by_record, by_content) {
        (Some(a), Some(b)) => Some(if b.0 < a.0 { b } else { a }),
        (a, b) => a.or(b),
    };
    if let Some((from, why)) = stale {
        if let Some(&first) = stages.iter().find(|&&s| s >= from && has_outputs(s)) {
            if !control.force {
                return Err(CampaignError::Changed { dir: dir.display().to_string(), stage: first, why });
            }
            for stage in stages.into_iter().filter(|&s| s >= from) {
                remove_outputs(&paths, stage).map_err(|(p, e)| io(&p, &e))?;
            }
        }
    }
    crate::io::output::write_atomic(&paths.config, toml.as_bytes()).map_err(|e| io(&paths.config, &e))?;
    let tell = |e: CampaignEvent| {
        if let Some(o) = control.events {
            o.update(&e);
        }
    };
    let stopped = || control.stop.load(Ordering::SeqCst);

    // the bank of this run, when built here (else read once, for the scan)
    let mut built_bank = None;
    if !paths.bank.exists() {
        tell(CampaignEvent::Started(Stage::Bank));
        let bank = match &c.bank {
            BankStage::Grid { spec, settings } => spec.build(settings)?,
            BankStage::Stochastic {
                config,
                cache_budget_bytes,
                batch_size,
                checkpoint_every_templates,
                checkpoint_every_s,
            } => {
                let options = BuildOptions {
                    checkpoint: Some(paths.bank_checkpoint.clone()),
                    checkpoint_every_templates: *checkpoint_every_templates,
                    checkpoint_every_s: *checkpoint_every_s,
                    resume: true,
                    cache_budget_bytes: *cache_budget_bytes,
                    batch_size: *batch_size,
                    interrupt: Some(control.stop.clone()),
                    progress: control.bank_progress,
                };
                match build(config, &options)? {
                    BuildOutcome::Finished { bank, .. } => bank,
                    BuildOutcome::Interrupted { .. } => return Ok(CampaignEnd::Interrupted(Stage::Bank)),
                }
            }
        };
        bank.write(&paths.bank)?;
        tell(CampaignEvent::BankWritten { templates: bank.len() });
        built_bank = Some(bank);
    }
    if stopped() {
        return Ok(CampaignEnd::Interrupted(Stage::Bank));
    }
    if !paths.injections.exists() {
        tell(CampaignEvent::Started(Stage::Injections));
        set.write(&paths.injections).map_err(|e| io(&paths.injections, &e))?;
        tell(CampaignEvent::InjectionsWritten { injections: set.len() });
    }
    if !paths.run.join(RESULTS_FILE).exists() {
        tell(CampaignEvent::Started(Stage::Scan));
        let bank = match built_bank {
            Some(b) => b,
            None => Bank::read(&paths.bank)?,
        };
        let scan_control = ScanControl {
            resume: true,
            stop: control.stop.clone(),
            progress: control.scan_progress.clone(),
            force: control.force,
            ..ScanControl::default()
        };
        // injections.ffi holds `set`: written above, or found equal to it (`stale_outputs`)
        match run_scan(&bank.templates, &set, &c.scan, Shard::WHOLE, &paths.run, &scan_control)? {
            ScanEnd::Finished { results, wall_time_s, .. } => {
                tell(CampaignEvent::ScanFinished { summary: Summary::of(&results.results), wall_time_s })
            }
            ScanEnd::Interrupted { .. } => return Ok(CampaignEnd::Interrupted(Stage::Scan)),
        }
    }
    if stopped() {
        return Ok(CampaignEnd::Interrupted(Stage::Scan));
    }
    let index_html = paths.report.join(INDEX_HTML);
    if !index_html.exists() {
        tell(CampaignEvent::Started(Stage::Report));
        let opts = ReportOptions { force: control.force || c.report.force, ..c.report.clone() };
        let written = crate::report::generate_from_run(&paths.run, Some(&paths.report), &opts)?;
        tell(CampaignEvent::ReportWritten { index_html: written.index_html.clone() });
    }
    Ok(CampaignEnd::Finished { index_html })
}

/// The files a report writes in `dir` (its pages, tables and pictures).
fn report_files(dir: &Path) -> impl Iterator<Item = PathBuf> {
    std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.is_file() && p.file_name().and_then(|n| n.to_str()).is_some_and(crate::report::is_report_file))
}

/// Remove a stage's outputs (only the files the stage writes; nothing else in the directory).
fn remove_outputs(paths: &StagePaths, stage: Stage) -> Result<(), (PathBuf, std::io::Error)> {
    let files: Vec<PathBuf> = match stage {
        Stage::Bank => vec![paths.bank.clone(), paths.bank_checkpoint.clone()],
        Stage::Injections => vec![paths.injections.clone()],
        Stage::Scan => crate::campaign::scan::RUN_FILES.iter().map(|f| paths.run.join(f)).collect(),
        Stage::Report => report_files(&paths.report).collect(),
    };
    for f in files {
        match std::fs::remove_file(&f) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err((f, e)),
        }
    }
    Ok(())
}

/// The first stage whose existing output does not belong to `c` (checked against the output's
/// own contents: the bank's settings, region and templates, the injection set, the scan's run
/// identity with its bank, injection and PSD hashes), and why.
fn stale_outputs(c: &Campaign, set: &InjectionSet, paths: &StagePaths) -> Option<(Stage, String)> {
    let mut bank_templates = None;
    if paths.bank.exists() {
        let why = |m: &str| Some((Stage::Bank, format!("another bank ({}: {m})", paths.bank.display())));
        let Ok(bank) = Bank::read(&paths.bank) else { return why("unreadable") };
        let same = match &c.bank {
            BankStage::Grid { spec, settings } => {
                bank.settings == *settings
                    && bank.region == spec.region
                    && spec.templates(settings.f_lower_hz).is_ok_and(|t| t == bank.templates)
            }
            BankStage::Stochastic { config, .. } => {
                bank.settings == config.settings
                    && bank.region == config.region
                    && bank.seed == Some(config.seed)
                    && bank.min_match == Some(config.min_match)
            }
        };
        if !same {
            return why("other settings, region or templates");
        }
        bank_templates = Some(bank.templates);
    }
    if paths.injections.exists() {
        let same = InjectionSet::read(&paths.injections).is_ok_and(|found| &found == set);
        if !same {
            return Some((Stage::Injections, format!("another injection set ({})", paths.injections.display())));
        }
    }
    let results = paths.run.join(RESULTS_FILE);
    if results.exists() {
        let family = super::TemplateFamily { approximant: c.scan.template_approximant, f_lower_hz: c.scan.f_lower_hz };
        let current = bank_templates
            .map(|t| super::scan::run_identity(&super::ScanBank::uniform(t, family), set, &c.scan, Shard::WHOLE));
        let same =
            current.is_some_and(|id| super::results::ScanResults::read(&results).is_ok_and(|r| r.identity == id));
        if !same {
            return Some((
                Stage::Scan,
                format!("another scan ({}: other settings, bank, injections or PSD)", results.display()),
            ));
        }
    }
    None
}
