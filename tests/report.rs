//! The report: generation on the committed example run `results/examples/`
//! (hand-made, plausible values over an (m1, m2) grid at e0 = 0, 0.1, 0.2 — see its README), with
//! every checked number recomputed here from the result records; scattered injections; the CLI.
//!
//! The example set is written by `example_results()` below:
//! `cargo test --test report -- --ignored regenerate_example_results` rewrites it.

use std::path::{Path, PathBuf};
use std::process::Command;

use fitfactor::campaign::results::{InjectionResult, Outcome, Recovery, ScanResults, SkipReason, Summary};
use fitfactor::campaign::scan::{RESULTS_CSV, RESULTS_FILE, SUMMARY_JSON};
use fitfactor::campaign::{content_hash, RunIdentity, ScanSettings, Shard, Template};
use fitfactor::error::{Bound, WaveformError};
use fitfactor::report::tables::Tables;
use fitfactor::report::{generate, generate_from_run, ChiEffKind, Colormap, ReportOptions, RunData};

const BIN: &str = env!("CARGO_BIN_EXE_fitfactor");

fn examples_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("results/examples")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ff-report-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn round(x: f64, decimals: i32) -> f64 {
    let s = 10f64.powi(decimals);
    (x * s).round() / s
}

/// A deterministic value in [−0.5, 0.5) (no libm, so the example is the same on every platform).
fn jitter(i: usize, salt: usize) -> f64 {
    ((i.wrapping_mul(2_654_435_761).wrapping_add(salt.wrapping_mul(40_503))) % 1000) as f64 / 1000.0 - 0.5
}

/// Hand-made, plausible FF: ≈ 0.99 at e0 = 0, falling with e0, faster for light and asymmetric
/// systems; tuned so the 10+10 BBH and the 10 M☉ q = 8 NSBH land near the paper's 0.90/0.81 and
/// 0.86/0.73. NOT a physics result.
fn model_ff(m1: f64, m2: f64, e0: f64, i: usize) -> f64 {
    let (q, m) = (m1 / m2, m1 + m2);
    let ff0 = (0.993 - 0.0015 * (q - 1.0).min(8.0) + 0.004 * jitter(i, 1)).min(0.999);
    let loss = 0.909 * e0 * (20.0 / m).powf(0.8) / (1.0 + 0.035 * (q - 1.0));
    round(ff0 * (1.0 - loss), 4)
}

/// The committed example run.
pub fn example_results() -> ScanResults {
    let grid = [5.0, 10.0, 15.0, 20.0, 30.0, 40.0, 50.0];
    let mut masses: Vec<(f64, f64)> = Vec::new();
    for &a in &grid {
        for &b in &grid {
            if a >= b {
                masses.push((a, b));
            }
        }
    }
    // GW150914-like, GW151226-like and the paper's 10 M☉, q = 8 NSBH ((10, 10) is on the grid).
    masses.extend([(36.0, 29.0), (14.2, 7.5), (round(80.0 / 9.0, 4), round(10.0 / 9.0, 4))]);
    let mut results = Vec::new();
    for &e0 in &[0.0, 0.1, 0.2] {
        for &(m1, m2) in &masses {
            let i = results.len();
            let skipped = e0 == 0.2 && m1 + m2 >= 90.0;
            let outcome = if skipped {
                let value = round(0.042 + 0.0008 * (m1 + m2 - 70.0), 4);
                Outcome::Skipped {
                    reason: SkipReason::from_signal(&WaveformError::OutOfRange {
                        model: "ax",
                        parameter: "eccentricity at attachment",
                        value,
                        limit: 0.05,
                        bound: Bound::Above,
                    }),
                }
            } else {
                let ff = model_ff(m1, m2, e0, i);
                let m = m1 + m2;
                let chi = round((-1.2 * e0 * 20.0 / m + 0.02 * jitter(i, 2)).clamp(-0.9, 0.9), 3);
                let template = Template {
                    mass1: round(m1 * (1.0 + 0.03 * e0), 3),
                    mass2: round(m2 * (1.0 - 0.02 * e0), 3),
                    spin1z: chi,
                    spin2z: chi,
                };
                let mchirp = (m1 * m2).powf(0.6) / m.powf(0.2);
                let widened = i == 5;
                Outcome::Recovered(Recovery {
                    fitting_factor: ff,
                    template_index: (i * 37) % 4800,
                    template,
                    chi_eff: fitfactor::waveform::chi_eff_mass_weighted(template.mass1, template.mass2, chi, chi),
                    chi_pn: fitfactor::waveform::chi_pn(template.mass1, template.mass2, chi, chi),
                    t_c_s: round(0.002 * jitter(i, 3), 6),
                    phi_c_rad: round(3.0 * jitter(i, 4), 4),
                    sigma_signal: round(8.0 * (mchirp / 8.7).powf(5.0 / 6.0), 4),
                    runner_up_overlap: round(ff - 0.001 - 0.004 * (jitter(i, 5) + 0.5), 4),
                    n_candidates: 40 + i % 17,
                    delta_f_hz: Some(0.0625),
                    mchirp_window_used: Some(if widened { 0.6 } else { 0.3 }),
                    widened,
                    fitting_factor_refined: None,
                    template_refined: None,
                })
            };
            results.push(InjectionResult {
                injection_index: i,
                mass1: m1,
                mass2: m2,
                eccentricity: e0,
                mean_per_ano: 0.0,
                n_overlaps: if skipped { 0 } else { 44 + i % 17 },
                outcome,
            });
        }
    }
    let identity = RunIdentity {
        settings: ScanSettings::default(),
        bank_hash: content_hash(&"hand-made example bank"),
        injections_hash: content_hash(&"hand-made example injections"),
        n_templates: 4800,
        n_injections: results.len(),
        shard: Shard::WHOLE,
        code_version: "hand-made example (tests/report.rs)".into(),
    };
    ScanResults { identity, results }
}

