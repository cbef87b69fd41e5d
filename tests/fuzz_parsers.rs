//! A bounded fuzz harness for every file parser fitfactor has (HDF5 aside: that reader is the
//! system libhdf5's): random bytes and mutations of valid files — flipped bytes, truncations,
//! insertions, repeated stretches, absurd length fields, and for native files payload damage with
//! the checksum recomputed, so the decoder itself meets garbage. Each parser must return `Ok` or
//! an error: zero panics, zero hangs (a watchdog aborts the run if one input takes over 20 s).
//!
//! Time: `FITFACTOR_FUZZ_SECONDS` per parser (default 6; about half a minute in all on 2 cores).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use fitfactor::bank::{Bank, Builder, MatchSettings, Region, Template};
use fitfactor::campaign::checkpoint::CheckpointLog;
use fitfactor::campaign::results::{InjectionResult, Outcome, ScanResults, SkipReason};
use fitfactor::campaign::scan::run_identity;
use fitfactor::campaign::{RunIdentity, ScanBank, ScanSettings, Shard, TemplateFamily};
use fitfactor::injection::InjectionSet;
use fitfactor::io::native;
use fitfactor::psd::PsdSpec;
use fitfactor::waveform::Approximant;

/// SplitMix64: deterministic, so a failure can be replayed from its case number.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const TEXT_ALPHABET: &[u8] = b"0123456789.eE+-nanifNAI, \t\n#%,xyz";

/// One mutation of `valid` (or plain random bytes), text-aware when `text`.
fn mutate(valid: &[u8], rng: &mut Rng, text: bool) -> Vec<u8> {
    let mut b = valid.to_vec();
    let random_byte = |rng: &mut Rng| {
        if text {
            TEXT_ALPHABET[rng.below(TEXT_ALPHABET.len())]
        } else {
            rng.next() as u8
        }
    };
    match rng.below(8) {
        0 => return (0..rng.below(512)).map(|_| random_byte(rng)).collect(),
        1 => b.truncate(rng.below(b.len() + 1)),
        2 => {
            for _ in 0..1 + rng.below(8) {
                if !b.is_empty() {
                    let i = rng.below(b.len());
                    b[i] = random_byte(rng);
                }
            }
        }
        3 => {
            let i = rng.below(b.len() + 1);
            let ins: Vec<u8> = (0..1 + rng.below(32)).map(|_| random_byte(rng)).collect();
            b.splice(i..i, ins);
        }
        4 if !b.is_empty() => {
            let i = rng.below(b.len());
            let j = (i + 1 + rng.below(64)).min(b.len());
            let chunk = b[i..j].to_vec();
            b.splice(j..j, chunk);
        }
        5 if b.len() >= 8 => {
            let i = rng.below(b.len() - 7);
            b[i..i + 8].copy_from_slice(&[0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x7F]);
        }
        6 if b.len() > 4 => {
            let i = rng.below(b.len());
            b.remove(i);
        }
        _ => {
            if !b.is_empty() {
                let i = rng.below(b.len());
                b[i] ^= 1 << rng.below(8);
            }
        }
    }
    b
}

/// Native files: damage the payload and recompute the CRC, so the payload decoder is exercised.
fn mutate_payload_keep_crc(valid: &[u8], rng: &mut Rng) -> Vec<u8> {
    const HEADER: usize = 44;
    let mut b = valid.to_vec();
    if b.len() <= HEADER {
        return b;
    }
    let mut payload = mutate(&b[HEADER..], rng, false);
    if payload.is_empty() {
        payload.push(0);
    }
    b.truncate(HEADER);
    b[32..40].copy_from_slice(&(payload.len() as u64).to_le_bytes());
    b[40..44].copy_from_slice(&native::crc32(&payload).to_le_bytes());
    b.extend_from_slice(&payload);
    b
}

fn budget() -> Duration {
    let s = std::env::var("FITFACTOR_FUZZ_SECONDS").ok().and_then(|v| v.parse::<f64>().ok()).unwrap_or(6.0);
    Duration::from_secs_f64(s.clamp(0.1, 600.0))
}

/// Feed mutations of `valid` (written to `file`) to `parse` for the time budget.
fn fuzz(name: &str, valid: &[u8], text: bool, native_file: bool, file: &Path, parse: impl Fn(&Path)) {
    fuzz_with(name, valid, file, parse, |valid, rng| {
        if native_file && rng.below(3) == 0 {
            mutate_payload_keep_crc(valid, rng)
        } else {
            mutate(valid, rng, text)
        }
    })
}

