//! `fitfactor campaign CONFIG.toml | --preset NAME`: bank → injections → scan → report in one
//! command. Every stage's arguments (the configuration gives them as for `fitfactor <stage> …`) are
//! parsed and turned into the stage's typed, validated settings before the first stage runs, so an
//! error anywhere in the configuration costs nothing; the stages then run in this process. A stage
//! whose output already exists is skipped, so an interrupted campaign resumes at the stage it was
//! in (and the scan from its checkpoint).

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::{Args, FromArgMatches};
use serde::Deserialize;

use super::Output;

/// Presets shipped in the repository (compiled in, so `--preset` works from any directory).
const PRESETS: &[(&str, &str)] = &[
    ("quick", include_str!("../../campaigns/quick.toml")),
    ("gw150914", include_str!("../../campaigns/gw150914.toml")),
    ("gw151226", include_str!("../../campaigns/gw151226.toml")),
    ("paper", include_str!("../../campaigns/paper.toml")),
    ("paper-nonspin", include_str!("../../campaigns/paper-nonspin.toml")),
];

#[derive(Args, Debug)]
pub struct CampaignCmd {
    /// Campaign configuration (TOML); see campaigns/*.toml.
    pub config: Option<PathBuf>,
    /// A shipped preset instead of a file: quick, gw150914, gw151226, paper, paper-nonspin.
    #[arg(long, conflicts_with = "config")]
    pub preset: Option<String>,
    /// Output directory (default: results/<name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Arguments of one stage (passed to `fitfactor <stage> …`).
#[derive(Debug, Deserialize)]
struct Stage {
    #[serde(default)]
    args: Vec<String>,
}

#[derive(Debug, Deserialize)]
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

/// One stage's command line, parsed as `fitfactor <stage> <args…>` would be.
fn parse_stage(stage: &str, subcommand: &str, args: &[String], out: Output) -> Result<super::Cli> {
    let argv = std::iter::once("fitfactor".to_string())
        .chain((out.quiet || out.json).then(|| "--quiet".to_string()))
        .chain(out.force.then(|| "--force".to_string()))
        .chain(std::iter::once(subcommand.to_string()))
        .chain(args.iter().cloned());
    let matches = super::command()
        .try_get_matches_from(argv)
        .map_err(|e| anyhow::anyhow!("the {stage} stage's arguments: {}", e.render().to_string().trim_end()))?;
    super::Cli::from_arg_matches(&matches).map_err(|e| anyhow::anyhow!("the {stage} stage: {e}"))
}

/// The four stages, parsed and checked.
struct Plan {
    bank: super::Cli,
    injections: super::Cli,
    scan: super::Cli,
    report: super::Cli,
}

/// Where a campaign in `dir` keeps each stage's output.
fn stage_outputs(dir: &Path) -> (PathBuf, PathBuf, PathBuf, PathBuf) {
    (dir.join("bank.ffb"), dir.join("injections.ffi"), dir.join("run"), dir.join("report"))
}

fn plan(cfg: &Config, dir: &Path, out: Output) -> Result<Plan> {
    let p = |x: &Path| x.display().to_string();
    let with = |args: &[String], more: &[String]| args.iter().chain(more).cloned().collect::<Vec<_>>();
    let (bank, inj, run, report) = stage_outputs(dir);
    let mut bank_args = with(&cfg.bank.args, &["--out".into(), p(&bank)]);
    if cfg.bank.args.first().is_some_and(|s| s == "stochastic") {
        bank_args.push("--resume".into()); // continue an interrupted build (starts afresh without a checkpoint)
    }
    let plan = Plan {
        bank: parse_stage("bank", "bank", &bank_args, out)?,
        injections: parse_stage("injections", "inject", &with(&cfg.injections.args, &["--out".into(), p(&inj)]), out)?,
        scan: parse_stage(
            "scan",
            "scan",
            &with(
                &[
                    "--bank".into(),
                    p(&bank),
                    "--injections".into(),
                    p(&inj),
                    "--out".into(),
                    p(&run),
                    "--resume".into(),
                ],
                &cfg.scan.args,
            ),
            out,
        )?,
        report: parse_stage("report", "report", &with(&[p(&run), "--out".into(), p(&report)], &cfg.report.args), out)?,
    };
    let bank_approximant = match &plan.bank.command {
        super::Command::Bank(b) => b.check().context("the bank stage")?,
        _ => bail!("the bank stage must be a bank builder (grid or stochastic)"),
    };
    match &plan.injections.command {
        super::Command::Inject(i) => i.build_set().map(|_| ()).context("the injections stage")?,
        _ => unreachable!("parsed as inject"),
    }
    match &plan.scan.command {
        super::Command::Scan(s) => s.check(bank_approximant).context("the scan stage")?,
        _ => unreachable!("parsed as scan"),
    }
    Ok(plan)
}

/// Run one parsed stage in this process; an interrupted stage (its work checkpointed) ends the
/// campaign with that stage's exit code.
fn run_stage(name: &str, cli: super::Cli, quiet: bool) -> Result<Option<i32>> {
    if !quiet {
        eprintln!("== {name}");
    }
    let code = super::run(cli).with_context(|| format!("the {name} stage failed; rerun the campaign to resume"))?;
    let interrupted = super::interrupt_flag().load(std::sync::atomic::Ordering::SeqCst);
    if code != 0 || interrupted {
        let code = if code != 0 { code } else { 130 };
        if !quiet {
            eprintln!("interrupted in the {name} stage (its work is checkpointed): rerun the campaign to resume");
        }
        return Ok(Some(code));
    }
    Ok(None)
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
    let cfg: Config = toml::from_str(&text).context("parsing the campaign configuration")?;
    let dir = c.out.clone().unwrap_or_else(|| PathBuf::from("results").join(&cfg.name));
    let quiet = out.quiet || out.json;
    let plan = plan(&cfg, &dir, out)?;
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let start = std::time::Instant::now();
    let (bank, inj, run, report) = stage_outputs(&dir);
    if !out.quiet && !cfg.description.is_empty() {
        eprintln!("campaign {}: {}", cfg.name, cfg.description);
    }
    let stages = [
        ("bank", plan.bank, !bank.exists()),
        ("injections", plan.injections, !inj.exists()),
        ("scan", plan.scan, !run.join(fitfactor::campaign::scan::RESULTS_FILE).exists()),
        ("report", plan.report, !report.join(fitfactor::report::INDEX_HTML).exists()),
    ];
    for (name, cli, needed) in stages {
        if needed {
            if let Some(code) = run_stage(name, cli, quiet)? {
                return Ok(code);
            }
        }
    }
    let wall = start.elapsed().as_secs_f64();
    if out.json {
        println!(
            "{}",
            serde_json::json!({"campaign": cfg.name, "out": dir, "report": report.join(fitfactor::report::INDEX_HTML), "wall_time_s": wall})
        );
    } else if !out.quiet {
        println!(
            "campaign {} done in {wall:.0} s: report at {}",
            cfg.name,
            report.join(fitfactor::report::INDEX_HTML).display()
        );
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
}