/// As scan.rs's `write_outputs`: results.ffr, results.csv and summary.json.
fn write_run(dir: &Path, results: &ScanResults, wall_time_s: f64, pairs_per_s: f64) {
    std::fs::create_dir_all(dir).unwrap();
    results.write(&dir.join(RESULTS_FILE)).unwrap();
    fitfactor::io::native::write_atomic(&dir.join(RESULTS_CSV), results.to_csv().as_bytes()).unwrap();
    let json = serde_json::json!({
        "identity": results.identity,
        "summary": Summary::of(&results.results),
        "wall_time_s": wall_time_s,
        "pairs_per_s": pairs_per_s,
    });
    fitfactor::io::native::write_atomic(
        &dir.join(SUMMARY_JSON),
        serde_json::to_string_pretty(&json).unwrap().as_bytes(),
    )
    .unwrap();
}

#[test]
#[ignore = "rewrites results/examples/"]
fn regenerate_example_results() {
    write_run(&examples_dir(), &example_results(), 1834.2, 1297.0);
}

#[test]
fn committed_example_is_the_generator_output_and_small() {
    let dir = examples_dir();
    let read = ScanResults::read(&dir.join(RESULTS_FILE)).expect("results/examples/results.ffr");
    assert_eq!(read, example_results(), "rerun: cargo test --test report -- --ignored regenerate_example_results");
    let csv = std::fs::read_to_string(dir.join(RESULTS_CSV)).unwrap();
    assert_eq!(csv, read.to_csv());
    let total: u64 = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().metadata().unwrap().len()).sum();
    assert!(total < 100_000, "results/examples is {total} bytes");
}

// ---- independent expectations, straight from the records ----

fn records_at(res: &ScanResults, e0: f64) -> Vec<&InjectionResult> {
    res.results.iter().filter(|r| r.eccentricity == e0).collect()
}

fn effective_ff(recs: &[&InjectionResult]) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for r in recs {
        if let Outcome::Recovered(x) = &r.outcome {
            num += (x.fitting_factor * x.sigma_signal).powi(3);
            den += x.sigma_signal.powi(3);
        }
    }
    (num / den).cbrt()
}

fn record(res: &ScanResults, m1: f64, m2: f64, e0: f64) -> &InjectionResult {
    res.results
        .iter()
        .find(|r| (r.mass1 - m1).abs() < 1e-3 && (r.mass2 - m2).abs() < 1e-3 && r.eccentricity == e0)
        .unwrap()
}

/// Whether the total mass of `r` is in `[lo, hi)` (`hi` = `None`: no upper edge).
fn in_mass_bin(r: &InjectionResult, lo: f64, hi: Option<f64>) -> bool {
    let m = r.mass1 + r.mass2;
    m >= lo && hi.is_none_or(|h| m < h)
}

