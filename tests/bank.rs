//! Template banks: the grid builder's counts and constraints, the
//! stochastic builder's coverage (verified fitting factors), determinism across thread counts and
//! batch sizes, interrupted builds resumed to the identical bank (SIGKILL and SIGINT through the real
//! binary), the bank file's refusals, CSV and (feature `hdf5`) HDF5 import/export.
//!
//! CI sizes: the stochastic configurations are non-spinning or narrow, f_lower 20 Hz, sampled at
//! 1024 Hz (f_upper 512 Hz), so each test runs in seconds in the optimised test profile.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use fitfactor::bank::grid::{Axis, GridSpec, MassAxes};
use fitfactor::bank::matcher::Window;
use fitfactor::bank::stochastic::{build, BuildOptions, BuildOutcome, Checkpoint, Convergence, StochasticConfig};
use fitfactor::bank::verify::{verify, VerifyConfig};
use fitfactor::bank::{
    chirp_times, Bank, BankError, Interval, Limits, MatchSettings, NeutronStarSpins, Region, Template,
};
use fitfactor::waveform::Approximant;

const BIN: &str = env!("CARGO_BIN_EXE_fitfactor");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ff-bank-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn iv(a: f64, b: f64) -> Interval {
    Interval::new(a, b)
}

fn ci_settings() -> MatchSettings {
    let mut s = MatchSettings::new(Approximant::IMRPhenomD, 20.0);
    s.sample_rate_hz = 1024.0;
    s
}

/// Non-spinning, m1, m2 ∈ [8, 12] M☉: ~130 templates at 0.97.
fn ci_config(seed: u64) -> StochasticConfig {
    StochasticConfig {
        region: Region::new(iv(8.0, 12.0), iv(8.0, 12.0), iv(0.0, 0.0), iv(0.0, 0.0)),
        settings: ci_settings(),
        min_match: 0.97,
        seed,
        convergence: Convergence::sbank(200.0),
        window: Window::default(),
    }
}

fn finished(outcome: BuildOutcome) -> Bank {
    match outcome {
        BuildOutcome::Finished { bank, .. } => bank,
        BuildOutcome::Interrupted { .. } => panic!("interrupted"),
    }
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap()
}

// ---------------------------------------------------------------------------------------------
// 1. Grid builder
// ---------------------------------------------------------------------------------------------

#[test]
fn grid_counts_follow_the_constraints() {
    // m1, m2 ∈ {5, 6, …, 10}: 21 pairs with m1 ≥ m2; M ≤ 17 and q ≤ 1.6 leave fewer.
    let mut region = Region::new(iv(5.0, 10.0), iv(5.0, 10.0), iv(0.0, 0.0), iv(0.0, 0.0));
    let spec = |region: &Region| GridSpec {
        region: region.clone(),
        masses: MassAxes::ComponentMasses { mass1: Axis::count(5.0, 10.0, 6), mass2: Axis::step(5.0, 10.0, 1.0) },
        spin1z: Axis::fixed(0.0),
        spin2z: Axis::fixed(0.0),
    };
    assert_eq!(spec(&region).templates(15.0).unwrap().len(), 21);
    region.mtotal = Limits { min: None, max: Some(17.0) };
    region.mratio = Limits { min: None, max: Some(1.6) };
    let t = spec(&region).templates(15.0).unwrap();
    let mut expected = 0;
    for m1 in 5..=10 {
        for m2 in 5..=m1 {
            if m1 + m2 <= 17 && m1 as f64 / m2 as f64 <= 1.6 {
                expected += 1;
            }
        }
    }
    assert_eq!(t.len(), expected);
    assert!(t.iter().all(|t| t.mass1 >= t.mass2 && t.mass1 + t.mass2 <= 17.0 && t.mass1 / t.mass2 <= 1.6));
    assert!(t.contains(&Template::new(9.0, 8.0, 0.0, 0.0)) && !t.contains(&Template::new(9.0, 5.0, 0.0, 0.0)));

    // NSBH: spins on a 5-point axis over [−0.5, 0.5]; components below 3 M☉ keep |χ| ≤ 0.05, which
    // leaves only χ = 0 for them.
    let mut nsbh = Region::new(iv(1.0, 10.0), iv(1.0, 10.0), iv(-0.5, 0.5), iv(-0.5, 0.5));
    nsbh.ns_spins = Some(NeutronStarSpins { boundary_mass: 3.0, spin: iv(-0.05, 0.05) });
    let g = GridSpec {
        region: nsbh.clone(),
        masses: MassAxes::ComponentMasses { mass1: Axis::step(1.0, 10.0, 1.0), mass2: Axis::step(1.0, 10.0, 1.0) },
        spin1z: Axis::count(-0.5, 0.5, 5),
        spin2z: Axis::count(-0.5, 0.5, 5),
    };
    let t = g.templates(15.0).unwrap();
    let mut expected = 0;
    for m1 in 1..=10 {
        for m2 in 1..=m1 {
            let n = |m: i32| if m < 3 { 1 } else { 5 };
            expected += n(m1) * n(m2);
        }
    }
    assert_eq!(t.len(), expected);
    assert!(t.iter().all(|t| nsbh.contains(t)));
    assert!(t.iter().filter(|t| t.mass2 < 3.0).all(|t| t.spin2z == 0.0));
    assert!(t.iter().any(|t| t.mass2 >= 3.0 && t.spin2z == -0.5));
}

