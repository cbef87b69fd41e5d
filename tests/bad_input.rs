//! What a hostile or careless user can hand the `fitfactor` binary, class by class: each input is
//! refused with a non-zero exit and a message that names the option or file (and line), the value
//! and the limit, or — where the input is valid but unusual — gives the right result. No input
//! may panic, hang, abort on memory, or lose or overwrite work.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;
const BIN: &str = env!("CARGO_BIN_EXE_fitfactor");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ff-bad-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Run with a deadline (a hang is a failure, not a stuck suite).
fn run_in(dir: &Path, args: &[&str], limit: Duration) -> Output {
    let mut child =
        Command::new(BIN).args(args).current_dir(dir).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    // drain both pipes while waiting, so a long output cannot block the child
    let drain = |mut r: Box<dyn std::io::Read + Send>| {
        std::thread::spawn(move || {
            let mut v = Vec::new();
            let _ = r.read_to_end(&mut v);
            v
        })
    };
    let out_reader = drain(Box::new(child.stdout.take().unwrap()));
    let err_reader = drain(Box::new(child.stderr.take().unwrap()));
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("fitfactor {args:?} still running after {limit:?}: a hang");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let out = Output { status, stdout: out_reader.join().unwrap(), stderr: err_reader.join().unwrap() };
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "fitfactor {args:?} panicked:\n{stderr}");
    out
}

fn run(args: &[&str]) -> Output {
    run_in(&std::env::temp_dir(), args, Duration::from_secs(60))
}

/// The run fails, and its error message holds every one of `needles`.
fn refused(args: &[&str], needles: &[&str]) -> String {
    let out = run(args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "fitfactor {args:?} succeeded; stderr:\n{stderr}");
    for n in needles {
        assert!(stderr.contains(n), "fitfactor {args:?}: '{n}' missing from:\n{stderr}");
    }
    stderr
}

fn ok(args: &[&str]) -> String {
    let out = run(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "fitfactor {args:?} failed:\n{stderr}");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// A path as an argument (leaked: a test's few paths live as long as the test process).
fn p(path: &Path) -> &'static str {
    Box::leak(path.to_str().unwrap().to_string().into_boxed_str())
}

/// An output path in a fresh scratch directory (the inputs that name it are refused, so nothing
/// should appear there).
fn never(name: &str) -> &'static str {
    p(&tmp("never").join(name))
}

/// One optimally oriented IMRPhenomD 20+20 M☉ injection in `dir/i.ffi`.
fn inject_one(dir: &Path) {
    let args = ["--quiet", "inject", "grid", "--mass1", "20", "--mass2", "20", "--approximant", "IMRPhenomD"];
    ok(&with(&args, &["--out", p(&dir.join("i.ffi"))]));
}

const WF: &[&str] = &["waveform", "--approximant", "IMRPhenomD", "--mass1", "20", "--mass2", "15", "--delta-f", "0.25"];

