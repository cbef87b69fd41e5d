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
    /// One overlap (product + band-limited inverse FFT + peak search) against a bare rustfft
    /// inverse FFT of the same length, measured in the same run.
    Filter {
        /// log2 of the inverse-FFT lengths to measure.
        #[arg(long, value_delimiter = ',', default_value = "16,17,18,19")]
        log2n: Vec<u32>,
        /// Repetitions per measurement (the median is reported).
        #[arg(long, default_value_t = 30)]
        repeats: usize,
    },
    /// Template generation per template (both polarisations) on the grid a matched filter at
    /// 8192 Hz uses, for comparison with LALSimulation (`benches/lal_timing.py --fitfactor`).
    Templates {
        /// Cases `mass1:mass2:delta_f` (non-spinning, f_lower 15 Hz, f_max 4096 Hz).
        #[arg(long = "grid", value_delimiter = ' ', default_values = ["10:10:0.0625", "36:29:0.25", "8.75:1.25:0.0078125"])]
        grids: Vec<String>,
        /// Repetitions per measurement (the median is reported).
        #[arg(long, default_value_t = 7)]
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
        #[arg(long, default_value_t = 9)]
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
        BenchWhat::Filter { log2n, repeats } => {
            let mut rows = Vec::new();
            for l in log2n {
                let n = 1usize << l;
                let delta_f = 4096.0 / n as f64;
                let signal = test_chirp(n + 1, delta_f, 20.0);
                let template = test_chirp(n + 1, delta_f, 20.2);
                let w = NoiseWeighting::new(&ZdhpPsd, delta_f, n + 1, 15.0, Some(4096.0))?;
                let mf = MatchedFilter::new(w);
                let mut sf = mf.with_signal(&signal)?;
                let band = mf.weighting().band();
                let t_overlap = median_seconds(
                    || {
                        std::hint::black_box(sf.overlap(&template, PeakRefinement::Quadratic).unwrap());
                    },
                    repeats,
                );
                // as a scan does it: the generator writes the template into the filter's buffer
                let t_slot = median_seconds(
                    || {
                        sf.template_slot().copy_from_slice(&template[band.range()]);
                        std::hint::black_box(sf.overlap_slot().unwrap());
                    },
                    repeats,
                );
                let t_exact = median_seconds(
                    || {
                        std::hint::black_box(sf.overlap(&template, PeakRefinement::Exact).unwrap());
                    },
                    repeats.div_ceil(3),
                );
                let ifft = FftPlanner::<f64>::new().plan_fft_inverse(n);
                let mut buf = vec![Complex64::new(0.0, 0.0); n];
                let mut scratch = vec![Complex64::new(0.0, 0.0); ifft.get_inplace_scratch_len()];
                let t_ifft = median_seconds(|| ifft.process_with_scratch(&mut buf, &mut scratch), repeats);
                rows.push((n, t_overlap, t_slot, t_ifft, t_exact));
            }
            if out.json {
                let v: Vec<_> = rows
                    .iter()
                    .map(|(n, o, sl, i, e)| {
                        serde_json::json!({"n": n, "overlap_s": o, "overlap_slot_s": sl, "bare_ifft_s": i,
                            "ratio": o / i, "ratio_slot": sl / i, "overlap_exact_s": e})
                    })
                    .collect();
                println!("{}", serde_json::Value::Array(v));
            } else if !out.quiet {
                println!("N = inverse-FFT length; the data it filters have 2N samples (8192 Hz, band 15-4096 Hz)");
                println!(
                    "{:>8} {:>13} {:>8} {:>16} {:>8} {:>15} {:>17}",
                    "N", "overlap [ms]", "ratio", "in-slot [ms]", "ratio", "bare IFFT [ms]", "+exact peak [ms]"
                );
                for (n, o, sl, i, e) in rows {
                    println!(
                        "{:>8} {:>13.3} {:>8.3} {:>16.3} {:>8.3} {:>15.3} {:>17.3}",
                        n,
                        o * 1e3,
                        o / i,
                        sl * 1e3,
                        sl / i,
                        i * 1e3,
                        e * 1e3
                    );
                }
            }
            Ok(())
        }
    }
}
