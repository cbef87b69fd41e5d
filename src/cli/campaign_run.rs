//! `fitfactor campaign CONFIG.toml | --preset NAME`: bank → injections → scan → report in one
//! command. A configuration gives each stage's arguments as for `fitfactor <stage> …` (the form of
//! `campaigns/*.toml`), or is the typed form a campaign records in its directory
//! (`campaign.toml`). Either way it becomes the library's typed
//! [`Campaign`](fitfactor::campaign::config::Campaign), which is validated whole and then run by
//! [`run_campaign`](fitfactor::campaign::config::run_campaign); this module only parses and renders.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::{Args, FromArgMatches};
use fitfactor::campaign::config::{
    run_campaign, BankStage, Campaign, CampaignControl, CampaignEnd, CampaignEvent, InjectionStage,
};
use serde::Deserialize;

use super::Output;

/// Presets shipped in the repository (compiled in, so `--preset` works from any directory).
const PRESETS: &[(&str, &str)] = &[
    ("quick", include_str!("../../campaigns/quick.toml")),
    ("gw150914", include_str!("../../campaigns/gw150914.toml")),
    ("gw151226", include_str!("../../campaigns/gw151226.toml")),
    ("paper", include_str!("../../campaigns/paper.toml")),
    ("paper-nonspin", include_str!("../../campaigns/paper-nonspin.toml")),
    ("paper-axphenomd", include_str!("../../campaigns/paper-axphenomd.toml")),
    ("paper-nonspin-axphenomd", include_str!("../../campaigns/paper-nonspin-axphenomd.toml")),
    ("paper-full", include_str!("../../campaigns/paper-full.toml")),
];

#[derive(Args, Debug)]
pub struct CampaignCmd {
    /// Campaign configuration (TOML); see campaigns/*.toml.
    pub config: Option<PathBuf>,
    /// A shipped preset instead of a file: quick, gw150914, gw151226, paper, paper-nonspin,
    /// paper-axphenomd, paper-nonspin-axphenomd, paper-full.
    #[arg(long, conflicts_with = "config")]
    pub preset: Option<String>,
    /// Output directory (default: results/<name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the campaign's typed configuration (TOML, every default resolved; the form a
    /// campaign records as campaign.toml and reads back) and run nothing.
    #[arg(long)]
    pub print_config: bool,
}

/// Arguments of one stage (passed to `fitfactor <stage> …`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Stage {
    #[serde(default)]
    args: Vec<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Config {
    name: String,
    #[serde(default)]
    description: String,
    bank: Stage,
    injections: Stage,
    scan: Stage,
    #[serde(default = "empty_stage")]
    report: Stage,
}

fn empty_stage() -> Stage {
    Stage { args: Vec::new() }
}

/// One stage's command line, parsed as `fitfactor <subcommand> <before…> <args…> <after…>` would
/// be (`before`, `after`: the paths a campaign sets itself, which the stage commands require).
fn parse_stage(
    stage: &str,
    subcommand: &str,
    before: &[&str],
    args: &[String],
    after: &[&str],
    out: Output,
) -> Result<super::Cli> {
    let argv = std::iter::once("fitfactor".to_string())
        .chain((out.quiet || out.json).then(|| "--quiet".to_string()))
        .chain(out.force.then(|| "--force".to_string()))
        .chain(std::iter::once(subcommand.to_string()))
        .chain(before.iter().map(|s| s.to_string()))
        .chain(args.iter().cloned())
        .chain(after.iter().map(|s| s.to_string()));
    let matches = super::command()
        .try_get_matches_from(argv)
        .map_err(|e| anyhow::anyhow!("the {stage} stage's arguments: {}", e.render().to_string().trim_end()))?;
    super::Cli::from_arg_matches(&matches).map_err(|e| anyhow::anyhow!("the {stage} stage: {e}"))
}

