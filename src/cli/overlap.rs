use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;
use fitfactor::filter::{MatchedFilter, NoiseWeighting, PeakRefinement};
use fitfactor::io::text::read_time_series;
use fitfactor::series::{taper_start, ForwardFft, Taper};

use super::{Output, PsdArgs};

#[derive(Args, Debug)]
pub struct OverlapCmd {
    /// First time series (template): text columns `t h`.
    #[arg(long = "a")]
    pub a: PathBuf,
    /// Second time series (signal): text columns `t h`.
    #[arg(long = "b")]
    pub b: PathBuf,
    #[command(flatten)]
    pub psd: PsdArgs,
    /// Lower frequency cutoff in Hz.
    #[arg(long, default_value_t = 15.0)]
    pub f_lower: f64,
    /// Upper frequency cutoff in Hz (default: Nyquist).
    #[arg(long)]
    pub f_upper: Option<f64>,
    /// Column of the strain in the files (0 is time).
    #[arg(long, default_value_t = 1)]
    pub column: usize,
    /// Taper the start of both series over this many seconds (0: none).
    #[arg(long, default_value_t = 0.0)]
    pub taper_s: f64,
}

pub fn run(c: OverlapCmd, out: Output) -> Result<()> {
    let mut a = read_time_series(&c.a, c.column)?;
    let mut b = read_time_series(&c.b, c.column)?;
    if (a.delta_t_s - b.delta_t_s).abs() > 1e-9 * a.delta_t_s {
        bail!("the two series have different sample spacings: {} s and {} s", a.delta_t_s, b.delta_t_s);
    }
    if c.taper_s > 0.0 {
        for ts in [&mut a, &mut b] {
            let n = (c.taper_s / ts.delta_t_s).round() as usize;
            taper_start(&mut ts.data, n, Taper::Planck);
        }
    }
    let n_fft = a.data.len().max(b.data.len()).next_power_of_two();
    let mut fft = ForwardFft::new(n_fft, a.delta_t_s)?;
    let fa = fft.transform(&a)?;
    let fb = fft.transform(&b)?;
    let (_, model) = c.psd.load()?;
    let weighting = NoiseWeighting::new(model.as_ref(), fa.delta_f_hz, fa.data.len(), c.f_lower, c.f_upper)
        .context("setting up the noise weighting")?;
    let mf = MatchedFilter::new(weighting);
    let mut sf = mf.with_signal(&fb.data)?;
    let o = sf.overlap(&fa.data, PeakRefinement::Exact)?;
    // the template's time shift, expressed as the offset between the two series' epochs
    let t_c = o.t_c_s + (b.epoch_s - a.epoch_s);
    if out.json {
        println!(
            "{}",
            serde_json::json!({"overlap": o.overlap, "t_c_s": t_c, "phi_c_rad": o.phi_c_rad,
                "sigma_a": o.sigma_sq_template.sqrt(), "sigma_b": sf.sigma_sq_signal().sqrt(),
                "delta_f_hz": fa.delta_f_hz, "n_fft": n_fft})
        );
    } else if !out.quiet {
        println!("overlap {:.12}", o.overlap);
        println!("t_c     {:.9} s", t_c);
        println!("phi_c   {:.9} rad", o.phi_c_rad);
    }
    Ok(())
}