#[test]
fn zero_spin_slice_is_the_non_spinning_grid() {
    let mut region = Region::new(iv(3.0, 20.0), iv(1.2, 20.0), iv(-0.5, 0.5), iv(-0.5, 0.5));
    region.mtotal = Limits { min: Some(6.0), max: Some(25.0) };
    region.ns_spins = Some(NeutronStarSpins { boundary_mass: 3.0, spin: iv(-0.05, 0.05) });
    for masses in [
        MassAxes::ComponentMasses { mass1: Axis::count(3.0, 20.0, 18), mass2: Axis::count(1.2, 20.0, 15) },
        MassAxes::ChirpMassEta { mchirp: Axis::count(2.0, 9.0, 12), eta: Axis::count(0.1, 0.25, 7) },
        MassAxes::ChirpTimes { tau0: Axis::count(3.0, 60.0, 15), tau3: Axis::count(0.5, 3.0, 12) },
    ] {
        let spinning = GridSpec {
            region: region.clone(),
            masses,
            spin1z: Axis::count(-0.5, 0.5, 5),
            spin2z: Axis::step(-0.5, 0.5, 0.25),
        };
        let mut flat_region = region.clone();
        flat_region.spin1z = iv(0.0, 0.0);
        flat_region.spin2z = iv(0.0, 0.0);
        let flat = GridSpec { region: flat_region, masses, spin1z: Axis::fixed(0.0), spin2z: Axis::fixed(0.0) };
        let all = spinning.templates(15.0).unwrap();
        let slice: Vec<Template> = all.iter().copied().filter(|t| t.spin1z == 0.0 && t.spin2z == 0.0).collect();
        let non_spinning = flat.templates(15.0).unwrap();
        assert!(non_spinning.len() > 10, "{masses:?}: {}", non_spinning.len());
        assert!(all.len() > 3 * non_spinning.len());
        assert_eq!(slice, non_spinning, "{masses:?}");
        assert!(all.iter().all(|t| region.contains(t)));
    }
}

#[test]
fn chirp_time_grids_sit_on_their_axes() {
    let region = Region::new(iv(5.0, 30.0), iv(5.0, 30.0), iv(0.0, 0.0), iv(0.0, 0.0));
    let tau0 = Axis::count(2.0, 40.0, 20);
    let tau3 = Axis::count(0.4, 1.6, 20);
    let g = GridSpec {
        region,
        masses: MassAxes::ChirpTimes { tau0, tau3 },
        spin1z: Axis::fixed(0.0),
        spin2z: Axis::fixed(0.0),
    };
    let t = g.templates(15.0).unwrap();
    assert!(t.len() > 20);
    let (v0, v3) = (tau0.values().unwrap(), tau3.values().unwrap());
    for x in &t {
        let (a, b) = chirp_times(x.mass1, x.mass2, 15.0);
        assert!(v0.iter().any(|v| (v - a).abs() < 1e-9 * v), "{x:?} τ0 {a}");
        assert!(v3.iter().any(|v| (v - b).abs() < 1e-9 * v), "{x:?} τ3 {b}");
    }
    let bank = g.build(&ci_settings()).unwrap();
    assert_eq!(bank.builder.name, "grid");
    assert!(bank.builder.arguments.iter().any(|(k, v)| k == "mass-coordinates" && v == "tau0-tau3"));
}

