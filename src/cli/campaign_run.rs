//! `fitfactor campaign CONFIG.toml | --preset NAME`: bank → injections → scan → report in one
//! command. Each stage runs this same executable's subcommand with the arguments the
//! configuration gives, and is skipped when its output already exists, so an interrupted
//! campaign resumes at the stage it was in (and the scan resumes from its checkpoint).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{bail, Context, Result};
use clap::Args;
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

/// Run one stage and wait for it. A SIGINT/SIGTERM that reaches the campaign (a scheduler may
/// signal only the process it started) is passed on to the stage, which checkpoints and exits;
/// the campaign then stops too.
fn run_stage(exe: &Path, name: &str, args: &[String], quiet: bool, interrupt: &AtomicBool) -> Result<()> {
    if !quiet {
        eprintln!("== {name}: fitfactor {}", args.join(" "));
    }
    let mut cmd = Command::new(exe);
    if quiet {
        cmd.arg("--quiet");
    }
    let mut child = cmd.args(args).spawn().with_context(|| format!("starting the {name} stage"))?;
    let mut forwarded = false;
    let status = loop {
        if let Some(status) = child.try_wait().with_context(|| format!("waiting for the {name} stage"))? {
            break status;
        }
        if interrupt.load(Ordering::SeqCst) && !forwarded {
            forwarded = true;
            #[cfg(unix)]
            // SAFETY: a signal to our own child process, which has not been reaped yet.
            unsafe {
                libc::kill(child.id() as libc::pid_t, libc::SIGTERM);
            }
            #[cfg(not(unix))]
            let _ = child.kill();
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    };
    if forwarded {
        bail!("interrupted in the {name} stage (its work is checkpointed); rerun the campaign to resume");
    }
    if !status.success() {
        bail!("the {name} stage failed ({status}); rerun the campaign to resume");
    }
    Ok(())
}

pub fn run(c: CampaignCmd, out: Output) -> Result<()> {
    let text = match (&c.config, &c.preset) {
        (Some(p), _) => std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?,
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
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let exe = std::env::current_exe()?;
    let interrupt = super::interrupt_flag("stopping: the stage in progress checkpoints its work...");
    let start = std::time::Instant::now();
    let (bank, inj, run, report) =
        (dir.join("bank.ffb"), dir.join("injections.ffi"), dir.join("run"), dir.join("report"));
    let p = |x: &Path| x.display().to_string();
    if !out.quiet && !cfg.description.is_empty() {
        eprintln!("campaign {}: {}", cfg.name, cfg.description);
    }
    if !bank.exists() {
        let mut a = vec!["bank".to_string()];
        a.extend(cfg.bank.args.iter().cloned());
        a.extend(["--out".into(), p(&bank)]);
        if cfg.bank.args.first().is_some_and(|s| s == "stochastic") {
            a.push("--resume".into()); // continue an interrupted build (starts afresh without a checkpoint)
        }
        run_stage(&exe, "bank", &a, out.quiet, &interrupt)?;
    }
    if !inj.exists() {
        let mut a = vec!["inject".to_string()];
        a.extend(cfg.injections.args.iter().cloned());
        a.extend(["--out".into(), p(&inj)]);
        run_stage(&exe, "injections", &a, out.quiet, &interrupt)?;
    }
    if !run.join(fitfactor::campaign::scan::RESULTS_FILE).exists() {
        let mut a: Vec<String> = ["scan", "--bank", &p(&bank), "--injections", &p(&inj), "--out", &p(&run), "--resume"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        a.extend(cfg.scan.args.iter().cloned());
        run_stage(&exe, "scan", &a, out.quiet, &interrupt)?;
    }
    if !report.join("index.html").exists() {
        let mut a = vec!["report".to_string(), p(&run), "--out".into(), p(&report)];
        a.extend(cfg.report.args.iter().cloned());
        run_stage(&exe, "report", &a, out.quiet, &interrupt)?;
    }
    let wall = start.elapsed().as_secs_f64();
    if out.json {
        println!(
            "{}",
            serde_json::json!({"campaign": cfg.name, "out": dir, "report": report.join("index.html"), "wall_time_s": wall})
        );
    } else if !out.quiet {
        println!("campaign {} done in {wall:.0} s: report at {}", cfg.name, report.join("index.html").display());
    }
    Ok(())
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
