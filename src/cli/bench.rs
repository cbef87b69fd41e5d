use anyhow::Result;
use clap::{Args, Subcommand};
use fitfactor::filter::{MatchedFilter, NoiseWeighting, PeakRefinement};
use fitfactor::psd::ZdhpPsd;
use num_complex::Complex64;
use rustfft::FftPlanner;

use super::Output;

#[derive(Args, Debug)]
pub struct BenchCmd {
    #[command(subcommand)]
    pub what: BenchWhat,
}

#[derive(Subcommand, Debug)]
pub enum BenchWhat {
    /// One overlap (product + band-limited inverse FFT + peak search), in f64 and in the f32
    /// screen, each against a bare rustfft inverse FFT of the same length and precision, measured
    /// in the same run (interleaved).
    Filter {
        /// log2 of the inverse-FFT lengths to measure.
        #[arg(long, value_delimiter = ',', default_value = "16,17,18,19", value_parser = clap::value_parser!(u32).range(4..=24))]
        log2n: Vec<u32>,
        /// Repetitions per measurement (the median is reported).
        #[arg(long, default_value_t = 30, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=10_000))]
        repeats: usize,
    },
    /// Template generation per template (both polarisations) on the grid a matched filter at
    /// 8192 Hz uses, for comparison with LALSimulation (`benches/lal_timing.py --fitfactor`).
    Templates {
        /// Cases `mass1:mass2:delta_f` (non-spinning, f_lower 15 Hz, f_max 4096 Hz).
        #[arg(long = "grid", value_delimiter = ' ', default_values = ["10:10:0.0625", "36:29:0.25", "8.75:1.25:0.0078125"])]
        grids: Vec<String>,
        /// Repetitions per measurement (the median is reported).
        #[arg(long, default_value_t = 7, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=10_000))]
        repeats: usize,
    },
    /// The two eccentric families (ax and axPhenomD) for one binary, each whole waveform (inspiral,
    /// merger, ringdown), measured in the same run.
    Families {
        #[arg(long, default_value_t = 5.0)]
        mass1: f64,
        #[arg(long, default_value_t = 5.0)]
        mass2: f64,
        /// e0 at f_ecc = 14 Hz.
        #[arg(long, default_value_t = 0.4)]
        eccentricity: f64,
        /// Repetitions per measurement (the median is reported).
        #[arg(long, default_value_t = 9, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=10_000))]
        repeats: usize,
    },
}

/// ax and axPhenomD waveforms of the same binary, measured in the same run; their ratio.
fn bench_families(mass1: f64, mass2: f64, eccentricity: f64, repeats: usize, out: Output) -> Result<()> {
    use fitfactor::waveform::ax::imr::{ax_waveform, AxImrOptions};
    use fitfactor::waveform::ax::AxParams;
    use fitfactor::waveform::axphenomd::axphenomd_waveform;
    let p = AxParams::new(mass1, mass2, eccentricity);
    // refuse a parameter either model refuses before timing anything
    ax_waveform(&p, &AxImrOptions::default())?;
    axphenomd_waveform(&p)?;
    let t_ax = median_seconds(|| drop(std::hint::black_box(ax_waveform(&p, &AxImrOptions::default()))), repeats);
    let t_d = median_seconds(|| drop(std::hint::black_box(axphenomd_waveform(&p))), repeats);
    let what = format!("({mass1}, {mass2}) e0 = {eccentricity} at 14 Hz, from 15 Hz, 8192 Hz");
    if out.json {
        println!(
            "{}",
            serde_json::json!({"binary": what, "ax_s": t_ax, "axPhenomD_s": t_d, "ratio_axPhenomD_over_ax": t_d / t_ax})
        );
    } else if !out.quiet {
        println!("{what}");
        println!("ax         {:10.3} ms", t_ax * 1e3);
        println!("axPhenomD  {:10.3} ms  ({:.3}x ax)", t_d * 1e3, t_d / t_ax);
    }
    Ok(())
}

/// Medians of each of `fs`, measured in rounds (each round runs every one once, in turn), so
/// all of them see the same machine state (steal time, another job's load) and their ratios are
/// fair. Each returns the seconds of its timed part ([`seconds`]), so a set-up step (a template
/// copied into a filter's slot) can stay outside the time.
fn interleaved_medians(fs: &mut [&mut dyn FnMut() -> f64], repeats: usize) -> Vec<f64> {
    fs.iter_mut().for_each(|f| {
        f();
    }); // warm up
    let mut t = vec![Vec::with_capacity(repeats); fs.len()];
    for _ in 0..repeats {
        for (f, ti) in fs.iter_mut().zip(&mut t) {
            ti.push(f());
        }
    }
    t.into_iter()
        .map(|mut v| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        })
        .collect()
}