/// [`fuzz`] with a mutator of its own.
fn fuzz_with(
    name: &str,
    valid: &[u8],
    file: &Path,
    parse: impl Fn(&Path),
    mut mutator: impl FnMut(&[u8], &mut Rng) -> Vec<u8>,
) {
    let heartbeat = Arc::new(AtomicU64::new(0));
    let start = Instant::now();
    {
        let hb = heartbeat.clone();
        let name = name.to_string();
        std::thread::spawn(move || {
            let mut last = (0u64, Instant::now());
            loop {
                std::thread::sleep(Duration::from_millis(500));
                let now = hb.load(Ordering::Relaxed);
                if now == u64::MAX {
                    return;
                }
                if now != last.0 {
                    last = (now, Instant::now());
                } else if last.1.elapsed() > Duration::from_secs(20) {
                    eprintln!("fuzz {name}: case {now} has run for over 20 s: a hang");
                    std::process::abort();
                }
            }
        });
    }
    let mut rng = Rng(0x5EED_0000 ^ name.len() as u64);
    let mut cases = 0u64;
    let mut panics = Vec::new();
    while start.elapsed() < budget() {
        let bytes = mutator(valid, &mut rng);
        std::fs::write(file, &bytes).unwrap();
        heartbeat.store(cases + 1, Ordering::Relaxed);
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| parse(file)));
        if r.is_err() {
            panics.push((cases, bytes.len()));
        }
        cases += 1;
    }
    heartbeat.store(u64::MAX, Ordering::Relaxed);
    eprintln!("fuzz {name}: {cases} cases in {:.1} s, {} panics", start.elapsed().as_secs_f64(), panics.len());
    assert!(cases > 10, "{name}: too few cases ran");
    assert!(panics.is_empty(), "{name}: parser panicked on cases {panics:?} (case, input length)");
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ff-fuzz-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The bytes of a valid file, written by `write` as `dir/name`.
fn written(dir: &Path, name: &str, write: impl FnOnce(&Path)) -> Vec<u8> {
    let f = dir.join(name);
    write(&f);
    std::fs::read(&f).unwrap()
}

fn templates() -> Vec<Template> {
    vec![Template::new(10.0, 8.0, 0.1, -0.2), Template::new(12.5, 7.0, 0.0, 0.3), Template::new(30.0, 29.0, -0.5, 0.5)]
}

fn bank() -> Bank {
    let t = templates();
    let settings = MatchSettings::new(Approximant::IMRPhenomD, 15.0);
    let builder = Builder::new("test", vec![("a".into(), "b".into())]);
    Bank::new(settings, Region::bounding(&t).unwrap(), builder, None, None, t)
}

fn injection_set() -> InjectionSet {
    let mut set =
        InjectionSet::grid_and_pairs(&[10.0, 20.0], &[10.0], &[[36.0, 29.0]], &[0.0, 0.1], 15.0, 14.0).unwrap();
    set.injections[1].theta_det = Some(0.3);
    set.injections[1].phi_det = Some(1.1);
    set
}

#[test]
fn psd_and_asd_text_files() {
    let d = scratch("psd");
    let valid = b"# f  S_n\n10 1e-46\n20 2.5e-47\n% comment\n40 1e-47\n\n80 3e-47\n160 1e-46\n".to_vec();
    for is_asd in [false, true] {
        fuzz(if is_asd { "asd text" } else { "psd text" }, &valid, true, false, &d.join("psd.txt"), |p| {
            if let Ok(spec) = PsdSpec::from_file(p, is_asd) {
                if let Ok(m) = spec.load() {
                    let _ = m.check_covers(15.0, 100.0);
                }
            }
        });
    }
}

#[test]
fn time_series_text_files() {
    let d = scratch("series");
    let valid: String = (0..64).map(|j| format!("{} {}\n", j as f64 / 64.0, (j as f64).sin())).collect();
    fuzz("time series text", valid.as_bytes(), true, false, &d.join("h.txt"), |p| {
        let _ = fitfactor::io::text::read_time_series(p, 1);
    });
}

#[test]
fn csv_banks() {
    let d = scratch("csvbank");
    let valid = b"# a bank\nmass1,mass2,spin1z,spin2z,f_lower,approximant,template_hash\n10,8,0.1,-0.2,15,IMRPhenomD,123\n12.5,7,0,0.3,15,IMRPhenomD,-9\n".to_vec();
    fuzz("csv bank", &valid, true, false, &d.join("bank.csv"), |p| {
        let _ = fitfactor::bank::read_bank_input(p);
    });
}

#[test]
fn csv_injections() {
    let d = scratch("csvinj");
    let valid = written(&d, "valid.csv", |f| injection_set().write_csv(f).unwrap());
    fuzz("csv injections", &valid, true, false, &d.join("inj.csv"), |p| {
        let _ = InjectionSet::read(p);
    });
}

#[test]
fn native_banks() {
    let d = scratch("nativebank");
    let valid = written(&d, "valid.ffb", |f| bank().write(f).unwrap());
    fuzz("native bank", &valid, false, true, &d.join("b.ffb"), |p| {
        let _ = Bank::read(p);
    });
}