// ---------------------------------------------------------------------------------------------
// 2. Stochastic builder: coverage and determinism
// ---------------------------------------------------------------------------------------------

#[test]
fn stochastic_bank_covers_its_region() {
    let config = ci_config(7);
    let bank = finished(build(&config, &BuildOptions::default()).unwrap());
    assert!(bank.len() > 50 && bank.len() < 400, "{} templates", bank.len());
    assert!(bank.templates.iter().all(|t| config.region.contains(t)));
    let vc = VerifyConfig { n_points: 1000, seed: 11, window: Some(Window::default()), ..VerifyConfig::default() };
    let report = verify(&bank, &vc, None).unwrap();
    assert_eq!(report.n_points, 1000);
    assert!(report.fraction_above >= 0.99, "{:.4} above 0.97; 1 %: {}", report.fraction_above, report.ff_p01);
    assert!(report.ff_p01 > 0.97 && report.ff_median > 0.98, "1 %: {}, median {}", report.ff_p01, report.ff_median);
    // the check can fail: the same bank does not reach a much higher minimal match
    let strict =
        verify(&bank, &VerifyConfig { n_points: 300, seed: 11, min_match: Some(0.995), ..vc.clone() }, None).unwrap();
    assert!(strict.fraction_above < 0.9, "{}", strict.fraction_above);
    // and a sparse bank (every fourth template) fails the 0.97 check
    let mut sparse = bank.clone();
    sparse.templates = bank.templates.iter().step_by(4).copied().collect();
    let r = verify(&sparse, &VerifyConfig { n_points: 300, ..vc.clone() }, None).unwrap();
    assert!(r.fraction_above < 0.9, "{}", r.fraction_above);
    // the τ0/τ3 pre-filter finds the best template: exhaustive search agrees
    let ex = verify(&bank, &VerifyConfig { n_points: 200, seed: 11, window: None, ..vc }, None).unwrap();
    let win = &report.points[..200];
    let same = win.iter().zip(&ex.points).filter(|(a, b)| a.fitting_factor == b.fitting_factor).count();
    assert!(win.iter().zip(&ex.points).all(|(a, b)| b.fitting_factor >= a.fitting_factor));
    assert!(same >= 198, "{same} of 200 identical");
}

#[test]
fn spinning_bank_covers_its_region() {
    let config = StochasticConfig {
        region: Region::new(iv(9.5, 10.5), iv(9.5, 10.5), iv(-0.2, 0.2), iv(-0.2, 0.2)),
        convergence: Convergence::sbank(100.0),
        ..ci_config(5)
    };
    let bank = finished(build(&config, &BuildOptions::default()).unwrap());
    assert!(bank.templates.iter().any(|t| t.spin1z.abs() > 0.1) && bank.len() > 50);
    let vc = VerifyConfig { n_points: 500, seed: 2, window: Some(Window::default()), ..VerifyConfig::default() };
    let report = verify(&bank, &vc, None).unwrap();
    assert!(report.fraction_above >= 0.99, "{} templates: {:.4} above", bank.len(), report.fraction_above);
}

#[test]
fn the_bank_does_not_depend_on_threads_or_batches() {
    let config = ci_config(3);
    let reference = pool(1).install(|| finished(build(&config, &BuildOptions::default()).unwrap()));
    let bytes = reference.to_bytes().unwrap();
    for (threads, batch) in [(2, None), (2, Some(1)), (1, Some(7)), (2, Some(64))] {
        let options = BuildOptions { batch_size: batch, cache_budget_bytes: 1 << 20, ..BuildOptions::default() };
        let b = pool(threads).install(|| finished(build(&config, &options).unwrap()));
        assert!(
            b.to_bytes().unwrap() == bytes,
            "threads {threads}, batch {batch:?}: {} vs {}",
            b.len(),
            reference.len()
        );
    }
    let mut point = ci_config(4);
    point.region.mtotal = Limits { min: Some(20.0), max: Some(20.0) };
    let e = build(&point, &BuildOptions::default()).unwrap_err().to_string();
    assert!(e.contains("no area"), "{e}");
    let other = finished(build(&ci_config(4), &BuildOptions::default()).unwrap());
    assert_ne!(other.templates, reference.templates, "another seed gives another bank");
}