fn with<'a>(base: &[&'a str], more: &[&'a str]) -> Vec<&'a str> {
    base.iter().chain(more).copied().collect()
}

// --- negative numbers in the space form --------------------------------------------

#[test]
fn negative_numbers_are_taken_in_the_space_form() {
    let spaced = ok(&with(WF, &["--spin1z", "-0.5", "--spin2z", "-0.25"]));
    let joined = ok(&with(WF, &["--spin1z=-0.5", "--spin2z=-0.25"]));
    assert_eq!(spaced, joined);
    // lists too, and a negative value in a list is then refused by its range check
    refused(
        &["inject", "grid", "--mass1", "10", "--mass2", "5", "--eccentricity", "-0.1,0.2", "--out", never("x.ffi")],
        &["eccentricity = -0.1", "below the minimum 0"],
    );
}

// --- hangs -------------------------------------------------------------------------

#[test]
fn a_huge_mean_anomaly_is_a_valid_angle() {
    let base = ["waveform", "--approximant", "ax", "--mass1", "10", "--mass2", "10", "--eccentricity", "0.2"];
    let base: Vec<&str> = base.into_iter().chain(["--inspiral-only", "--sample-rate", "2048", "--json"]).collect();
    // 0.5 + 2π·10⁹ and 0.5 are the same anomaly: the same signal length, and no hang
    let big = format!("{}", 0.5 + std::f64::consts::TAU * 1e9);
    let a = run_in(&std::env::temp_dir(), &with(&base, &["--mean-anomaly", &big]), Duration::from_secs(20));
    let b = run_in(&std::env::temp_dir(), &with(&base, &["--mean-anomaly", "0.5"]), Duration::from_secs(20));
    assert!(a.status.success() && b.status.success());
    let n = |o: &Output| {
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v["n_samples"].as_u64().unwrap()
    };
    assert_eq!(n(&a), n(&b));
    let c = run_in(&std::env::temp_dir(), &with(&base, &["--mean-anomaly", "1e300"]), Duration::from_secs(20));
    assert!(c.status.success());
}

#[test]
fn window_options_that_cannot_work_are_refused_up_front() {
    let d = tmp("window");
    std::fs::write(d.join("bank.csv"), "mass1,mass2\n30,30\n").unwrap();
    ok(&["--quiet", "inject", "grid", "--mass1", "10", "--mass2", "10", "--out", p(&d.join("i.ffi"))]);
    for (w, needle) in [("0", "mchirp_window = 0"), ("-1", "mchirp_window = -1"), ("nan", "not a finite number")] {
        let args = ["scan", "--bank", p(&d.join("bank.csv")), "--injections", p(&d.join("i.ffi"))];
        let out = d.join(format!("run{w}"));
        refused(&with(&args, &["--out", p(&out), "--mchirp-window", w]), &[needle]);
    }
}

// --- panics ------------------------------------------------------------------------

#[test]
fn bad_durations_and_closed_stdout_do_not_panic() {
    let d = tmp("durations");
    std::fs::write(d.join("bank.csv"), "mass1,mass2\n10,10\n").unwrap();
    ok(&["--quiet", "inject", "grid", "--mass1", "10", "--mass2", "10", "--out", p(&d.join("i.ffi"))]);
    for t in ["-5", "inf", "1e300"] {
        let args = ["scan", "--bank", p(&d.join("bank.csv")), "--injections", p(&d.join("i.ffi"))];
        refused(&with(&args, &["--out", p(&d.join("r")), "--max-time", t]), &["--max-time"]);
    }
    // a closed stdout ends the process quietly, whatever the command
    let cmds: Vec<Vec<&str>> = vec![
        vec![
            "match",
            "--signal",
            "approximant=IMRPhenomD,mass1=10,mass2=10",
            "--template",
            "approximant=IMRPhenomD,mass1=10,mass2=9",
        ],
        WF.to_vec(),
        vec!["psd", "--delta-f", "0.01"],
    ];
    for args in cmds {
        let mut child = Command::new(BIN).args(&args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
        drop(child.stdout.take()); // the reader goes away at once
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        use std::os::unix::process::ExitStatusExt;
        assert_eq!(out.status.signal(), Some(libc::SIGPIPE), "{args:?} ended by SIGPIPE: {:?} {stderr}", out.status);
        assert!(stderr.is_empty(), "{args:?}: {stderr}");
    }
}

// --- sizes refused with the memory they would need ---------------------------------

#[test]
fn huge_sizes_are_refused_with_the_memory_they_need() {
    refused(&["inject", "random", "--n", "100000000000", "--out", never("never.ffi")], &["GiB", "--n"]);
    refused(&["psd", "--delta-f", "1e-12"], &["GiB", "--delta-f"]);
    let wf = ["waveform", "--approximant", "IMRPhenomD", "--mass1", "20", "--mass2", "15"];
    refused(&with(&wf, &["--delta-f", "1e-12"]), &["GiB", "--delta-f"]);
    let start = Instant::now();
    refused(
        &[
            "match",
            "--signal",
            "approximant=IMRPhenomD,mass1=10,mass2=0.01",
            "--template",
            "approximant=IMRPhenomD,mass1=10,mass2=10",
        ],
        &["mass_ratio = 1000", "18"],
    );
    assert!(start.elapsed() < Duration::from_secs(20), "refused only after {:?}", start.elapsed());
    refused(
        &["bank", "grid", "--mass1-min", "5", "--mass1-max", "50", "--mass1-points", "9000000", "--mass2-min", "5"]
            .into_iter()
            .chain(["--mass2-max", "50", "--mass2-points", "9000000", "--out", never("never.ffb")])
            .collect::<Vec<_>>(),
        &["GiB", "fewer points"],
    );
}

// --- threads -----------------------------------------------------------------------

#[test]
fn thread_counts_are_bounded() {
    let args = ["bank", "stochastic", "--mass1-min", "10", "--mass1-max", "12", "--mass2-min", "10"];
    let args: Vec<&str> = args.into_iter().chain(["--mass2-max", "12", "--out", never("never-threads.ffb")]).collect();
    refused(&with(&args, &["--threads", "100000"]), &["threads = 100000", "four per core"]);
    refused(&with(&args, &["--threads", "0"]), &["threads"]);
}

// --- silently ignored or accepted nonsense -----------------------------------------

#[test]
fn parameters_a_model_lacks_and_out_of_range_values_are_refused() {
    let ax = ["waveform", "--approximant", "ax", "--mass1", "10", "--mass2", "10", "--sample-rate", "2048"];
    refused(&with(&ax, &["--spin1z", "0.3"]), &["spin1z = 0.3", "non-spinning"]);
    let t4 = ["waveform", "--approximant", "TaylorT4", "--mass1", "10", "--mass2", "10", "--sample-rate", "2048"];
    refused(&with(&t4, &["--spin2z", "0.1"]), &["spin2z = 0.1", "non-spinning"]);
    refused(&with(&t4, &["--eccentricity", "0.1"]), &["eccentricity = 0.1", "quasi-circular"]);
    refused(&with(WF, &["--spin1z", "1.5"]), &["spin1z = 1.5", "maximum"]);
    refused(&with(WF, &["--spin1z", "nan"]), &["--spin1z", "not a finite number"]);
    let grid = ["inject", "grid", "--mass1", "10", "--mass2", "5", "--out", never("never.ffi")];
    refused(&with(&grid, &["--eccentricity", "1.5"]), &["eccentricity = 1.5", "maximum 0.6"]);
    refused(&with(&grid, &["--f-lower", "0"]), &["f_lower", "must be positive"]);
    refused(&with(&grid, &["--mass1", "inf"]), &["--mass1", "not a finite number"]);
    let random = ["inject", "random", "--n", "3", "--out", never("never.ffi")];
    refused(&with(&random, &["--mass1-min", "40", "--mass1-max", "10"]), &["mass1_min = 40", "mass1_max = 10"]);
    refused(&with(&random, &["--eccentricity-max", "1"]), &["--eccentricity-max", "= 1", "maximum 0.6"]);
    // --uniform-in-mtotal-q keeps the component-mass bounds
    let d = tmp("mtotalq");
    let f = d.join("i.csv");
    ok(&[
        "--quiet",
        "inject",
        "random",
        "--n",
        "40",
        "--uniform-in-mtotal-q",
        "--mass1-min",
        "10",
        "--mass1-max",
        "20",
    ]
    .into_iter()
    .chain(["--mass2-min", "10", "--mass2-max", "20", "--out", p(&f)])
    .collect::<Vec<_>>());
    let text = std::fs::read_to_string(&f).unwrap();
    for line in text.lines().filter(|l| !l.starts_with('#') && !l.starts_with("mass1")) {
        let v: Vec<f64> = line.split(',').take(2).map(|x| x.parse().unwrap()).collect();
        assert!((10.0..=20.0).contains(&v[0]) && (10.0..=20.0).contains(&v[1]), "{line}");
    }
}

#[test]
fn scan_settings_that_cannot_work_are_refused_before_any_injection() {
    let d = tmp("scansettings");
    std::fs::write(d.join("bank.csv"), "mass1,mass2\n10,10\n").unwrap();
    ok(&["--quiet", "inject", "grid", "--mass1", "10", "--mass2", "10", "--out", p(&d.join("i.ffi"))]);
    let base = ["scan", "--bank", p(&d.join("bank.csv")), "--injections", p(&d.join("i.ffi"))];
    let run = d.join("run");
    let base: Vec<&str> = base.into_iter().chain(["--out", p(&run)]).collect();
    refused(&with(&base, &["--f-lower", "0"]), &["f_lower", "must be positive"]);
    refused(&with(&base, &["--sample-rate", "1024", "--f-upper", "1000"]), &["f_upper", "Nyquist", "512"]);
    refused(
        &with(&base, &["--template-approximant", "TaylorT4"]),
        &["template_approximant = TaylorT4", "frequency-domain"],
    );
    assert!(!run.join("results.csv").exists(), "nothing was written");
}

// --- wrong file types and bad rows -------------------------------------------------

#[test]
fn wrong_files_and_bad_rows_are_refused_with_their_line() {
    let d = tmp("files");
    ok(&["--quiet", "inject", "grid", "--mass1", "10", "--mass2", "10", "--out", p(&d.join("i.ffi"))]);
    let scan = |bank: &Path| -> Vec<String> {
        ["scan", "--bank", p(bank), "--injections", p(&d.join("i.ffi")), "--out", p(&d.join("run"))]
            .iter()
            .map(|s| s.to_string())
            .collect()
    };
    let cases = [
        (
            "results.csv",
            "injection_index,mass1,mass2,eccentricity,fitting_factor\n0,10,10,0,0.9\n",
            "not a template bank",
        ),
        ("nan.csv", "mass1,mass2\n10,10\nnan,10\n", "line 3"),
        ("neg.csv", "mass1,mass2\n10,10\n10,-1\n", "line 3"),
        ("spin.csv", "mass1,mass2,spin1z\n10,10,1.5\n", "spin1z = 1.5"),
        ("approx.csv", "mass1,mass2,approximant\n10,10,IMRPhenomXAS\n", "contradicts"),
        ("flow.csv", "mass1,mass2,f_lower\n10,10,20\n", "gives 20 for 1 of its 1 templates"),
        ("flow0.csv", "mass1,mass2,f_lower\n10,10,0\n", "f_lower = 0"),
        ("spa.csv", "mass1,mass2,approximant\n10,10,SPAtmplt\n", "--override-approximant"),
    ];
    for (name, text, needle) in cases {
        let f = d.join(name);
        std::fs::write(&f, text).unwrap();
        let mut args = scan(&f);
        if name == "approx.csv" {
            args.extend(["--template-approximant".into(), "IMRPhenomD".into()]);
        }
        if name == "flow.csv" {
            args.extend(["--f-lower".into(), "15".into()]);
        }
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(&args, &[needle, name]);
    }
    // injection CSV metadata that does not parse
    let inj = d.join("bad-meta.csv");
    let header = "mass1,mass2,eccentricity,mean_per_ano,coa_phase,inclination,polarization,theta_det,phi_det";
    std::fs::write(
        &inj,
        format!("# fitfactor injections: approximant=ax f_lower=fifteen f_ecc=14\n{header}\n10,10,0,0,0,0,0,nan,nan\n"),
    )
    .unwrap();
    std::fs::write(d.join("bank.csv"), "mass1,mass2\n10,10\n").unwrap();
    refused(
        &["scan", "--bank", p(&d.join("bank.csv")), "--injections", p(&inj), "--out", p(&d.join("run2"))],
        &["bad-meta.csv", "line 1", "f_lower=fifteen"],
    );
}

// --- inputs identified by content --------------------------------------------------

#[test]
fn a_psd_file_changed_before_a_resume_is_noticed() {
    let d = tmp("psdhash");
    ok(&["--quiet", "psd", "--f-lower", "10", "--f-upper", "1024", "--delta-f", "1", "--out", p(&d.join("psd.txt"))]);
    std::fs::write(d.join("bank.csv"), "mass1,mass2\n20,20\n21,20\n").unwrap();
    ok(&[
        "--quiet",
        "inject",
        "grid",
        "--mass1",
        "20,22",
        "--mass2",
        "20",
        "--approximant",
        "IMRPhenomD",
        "--out",
        p(&d.join("i.ffi")),
    ]);
    let args = ["--quiet", "scan", "--bank", p(&d.join("bank.csv")), "--injections", p(&d.join("i.ffi"))];
    let args: Vec<&str> = args
        .into_iter()
        .chain([
            "--psd-file",
            p(&d.join("psd.txt")),
            "--sample-rate",
            "2048",
            "--f-lower",
            "20",
            "--out",
            p(&d.join("run")),
        ])
        .collect();
    let mut first = args.clone();
    first.extend(["--max-injections", "1"]);
    ok(&first);
    // the same path, other content
    let text = std::fs::read_to_string(d.join("psd.txt")).unwrap().replace("e-4", "e-3");
    std::fs::write(d.join("psd.txt"), text).unwrap();
    let mut resume = args.clone();
    resume.push("--resume");
    refused(&resume, &["different run"]);
}

// --- checkpoint damage costs exactly the damaged record ----------------------------

#[test]
fn one_damaged_checkpoint_record_costs_that_record_and_duplicates_are_dropped() {
    let d = tmp("ckpt");
    std::fs::write(d.join("bank.csv"), "mass1,mass2\n12,11\n13,12\n14,12\n").unwrap();
    ok(&[
        "--quiet",
        "inject",
        "grid",
        "--mass1",
        "12.5,13,13.5,14",
        "--mass2",
        "11.5,12",
        "--approximant",
        "IMRPhenomD",
        "--f-lower",
        "20",
    ]
    .into_iter()
    .chain(["--out", p(&d.join("i.csv"))])
    .collect::<Vec<_>>());
    let base = |out: &str| -> Vec<String> {
        ["scan", "--bank", p(&d.join("bank.csv")), "--injections", p(&d.join("i.csv")), "--f-lower", "20"]
            .iter()
            .map(|s| s.to_string())
            .chain(["--sample-rate".into(), "1024".into(), "--out".into(), p(&d.join(out)).into()])
            .collect()
    };
    let strs = |v: &[String]| v.iter().map(String::as_str).collect::<Vec<_>>().join("\u{1}");
    let call = |v: Vec<String>| {
        let joined = strs(&v);
        let args: Vec<&str> = joined.split('\u{1}').collect();
        run(&args)
    };
    assert!(call(base("clean")).status.success());
    let clean_csv = std::fs::read(d.join("clean/results.csv")).unwrap();
    let ck = std::fs::read(d.join("clean/checkpoint.ckpt")).unwrap();
    let hlen = u64::from_le_bytes(ck[..8].try_into().unwrap()) as usize;
    let body = 8 + hlen;
    // the offsets of the 8 records
    let mut starts = vec![body];
    while *starts.last().unwrap() < ck.len() {
        let s = *starts.last().unwrap();
        starts.push(s + 8 + u32::from_le_bytes(ck[s..s + 4].try_into().unwrap()) as usize);
    }
    assert_eq!(starts.len(), 9, "8 records");
    for (k, offset) in [(0usize, 0usize), (1, 3), (2, 6), (3, 20), (5, 40)] {
        let dir = format!("damaged{k}");
        std::fs::create_dir_all(d.join(&dir)).unwrap();
        let mut bytes = ck.clone();
        let at = (starts[k] + offset).min(starts[k + 1] - 1);
        bytes[at] ^= 0xA5;
        std::fs::write(d.join(&dir).join("checkpoint.ckpt"), &bytes).unwrap();
        let mut args = base(&dir);
        args.extend(["--resume".into()]);
        let out = call(args);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains("resumed: 7 injections"), "record {k}, byte {offset}: {stderr}");
        assert_eq!(std::fs::read(d.join(&dir).join("results.csv")).unwrap(), clean_csv, "record {k}");
    }
    // a record written twice is counted once
    std::fs::create_dir_all(d.join("dup")).unwrap();
    let mut bytes = ck[..starts[4]].to_vec();
    bytes.extend_from_slice(&ck[starts[2]..starts[3]]);
    bytes.extend_from_slice(&ck[starts[4]..]);
    std::fs::write(d.join("dup/checkpoint.ckpt"), &bytes).unwrap();
    let mut args = base("dup");
    args.push("--resume".into());
    let out = call(args);
    assert!(String::from_utf8_lossy(&out.stderr).contains("1 duplicate"), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(std::fs::read(d.join("dup/results.csv")).unwrap(), clean_csv);
}

#[test]
fn a_bank_build_does_not_throw_away_a_checkpoint() {
    let d = tmp("bankck");
    let out = d.join("b.ffb");
    std::fs::write(d.join("b.ffb.ckpt"), b"an earlier build").unwrap();
    refused(
        &[
            "bank",
            "stochastic",
            "--mass1-min",
            "10",
            "--mass1-max",
            "12",
            "--mass2-min",
            "10",
            "--mass2-max",
            "12",
            "--out",
            p(&out),
        ],
        &["b.ffb.ckpt", "--resume"],
    );
    assert_eq!(std::fs::read(d.join("b.ffb.ckpt")).unwrap(), b"an earlier build");
}

// --- outputs never destroy inputs or users' files, run directories are locked -----

#[test]
fn outputs_never_overwrite_inputs_or_foreign_files() {
    let d = tmp("outputs");
    let psd = d.join("psd.txt");
    ok(&["--quiet", "psd", "--f-lower", "10", "--f-upper", "1024", "--delta-f", "1", "--out", p(&psd)]);
    let before = std::fs::read(&psd).unwrap();
    refused(
        &["psd", "--psd-file", p(&psd), "--f-lower", "20", "--f-upper", "500", "--out", p(&psd)],
        &["is the input"],
    );
    // the same file under another spelling
    let other = format!("{}/./psd.txt", d.display());
    refused(&["psd", "--psd-file", p(&psd), "--f-lower", "20", "--f-upper", "500", "--out", &other], &["is the input"]);
    assert_eq!(std::fs::read(&psd).unwrap(), before);

    std::fs::write(d.join("bank.csv"), "mass1,mass2\n20,20\n").unwrap();
    inject_one(&d);
    let scan = |out: &Path, extra: &[&str]| {
        let mut v = vec!["--quiet", "scan", "--bank", p(&d.join("bank.csv")), "--injections", p(&d.join("i.ffi"))];
        v.extend(["--f-lower", "20", "--sample-rate", "1024", "--out", p(out)]);
        v.extend(extra);
        v.into_iter().map(String::from).collect::<Vec<_>>()
    };
    let call = |v: Vec<String>| run(&v.iter().map(String::as_str).collect::<Vec<_>>());
    // a user's own files in --out
    let mine = d.join("mine");
    std::fs::create_dir_all(&mine).unwrap();
    std::fs::write(mine.join("results.csv"), "my own table").unwrap();
    std::fs::write(mine.join("notes.txt"), "my notes").unwrap();
    let out = call(scan(&mine, &[]));
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--force"));
    assert_eq!(std::fs::read_to_string(mine.join("results.csv")).unwrap(), "my own table");
    // --force replaces fitfactor's outputs and keeps the rest
    assert!(call(scan(&mine, &["--force"])).status.success());
    assert_eq!(std::fs::read_to_string(mine.join("notes.txt")).unwrap(), "my notes");
    // a bank inside the run directory under a name the scan writes
    let inside = d.join("inside");
    std::fs::create_dir_all(&inside).unwrap();
    std::fs::copy(d.join("bank.csv"), inside.join("results.csv")).unwrap();
    let mut v = scan(&inside, &["--force"]);
    let i = v.iter().position(|a| a.ends_with("bank.csv")).unwrap();
    v[i] = p(&inside.join("results.csv")).into();
    let out = call(v);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("over its input"));
    // merge --out equal to a part
    let run = d.join("run");
    assert!(call(scan(&run, &[])).status.success());
    // resuming a finished run (a resubmitted job array does) rewrites the same results
    let first = std::fs::read(run.join("results.csv")).unwrap();
    assert!(call(scan(&run, &["--resume"])).status.success());
    assert_eq!(std::fs::read(run.join("results.csv")).unwrap(), first);
    // a fresh run there without --force would discard it: refused
    let out = call(scan(&run, &[]));
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("--resume"));
    let out = run_in(&d, &["merge", p(&run), "--out", p(&run)], Duration::from_secs(30));
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("input"));
    assert!(run.join("results.ffr").exists());
    // a second run into a locked directory is refused, naming the holder
    let locked = d.join("locked");
    std::fs::create_dir_all(&locked).unwrap();
    {
        // this test process holds the lock, as a running scan would
        use std::io::Write;
        use std::os::unix::io::AsRawFd;
        let mut f = std::fs::File::create(locked.join("fitfactor.lock")).unwrap();
        write!(f, "pid={} host=this-test", std::process::id()).unwrap();
        assert_eq!(unsafe { libc::flock(f.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) }, 0);
        let out = call(scan(&locked, &[]));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && stderr.contains(&format!("pid={}", std::process::id())), "{stderr}");
        assert!(!locked.join("results.csv").exists());
    }
    // the holder is gone (its descriptor closed, as when a process dies): the next run proceeds
    assert!(call(scan(&locked, &[])).status.success());
    assert!(locked.join("results.csv").exists());
}