fn ff_of(r: &InjectionResult) -> f64 {
    r.recovery().unwrap().fitting_factor
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + a.abs())
}

fn is_png(path: &Path, min_bytes: u64) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{} is not a PNG", path.display());
    assert!(bytes.len() as u64 >= min_bytes, "{} has only {} bytes", path.display(), bytes.len());
    // IHDR: width and height, big-endian, at bytes 16..24.
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert!(w >= 600 && h >= 400, "{}: {w}×{h}", path.display());
}

#[test]
fn report_of_the_example_run_has_the_right_numbers_and_files() {
    let out = tmp("examples");
    let rep = generate_from_run(&examples_dir(), Some(&out), &ReportOptions::default()).unwrap();
    let res = example_results();
    let t = &rep.tables;

    // Files: HTML (self-contained), Markdown, tables.json, PNG + SVG per picture.
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.len() > 200_000, "index.html: {} bytes", html.len());
    assert_eq!(html.matches("src=\"data:image/png;base64,").count(), rep.pictures.len());
    assert!(!html.contains("src=\"http") && !html.contains("href=\"http") && !html.contains("<link"));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.len() > 3000);
    assert!(rep.pictures.len() >= 7);
    for p in &rep.pictures {
        is_png(&p.png, 15_000);
        assert!(md.contains(&format!("]({}.png)", p.name)), "report.md lacks {}", p.name);
        let svg = std::fs::read_to_string(&p.svg).unwrap();
        assert!(svg.contains("<svg") && svg.len() > 5_000 && svg.contains("</svg>"), "{}", p.svg.display());
    }
    for name in ["ff_map_m1m2", "ff_map_mq", "chi_eff_map_m1m2", "ff_vs_e0_systems", "ff_histogram", "ff_cumulative"] {
        assert!(rep.pictures.iter().any(|p| p.name == name), "missing picture {name}");
    }
    let back: Tables = serde_json::from_str(&std::fs::read_to_string(out.join("tables.json")).unwrap()).unwrap();
    assert_eq!(&back, t);

    // Per e0: counts, effective FF and signal recovery fraction.
    assert_eq!(t.per_e0.len(), 3);
    for e0 in [0.0, 0.1, 0.2] {
        let recs = records_at(&res, e0);
        let g = t.per_e0_at(e0).unwrap();
        let skipped = recs.iter().filter(|r| r.recovery().is_none()).count();
        assert_eq!((g.n_injections, g.n_skipped), (recs.len(), skipped));
        let eff = effective_ff(&recs);
        assert!((g.effective_ff.unwrap() - eff).abs() < 1e-12, "e0 {e0}: {:?} vs {eff}", g.effective_ff);
        assert!((g.signal_recovery_fraction.unwrap() - eff.powi(3)).abs() < 1e-12);
        let ff: Vec<f64> = recs.iter().filter_map(|r| r.recovery()).map(|x| x.fitting_factor).collect();
        let min = ff.iter().copied().fold(f64::INFINITY, f64::min);
        assert_eq!(g.ff_min, Some(min));
        let frac97 = ff.iter().filter(|&&f| f >= 0.97).count() as f64 / ff.len() as f64;
        assert!(close(g.fraction_ff_at_least[0].fraction.unwrap(), frac97));
    }
    assert_eq!(t.overall.n_skipped, res.results.iter().filter(|r| r.recovery().is_none()).count());

    // GW150914-like: the (36, 29) injection at each e0, at distance 0; largest e0 with FF ≥ 0.97/0.95.
    let gw = t.system("GW150914-like").unwrap();
    assert_eq!(gw.rows.len(), 3);
    let mut largest = [None, None];
    let mut alive = [true, true];
    for (row, e0) in gw.rows.iter().zip([0.0, 0.1, 0.2]) {
        let r = record(&res, 36.0, 29.0, e0);
        assert_eq!(row.e0, e0);
        assert_eq!(row.injection_index, r.injection_index);
        assert_eq!(row.distance_msun, 0.0);
        assert!(row.near);
        assert_eq!(row.fitting_factor, Some(ff_of(r)));
        for (k, thr) in [0.97, 0.95].into_iter().enumerate() {
            alive[k] &= ff_of(r) >= thr;
            if alive[k] {
                largest[k] = Some(e0);
            }
        }
    }
    assert_eq!(gw.largest_e0_with_ff_at_least[0].threshold, 0.97);
    assert_eq!(gw.largest_e0_with_ff_at_least[0].e0, largest[0]);
    assert_eq!(gw.largest_e0_with_ff_at_least[1].e0, largest[1]);
    // With these hand-made values: FF ≥ 0.97 only at e0 = 0, FF ≥ 0.95 up to e0 = 0.1.
    assert_eq!(largest, [Some(0.0), Some(0.1)]);

    // GW151226-like: nearest to (14.2, 7.5) is the injection placed there.
    let gw2 = t.system("GW151226-like").unwrap();
    let r = record(&res, 14.2, 7.5, 0.1);
    assert_eq!(gw2.rows[1].injection_index, r.injection_index);
    assert_eq!(gw2.rows[1].fitting_factor, Some(ff_of(r)));

    // The paper's quoted FFs next to this run's.
    // the seed's equal-mass quotes against both readings of "10 M☉ BBH" (5+5 and 10+10), and the NSBH's
    assert_eq!(t.paper_comparison.len(), 6);
    for (system, m1, m2, e0, seed) in [
        ("BBH 10+10", 10.0, 10.0, 0.1, 0.90),
        ("BBH 10+10", 10.0, 10.0, 0.2, 0.81),
        ("NSBH M=10 q=8", 80.0 / 9.0, 10.0 / 9.0, 0.1, 0.86),
        ("NSBH M=10 q=8", 80.0 / 9.0, 10.0 / 9.0, 0.2, 0.73),
    ] {
        let c = t.paper_comparison.iter().find(|c| c.system == system && c.e0 == e0).unwrap();
        let r = record(&res, m1, m2, e0);
        assert_eq!(c.paper_ff, seed);
        let row = c.row.as_ref().unwrap();
        assert_eq!(row.injection_index, r.injection_index);
        assert!(row.distance_msun < 1e-3);
        assert!(close(c.difference.unwrap(), ff_of(r) - seed));
    }

    // Per mass bin: e0 = 0.1, 15 ≤ M < 30.
    let cell = t.per_mass_bin.iter().find(|m| m.e0 == 0.1 && m.mtotal_min == 15.0).unwrap();
    let recs: Vec<&InjectionResult> =
        records_at(&res, 0.1).into_iter().filter(|r| (15.0..30.0).contains(&(r.mass1 + r.mass2))).collect();
    assert_eq!(cell.n_injections, recs.len());
    assert!((cell.effective_ff.unwrap() - effective_ff(&recs)).abs() < 1e-12);

    // Distributions: every recovered injection once; cumulative fractions end at 1.
    for d in &t.ff_distribution {
        assert_eq!(d.counts.iter().sum::<usize>(), d.n_recovered);
        assert!((d.cumulative_fraction.last().unwrap() - 1.0).abs() < 1e-12);
    }

    // Skipped injections: listed with their reasons, in the page and the Markdown.
    let skipped: Vec<&InjectionResult> = res.results.iter().filter(|r| r.recovery().is_none()).collect();
    assert!(!skipped.is_empty());
    assert_eq!(t.skipped.len(), skipped.len());
    for (row, r) in t.skipped.iter().zip(&skipped) {
        let Outcome::Skipped { reason } = &r.outcome else { unreachable!() };
        let reason = reason.to_string();
        assert_eq!((row.injection_index, &row.reason), (r.injection_index, &reason));
        assert!(html.contains(&fitfactor::report::html::escape(&reason)) && md.contains(reason.as_str()));
    }

    // Metadata from the identity and summary.json.
    let m = &t.metadata;
    assert_eq!(m.bank_hash, res.identity.bank_hash);
    assert_eq!(m.injections_hash, res.identity.injections_hash);
    assert_eq!(m.psd, "aLIGOZeroDetHighPower");
    assert_eq!(m.f_lower_hz, 15.0);
    assert_eq!(m.code_version, res.identity.code_version);
    assert_eq!((m.wall_time_s, m.pairs_per_s), (Some(1834.2), Some(1297.0)));
    for text in [&html, &md] {
        assert!(text.contains(&res.identity.bank_hash) && text.contains("1834.2 s") && text.contains("GW150914-like"));
    }
}

