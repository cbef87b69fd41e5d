//! The scan engine: fitting factors, pre-filter vs exhaustive, resume after an
//! interruption bit for bit, damaged checkpoints, shards and merges. Quasi-circular injections keep
//! these tests fast; the eccentric ones run through the same code.

use std::path::PathBuf;

use fitfactor::campaign::results::{Outcome, ScanResults, SkipReason};
use fitfactor::campaign::scan::{
    merge_runs, run_scan, ScanControl, ScanEnd, CHECKPOINT_FILE, RESULTS_CSV, RESULTS_FILE,
};
use fitfactor::campaign::{ScanSettings, Shard, Template};
use fitfactor::injection::InjectionSet;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ff-campaign-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn bank() -> Vec<Template> {
    let mut t = Vec::new();
    for &m1 in &[14.0, 16.0, 18.0, 20.0, 24.0] {
        for &m2 in &[12.0, 14.0, 16.0] {
            for &s in &[-0.2, 0.0, 0.2] {
                if m1 >= m2 {
                    t.push(Template { mass1: m1, mass2: m2, spin1z: s, spin2z: s });
                }
            }
        }
    }
    t
}

fn injections() -> InjectionSet {
    let mut s = InjectionSet::grid(&[16.0, 19.0, 23.0], &[14.0, 15.0], &[0.0], 20.0, 14.0);
    s.meta.approximant = "IMRPhenomD".into();
    s
}

fn settings() -> ScanSettings {
    ScanSettings { f_lower_hz: 20.0, sample_rate_hz: 2048.0, mchirp_window: 0.15, ..ScanSettings::default() }
}

fn finished(end: ScanEnd) -> ScanResults {
    match end {
        ScanEnd::Finished { results, .. } => results,
        other => panic!("expected a finished scan, got {other:?}"),
    }
}

#[test]
fn injection_on_a_template_has_ff_one_and_prefilter_loses_nothing() {
    let (bank, inj, set) = (bank(), injections(), settings());
    let a = finished(run_scan(&bank, &inj, &set, Shard::WHOLE, &tmp("a"), &ScanControl::default()).unwrap());
    let ex = ScanSettings { exhaustive: true, ..set.clone() };
    let b = finished(run_scan(&bank, &inj, &ex, Shard::WHOLE, &tmp("b"), &ScanControl::default()).unwrap());
    assert_eq!(a.results.len(), inj.len());
    for (ra, rb) in a.results.iter().zip(&b.results) {
        let (xa, xb) = (ra.recovery().unwrap(), rb.recovery().unwrap());
        assert_eq!(xa.fitting_factor, xb.fitting_factor, "pre-filter vs exhaustive, injection {}", ra.injection_index);
        assert_eq!(xa.template_index, xb.template_index);
        assert!(xb.n_candidates == bank.len() && xa.n_candidates < bank.len());
        // (16, 14, 0) is a bank template: FF = 1 and that template wins
        if ra.mass1 == 16.0 && ra.mass2 == 14.0 {
            assert!((xa.fitting_factor - 1.0).abs() < 1e-9, "FF {}", xa.fitting_factor);
            assert_eq!((xa.template.mass1, xa.template.mass2, xa.template.spin1z), (16.0, 14.0, 0.0));
            assert!(xa.t_c_s.abs() < 1e-6 && xa.phi_c_rad.abs() < 1e-6);
        }
        assert!(xa.fitting_factor > 0.9 && xa.fitting_factor <= 1.0 + 1e-12);
        assert!(xa.runner_up_overlap <= xa.fitting_factor);
    }
}

/// The runner-up overlap is exact, also with one exact re-evaluation: the second screened
/// template is then evaluated exactly (the screen's value is single precision and its peak
/// parabolic), so it equals the runner-up of a scan that evaluates every template exactly.
#[test]
fn runner_up_overlap_is_exact_with_one_exact_re_evaluation() {
    let (bank, inj) = (bank(), injections());
    let one = ScanSettings { exact_top: 1, ..settings() };
    let all = ScanSettings { exact_top: bank.len(), ..settings() };
    let a = finished(run_scan(&bank, &inj, &one, Shard::WHOLE, &tmp("ru1"), &ScanControl::default()).unwrap());
    let b = finished(run_scan(&bank, &inj, &all, Shard::WHOLE, &tmp("ruall"), &ScanControl::default()).unwrap());
    for (ra, rb) in a.results.iter().zip(&b.results) {
        let (xa, xb) = (ra.recovery().unwrap(), rb.recovery().unwrap());
        assert_eq!(xa.template_index, xb.template_index, "injection {}", ra.injection_index);
        assert!(xa.runner_up_overlap > 0.5);
        assert!(
            (xa.runner_up_overlap - xb.runner_up_overlap).abs() <= 1e-12,
            "injection {}: runner-up {} with one exact re-evaluation, {} with all",
            ra.injection_index,
            xa.runner_up_overlap,
            xb.runner_up_overlap
        );
    }
}