/// The typed campaign of an argument-list configuration: each stage's arguments parsed as its
/// command would parse them, then turned into that command's typed settings.
fn campaign_of(cfg: &Config, out: Output) -> Result<Campaign> {
    let refuse = |stage: &str, what: &str| {
        anyhow::anyhow!("the {stage} stage: {what} is not available in a campaign (the campaign sets it)")
    };
    let bank_cli = parse_stage("bank", "bank", &[], &cfg.bank.args, &["--out", "bank.ffb"], out)?;
    let bank = match bank_cli.command {
        super::Command::Bank(b) => match b.what {
            super::bank::BankWhat::Grid(g) => {
                let (spec, settings) = g.spec().context("the bank stage")?;
                BankStage::Grid { spec, settings }
            }
            super::bank::BankWhat::Stochastic(s) => {
                if s.checkpoint.is_some() || s.no_checkpoint || s.resume || s.extend.is_some() {
                    return Err(refuse("bank", "--checkpoint, --no-checkpoint, --resume or --extend"));
                }
                if s.threads.is_some() {
                    return Err(refuse("bank", "--threads (give it to the whole campaign through RAYON_NUM_THREADS)"));
                }
                BankStage::Stochastic {
                    config: s.config().context("the bank stage")?,
                    cache_budget_bytes: super::bank::cache_bytes(s.cache_mb).context("the bank stage")?,
                    batch_size: super::bank::batch_size(s.batch_size).context("the bank stage")?,
                    checkpoint_every_templates: s.checkpoint_every,
                    checkpoint_every_s: fitfactor::input::at_least("--checkpoint-seconds", s.checkpoint_seconds, 0.0)
                        .context("the bank stage")?,
                }
            }
            _ => bail!("the bank stage must be a bank builder (grid or stochastic)"),
        },
        _ => unreachable!("parsed as bank"),
    };
    let inj_cli = parse_stage("injections", "inject", &[], &cfg.injections.args, &["--out", "injections.ffi"], out)?;
    let injections = match &inj_cli.command {
        super::Command::Inject(i) => {
            let set = i.build_set().context("the injections stage")?;
            if set.injections.iter().any(|j| j.ra.is_some()) {
                return Err(refuse("inject", "--tc, --ra, --dec or --random-sky (sky positions)"));
            }
            InjectionStage::of(&set)
        }
        _ => unreachable!("parsed as inject"),
    };
    let scan_paths = ["--bank", "bank.ffb", "--injections", "injections.ffi", "--out", "run"];
    let scan_cli = parse_stage("scan", "scan", &scan_paths, &cfg.scan.args, &[], out)?;
    let scan = match &scan_cli.command {
        super::Command::Scan(s) => {
            if s.resume
                || s.max_time.is_some()
                || s.max_injections.is_some()
                || s.shard != "0/1"
                || s.checkpoint_exit_code != 0
            {
                return Err(refuse(
                    "scan",
                    "--resume, --max-time, --max-injections, --shard or --checkpoint-exit-code",
                ));
            }
            let family = s
                .family_choice()
                .and_then(|c| Ok(c.resolve(bank.template_family())?))
                .context("the scan stage (its templates come from the bank stage)")?;
            s.settings(family).context("the scan stage")?.0
        }
        _ => unreachable!("parsed as scan"),
    };
    let report_cli = parse_stage("report", "report", &["run"], &cfg.report.args, &[], out)?;
    let report = match &report_cli.command {
        super::Command::Report(r) => {
            if r.out.is_some() {
                return Err(refuse("report", "--out"));
            }
            r.options(false)
        }
        _ => unreachable!("parsed as report"),
    };
    let campaign =
        Campaign { name: cfg.name.clone(), description: cfg.description.clone(), bank, injections, scan, report };
    Ok(campaign)
}

/// The campaign a configuration text describes: the argument-list form (a `[bank]` table with
/// `args`) or the typed form. Validated whole by `run_campaign` (and before `--print-config`).
fn parse_config(text: &str, out: Output) -> Result<Campaign> {
    let value: toml::Table = toml::from_str(text).context("parsing the campaign configuration")?;
    let argument_form = value.get("bank").and_then(|b| b.as_table()).is_some_and(|b| b.contains_key("args"));
    if argument_form {
        let cfg: Config = toml::from_str(text).context("parsing the campaign configuration")?;
        campaign_of(&cfg, out)
    } else {
        toml::from_str(text).context("parsing the campaign configuration (typed form)")
    }
}