/// Build `config` with checkpoints in `ck`, interrupting it (through the library's flag) at the
/// first batch boundary with at least half of the `full_len` templates of its uninterrupted bank.
fn build_until_half(config: &StochasticConfig, full_len: usize, ck: &Path) -> BuildOutcome {
    let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let stop_at = |p: &fitfactor::bank::stochastic::BuildProgress| {
        if p.templates >= full_len / 2 {
            flag.store(true, std::sync::atomic::Ordering::SeqCst);
        }
    };
    let options = BuildOptions {
        checkpoint: Some(ck.to_path_buf()),
        checkpoint_every_templates: 5,
        interrupt: Some(flag.clone()),
        progress: Some(&stop_at),
        ..BuildOptions::default()
    };
    build(config, &options).unwrap()
}

#[test]
fn library_interrupt_and_resume_give_the_same_bank() {
    let dir = tmp("lib-resume");
    let config = ci_config(9);
    let reference = finished(build(&config, &BuildOptions::default()).unwrap());
    let ck = dir.join("b.ckpt");
    match build_until_half(&config, reference.len(), &ck) {
        BuildOutcome::Interrupted { checkpoint, stats } => {
            assert_eq!(checkpoint.as_deref(), Some(ck.as_path()));
            assert!(stats.templates < reference.len());
        }
        BuildOutcome::Finished { .. } => panic!("not interrupted"),
    }
    let saved = Checkpoint::read(&ck).unwrap();
    assert!(saved.proposals() > 0 && !saved.templates().is_empty());
    assert_eq!(saved.templates(), &reference.templates[..saved.templates().len()]);
    // a different configuration refuses the checkpoint
    let other = StochasticConfig { min_match: 0.96, ..config.clone() };
    let resume = BuildOptions { checkpoint: Some(ck.clone()), resume: true, ..BuildOptions::default() };
    let e = build(&other, &resume).unwrap_err();
    assert!(matches!(e, BankError::Checkpoint { .. }) && e.to_string().contains("different settings"), "{e}");
    let resumed = match build(&config, &resume).unwrap() {
        BuildOutcome::Finished { bank, stats, .. } => {
            assert_eq!(stats.resumed_from, saved.proposals());
            bank
        }
        BuildOutcome::Interrupted { .. } => panic!(),
    };
    assert!(resumed.to_bytes().unwrap() == reference.to_bytes().unwrap());
    assert!(!ck.exists(), "the checkpoint of a finished build is removed");
}

/// The stopping criteria may change on resume: the checkpoint's record is replayed under the new
/// ones, so the result is the bank a fresh build with them gives, whether they stop before the
/// checkpoint (the bank is cut back) or after it (the build goes on).
#[test]
fn resuming_under_new_stopping_criteria_gives_their_fresh_bank() {
    let dir = tmp("lib-resume-criteria");
    let config = ci_config(11);
    let reference = finished(build(&config, &BuildOptions::default()).unwrap());
    let ck = dir.join("b.ckpt");
    assert!(matches!(build_until_half(&config, reference.len(), &ck), BuildOutcome::Interrupted { .. }));
    let saved = Checkpoint::read(&ck).unwrap();
    let outcomes = saved.replay_outcomes().unwrap();
    assert_eq!(outcomes.len() as u64, saved.proposals());
    assert_eq!(outcomes.iter().filter(|&&a| a).count(), saved.templates().len());
    assert!(outcomes[0], "the first proposal is always kept");
    let kept_at_ck = saved.templates().len();
    for (convergence, cut_back) in [
        (Convergence { max_templates: Some(kept_at_ck / 2), ..Default::default() }, true),
        (Convergence::sbank(3.0), true),
        (Convergence::sbank(300.0), false),
    ] {
        let new = StochasticConfig { convergence, ..config.clone() };
        let fresh = finished(build(&new, &BuildOptions::default()).unwrap());
        assert_eq!(fresh.len() < kept_at_ck, cut_back, "{} vs {kept_at_ck}", fresh.len());
        let copy = dir.join("copy.ckpt");
        std::fs::copy(&ck, &copy).unwrap();
        let resume = BuildOptions { checkpoint: Some(copy.clone()), resume: true, ..BuildOptions::default() };
        let resumed = finished(build(&new, &resume).unwrap());
        assert!(resumed.to_bytes().unwrap() == fresh.to_bytes().unwrap(), "{new:?}");
        assert!(!copy.exists());
    }
}