// --- impossible values in a results file ------------------------------------------

#[test]
fn impossible_results_are_reported_with_a_warning() {
    use fitfactor::campaign::results::{Outcome, ScanResults};
    let d = tmp("impossible");
    std::fs::write(d.join("bank.csv"), "mass1,mass2\n20,20\n").unwrap();
    inject_one(&d);
    let rundir = d.join("run");
    ok(&["--quiet", "scan", "--bank", p(&d.join("bank.csv")), "--injections", p(&d.join("i.ffi")), "--f-lower", "20"]
        .into_iter()
        .chain(["--sample-rate", "1024", "--out", p(&rundir)])
        .collect::<Vec<_>>());
    let mut r = ScanResults::read(&rundir.join("results.ffr")).unwrap();
    if let Outcome::Recovered(x) = &mut r.results[0].outcome {
        x.fitting_factor = 1.7;
    }
    r.write(&rundir.join("results.ffr")).unwrap();
    let out = run(&["report", p(&rundir), "--out", p(&d.join("report"))]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("warning") && stderr.contains("impossible fitting factor 1.7"), "{stderr}");
    let md = std::fs::read_to_string(d.join("report/report.md")).unwrap();
    assert!(md.contains("impossible fitting factor 1.7"));
}

// --- a campaign checks every stage before it runs the first ---------------------------------