#[test]
fn scattered_injections_with_continuous_e0_render_as_points_in_e0_bins() {
    let mut res = example_results();
    let mut rng = 12345u64;
    let mut next = || {
        rng = rng.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (rng >> 11) as f64 / (1u64 << 53) as f64
    };
    let template = res.results.iter().find_map(|r| r.recovery().cloned()).unwrap();
    res.results = (0..240)
        .map(|i| {
            let (a, b) = (5.0 + 45.0 * next(), 5.0 + 45.0 * next());
            let e0 = 0.3 * next();
            let outcome = if i == 7 {
                Outcome::Skipped { reason: SkipReason::Signal { message: "ax: something went wrong".into() } }
            } else {
                Outcome::Recovered(Recovery { fitting_factor: model_ff(a.max(b), a.min(b), e0, i), ..template.clone() })
            };
            InjectionResult {
                injection_index: i,
                mass1: a,
                mass2: b,
                eccentricity: e0,
                mean_per_ano: 0.0,
                outcome,
                n_overlaps: 10,
            }
        })
        .collect();
    res.identity.n_injections = res.results.len();
    let dir = tmp("scattered-run");
    write_run(&dir, &res, f64::NAN, f64::NAN); // as after a merge: no timing
    let out = dir.join("report");
    let opts = ReportOptions {
        colormap: "magma".parse::<Colormap>().unwrap(),
        ff_min: Some(0.6),
        chi_eff: ChiEffKind::MassWeighted,
        mass_bins: vec![0.0, 30.0, 60.0],
        ..ReportOptions::default()
    };
    let rep = generate(&RunData::load(&dir).unwrap(), &out, &opts).unwrap();
    let t = &rep.tables;
    assert!(t.per_e0.len() > 5 && t.per_e0.iter().all(|g| g.e0_min < g.e0_max));
    assert_eq!(t.per_e0[3].e0_label, "e0 ≈ 0.15 ± 0.025");
    assert_eq!(t.per_e0.iter().map(|g| g.n_injections).sum::<usize>(), 240);
    assert_eq!(t.skipped.len(), 1);
    assert_eq!(t.metadata.wall_time_s, None);
    // Nearest injections in bins centred on 0, 0.05, ..., 0.3.
    let gw = t.system("GW150914-like").unwrap();
    assert!(!gw.rows.is_empty());
    for row in &gw.rows {
        assert!((row.injection_e0 - row.e0).abs() <= 0.025 + 1e-12);
    }
    for p in &rep.pictures {
        is_png(&p.png, 10_000);
    }
}