#[test]
fn resumed_run_is_bit_identical_and_damaged_tail_is_redone() {
    let (bank, inj, set) = (bank(), injections(), settings());
    let whole = tmp("whole");
    finished(run_scan(&bank, &inj, &set, Shard::WHOLE, &whole, &ScanControl::default()).unwrap());
    let want = std::fs::read(whole.join(RESULTS_CSV)).unwrap();

    let part = tmp("part");
    for stop_after in [2, 1] {
        let c = ScanControl { resume: true, max_injections: Some(stop_after), ..ScanControl::default() };
        match run_scan(&bank, &inj, &set, Shard::WHOLE, &part, &c).unwrap() {
            ScanEnd::Interrupted { .. } => {}
            other => panic!("expected an interruption, got {other:?}"),
        }
    }
    // damage the last record (a torn write)
    let ck = part.join(CHECKPOINT_FILE);
    let mut bytes = std::fs::read(&ck).unwrap();
    let n = bytes.len();
    bytes.truncate(n - 5);
    std::fs::write(&ck, &bytes).unwrap();
    // without --resume an existing checkpoint is never overwritten
    assert!(run_scan(&bank, &inj, &set, Shard::WHOLE, &part, &ScanControl::default()).is_err());
    let c = ScanControl { resume: true, ..ScanControl::default() };
    finished(run_scan(&bank, &inj, &set, Shard::WHOLE, &part, &c).unwrap());
    assert_eq!(std::fs::read(part.join(RESULTS_CSV)).unwrap(), want, "resumed results differ");

    // a checkpoint from another run (different bank) is refused
    let mut other_bank = bank.clone();
    other_bank.pop();
    assert!(run_scan(&other_bank, &inj, &set, Shard::WHOLE, &part, &c).is_err());
}

#[test]
fn shards_merge_to_the_single_process_result() {
    let (bank, inj, set) = (bank(), injections(), settings());
    let whole = tmp("single");
    finished(run_scan(&bank, &inj, &set, Shard::WHOLE, &whole, &ScanControl::default()).unwrap());
    let mut parts = Vec::new();
    for k in 0..3 {
        let d = tmp(&format!("shard{k}"));
        finished(run_scan(&bank, &inj, &set, Shard { index: k, count: 3 }, &d, &ScanControl::default()).unwrap());
        parts.push(d.join(RESULTS_FILE));
    }
    let merged_dir = tmp("merged");
    assert!(merge_runs(&parts[..2], &merged_dir, false).is_err(), "an incomplete set of shards is refused");
    merge_runs(&parts, &merged_dir, false).unwrap();
    assert_eq!(std::fs::read(merged_dir.join(RESULTS_CSV)).unwrap(), std::fs::read(whole.join(RESULTS_CSV)).unwrap());
    // the merged summary keeps what every shard's records: the injection and template families
    let summary = |d: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap()
    };
    let (single, merged) = (summary(&whole), summary(&merged_dir));
    for key in ["injection_approximant", "template_families"] {
        assert!(!single[key].is_null(), "{key} recorded by the scan");
        assert_eq!(merged[key], single[key], "{key} kept by the merge");
    }
}

#[test]
fn an_ungeneratable_signal_is_skipped_with_its_reason() {
    let (bank, set) = (bank(), settings());
    let mut inj = injections();
    inj.injections[0].mass1 = 400.0; // q = 28.6: beyond IMRPhenomD's q ≤ 18
    let r = finished(run_scan(&bank, &inj, &set, Shard::WHOLE, &tmp("skip"), &ScanControl::default()).unwrap());
    match &r.results[0].outcome {
        Outcome::Skipped { reason } => {
            assert!(matches!(reason, SkipReason::OutOfRange { .. }), "the model's typed refusal: {reason:?}");
            assert!(reason.to_string().contains("mass_ratio"), "{reason}");
            assert!(reason.cause().is_some_and(|c| !c.contains("400")), "the cause leaves out the injection's numbers");
        }
        other => panic!("expected a skip, got {other:?}"),
    }
}