#[test]
fn a_campaign_with_an_error_in_a_late_stage_is_refused_before_it_starts() {
    let d = tmp("campaign");
    let stages = r#"
[bank]
args = ["grid", "--mass1-min", "10", "--mass1-max", "12", "--mass1-points", "2", "--mass2-min", "10", "--mass2-max", "12", "--mass2-points", "2"]
[injections]
args = ["grid", "--mass1", "11", "--mass2", "10"]
"#;
    let cases = [
        ("scan", "[scan]\nargs = [\"--mchirp-window\", \"-1\"]\n", "mchirp_window = -1"),
        ("scan", "[scan]\nargs = [\"--f-lower\", \"15\", \"--template-approximant\", \"TaylorT4\"]\n", "TaylorT4"),
        ("report", "[scan]\nargs = []\n[report]\nargs = [\"--colormap\", \"nosuch\"]\n", "nosuch"),
        ("injections", "", "eccentricity = 0.9"),
    ];
    for (i, (stage, tail, needle)) in cases.iter().enumerate() {
        let mut text = format!("name = \"c{i}\"\ndescription = \"bad\"\n{stages}{tail}");
        if *stage == "injections" {
            text = text.replace("\"--mass2\", \"10\"]", "\"--mass2\", \"10\", \"--eccentricity\", \"0.9\"]");
            text.push_str("[scan]\nargs = []\n");
        }
        let cfg = d.join(format!("c{i}.toml"));
        std::fs::write(&cfg, text).unwrap();
        let out_dir = d.join(format!("out{i}"));
        refused(&["campaign", p(&cfg), "--out", p(&out_dir)], &[stage, needle]);
        assert!(!out_dir.exists(), "case {i}: nothing was built before the refusal");
    }
}