/// A finished bank can be extended under new stopping criteria: its build is recovered from the
/// seed and goes on, giving the bank a fresh build with those criteria gives (stricter: more
/// templates; looser: cut back; the same: the same bank). Other settings are refused.
#[test]
fn extending_a_finished_bank_gives_the_fresh_bank_of_the_new_criteria() {
    let dir = tmp("lib-extend");
    let loose = StochasticConfig { convergence: Convergence::sbank(20.0), ..ci_config(13) };
    let done = finished(build(&loose, &BuildOptions::default()).unwrap());
    for (convergence, more) in [
        (Convergence::sbank(200.0), Some(true)),
        (Convergence::sbank(20.0), None),
        (Convergence { max_templates: Some(done.len() / 2), ..Default::default() }, Some(false)),
    ] {
        let new = StochasticConfig { convergence, ..loose.clone() };
        let fresh = finished(build(&new, &BuildOptions::default()).unwrap());
        match more {
            Some(true) => assert!(fresh.len() > done.len(), "{} vs {}", fresh.len(), done.len()),
            Some(false) => assert!(fresh.len() < done.len()),
            None => assert_eq!(fresh.len(), done.len()),
        }
        let ck = dir.join("extend.ckpt");
        let start = Checkpoint::from_finished_bank(&new, &done).unwrap();
        assert_eq!(start.templates(), &done.templates[..]);
        start.write_to(&ck).unwrap();
        let resume = BuildOptions { checkpoint: Some(ck.clone()), resume: true, ..BuildOptions::default() };
        let extended = finished(build(&new, &resume).unwrap());
        assert!(extended.to_bytes().unwrap() == fresh.to_bytes().unwrap(), "{new:?}");
    }
    let other = StochasticConfig { min_match: 0.96, ..loose.clone() };
    let e = Checkpoint::from_finished_bank(&other, &done).unwrap_err().to_string();
    assert!(e.contains("other settings"), "{e}");
    let other_seed = StochasticConfig { seed: 14, ..loose.clone() };
    assert!(Checkpoint::from_finished_bank(&other_seed, &done).is_err());
}

// ---------------------------------------------------------------------------------------------
// 5. Interrupted builds through the binary: SIGKILL and SIGINT
// ---------------------------------------------------------------------------------------------

/// A build of a few seconds: non-spinning, m1, m2 ∈ [8, 12], sbank's criterion at 500 (most of the
/// time is spent rejecting proposals once the templates are placed).
fn stochastic_cmd(out: &Path, extra: &[&str]) -> Command {
    let mut c = Command::new(BIN);
    c.args(["--quiet", "bank", "stochastic", "--mass1-min", "8", "--mass1-max", "12"]);
    c.args(["--f-lower", "20", "--sample-rate", "1024"]);
    c.args(["--min-match", "0.97", "--convergence-threshold", "500", "--seed", "42", "--out"]).arg(out);
    c.args(extra);
    c
}

/// Kills the child process when dropped (a failing test leaves no build running).
struct ChildGuard(std::process::Child);

impl Drop for ChildGuard {
    fn drop(&mut self) {
        if self.0.try_wait().ok().flatten().is_none() {
            let _ = self.0.kill();
            let _ = self.0.wait();
        }
    }
}

fn run_ok(mut c: Command) -> String {
    let o = c.output().unwrap();
    assert!(o.status.success(), "{:?}: {}", o.status, String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).unwrap()
}

/// Start an interruptible build, wait until its checkpoint holds at least `min_templates`
/// templates, then signal it. Returns the exit status.
fn interrupt_build(
    dir: &Path,
    out: &Path,
    signal: &str,
    threads: &str,
    min_templates: usize,
) -> std::process::ExitStatus {
    let ck = dir.join("int.ckpt");
    let mut guard = ChildGuard(
        stochastic_cmd(out, &["--threads", threads, "--checkpoint-every", "1", "--checkpoint-seconds", "0.2"])
            .arg("--checkpoint")
            .arg(&ck)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap(),
    );
    let child = &mut guard.0;
    let t0 = Instant::now();
    loop {
        if let Ok(c) = Checkpoint::read(&ck) {
            if c.templates().len() >= min_templates {
                break;
            }
        }
        assert!(child.try_wait().unwrap().is_none(), "the build finished before it could be interrupted");
        assert!(t0.elapsed() < Duration::from_secs(60), "no checkpoint");
        std::thread::sleep(Duration::from_millis(5));
    }
    if signal == "KILL" {
        child.kill().unwrap();
    } else {
        let st = Command::new("kill").args([&format!("-{signal}"), &child.id().to_string()]).status().unwrap();
        assert!(st.success());
    }
    let status = child.wait().unwrap();
    assert!(!out.exists(), "no bank is written by an interrupted build");
    assert!(ck.exists());
    status
}