pub fn run(c: CampaignCmd, out: Output) -> Result<i32> {
    let text = match (&c.config, &c.preset) {
        (Some(p), _) => fitfactor::io::read_input_text(p)?,
        (None, Some(name)) => {
            PRESETS.iter().find(|(n, _)| n == name).map(|(_, t)| t.to_string()).with_context(|| {
                format!(
                    "unknown preset '{name}' (known: {})",
                    PRESETS.iter().map(|p| p.0).collect::<Vec<_>>().join(", ")
                )
            })?
        }
        (None, None) => bail!("give a configuration file or --preset NAME"),
    };
    let campaign = parse_config(&text, out)?;
    if c.print_config {
        campaign.validate()?;
        print!("{}", campaign.to_toml()?);
        return Ok(0);
    }
    let dir = c.out.clone().unwrap_or_else(|| PathBuf::from("results").join(&campaign.name));
    let record = dir.join(fitfactor::campaign::config::CONFIG_FILE);
    if let Some(config) = &c.config {
        // the record would replace the configuration itself (a link, or the same file): only the
        // typed form, unchanged, may be rewritten in place
        if fitfactor::io::output::same_file(config, &record) && campaign.to_toml()? != text {
            bail!(
                "{} is the campaign's record {} in its output directory, which the campaign rewrites: keep the \
                 configuration elsewhere",
                config.display(),
                record.display()
            );
        }
    }
    let quiet = out.quiet || out.json;
    if !quiet && !campaign.description.is_empty() {
        eprintln!("campaign {}: {}", campaign.name, campaign.description);
    }
    let start = std::time::Instant::now();
    let (bar, scan_progress) = super::scan_progress_bar(!quiet);
    if let Some(b) = &bar {
        b.set_draw_target(indicatif::ProgressDrawTarget::hidden()); // shown when the scan starts
    }
    let spinner = (!quiet).then(|| {
        let b = indicatif::ProgressBar::new_spinner();
        b.set_style(
            indicatif::ProgressStyle::with_template("{spinner} {elapsed_precise} {msg}").expect("static template"),
        );
        b.set_draw_target(indicatif::ProgressDrawTarget::hidden());
        b
    });
    // stage lines printed above the bars, which appear only while their stage runs
    let say = |line: String| {
        if let Some(b) = &bar {
            b.suspend(|| eprintln!("{line}"))
        }
    };
    let events = |e: &CampaignEvent| {
        if quiet {
            return;
        }
        match e {
            CampaignEvent::Started(stage) => {
                say(format!("== {stage}"));
                if let (fitfactor::campaign::config::Stage::Scan, Some(b)) = (stage, &bar) {
                    b.set_draw_target(indicatif::ProgressDrawTarget::stderr());
                }
            }
            CampaignEvent::BankWritten { templates } => {
                if let Some(s) = &spinner {
                    s.finish_and_clear();
                }
                say(format!("bank: {templates} templates"))
            }
            CampaignEvent::InjectionsWritten { injections } => say(format!("injections: {injections}")),
            CampaignEvent::ScanFinished { summary, wall_time_s } => {
                if let Some(b) = &bar {
                    b.finish_and_clear();
                }
                say(format!(
                    "scan: {} recovered, {} skipped, effective FF {:.4}, in {wall_time_s:.0} s",
                    summary.n_recovered, summary.n_skipped, summary.effective_ff
                ))
            }
            CampaignEvent::ReportWritten { index_html } => say(format!("report: {}", index_html.display())),
        }
    };
    let bank_progress = |p: &fitfactor::bank::stochastic::BuildProgress| {
        if let Some(s) = &spinner {
            if s.is_hidden() {
                s.set_draw_target(indicatif::ProgressDrawTarget::stderr());
            }
            s.set_message(format!(
                "{} templates, {} proposals, {:.1} proposals/acceptance, {} matches",
                p.templates, p.proposals, p.proposals_per_acceptance, p.counters.matches
            ));
            s.tick();
        }
    };
    let control = CampaignControl {
        stop: super::interrupt_flag(),
        force: out.force,
        events: Some(&events),
        bank_progress: Some(&bank_progress),
        scan_progress,
    };
    let end = run_campaign(&campaign, &dir, &control);
    for b in bar.iter().chain(spinner.iter()) {
        b.finish_and_clear();
    }
    let index_html = match end.with_context(|| format!("campaign {} in {}", campaign.name, dir.display()))? {
        CampaignEnd::Finished { index_html } => index_html,
        CampaignEnd::Interrupted(stage) => {
            if !quiet {
                eprintln!("interrupted in the {stage} stage (its work is checkpointed): rerun the campaign to resume");
            }
            return Ok(130);
        }
    };
    let wall = start.elapsed().as_secs_f64();
    if out.json {
        println!(
            "{}",
            serde_json::json!({"campaign": campaign.name, "out": dir, "report": index_html, "wall_time_s": wall})
        );
    } else if !out.quiet {
        println!("campaign {} done in {wall:.0} s: report at {}", campaign.name, index_html.display());
    }
    Ok(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every shipped preset parses, carries its own name, and its stages name real subcommands'
    /// arguments (the bank stage starts with a builder, the injection stage with a generator).
    #[test]
    fn shipped_presets_parse() {
        for (name, text) in PRESETS {
            let c: Config = toml::from_str(text).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(&c.name, name);
            assert!(!c.description.is_empty(), "{name}");
            assert!(matches!(c.bank.args.first().map(String::as_str), Some("grid" | "stochastic")), "{name}");
            assert!(matches!(c.injections.args.first().map(String::as_str), Some("grid" | "random")), "{name}");
            assert!(c.scan.args.iter().any(|a| a == "--f-lower"), "{name}");
        }
    }

    /// Every preset becomes a valid typed campaign whose TOML (the form a campaign records and
    /// reads back) round-trips exactly; a scan option the campaign sets itself is refused by name.
    #[test]
    fn presets_become_typed_campaigns_that_round_trip() {
        let out = Output { quiet: true, json: false, force: false };
        for (name, text) in PRESETS {
            let campaign = parse_config(text, out).unwrap_or_else(|e| panic!("{name}: {e:#}"));
            campaign.validate().unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(&campaign.name, name);
            let typed = campaign.to_toml().unwrap();
            assert_eq!(parse_config(&typed, out).unwrap(), campaign, "{name}: {typed}");
        }
        let text = PRESETS[0].1.replace("\"--refine\"]", "\"--refine\", \"--max-time\", \"10\"]");
        let e = format!("{:#}", parse_config(&text, out).unwrap_err());
        assert!(e.contains("scan stage") && e.contains("--max-time"), "{e}");
    }
}
