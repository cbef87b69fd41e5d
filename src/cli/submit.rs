//! `fitfactor submit`: scale a scan out on a cluster — a Slurm job array plus a dependent merge
//! job, or an HTCondor DAG (the LIGO grid's scheduler, as pycbc_make_banksim writes).

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context, Result};
use clap::Args;

use super::Output;

#[derive(Args, Debug)]
pub struct SubmitCmd {
    /// Write and submit a Slurm job array (sbatch) and a dependent merge job.
    #[arg(long, conflicts_with = "condor")]
    pub slurm: bool,
    /// Write an HTCondor DAG (scan jobs with self-checkpointing, then the merge).
    #[arg(long)]
    pub condor: bool,
    /// Template bank.
    #[arg(long)]
    pub bank: PathBuf,
    /// Injection set.
    #[arg(long)]
    pub injections: PathBuf,
    /// Run directory: shards go to OUT/shard-K, the merged results to OUT/merged.
    #[arg(long)]
    pub out: PathBuf,
    /// Number of shards (jobs).
    #[arg(long, default_value_t = 4)]
    pub shards: usize,
    /// Extra arguments passed to every `fitfactor scan` (e.g. "--psd aLIGOZeroDetHighPower --f-lower 15").
    #[arg(long, default_value = "", allow_hyphen_values = true)]
    pub scan_args: String,
    /// Extra `#SBATCH` lines / HTCondor submit lines (e.g. "--time=02:00:00").
    #[arg(long)]
    pub scheduler_option: Vec<String>,
    /// HTCondor: per-job wall time after which a scan checkpoints and exits 85 to be restarted.
    #[arg(long, default_value_t = 3600.0)]
    pub checkpoint_every_s: f64,
    /// Write the files but submit nothing.
    #[arg(long)]
    pub dry_run: bool,
}

fn abs(p: &Path) -> Result<PathBuf> {
    Ok(if p.is_absolute() { p.to_path_buf() } else { std::env::current_dir()?.join(p) })
}

fn scan_line(exe: &Path, c: &SubmitCmd, bank: &Path, inj: &Path, out: &Path, shard: &str, extra: &str) -> String {
    format!(
        "{} --quiet scan --bank {} --injections {} --out {}/shard-{shard} --shard {shard}/{} --resume {} {}",
        exe.display(),
        bank.display(),
        inj.display(),
        out.display(),
        c.shards,
        extra,
        c.scan_args
    )
}