#[test]
fn refine_never_loses_and_reaches_one_off_grid() {
    let (set, mut inj) = (ScanSettings { refine: true, ..settings() }, injections());
    // off-grid quasi-circular signals between the templates
    for (i, x) in inj.injections.iter_mut().enumerate() {
        x.mass1 += 0.37 + 0.1 * i as f64;
        x.mass2 -= 0.21;
    }
    let r = finished(run_scan(&bank(), &inj, &set, Shard::WHOLE, &tmp("refine"), &ScanControl::default()).unwrap());
    for res in &r.results {
        let x = res.recovery().unwrap();
        let refined = x.fitting_factor_refined.unwrap();
        assert!(refined >= x.fitting_factor, "refined {refined} < bank {}", x.fitting_factor);
        assert!(
            refined >= 0.999,
            "injection {}: refined FF {refined} (bank {})",
            res.injection_index,
            x.fitting_factor
        );
    }
}

/// The example bank (138 non-spinning IMRPhenomD templates, m₁, m₂ ∈ [8, 12] M☉).
fn example_bank() -> Vec<Template> {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("banks/examples/bbh-8-12-nonspinning.bank");
    fitfactor::bank::Bank::read(&p).unwrap().templates
}

/// 200 seeded random injections over the example bank's range (and a little beyond it).
fn two_hundred(approximant: &str, eccentricity_max: f64) -> InjectionSet {
    let spec = fitfactor::injection::RandomSpec {
        n: 200,
        mass1_min: 7.5,
        mass1_max: 12.5,
        mass2_min: 7.5,
        mass2_max: 12.5,
        uniform_in_mtotal_q: false,
        mtotal_min: 0.0,
        mtotal_max: 1e9,
        q_max: 1e9,
        eccentricity_min: 0.0,
        eccentricity_max,
        random_mean_anomaly: eccentricity_max > 0.0,
        random_orientation: false,
    };
    let mut s = InjectionSet::random(&spec, 11, 20.0, 14.0).unwrap();
    s.meta.approximant = approximant.into();
    s
}

/// On a 200-injection sample, `--exhaustive` and the pre-filtered scan
/// give identical fitting factors (and best templates), with a window that does exclude templates.
fn exhaustive_equals_prefiltered(bank: &[Template], inj: &InjectionSet, window: f64, name: &str) {
    let set =
        ScanSettings { f_lower_hz: 20.0, sample_rate_hz: 1024.0, mchirp_window: window, ..ScanSettings::default() };
    let a = finished(
        run_scan(bank, inj, &set, Shard::WHOLE, &tmp(&format!("{name}-pre")), &ScanControl::default()).unwrap(),
    );
    let ex = ScanSettings { exhaustive: true, ..set.clone() };
    let b =
        finished(run_scan(bank, inj, &ex, Shard::WHOLE, &tmp(&format!("{name}-ex")), &ScanControl::default()).unwrap());
    let (mut differ, mut excluded, mut recovered) = (Vec::new(), 0usize, 0usize);
    for (ra, rb) in a.results.iter().zip(&b.results) {
        let (Some(xa), Some(xb)) = (ra.recovery(), rb.recovery()) else {
            assert_eq!(ra.recovery().is_none(), rb.recovery().is_none(), "injection {}", ra.injection_index);
            continue;
        };
        recovered += 1;
        assert_eq!(xb.n_candidates, bank.len());
        excluded += bank.len() - xa.n_candidates;
        if xa.fitting_factor != xb.fitting_factor || xa.template_index != xb.template_index {
            differ.push((
                ra.injection_index,
                xa.fitting_factor,
                xb.fitting_factor,
                xa.template_index,
                xb.template_index,
            ));
        }
    }
    eprintln!(
        "{name}: {recovered} recovered of {}; the window excluded {:.1} templates per injection on average; {} differ",
        inj.len(),
        excluded as f64 / recovered.max(1) as f64,
        differ.len()
    );
    assert!(recovered >= 190, "{name}: only {recovered} injections recovered");
    assert!(excluded > 0, "{name}: the window excluded nothing, the comparison would be empty");
    assert!(
        differ.is_empty(),
        "{name}: (index, FF pre-filtered, FF exhaustive, template pre, template ex): {differ:?}"
    );
}

#[test]
fn exhaustive_equals_prefiltered_on_200_quasicircular_injections() {
    // TaylorF2 signals against IMRPhenomD templates: the best template is never the signal itself
    exhaustive_equals_prefiltered(&example_bank(), &two_hundred("TaylorF2", 0.0), 0.1, "taylorf2");
}