#[test]
fn native_injection_sets() {
    let d = scratch("nativeinj");
    let valid = written(&d, "valid.ffi", |f| injection_set().write(f).unwrap());
    fuzz("native injections", &valid, false, true, &d.join("i.ffi"), |p| {
        let _ = InjectionSet::read(p);
    });
}

fn identity() -> RunIdentity {
    let s = ScanSettings::default();
    let family = TemplateFamily { approximant: s.template_approximant, f_lower_hz: s.f_lower_hz };
    run_identity(&ScanBank::uniform(templates(), family), &injection_set(), &s, Shard::WHOLE)
}

fn results() -> Vec<InjectionResult> {
    (0..3)
        .map(|i| InjectionResult {
            injection_index: i,
            mass1: 10.0 + i as f64,
            mass2: 10.0,
            eccentricity: 0.1,
            mean_per_ano: 0.0,
            outcome: Outcome::Skipped { reason: SkipReason::Signal { message: format!("reason {i}") } },
            n_overlaps: 7,
        })
        .collect()
}

#[test]
fn native_results() {
    let d = scratch("results");
    let valid =
        written(&d, "valid.ffr", |f| ScanResults { identity: identity(), results: results() }.write(f).unwrap());
    fuzz("native results", &valid, false, true, &d.join("r.ffr"), |p| {
        let _ = ScanResults::read(p);
    });
}

#[test]
fn scan_checkpoints() {
    let d = scratch("ckpt");
    let f = d.join("valid.ckpt");
    let id = identity();
    let mut log = CheckpointLog::create(&f, &id).unwrap();
    for r in results() {
        log.append(&r).unwrap();
    }
    drop(log);
    let valid = std::fs::read(&f).unwrap();
    fuzz("scan checkpoint", &valid, false, false, &d.join("c.ckpt"), |p| {
        let _ = CheckpointLog::open::<_, InjectionResult>(p, &id);
    });
}

/// The damage the system libhdf5 is robust against: truncation, random bytes, a damaged
/// signature. (It is not robust against arbitrary damage inside its metadata: a byte flipped in a
/// B-tree node can crash the library itself, in C, with SIGSEGV; fitfactor's own readers cannot
/// guard against that.)
#[cfg(feature = "hdf5")]
fn mutate_hdf5(valid: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut b = valid.to_vec();
    match rng.below(3) {
        0 => return (0..rng.below(4096)).map(|_| rng.next() as u8).collect(),
        1 => b.truncate(rng.below(b.len() + 1)),
        _ => {
            let i = rng.below(8);
            b[i] ^= 1 << rng.below(8);
        }
    }
    b
}

/// HDF5 banks and injection files (with `--features hdf5`): mutations of files fitfactor wrote in
/// PyCBC's layout, read through the system libhdf5.
#[cfg(feature = "hdf5")]
#[test]
fn hdf5_banks_and_injections() {
    let d = scratch("hdf5");
    let valid = written(&d, "valid-bank.hdf", |f| fitfactor::bank::hdf5::write_pycbc(&bank(), f).unwrap());
    fuzz_with("hdf5 bank", &valid, &d.join("b.hdf"), |p| drop(fitfactor::bank::hdf5::read(p)), mutate_hdf5);
    let valid = written(&d, "valid-inj.hdf", |f| injection_set().write_hdf5(f).unwrap());
    fuzz_with("hdf5 injections", &valid, &d.join("i.hdf"), |p| drop(InjectionSet::read(p)), mutate_hdf5);
}

/// A stochastic bank build's checkpoint (the state of an interrupted build).
#[test]
fn bank_build_checkpoints() {
    use fitfactor::bank::matcher::Window;
    use fitfactor::bank::stochastic::{build, BuildOptions, Checkpoint, Convergence, StochasticConfig};
    use fitfactor::bank::Interval;
    let d = scratch("bankckpt");
    let mut settings = MatchSettings::new(Approximant::IMRPhenomD, 20.0);
    settings.sample_rate_hz = 1024.0;
    let iv = Interval::new;
    let config = StochasticConfig {
        region: Region::new(iv(9.0, 11.0), iv(9.0, 11.0), iv(0.0, 0.0), iv(0.0, 0.0)),
        settings,
        min_match: 0.97,
        seed: 3,
        convergence: Convergence::sbank(50.0),
        window: Window::default(),
    };
    let f = d.join("valid.ckpt");
    // interrupted at once: the build checkpoints its first batch and returns
    let options = BuildOptions {
        checkpoint: Some(f.clone()),
        interrupt: Some(Arc::new(std::sync::atomic::AtomicBool::new(true))),
        ..BuildOptions::default()
    };
    build(&config, &options).unwrap();
    let valid = std::fs::read(&f).expect("the interrupted build wrote its checkpoint");
    fuzz("bank build checkpoint", &valid, false, true, &d.join("c.ckpt"), |p| {
        let _ = Checkpoint::read(p);
    });
}
