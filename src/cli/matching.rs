use anyhow::{bail, Context, Result};
use clap::Args;
use fitfactor::detector::AntennaPattern;
use fitfactor::filter::{MatchSetup, PeakRefinement};
use fitfactor::waveform::conditioning::{
    analysis_segment_s, check_params, duration_estimate_s, newtonian_chirp_time_s, strain_band, DEFAULT_SAMPLE_RATE_HZ,
};
use fitfactor::waveform::BinaryParams;

use super::{Output, PsdArgs};

#[derive(Args, Debug)]
pub struct MatchCmd {
    /// The signal: "approximant=ax,mass1=10,mass2=10,eccentricity=0.1,f_ecc=14" (keys as in PyCBC).
    #[arg(long)]
    pub signal: String,
    /// The template: "approximant=IMRPhenomD,mass1=10,mass2=10,spin1z=0.1".
    #[arg(long)]
    pub template: String,
    #[command(flatten)]
    pub psd: PsdArgs,
    /// Lower frequency cutoff of the overlap integral in Hz (also the waveforms' default f_lower).
    #[arg(long, default_value_t = 15.0)]
    pub f_lower: f64,
    /// Upper cutoff in Hz (default: Nyquist).
    #[arg(long)]
    pub f_upper: Option<f64>,
    /// Sample rate in Hz; fixes the grid's Nyquist frequency.
    #[arg(long, default_value_t = DEFAULT_SAMPLE_RATE_HZ)]
    pub sample_rate: f64,
    /// Frequency spacing of the analysis grid in Hz (default: chosen from the longer waveform as a
    /// scan chooses it). A scan's `delta_f` column (results.csv) reproduces its fitting factor.
    #[arg(long)]
    pub delta_f: Option<f64>,
    /// Detector-frame polar angle of the source in rad, with --phi-det (default: optimal
    /// orientation, F+ = 1, F× = 0), as an injection's theta_det.
    #[arg(long, requires = "phi_det")]
    pub theta_det: Option<f64>,
    /// Detector-frame azimuth of the source in rad, with --theta-det.
    #[arg(long, requires = "theta_det")]
    pub phi_det: Option<f64>,
    /// Polarization angle in rad (with --theta-det and --phi-det).
    #[arg(long, default_value_t = 0.0, requires = "theta_det")]
    pub polarization: f64,
}

fn parse(s: &str, f_lower: f64) -> Result<(fitfactor::waveform::Approximant, BinaryParams)> {
    let has = |k: &str| s.split(',').any(|kv| kv.trim().starts_with(&format!("{k}=")));
    let (a, mut p) = BinaryParams::parse_kv(s).with_context(|| format!("in '{s}'"))?;
    if !has("f_lower") && !has("f_min") {
        p.f_lower = f_lower;
    }
    if !has("f_ref") {
        p.f_ref = p.f_lower;
    }
    Ok((a, p))
}

pub fn run(c: MatchCmd, out: Output) -> Result<()> {
    let (sa, sp) = parse(&c.signal, c.f_lower)?;
    let (ta, tp) = parse(&c.template, c.f_lower)?;
    // each model's validity range first: a parameter it refuses must not cost a huge grid
    check_params(sa, &sp, c.sample_rate).context("the signal")?;
    check_params(ta, &tp, c.sample_rate).context("the template")?;
    // as a scan: the signal's estimate (from f_ecc where that is lower, for eccentric signals) and
    // a quasi-circular template's chirp time from its f_lower
    let template_duration = if ta.is_frequency_domain() {
        newtonian_chirp_time_s(tp.mass1, tp.mass2, tp.f_lower)
    } else {
        duration_estimate_s(&tp)
    };
    let duration = duration_estimate_s(&sp).max(template_duration);
    let (_, model) = c.psd.load()?;
    let MatchSetup { filter: mf, grid } = match c.delta_f {
        None => MatchSetup::for_duration(model.as_ref(), duration, c.sample_rate, c.f_lower, c.f_upper)?,
        Some(delta_f) => {
            let setup = MatchSetup::for_delta_f(model.as_ref(), delta_f, c.sample_rate, c.f_lower, c.f_upper)?;
            // the margin every analysis grid has, so that a merger and ringdown cannot wrap around
            let needed = analysis_segment_s(duration);
            if needed > 1.0 / delta_f {
                bail!(
                    "--delta-f {delta_f}: the grid holds {} s, less than the {needed:.1} s the waveforms need \
                     (1.25 × {duration:.1} s + 2 s); use a finer spacing or leave --delta-f out",
                    1.0 / delta_f
                );
            }
            setup
        }
    };
    let (delta_f, n_bins) = (grid.delta_f_hz, grid.n_bins);
    let antenna = match (c.theta_det, c.phi_det) {
        (Some(theta), Some(phi)) => AntennaPattern::from_angles(theta, phi, c.polarization),
        _ => AntennaPattern::OPTIMAL,
    };
    let signal = strain_band(sa, &sp, &grid, antenna).context("generating the signal")?;
    let template = strain_band(ta, &tp, &grid, AntennaPattern::OPTIMAL).context("generating the template")?;
    let mut sf = mf.with_signal_band(&signal)?;
    let o = sf.overlap_band(&template, PeakRefinement::Exact)?;
    if out.json {
        println!(
            "{}",
            serde_json::json!({"match": o.overlap, "t_c_s": o.t_c_s, "phi_c_rad": o.phi_c_rad,
                "sigma_signal": sf.sigma_sq_signal().sqrt(), "sigma_template": o.sigma_sq_template.sqrt(),
                "delta_f_hz": delta_f, "n_bins": n_bins, "psd": c.psd.spec()?.label(), "f_lower_hz": c.f_lower})
        );
    } else if !out.quiet {
        println!("match   {:.10}", o.overlap);
        println!("t_c     {:.9} s", o.t_c_s);
        println!("phi_c   {:.9} rad", o.phi_c_rad);
    }
    Ok(())
}