/// A campaign records its typed configuration (`campaign.toml`); that file runs the same campaign;
/// a different campaign is refused in the same directory, and with --force replaces its outputs.
#[test]
fn a_campaign_records_its_typed_configuration_and_refuses_another_in_its_directory() {
    let d = tmp("campaign-typed");
    let cfg = d.join("c.toml");
    let text = r#"name = "typed"
description = "a small campaign"
[bank]
args = ["grid", "--mass1-min", "12", "--mass1-max", "15", "--mass1-points", "4", "--mass2-min", "11", "--mass2-max", "13", "--mass2-points", "3", "--f-lower", "20", "--sample-rate", "1024"]
[injections]
args = ["grid", "--mass1", "12.5,14.5", "--mass2", "11.5", "--approximant", "IMRPhenomD", "--f-lower", "20"]
[scan]
args = ["--f-lower", "20", "--sample-rate", "1024"]
"#;
    std::fs::write(&cfg, text).unwrap();
    let campaign = |config: &Path, out: &Path, force: bool| {
        let mut c = Command::new(BIN);
        c.arg("--quiet");
        if force {
            c.arg("--force");
        }
        c.args(["campaign", p(config), "--out", p(out)]);
        c.output().unwrap()
    };
    assert!(campaign(&cfg, &d.join("a"), false).status.success());
    let recorded = d.join("a/campaign.toml");
    let typed = std::fs::read_to_string(&recorded).unwrap();
    assert!(typed.contains("[bank.grid") && !typed.contains("args"), "{typed}");
    // the recorded form runs the same campaign
    let copy = d.join("typed.toml");
    std::fs::copy(&recorded, &copy).unwrap();
    assert!(campaign(&copy, &d.join("b"), false).status.success());
    let want = std::fs::read(d.join("a/run/results.csv")).unwrap();
    assert_eq!(std::fs::read(d.join("b/run/results.csv")).unwrap(), want);
    // --print-config gives that form and runs nothing
    let printed = Command::new(BIN).args(["campaign", p(&cfg), "--print-config"]).output().unwrap();
    assert_eq!(String::from_utf8_lossy(&printed.stdout), typed);
    // another campaign in the same directory: refused, then replaced with --force
    std::fs::write(&cfg, text.replace("\"12.5,14.5\"", "\"13.5\"")).unwrap();
    let refused_run = campaign(&cfg, &d.join("a"), false);
    assert!(!refused_run.status.success());
    assert!(String::from_utf8_lossy(&refused_run.stderr).contains("different campaign"));
    assert_eq!(std::fs::read(d.join("a/run/results.csv")).unwrap(), want, "nothing replaced");
    assert!(campaign(&cfg, &d.join("a"), true).status.success());
    let replaced = std::fs::read_to_string(d.join("a/run/results.csv")).unwrap();
    assert_eq!(replaced.lines().count(), 2, "one injection now: {replaced}");
    // an output replaced behind the campaign's back is found by its content, whatever the record
    std::fs::copy(d.join("b/injections.ffi"), d.join("a/injections.ffi")).unwrap();
    let stale = campaign(&cfg, &d.join("a"), false);
    assert!(!stale.status.success());
    let msg = String::from_utf8_lossy(&stale.stderr);
    assert!(msg.contains("injections stage") && msg.contains("another injection set"), "{msg}");
    assert!(campaign(&cfg, &d.join("a"), true).status.success());
    assert_eq!(std::fs::read_to_string(d.join("a/run/results.csv")).unwrap(), replaced);
    // the record is never written over the configuration it came from
    let linked = d.join("linked");
    std::fs::create_dir_all(&linked).unwrap();
    std::os::unix::fs::symlink(&cfg, linked.join("campaign.toml")).unwrap();
    let before = std::fs::read(&cfg).unwrap();
    let refused_link = campaign(&cfg, &linked, true);
    assert!(!refused_link.status.success());
    assert!(String::from_utf8_lossy(&refused_link.stderr).contains("keep the configuration elsewhere"));
    assert_eq!(std::fs::read(&cfg).unwrap(), before, "the configuration is untouched");
}