/// A wide non-spinning grid bank, m₂ ≤ m₁ ∈ [5, 40] M☉: its longest template lasts far longer than
/// any candidate of a heavy injection.
fn wide_bank() -> Vec<Template> {
    let masses: Vec<f64> = (0..15).map(|i| 5.0 * 1.16f64.powi(i)).collect();
    let mut t = Vec::new();
    for &m1 in &masses {
        for &m2 in &masses {
            if m2 <= m1 {
                t.push(Template { mass1: m1, mass2: m2, spin1z: 0.0, spin2z: 0.0 });
            }
        }
    }
    t
}

#[test]
fn exhaustive_equals_prefiltered_on_200_injections_with_a_wide_bank() {
    let spec = fitfactor::injection::RandomSpec {
        n: 200,
        mass1_min: 6.0,
        mass1_max: 38.0,
        mass2_min: 6.0,
        mass2_max: 38.0,
        uniform_in_mtotal_q: false,
        mtotal_min: 0.0,
        mtotal_max: 1e9,
        q_max: 1e9,
        eccentricity_min: 0.0,
        eccentricity_max: 0.0,
        random_mean_anomaly: false,
        random_orientation: false,
    };
    let mut inj = InjectionSet::random(&spec, 5, 20.0, 14.0).unwrap();
    inj.meta.approximant = "IMRPhenomXAS".into();
    exhaustive_equals_prefiltered(&wide_bank(), &inj, 0.3, "wide");
}

/// On 50 injections: `--refine` never ends below the bank's FF, and on a quasi-circular
/// set (IMRPhenomD signals, the templates' own model, between the example bank's templates) it
/// reaches FF ≥ 0.999 on every injection.
#[test]
fn refine_on_50_quasicircular_injections_reaches_0999() {
    let mut inj = two_hundred("IMRPhenomD", 0.0);
    inj.injections.truncate(50);
    // inside the bank's range, so the continuous maximum is 1
    inj.injections.iter_mut().for_each(|x| {
        x.mass1 = 8.0 + (x.mass1 - 7.5) * 0.8;
        x.mass2 = 8.0 + (x.mass2 - 7.5) * 0.8;
    });
    let set = ScanSettings { f_lower_hz: 20.0, sample_rate_hz: 1024.0, refine: true, ..ScanSettings::default() };
    let r = finished(
        run_scan(&example_bank(), &inj, &set, Shard::WHOLE, &tmp("refine50"), &ScanControl::default()).unwrap(),
    );
    let (mut worst_bank, mut worst_refined) = (1.0f64, 1.0f64);
    for res in &r.results {
        let x = res.recovery().unwrap_or_else(|| panic!("injection {} skipped", res.injection_index));
        let refined = x.fitting_factor_refined.unwrap();
        assert!(
            refined >= x.fitting_factor,
            "injection {}: refined {refined} < bank {}",
            res.injection_index,
            x.fitting_factor
        );
        assert!(
            refined >= 0.999,
            "injection {}: refined FF {refined} (bank {})",
            res.injection_index,
            x.fitting_factor
        );
        worst_bank = worst_bank.min(x.fitting_factor);
        worst_refined = worst_refined.min(refined);
    }
    eprintln!("50 quasi-circular injections: min FF_bank {worst_bank:.6}, min FF_refined {worst_refined:.6}");
}

/// On 50 eccentric ax injections (e₀ ≤ 0.1 at 14 Hz): FF_refined ≥
/// FF_bank on every recovered injection.
#[test]
fn refine_on_50_eccentric_injections_never_loses() {
    let mut inj = two_hundred("ax", 0.1);
    inj.injections.truncate(50);
    let set = ScanSettings { f_lower_hz: 20.0, sample_rate_hz: 1024.0, refine: true, ..ScanSettings::default() };
    let r = finished(
        run_scan(&example_bank(), &inj, &set, Shard::WHOLE, &tmp("refine50ax"), &ScanControl::default()).unwrap(),
    );
    let mut gains = Vec::new();
    for res in &r.results {
        let Some(x) = res.recovery() else { continue };
        let refined = x.fitting_factor_refined.unwrap();
        assert!(
            refined >= x.fitting_factor,
            "injection {}: refined {refined} < bank {}",
            res.injection_index,
            x.fitting_factor
        );
        gains.push(refined - x.fitting_factor);
    }
    assert!(gains.len() >= 40, "only {} of 50 eccentric injections recovered", gains.len());
    gains.sort_by(f64::total_cmp);
    eprintln!(
        "{} of 50 eccentric injections recovered; FF_refined − FF_bank: min {:.2e}, median {:.2e}, max {:.2e}",
        gains.len(),
        gains[0],
        gains[gains.len() / 2],
        gains[gains.len() - 1]
    );
}