/// Wall time of `f`, s.
fn seconds(f: impl FnOnce()) -> f64 {
    let s = std::time::Instant::now();
    f();
    s.elapsed().as_secs_f64()
}

/// One filter benchmark row, every time measured in the same run (interleaved).
struct FilterRow {
    n: usize,
    overlap: f64,
    slot: f64,
    exact: f64,
    ifft: f64,
    ifft_oop: f64,
    screen_slot: f64,
    ifft_f32: f64,
    ifft_f32_oop: f64,
    /// The f64 overlap with the template already in the slot.
    kernel: f64,
    /// The f32 screen with the template already in the slot.
    screen_kernel: f64,
}

/// The f64 overlap (from a full template, and in the slot as a scan does it), the f32 screen in
/// the slot, and bare rustfft inverse FFTs of the same length in both precisions (in place, the
/// reference, and out of place, which the filters use).
fn bench_filter(log2n: &[u32], repeats: usize, out: Output) -> Result<()> {
    use num_complex::Complex32;
    let mut rows = Vec::new();
    for &l in log2n {
        let n = 1usize << l;
        let delta_f = 4096.0 / n as f64;
        let signal = test_chirp(n + 1, delta_f, 20.0);
        let template = test_chirp(n + 1, delta_f, 20.2);
        let w = NoiseWeighting::new(&ZdhpPsd, delta_f, n + 1, 15.0, Some(4096.0))?;
        let mf = MatchedFilter::new(w);
        let mut sf = mf.with_signal(&signal)?;
        let mut sf_slot = sf.clone();
        let mut screen = mf.screen_with_signal(&signal)?;
        let (mut sf_kernel, mut screen_kernel) = (sf.clone(), mf.screen_with_signal(&signal)?);
        let band = mf.weighting().band();
        let t_band = &template[band.range()];
        let ifft = FftPlanner::<f64>::new().plan_fft_inverse(n);
        let mut buf = vec![Complex64::new(0.0, 0.0); n];
        let (mut buf_in, mut buf_out) = (buf.clone(), buf.clone());
        let mut scratch = vec![Complex64::new(0.0, 0.0); ifft.get_inplace_scratch_len()];
        let mut scratch_oop = vec![Complex64::new(0.0, 0.0); ifft.get_outofplace_scratch_len()];
        let ifft32 = FftPlanner::<f32>::new().plan_fft_inverse(n);
        let mut b32 = vec![Complex32::new(0.0, 0.0); n];
        let (mut b32_in, mut b32_out) = (b32.clone(), b32.clone());
        let mut s32 = vec![Complex32::new(0.0, 0.0); ifft32.get_inplace_scratch_len()];
        let mut s32_oop = vec![Complex32::new(0.0, 0.0); ifft32.get_outofplace_scratch_len()];
        let t = interleaved_medians(
            &mut [
                &mut || {
                    seconds(|| {
                        std::hint::black_box(sf.overlap(&template, PeakRefinement::Quadratic).unwrap());
                    })
                },
                // as a scan does it: the generator writes the template into the filter's slot
                &mut || {
                    seconds(|| {
                        sf_slot.template_slot().copy_from_slice(t_band);
                        std::hint::black_box(sf_slot.overlap_slot().unwrap());
                    })
                },
                &mut || seconds(|| ifft.process_with_scratch(&mut buf, &mut scratch)),
                &mut || seconds(|| ifft.process_outofplace_with_scratch(&mut buf_in, &mut buf_out, &mut scratch_oop)),
                &mut || {
                    seconds(|| {
                        screen.template_slot().copy_from_slice(t_band);
                        std::hint::black_box(screen.overlap_slot().unwrap());
                    })
                },
                &mut || seconds(|| ifft32.process_with_scratch(&mut b32, &mut s32)),
                &mut || seconds(|| ifft32.process_outofplace_with_scratch(&mut b32_in, &mut b32_out, &mut s32_oop)),
                // the kernel alone: the template already in the slot (the generator's write, which a
                // scan counts as template generation), then product, inverse FFT and peak
                &mut || {
                    sf_kernel.template_slot().copy_from_slice(t_band);
                    seconds(|| {
                        std::hint::black_box(sf_kernel.overlap_slot().unwrap());
                    })
                },
                &mut || {
                    screen_kernel.template_slot().copy_from_slice(t_band);
                    seconds(|| {
                        std::hint::black_box(screen_kernel.overlap_slot().unwrap());
                    })
                },
            ],
            repeats,
        );
        let exact = median_seconds(
            || {
                std::hint::black_box(sf.overlap(&template, PeakRefinement::Exact).unwrap());
            },
            repeats.div_ceil(3),
        );
        rows.push(FilterRow {
            n,
            overlap: t[0],
            slot: t[1],
            ifft: t[2],
            ifft_oop: t[3],
            screen_slot: t[4],
            ifft_f32: t[5],
            ifft_f32_oop: t[6],
            kernel: t[7],
            screen_kernel: t[8],
            exact,
        });
    }
    if out.json {
        let v: Vec<_> = rows
            .iter()
            .map(|r| {
                serde_json::json!({"n": r.n, "overlap_s": r.overlap, "overlap_slot_s": r.slot, "bare_ifft_s": r.ifft,
                    "ratio": r.overlap / r.ifft, "ratio_slot": r.slot / r.ifft, "overlap_exact_s": r.exact,
                    "bare_ifft_outofplace_s": r.ifft_oop,
                    "screen_f32_slot_s": r.screen_slot, "bare_ifft_f32_s": r.ifft_f32,
                    "bare_ifft_f32_outofplace_s": r.ifft_f32_oop, "ratio_f32_slot": r.screen_slot / r.ifft_f32,
                    "speed_f32_over_f64_slot": r.slot / r.screen_slot,
                    "overlap_kernel_s": r.kernel, "ratio_kernel": r.kernel / r.ifft,
                    "screen_f32_kernel_s": r.screen_kernel, "ratio_f32_kernel": r.screen_kernel / r.ifft_f32})
            })
            .collect();
        println!("{}", serde_json::Value::Array(v));
    } else if !out.quiet {
        println!("N = inverse-FFT length; the data it filters have 2N samples (8192 Hz, band 15-4096 Hz)");
        println!("times [ms] are medians of interleaved rounds; ratios are to the bare in-place inverse FFT of the same precision");
        println!(
            "in-slot: the template copied into the filter's slot, then the overlap; kernel: the overlap alone (the"
        );
        println!("template already in the slot, as the generator leaves it in a scan: product, inverse FFT, peak)");
        println!(
            "{:>7} | {:>8} {:>6} {:>8} {:>6} {:>8} {:>6} {:>9} {:>9} {:>8} | {:>8} {:>6} {:>8} {:>6} {:>9} {:>9} | {:>7}",
            "N",
            "overlap",
            "ratio",
            "in-slot",
            "ratio",
            "kernel",
            "ratio",
            "IFFT",
            "IFFT oop",
            "+exact",
            "f32 slot",
            "ratio",
            "f32 kern",
            "ratio",
            "IFFT f32",
            "oop f32",
            "f64/f32"
        );
        for r in rows {
            println!(
                "{:>7} | {:>8.3} {:>6.3} {:>8.3} {:>6.3} {:>8.3} {:>6.3} {:>9.3} {:>9.3} {:>8.3} | {:>8.3} {:>6.3} {:>8.3} {:>6.3} {:>9.3} {:>9.3} | {:>7.2}",
                r.n,
                r.overlap * 1e3,
                r.overlap / r.ifft,
                r.slot * 1e3,
                r.slot / r.ifft,
                r.kernel * 1e3,
                r.kernel / r.ifft,
                r.ifft * 1e3,
                r.ifft_oop * 1e3,
                r.exact * 1e3,
                r.screen_slot * 1e3,
                r.screen_slot / r.ifft_f32,
                r.screen_kernel * 1e3,
                r.screen_kernel / r.ifft_f32,
                r.ifft_f32 * 1e3,
                r.ifft_f32_oop * 1e3,
                r.slot / r.screen_slot
            );
        }
    }
    Ok(())
}