fn resume_build(dir: &Path, out: &Path) -> serde_json::Value {
    let ck = dir.join("int.ckpt");
    let mut c = stochastic_cmd(out, &["--resume", "--json", "--threads", "1"]);
    c.arg("--checkpoint").arg(&ck);
    let v: serde_json::Value = serde_json::from_str(run_ok(c).trim()).unwrap();
    assert!(!ck.exists());
    v
}

#[test]
fn sigkill_then_resume_gives_the_identical_bank() {
    let dir = tmp("sigkill");
    let reference = dir.join("ref.bank");
    run_ok(stochastic_cmd(&reference, &["--threads", "1", "--no-checkpoint"]));
    let ref_bytes = std::fs::read(&reference).unwrap();
    let n = Bank::read(&reference).unwrap().len();
    for (i, frac) in [0.2, 0.7].into_iter().enumerate() {
        let out = dir.join(format!("killed{i}.bank"));
        let status = interrupt_build(&dir, &out, "KILL", "2", (frac * n as f64) as usize);
        assert!(!status.success());
        let v = resume_build(&dir, &out);
        assert!(v["stats"]["resumed_from"].as_u64().unwrap() > 0, "{v}");
        assert!(std::fs::read(&out).unwrap() == ref_bytes, "resumed bank differs (kill at {frac})");
    }
}

#[test]
fn sigint_checkpoints_exits_cleanly_and_resumes_to_the_identical_bank() {
    let dir = tmp("sigint");
    let reference = dir.join("ref.bank");
    run_ok(stochastic_cmd(&reference, &["--threads", "2", "--no-checkpoint"]));
    let ref_bytes = std::fs::read(&reference).unwrap();
    let n = Bank::read(&reference).unwrap().len();
    let out = dir.join("int.bank");
    let status = interrupt_build(&dir, &out, "INT", "2", n / 3);
    assert_eq!(status.code(), Some(130), "{status:?}");
    let v = resume_build(&dir, &out);
    assert!(v["stats"]["resumed_from"].as_u64().unwrap() > 0);
    assert!(std::fs::read(&out).unwrap() == ref_bytes);
}

// ---------------------------------------------------------------------------------------------
// Bank file: determinism, refusals, info, CSV; the committed example
// ---------------------------------------------------------------------------------------------

#[test]
fn the_same_command_gives_a_byte_identical_file_and_info_reports_it() {
    let dir = tmp("cli-det");
    let a = dir.join("a.bank");
    let b = dir.join("b.bank");
    let grid = |out: &Path| {
        let mut c = Command::new(BIN);
        c.args(["--quiet", "bank", "grid", "--mass1-min", "5", "--mass1-max", "10", "--mass1-step", "0.5"]);
        c.args(["--mass2-step", "0.5", "--spin1z-min=-0.4", "--spin1z-max", "0.4", "--spin1z-points", "3"]);
        c.args(["--spin2z-points", "3", "--mtotal-max", "18", "--out"]).arg(out);
        c
    };
    run_ok(grid(&a));
    run_ok(grid(&b));
    assert!(std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap());
    let mut c = Command::new(BIN);
    c.args(["--json", "bank", "info"]).arg(&a);
    let v: serde_json::Value = serde_json::from_str(run_ok(c).trim()).unwrap();
    let bank = Bank::read(&a).unwrap();
    assert_eq!(v["templates"].as_u64().unwrap() as usize, bank.len());
    assert_eq!(v["approximant"], "IMRPhenomD");
    assert_eq!(v["f_lower_hz"], 15.0);
    assert_eq!(v["psd"], "aLIGOZeroDetHighPower");
    assert_eq!(v["builder"], "grid");
    assert_eq!(v["arguments"]["mtotal-max"], "18.0");
    assert_eq!(v["ranges"]["spin1z"][0], -0.4);
    // 11 × 11 mass points with m1 ≥ m2 and M ≤ 18, × 9 spin pairs
    let pairs = (0..11).flat_map(|i| (0..=i).map(move |j| (5.0 + 0.5 * i as f64, 5.0 + 0.5 * j as f64)));
    assert_eq!(bank.len(), 9 * pairs.filter(|(x, y)| x + y <= 18.0).count());
}