#[test]
fn bad_options_and_missing_runs_are_errors() {
    let run = RunData::load(&examples_dir()).unwrap();
    let out = tmp("bad");
    for opts in [
        ReportOptions { ff_min: Some(1.2), ..ReportOptions::default() },
        ReportOptions { mass_bins: vec![10.0, 5.0], ..ReportOptions::default() },
        ReportOptions { mass_bins: vec![], ..ReportOptions::default() },
    ] {
        assert!(generate(&run, &out, &opts).is_err());
    }
    let e = RunData::load(&tmp("nothing-here")).unwrap_err().to_string();
    assert!(e.contains("results.ffr"), "{e}");
}

#[test]
fn cli_writes_the_report_and_prints_json() {
    let out = tmp("cli");
    let o = Command::new(BIN)
        .args(["--json", "report"])
        .arg(examples_dir())
        .arg("--out")
        .arg(&out)
        .args(["--colormap", "inferno", "--ff-min", "0.7"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(Path::new(v["index_html"].as_str().unwrap()).exists());
    assert!(Path::new(v["tables_json"].as_str().unwrap()).exists());
    assert_eq!(v["png"].as_array().unwrap().len(), v["svg"].as_array().unwrap().len());
    let res = example_results();
    let eff = effective_ff(&records_at(&res, 0.1));
    let g = v["per_e0"].as_array().unwrap().iter().find(|g| g["e0"] == 0.1).unwrap();
    assert!((g["effective_ff"].as_f64().unwrap() - eff).abs() < 1e-12);
    assert_eq!(v["systems"][0]["name"], "GW150914-like");
    let bad = Command::new(BIN).args(["--quiet", "report"]).arg(examples_dir()).args(["--colormap", "jet"]).output();
    assert!(!bad.unwrap().status.success());
}

/// `--compare`: a second run of the same injections whose FFs are lower by a known amount (0.02 at
/// e0 = 0, 0.02 + 0.1·e0 elsewhere, one injection missing, one skipped there) gives back exactly
/// those gains, per e0, and the part beyond the e0 = 0 gain; the tables and both pages carry them.
#[test]
fn comparison_with_another_run_gives_the_known_gains() {
    let here = example_results();
    let mut there = here.clone();
    let drop = |e0: f64| 0.02 + 0.1 * e0;
    for r in &mut there.results {
        let e0 = r.eccentricity;
        if let Outcome::Recovered(x) = &mut r.outcome {
            x.fitting_factor -= drop(e0);
        }
    }
    // (40, 5) at e0 = 0.1 is absent there, (50, 50) at e0 = 0 skipped there.
    let absent = there.results.iter().position(|r| (r.mass1, r.mass2, r.eccentricity) == (40.0, 5.0, 0.1)).unwrap();
    there.results.remove(absent);
    let skipped = there.results.iter_mut().find(|r| (r.mass1, r.mass2, r.eccentricity) == (50.0, 50.0, 0.0)).unwrap();
    skipped.outcome = Outcome::Skipped { reason: SkipReason::Signal { message: "test".into() } };
    there.identity.n_injections = there.results.len();
    there.identity.n_templates = 300;
    let (dh, dt) = (tmp("compare-here"), tmp("compare-there"));
    write_run(&dh, &here, 10.0, 100.0);
    write_run(&dt, &there, 10.0, 100.0);
    let opts = ReportOptions { compare: Some(dt.clone()), ..ReportOptions::default() };
    let rep = generate(&RunData::load(&dh).unwrap(), &dh.join("report"), &opts).unwrap();
    let c = rep.tables.comparison.as_ref().expect("a comparison");
    assert!(c.same_injections, "a copy of the same run: the same injections hash");
    assert_eq!(c.other_n_templates, 300);
    assert_eq!(c.n_unmatched, 2, "one absent, one skipped there");
    assert_eq!(c.rows.len(), 3);
    for row in &c.rows {
        let recovered_here = records_at(&here, row.e0).iter().filter(|r| r.recovery().is_some()).count();
        let expected_pairs = recovered_here - usize::from(row.e0 == 0.0 || row.e0 == 0.1);
        assert_eq!(row.n_pairs, expected_pairs, "e0 = {}", row.e0);
        assert!(close(row.gain_mean.unwrap(), drop(row.e0)), "e0 = {}: {:?}", row.e0, row.gain_mean);
        assert!(close(row.gain_max.unwrap(), drop(row.e0)));
        assert_eq!(row.fraction_gained, Some(1.0));
        assert!(close(row.ff_mean.unwrap() - row.other_ff_mean.unwrap(), drop(row.e0)));
        // The share of the loss there that is recovered here: drop / (1 − FF there), of the means.
        let (f, o) = (row.ff_mean.unwrap(), row.other_ff_mean.unwrap());
        assert!(close(row.mismatch_recovered.unwrap(), drop(row.e0) / (1.0 - o)), "e0 = {}", row.e0);
        assert!(f > o);
        // Beyond e0 = 0: drop(e0) − drop(0) = 0.1·e0, over the systems recovered in both at e0 = 0.
        assert!(close(row.gain_beyond_e0_zero_mean.unwrap(), 0.1 * row.e0), "e0 = {}", row.e0);
        // (50, 50) has no e0 = 0 pair; at e0 = 0.2 it is skipped here anyway.
        assert_eq!(row.n_with_e0_zero, row.n_pairs - usize::from(row.e0 == 0.1), "e0 = {}", row.e0);
        // Per total-mass bin: every system lands in one bin, each bin's mean is 0.1·e0 too.
        let bins = &row.gain_beyond_e0_zero_by_mass;
        assert_eq!(bins.len(), rep.tables.mass_bin_edges.len());
        assert_eq!(bins.iter().map(|b| b.n_systems).sum::<usize>(), row.n_with_e0_zero, "e0 = {}", row.e0);
        for b in bins {
            let in_bin =
                records_at(&here, row.e0).iter().filter(|r| in_mass_bin(r, b.mtotal_min, b.mtotal_max)).count();
            assert!(b.n_systems <= in_bin, "e0 = {} from {} M☉", row.e0, b.mtotal_min);
            match b.mean {
                Some(g) => assert!(close(g, 0.1 * row.e0), "e0 = {} from {} M☉: {g}", row.e0, b.mtotal_min),
                None => assert_eq!(b.n_systems, 0),
            }
        }
    }
    let md = std::fs::read_to_string(&rep.report_md).unwrap();
    assert!(md.contains("Gain beyond e0 = 0 per total-mass bin"), "per-mass-bin table");
    for row in &c.rows {
        for b in row.gain_beyond_e0_zero_by_mass.iter().filter(|b| b.n_systems > 0) {
            let cell = format!("{:+.4} ({})", 0.1 * row.e0, b.n_systems);
            assert!(md.contains(&cell), "per-mass-bin cell {cell}");
        }
    }
    assert!(
        md.contains("Against another run of the same injections")
            && md.contains("| 0.0200 |")
            && md.contains("+0.0100"),
        "markdown"
    );
    assert!(md.contains("mean FF gain +0.0200 at e0 = 0.00, +0.0300 at e0 = 0.10"), "findings line");
    assert!(md.contains("share of the other run's mean FF loss recovered: "), "findings line");
    // The column and its cells, from the independently computed expectation drop/(1 − F̄ there).
    assert!(md.contains("| share of the loss there recovered |"), "column header");
    for row in &c.rows {
        let expected = drop(row.e0) / (1.0 - row.other_ff_mean.unwrap());
        let cell = format!("| {:.4} | {:.0} % |", row.other_ff_mean.unwrap(), 100.0 * expected);
        assert!(md.contains(&cell), "table cell {cell}");
        assert!(md.contains(&format!("{:.0} % at {}", 100.0 * expected, row.e0_label)), "findings line");
    }
    let html = std::fs::read_to_string(&rep.index_html).unwrap();
    assert!(html.contains("mean gain beyond e0 = 0"));
    for m in &rep.tables.per_mass_bin {
        let chi: Vec<f64> = records_at(&here, m.e0)
            .iter()
            .filter(|r| in_mass_bin(r, m.mtotal_min, m.mtotal_max))
            .filter_map(|r| r.recovery().map(|x| x.reported_chi_pn().abs()))
            .collect();
        let expected = (!chi.is_empty()).then(|| chi.iter().sum::<f64>() / chi.len() as f64);
        assert_eq!(m.chi_pn_abs_mean, expected, "mean |χ_eff| of e0 = {} from {} M☉", m.e0, m.mtotal_min);
    }
    // A different injection set: matched by parameters, the same numbers; a system that occurs
    // twice there is ambiguous and left out.
    there.identity.injections_hash = content_hash(&"another set");
    write_run(&dt, &there, 10.0, 100.0);
    let by_parameters = generate(&RunData::load(&dh).unwrap(), &dh.join("report4"), &opts).unwrap();
    let cp = by_parameters.tables.comparison.unwrap();
    assert!(!cp.same_injections);
    assert_eq!((cp.n_unmatched, &cp.rows), (c.n_unmatched, &c.rows));
    let twice = there.results.iter().find(|r| (r.mass1, r.mass2, r.eccentricity) == (20.0, 10.0, 0.2)).unwrap().clone();
    there.results.push(InjectionResult { injection_index: there.results.len() + 100, ..twice });
    write_run(&dt, &there, 10.0, 100.0);
    let ambiguous = generate(&RunData::load(&dh).unwrap(), &dh.join("report5"), &opts).unwrap();
    let ca = ambiguous.tables.comparison.unwrap();
    assert_eq!(ca.n_unmatched, c.n_unmatched + 1);
    assert_eq!(ca.rows[2].n_pairs, c.rows[2].n_pairs - 1);
    // Without --compare there is no comparison; a missing run to compare with is an error.
    let plain = generate(&RunData::load(&dh).unwrap(), &dh.join("report2"), &ReportOptions::default()).unwrap();
    assert!(plain.tables.comparison.is_none());
    let missing = ReportOptions { compare: Some(tmp("compare-nothing")), ..ReportOptions::default() };
    assert!(generate(&RunData::load(&dh).unwrap(), &dh.join("report3"), &missing).is_err());
}

/// `--compare` per total-mass bin, with a drop that differs between bins (0.02 + e0·g, g = 0.05
/// below 25 M☉, 0.15 in [25, 60) M☉, 0.30 above): each bin's mean gain beyond e0 = 0 is e0·g of
/// that bin and its count is the number of systems, enumerated here, recovered at e0 and at 0.
#[test]
fn gain_beyond_e0_zero_per_mass_bin_follows_a_mass_dependent_drop() {
    let here = example_results();
    let mut there = here.clone();
    let g = |m: f64| {
        if m < 25.0 {
            0.05
        } else if m < 60.0 {
            0.15
        } else {
            0.30
        }
    };
    for r in &mut there.results {
        let (e0, m) = (r.eccentricity, r.mass1 + r.mass2);
        if let Outcome::Recovered(x) = &mut r.outcome {
            x.fitting_factor -= 0.02 + e0 * g(m);
        }
    }
    let (dh, dt) = (tmp("bins-here"), tmp("bins-there"));
    write_run(&dh, &here, 10.0, 100.0);
    write_run(&dt, &there, 10.0, 100.0);
    let opts = ReportOptions { compare: Some(dt), mass_bins: vec![0.0, 25.0, 60.0], ..ReportOptions::default() };
    let rep = generate(&RunData::load(&dh).unwrap(), &dh.join("report"), &opts).unwrap();
    let c = rep.tables.comparison.as_ref().expect("a comparison");
    let md = std::fs::read_to_string(&rep.report_md).unwrap();
    let edges = [(0.0, Some(25.0), 0.05), (25.0, Some(60.0), 0.15), (60.0, None, 0.30)];
    let mut n_nonzero_bins = 0;
    for row in c.rows.iter().filter(|r| r.e0 != 0.0) {
        let bins = &row.gain_beyond_e0_zero_by_mass;
        assert_eq!(bins.len(), 3);
        for (b, &(lo, hi, gk)) in bins.iter().zip(&edges) {
            assert_eq!((b.mtotal_min, b.mtotal_max), (lo, hi));
            let expected_n = records_at(&here, row.e0)
                .iter()
                .filter(|r| in_mass_bin(r, lo, hi))
                .filter(|r| r.recovery().is_some() && record(&here, r.mass1, r.mass2, 0.0).recovery().is_some())
                .count();
            assert_eq!(b.n_systems, expected_n, "e0 = {} from {lo} M☉", row.e0);
            assert!(expected_n > 0, "the example has systems in every bin");
            let mean = b.mean.unwrap();
            assert!((mean - row.e0 * gk).abs() < 1e-12, "e0 = {} from {lo} M☉: {mean}", row.e0);
            assert!(
                md.contains(&format!("{:+.4} ({expected_n})", row.e0 * gk)),
                "cell for e0 = {} from {lo} M☉",
                row.e0
            );
            n_nonzero_bins += 1;
        }
        // The pooled mean is the count-weighted mean of the bins, not any one bin's.
        let pooled = bins.iter().map(|b| b.mean.unwrap() * b.n_systems as f64).sum::<f64>() / row.n_with_e0_zero as f64;
        assert!((row.gain_beyond_e0_zero_mean.unwrap() - pooled).abs() < 1e-12);
    }
    assert_eq!(n_nonzero_bins, 6, "two eccentric e0 values × three bins");
}

/// A results file of schema 2 (the committed `paper` run, written before the settings recorded
/// the refinement method and the screen's precision) is read, as the exact refinement and the
/// f64 screen that run used, with every record intact.
#[test]
fn schema_two_results_are_migrated() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("results/paper/run").join(RESULTS_FILE);
    let bytes = std::fs::read(&path).unwrap();
    let read = ScanResults::read(&path).expect("results/paper/run/results.ffr");
    let s = &read.identity.settings;
    assert!(s.refine);
    assert_eq!(s.refine_method, fitfactor::campaign::refine::RefineMethod::Exact);
    assert_eq!(s.screen_precision, fitfactor::campaign::ScreenPrecision::Double);
    assert_eq!(read.results.len(), 294);
    assert!(read.results.iter().all(|r| r.recovery().is_some_and(|x| x.fitting_factor_refined.is_some())));
    // the same FFs as the CSV committed beside it (written then, in that version's columns)
    let csv = std::fs::read_to_string(path.with_file_name(RESULTS_CSV)).unwrap();
    let ff_column: Vec<f64> = csv.lines().skip(1).map(|l| l.split(',').nth(6).unwrap().parse().unwrap()).collect();
    let ff: Vec<f64> = read.results.iter().map(|r| r.recovery().unwrap().fitting_factor).collect();
    assert_eq!(ff_column, ff);
    assert!(bytes.len() > 1000);
}