fn median_seconds(mut f: impl FnMut(), repeats: usize) -> f64 {
    f(); // warm up
    let mut t: Vec<f64> = (0..repeats)
        .map(|_| {
            let s = std::time::Instant::now();
            f();
            s.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

fn test_chirp(n_bins: usize, delta_f: f64, total_mass_msun: f64) -> Vec<Complex64> {
    (0..n_bins)
        .map(|k| {
            let f = (k as f64 * delta_f).max(1.0);
            let v = (std::f64::consts::PI * total_mass_msun * fitfactor::constants::MTSUN_SI * f).cbrt();
            Complex64::from_polar(f.powf(-7.0 / 6.0), -3.0 / 32.0 * v.powi(-5))
        })
        .collect()
}

fn bench_templates(grids: &[String], repeats: usize, out: Output) -> Result<()> {
    use fitfactor::filter::Band;
    use fitfactor::waveform::conditioning::taylort4_params;
    use fitfactor::waveform::quasicircular::{FdGrid, QuasiCircularGenerator};
    use fitfactor::waveform::taylort4::taylort4_polarizations;
    use fitfactor::waveform::{Approximant, BinaryParams};
    let mut res = serde_json::Map::new();
    let mut rows = Vec::new();
    for g in grids {
        let v: Vec<f64> = g.split(':').map(str::parse).collect::<Result<_, _>>()?;
        anyhow::ensure!(v.len() == 3, "--grid takes mass1:mass2:delta_f, got '{g}'");
        let (m1, m2, df) = (v[0], v[1], v[2]);
        let k_top = (4096.0 / df).floor() as usize;
        let grid = FdGrid::new(df, k_top + 1, Band { k_lower: (15.0 / df).floor() as usize, k_upper: k_top + 1 })?;
        for a in [Approximant::IMRPhenomD, Approximant::IMRPhenomXAS, Approximant::TaylorF2] {
            let generator = QuasiCircularGenerator::new(a, &grid)?.with_f_max(4096.0)?;
            let mut p = BinaryParams::new(m1, m2);
            p.f_ref = 15.0;
            let n = grid.band.len();
            let (mut hp, mut hc) = (vec![Complex64::new(0.0, 0.0); n], vec![Complex64::new(0.0, 0.0); n]);
            let t = median_seconds(|| generator.generate_band(&p, &mut hp, &mut hc).unwrap(), repeats);
            let key = format!("fd_{}_{}_{}", a.name(), m1, m2);
            rows.push((key.clone(), t, format!("df={df} Hz, {n} bins")));
            res.insert(key, t.into());
        }
    }
    let p = BinaryParams::new(5.0, 5.0);
    let t = median_seconds(
        || {
            std::hint::black_box(taylort4_polarizations(&taylort4_params(&p, 1.0 / 8192.0).unwrap()).unwrap());
        },
        repeats,
    );
    rows.push(("td_TaylorT4_5_5".into(), t, "dt=1/8192 s".into()));
    res.insert("td_TaylorT4_5_5".into(), t.into());
    // the ax inspiral at the eccentricity LAL's EccentricTD takes (at f_min = 15 Hz)
    for (e0, key) in [(0.4, "td_EccentricTD_5_5_e0.4"), (0.0, "td_EccentricTD_5_5_e1e-08")] {
        let mut a = fitfactor::waveform::ax::AxParams::new(5.0, 5.0, e0);
        a.f_ecc_hz = 15.0;
        let t = median_seconds(
            || {
                std::hint::black_box(fitfactor::waveform::ax::ax_inspiral(&a).unwrap());
            },
            repeats,
        );
        rows.push((format!("ax inspiral (5,5) e0={e0} [vs {key}]"), t, "dt=1/8192 s, from 15 Hz".into()));
        res.insert(key.into(), t.into());
    }
    if out.json {
        println!("{}", serde_json::Value::Object(res));
    } else if !out.quiet {
        for (k, t, note) in rows {
            println!("{k:28} {:10.3} ms  {note}", t * 1e3);
        }
    }
    Ok(())
}

pub fn run(c: BenchCmd, out: Output) -> Result<()> {
    match c.what {
        BenchWhat::Templates { grids, repeats } => bench_templates(&grids, repeats, out),
        BenchWhat::Families { mass1, mass2, eccentricity, repeats } => {
            bench_families(mass1, mass2, eccentricity, repeats, out)
        }
        BenchWhat::Filter { log2n, repeats } => bench_filter(&log2n, repeats, out),
    }
}