#[test]
fn damaged_and_foreign_bank_files_are_refused_with_a_reason() {
    let dir = tmp("refuse");
    let templates = vec![Template::new(10.0, 8.0, 0.1, 0.0), Template::new(9.0, 8.5, 0.0, -0.2)];
    let region = Region::bounding(&templates).unwrap();
    let bank = Bank::new(ci_settings(), region, fitfactor::bank::Builder::new("test", vec![]), None, None, templates);
    let p = dir.join("good.bank");
    bank.write(&p).unwrap();
    assert_eq!(Bank::read(&p).unwrap(), bank);
    let good = std::fs::read(&p).unwrap();
    let refusal = |bytes: &[u8]| {
        let q = dir.join("bad.bank");
        std::fs::write(&q, bytes).unwrap();
        Bank::read(&q).unwrap_err().to_string()
    };
    assert!(refusal(&good[..good.len() - 10]).contains("truncated"));
    assert!(refusal(&good[..30]).contains("truncated"));
    let mut flipped = good.clone();
    flipped[60] ^= 0x10;
    assert!(refusal(&flipped).contains("checksum"));
    let mut version = good.clone();
    version[28] = 2; // the schema version field of the native header
    let m = refusal(&version);
    assert!(m.contains("schema version 2") && m.contains("reads version 1"), "{m}");
    let mut foreign = good.clone();
    foreign[..8].copy_from_slice(b"NOTABANK");
    assert!(refusal(&foreign).contains("not a fitfactor file"));
    assert!(refusal(b"mass1,mass2\n10,5\n").contains("not a fitfactor file"));
    // a checkpoint is not a bank
    let ck = dir.join("c.ckpt");
    let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
    let o = BuildOptions { checkpoint: Some(ck.clone()), interrupt: Some(flag), ..BuildOptions::default() };
    assert!(matches!(build(&ci_config(1), &o).unwrap(), BuildOutcome::Interrupted { .. }));
    let m = Bank::read(&ck).unwrap_err().to_string();
    assert!(m.contains("'bank-ckpt' file, expected 'bank'"), "{m}");
    // through the binary: a clear message and a failure status
    let o = Command::new(BIN).args(["bank", "info"]).arg(dir.join("bad.bank")).output().unwrap();
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("not a fitfactor file"));
}

#[test]
fn csv_export_and_import_keep_every_bit() {
    let dir = tmp("csv");
    let config = ci_config(2);
    let bank = finished(
        build(&StochasticConfig { convergence: Convergence::sbank(20.0), ..config }, &BuildOptions::default()).unwrap(),
    );
    let native = dir.join("b.bank");
    bank.write(&native).unwrap();
    let csv = dir.join("b.csv");
    run_ok({
        let mut c = Command::new(BIN);
        c.args(["--quiet", "bank", "export"]).arg(&native).args(["--format", "csv", "--out"]).arg(&csv);
        c
    });
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("mass1,mass2,spin1z,spin2z,f_lower,approximant,template_hash\n"));
    let back = dir.join("back.bank");
    run_ok({
        let mut c = Command::new(BIN);
        c.args(["--quiet", "bank", "import"]).arg(&csv).args(["--sample-rate", "1024", "--out"]).arg(&back);
        c
    });
    let imported = Bank::read(&back).unwrap();
    assert_eq!(imported.templates, bank.templates);
    assert_eq!(imported.settings, bank.settings);
    assert_eq!(imported.builder.name, "import");
    let table = fitfactor::bank::format::read_csv(&csv).unwrap();
    let hashes: Vec<i64> = bank.templates.iter().map(fitfactor::bank::hash::template_hash).collect();
    assert_eq!(table.template_hash, Some(hashes));
}