/// SIGTERM to a campaign (it runs its stages in-process): it stops within seconds with the scan
/// checkpointed, exits non-zero, and a rerun finishes with the same results as an uninterrupted one.
#[test]
fn sigterm_to_a_campaign_checkpoints_and_a_rerun_completes_it() {
    let d = tmp("campaign-term");
    let cfg = d.join("c.toml");
    std::fs::write(
        &cfg,
        r#"name = "term"
description = "a small campaign"
[bank]
args = ["grid", "--mass1-min", "12", "--mass1-max", "17", "--mass1-points", "6", "--mass2-min", "11", "--mass2-max", "13", "--mass2-points", "3", "--f-lower", "20", "--sample-rate", "1024"]
[injections]
args = ["grid", "--mass1", "12.5,13,13.5,14,14.5,15,15.5,16,16.5,17", "--mass2", "11.5,12,12.5,11", "--approximant", "IMRPhenomD", "--f-lower", "20"]
[scan]
args = ["--f-lower", "20", "--sample-rate", "1024", "--refine"]
"#,
    )
    .unwrap();
    let campaign = |out: &Path| {
        let mut c = Command::new(BIN);
        c.args(["--quiet", "campaign", p(&cfg), "--out", p(out)]);
        c
    };
    assert!(campaign(&d.join("whole")).status().unwrap().success());
    let want = std::fs::read(d.join("whole/run/results.csv")).unwrap();
    let out = d.join("term");
    let mut child = campaign(&out).spawn().unwrap();
    let ckpt = out.join("run/checkpoint.ckpt");
    let t0 = Instant::now();
    let len = || std::fs::metadata(&ckpt).map_or(0, |m| m.len());
    let mut first = 0;
    // wait for the checkpoint's header, then for its first record
    while (first == 0 || len() <= first)
        && child.try_wait().unwrap().is_none()
        && t0.elapsed() < Duration::from_secs(60)
    {
        if first == 0 {
            first = len();
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    let status = common::sigterm_and_wait(&mut child, Duration::from_secs(15));
    assert!(!out.join("report/index.html").exists(), "the campaign was interrupted before its end");
    assert_eq!(status.code(), Some(130), "an interrupted campaign says so");
    assert!(campaign(&out).status().unwrap().success(), "the rerun completes it");
    assert_eq!(std::fs::read(out.join("run/results.csv")).unwrap(), want);
    assert!(out.join("report/index.html").exists());
}

// --- more sizes, devices and existing outputs ------------------------------------------------

#[test]
fn batch_sizes_devices_and_existing_outputs_are_refused() {
    let d = tmp("more");
    let st =
        ["bank", "stochastic", "--mass1-min", "8", "--mass1-max", "12", "--f-lower", "20", "--sample-rate", "1024"];
    let st: Vec<&str> = st.into_iter().chain(["--max-proposals", "50", "--out", p(&d.join("bs.bank"))]).collect();
    for b in ["18446744073709551615", "4294967296", "0"] {
        refused(&with(&st, &["--batch-size", b]), &["--batch-size", b]);
    }
    refused(&with(&st, &["--cache-mb", "18446744073709551615"]), &["--cache-mb", "GiB"]);
    refused(&with(&st, &["--checkpoint-seconds", "-1"]), &["--checkpoint-seconds"]);
    refused(&with(&st, &["--mratio-min", "0.5"]), &["mratio", "below 1"]);
    // an endless device is not read forever
    let start = Instant::now();
    refused(&["bank", "info", "/dev/zero"], &["/dev/zero", "not a regular file"]);
    refused(&["psd", "--psd-file", "/dev/zero"], &["/dev/zero"]);
    assert!(start.elapsed() < Duration::from_secs(30));
    refused(&["bank", "info", p(&d)], &["is a directory"]);
    // an output that exists is replaced only with --force; an input never
    let mine = d.join("mine.txt");
    std::fs::write(&mine, "precious").unwrap();
    refused(&["psd", "--out", p(&mine)], &["mine.txt exists", "--force"]);
    refused(&["inject", "grid", "--mass1", "10", "--mass2", "10", "--out", p(&mine)], &["exists", "--force"]);
    assert_eq!(std::fs::read_to_string(&mine).unwrap(), "precious");
    ok(&["--quiet", "--force", "psd", "--out", p(&mine)]);
    let bank = d.join("a.bank");
    std::fs::copy(concat!(env!("CARGO_MANIFEST_DIR"), "/banks/examples/bbh-8-12-nonspinning.bank"), &bank).unwrap();
    let before = std::fs::read(&bank).unwrap();
    refused(&["--force", "bank", "export", p(&bank), "--out", p(&bank)], &["is the input"]);
    std::os::unix::fs::symlink(&bank, d.join("link.csv")).unwrap();
    refused(&["--force", "bank", "export", p(&bank), "--out", p(&d.join("link.csv"))], &["is the input"]);
    assert_eq!(std::fs::read(&bank).unwrap(), before);
    // checkpoint exit codes are exit statuses
    std::fs::write(d.join("b.csv"), "mass1,mass2\n20,20\n").unwrap();
    inject_one(&d);
    let scan = ["scan", "--bank", p(&d.join("b.csv")), "--injections", p(&d.join("i.ffi")), "--out", p(&d.join("r"))];
    for code in ["256", "-1", "101"] {
        refused(&with(&scan, &["--checkpoint-exit-code", code]), &["--checkpoint-exit-code"]);
    }
    refused(&with(&scan, &["--sample-rate", "1e308"]), &["sample_rate", "maximum"]);
}

#[test]
fn bank_rows_and_injections_outside_their_models_are_refused() {
    let d = tmp("models");
    inject_one(&d);
    let scan = |bank: &Path| {
        let args = ["scan", "--bank", p(bank), "--injections", p(&d.join("i.ffi")), "--out", p(&d.join("r"))];
        args.into_iter().map(String::from).collect::<Vec<_>>()
    };
    let call = |v: Vec<String>| run(&v.iter().map(String::as_str).collect::<Vec<_>>());
    for (name, text, needle) in [
        ("flow.csv", "mass1,mass2,f_lower\n20,20,-1\n", "line 2"),
        ("spin.csv", "mass1,mass2,spin1z\n20,20,0.995\n", "spin1z = 0.995"),
        ("huge.csv", "mass1,mass2\n1e308,1e308\n", "template 0"),
    ] {
        std::fs::write(d.join(name), text).unwrap();
        let out = call(scan(&d.join(name)));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && stderr.contains(needle), "{name}: {stderr}");
    }
    let grid = ["inject", "grid", "--approximant", "IMRPhenomD", "--out", never("x.ffi")];
    refused(&with(&grid, &["--mass1", "1e308", "--mass2", "1e308"]), &["injection 0"]);
    let ax = ["inject", "grid", "--mass1", "10", "--mass2", "10", "--out", never("y.ffi")];
    refused(&with(&ax, &["--f-ecc", "1e300", "--eccentricity", "0.1"]), &["injection 0", "f_ecc"]);
    refused(
        &["waveform", "--approximant", "ax", "--mass1", "10", "--mass2", "10", "--distance", "1e-200"],
        &["distance_mpc"],
    );
    refused(&["waveform", "--approximant", "ax", "--mass1", "10", "--mass2", "10", "--f-ecc", "1e-300"], &["f_ecc_hz"]);
}