pub fn run(c: SubmitCmd, out: Output) -> Result<()> {
    if !c.slurm & !c.condor {
        bail!("choose --slurm or --condor");
    }
    if c.shards == 0 {
        bail!("--shards must be at least 1");
    }
    let exe = std::env::current_exe().context("locating the fitfactor executable")?;
    let (bank, inj, dir) = (abs(&c.bank)?, abs(&c.injections)?, abs(&c.out)?);
    let sub = dir.join("submit");
    std::fs::create_dir_all(&sub).with_context(|| format!("creating {}", sub.display()))?;
    let shard_dirs: Vec<String> = (0..c.shards).map(|k| format!("{}/shard-{k}", dir.display())).collect();
    let merge = format!("{} --quiet merge {} --out {}/merged", exe.display(), shard_dirs.join(" "), dir.display());
    let mut written = Vec::new();
    if c.slurm {
        let opts: String = c.scheduler_option.iter().map(|o| format!("#SBATCH {o}\n")).collect();
        let array = format!(
            "#!/bin/bash\n#SBATCH --job-name=fitfactor-scan\n#SBATCH --array=0-{}\n#SBATCH --output={}/scan-%a.log\n{opts}\
             set -euo pipefail\n{}\n",
            c.shards - 1,
            sub.display(),
            scan_line(&exe, &c, &bank, &inj, &dir, "${SLURM_ARRAY_TASK_ID}", "")
        );
        let merge_job = format!(
            "#!/bin/bash\n#SBATCH --job-name=fitfactor-merge\n#SBATCH --output={}/merge.log\n{opts}set -euo pipefail\n{merge}\n",
            sub.display()
        );
        fitfactor::io::output::write_atomic(&sub.join("scan.sbatch"), array.as_bytes())?;
        fitfactor::io::output::write_atomic(&sub.join("merge.sbatch"), merge_job.as_bytes())?;
        written.extend([sub.join("scan.sbatch"), sub.join("merge.sbatch")]);
        if !c.dry_run {
            let o = Command::new("sbatch")
                .arg("--parsable")
                .arg(sub.join("scan.sbatch"))
                .output()
                .context("running sbatch")?;
            if !o.status.success() {
                bail!("sbatch failed: {}", String::from_utf8_lossy(&o.stderr));
            }
            let job = String::from_utf8_lossy(&o.stdout).trim().split(';').next().unwrap_or("").to_string();
            let o2 = Command::new("sbatch")
                .arg("--parsable")
                .arg(format!("--dependency=afterok:{job}"))
                .arg(sub.join("merge.sbatch"))
                .output()
                .context("running sbatch for the merge")?;
            if !o2.status.success() {
                bail!("sbatch (merge) failed: {}", String::from_utf8_lossy(&o2.stderr));
            }
            let merge_job = String::from_utf8_lossy(&o2.stdout).trim().to_string();
            if out.json {
                println!("{}", serde_json::json!({"scan_job": job, "merge_job": merge_job, "files": written}));
            } else if !out.quiet {
                println!("submitted scan array {job} ({} tasks) and merge job {merge_job}", c.shards);
            }
            return Ok(());
        }
    } else {
        let opts: String = c.scheduler_option.iter().map(|o| format!("{o}\n")).collect();
        let args = scan_line(
            &exe,
            &c,
            &bank,
            &inj,
            &dir,
            "$(Process)",
            &format!("--max-time {} --checkpoint-exit-code 85", c.checkpoint_every_s),
        );
        let (prog, rest) = args.split_once(' ').expect("the scan line has arguments");
        let scan_sub = format!(
            "universe = vanilla\nexecutable = {prog}\narguments = \"{rest}\"\n\
             # self-checkpointing: exit code 85 means 'checkpointed, run me again'\ncheckpoint_exit_code = 85\n\
             output = {0}/scan-$(Process).out\nerror = {0}/scan-$(Process).err\nlog = {0}/scan.log\n{opts}queue {1}\n",
            sub.display(),
            c.shards
        );
        let (mprog, mrest) = merge.split_once(' ').expect("the merge line has arguments");
        let merge_sub = format!(
            "universe = vanilla\nexecutable = {mprog}\narguments = \"{mrest}\"\noutput = {0}/merge.out\nerror = {0}/merge.err\n\
             log = {0}/merge.log\n{opts}queue 1\n",
            sub.display()
        );
        let dag = "JOB scan scan.sub\nJOB merge merge.sub\nPARENT scan CHILD merge\nRETRY scan 3\n".to_string();
        fitfactor::io::output::write_atomic(&sub.join("scan.sub"), scan_sub.as_bytes())?;
        fitfactor::io::output::write_atomic(&sub.join("merge.sub"), merge_sub.as_bytes())?;
        fitfactor::io::output::write_atomic(&sub.join("campaign.dag"), dag.as_bytes())?;
        written.extend([sub.join("scan.sub"), sub.join("merge.sub"), sub.join("campaign.dag")]);
        if !c.dry_run {
            let st = Command::new("condor_submit_dag")
                .arg("campaign.dag")
                .current_dir(&sub)
                .status()
                .context("running condor_submit_dag")?;
            if !st.success() {
                bail!("condor_submit_dag failed");
            }
        }
    }
    if out.json {
        println!("{}", serde_json::json!({"files": written, "submitted": !c.dry_run}));
    } else if !out.quiet {
        for f in &written {
            println!("wrote {}", f.display());
        }
    }
    Ok(())
}