#[test]
fn the_example_bank_reads_and_rebuilds() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("banks/examples/bbh-8-12-nonspinning.bank");
    let bank = Bank::read(&path).unwrap();
    assert!(std::fs::metadata(&path).unwrap().len() < 50_000);
    assert_eq!(bank.builder.name, "stochastic");
    // banks/examples/README.md gives the command; the library rebuild gives the same templates
    let config = StochasticConfig { convergence: Convergence::sbank(200.0), ..ci_config(1) };
    let again = finished(build(&config, &BuildOptions::default()).unwrap());
    assert_eq!(again.templates, bank.templates);
    assert_eq!(again.settings, bank.settings);
}

// ---------------------------------------------------------------------------------------------
// 4. HDF5 (feature `hdf5`)
// ---------------------------------------------------------------------------------------------

#[cfg(feature = "hdf5")]
mod hdf5 {
    use super::*;
    use fitfactor::bank::format::{bank_from_table, ImportOptions};
    use fitfactor::bank::hash::template_hash;

    fn fixtures() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/bank")
    }

    #[test]
    fn export_then_import_is_identical() {
        let dir = tmp("h5-rt");
        let bank = finished(
            build(
                &StochasticConfig { convergence: Convergence::sbank(20.0), ..ci_config(5) },
                &BuildOptions::default(),
            )
            .unwrap(),
        );
        let native = dir.join("b.bank");
        bank.write(&native).unwrap();
        let h5 = dir.join("b.hdf");
        run_ok({
            let mut c = Command::new(BIN);
            c.args(["--quiet", "bank", "export"]).arg(&native).arg("--out").arg(&h5);
            c
        });
        let back = dir.join("back.bank");
        run_ok({
            let mut c = Command::new(BIN);
            c.args(["--quiet", "bank", "import"]).arg(&h5).arg("--out").arg(&back);
            c
        });
        assert!(std::fs::read(&back).unwrap() == std::fs::read(&native).unwrap(), "bank → HDF5 → bank");
        let table = fitfactor::bank::hdf5::read(&h5).unwrap();
        assert_eq!(table.source_format, "PyCBC HDF5");
        assert_eq!(table.template_hash.unwrap(), bank.templates.iter().map(template_hash).collect::<Vec<_>>());
    }

    /// tests/fixtures/make_bank_fixtures.py (h5py) writes these files; the expected values are in
    /// its JSON manifest.
    #[test]
    fn h5py_written_pycbc_and_sbank_files_are_read_correctly() {
        let manifest: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(fixtures().join("manifest.json")).unwrap()).unwrap();
        for case in manifest["files"].as_array().unwrap() {
            let file = fixtures().join(case["file"].as_str().unwrap());
            let t = fitfactor::bank::hdf5::read(&file).unwrap();
            let rows = case["templates"].as_array().unwrap();
            assert_eq!(t.templates.len(), rows.len(), "{file:?}");
            for (got, want) in t.templates.iter().zip(rows) {
                let w: Vec<f64> = want.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
                assert_eq!([got.mass1, got.mass2, got.spin1z, got.spin2z], [w[0], w[1], w[2], w[3]], "{file:?}");
            }
            assert_eq!(t.common_f_lower_hz("f").unwrap(), case["f_lower"].as_f64(), "{file:?}");
            assert_eq!(
                t.common_approximant("f").unwrap().map(|a| a.name().to_string()),
                case["approximant"].as_str().map(String::from)
            );
            assert_eq!(t.source_format, case["layout"].as_str().unwrap());
            if let Some(h) = case["template_hash"].as_array() {
                let want: Vec<i64> = h.iter().map(|x| x.as_i64().unwrap()).collect();
                assert_eq!(t.template_hash.as_ref().unwrap(), &want, "the file's hashes");
                let ours: Vec<i64> = t.templates.iter().map(template_hash).collect();
                assert_eq!(ours, want, "PyCBC's template_hash, recomputed");
            }
            let b = bank_from_table(t, &ImportOptions { settings: ci_settings(), force: false }, "fixture").unwrap();
            assert_eq!(b.len(), rows.len());
        }
        for bad in ["truncated.hdf", "empty_sbank.hdf"] {
            let e = fitfactor::bank::hdf5::read(&fixtures().join(bad)).unwrap_err().to_string();
            assert!(e.contains(bad), "{e}");
        }
    }
}
