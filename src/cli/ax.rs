//! `ax-attach-map` (rebuild the t*_opt map) and `ax-validate` (the zero-eccentricity comparison
//! with IMRPhenomD over m1, m2 ∈ [5, 50] M☉).

use fitfactor::io::csv::CsvWriter;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use fitfactor::calibration::{compare_with_reference, optimise_attachment, ReferenceSettings};
use fitfactor::waveform::ax::merger::GirsAmplitude;
use fitfactor::waveform::ax::radiation::QuasiCircularCorrections;
use fitfactor::waveform::Approximant;
use rayon::prelude::*;

use super::{mass_pairs, Output, PsdArgs};

/// Model variants of the ax waveform used by the calibration commands.
#[derive(Args, Debug)]
pub struct AxModelArgs {
    /// Quasi-circular add-ons of the inspiral: `6pn` (Huerta et al. 2017 Eq. dxdtT4_byho, the IMR model),
    /// `3.5pn` (Eq. def_35pn only), or the diagnostics `4.5pn-complete` (3.5PN + the complete
    /// comparable-mass 4PN and 4.5PN terms, Blanchet et al. 2023) and `6pn-complete4.5` (the paper's
    /// 5–6PN terms on top of those).
    #[arg(long, default_value = "6pn")]
    pub qc_corrections: String,
    /// gIRS amplitude: `energy-balance` (with the square root, default) or `seed-printed` (Eq. amp
    /// as printed).
    #[arg(long, default_value = "energy-balance")]
    pub girs_amplitude: String,
}

impl AxModelArgs {
    pub fn settings(&self) -> Result<ReferenceSettings> {
        let qc_corrections = parse_qc_corrections(&self.qc_corrections)?;
        let amplitude_form = match self.girs_amplitude.as_str() {
            "energy-balance" => GirsAmplitude::EnergyBalance,
            "seed-printed" => GirsAmplitude::PaperPrinted,
            other => anyhow::bail!("--girs-amplitude {other}: expected energy-balance or seed-printed"),
        };
        Ok(ReferenceSettings { qc_corrections, amplitude_form, ..ReferenceSettings::default() })
    }
}

/// The `--qc-corrections` names of [`QuasiCircularCorrections`].
pub fn parse_qc_corrections(name: &str) -> Result<QuasiCircularCorrections> {
    Ok(match name {
        "6pn" => QuasiCircularCorrections::SixPn,
        "3.5pn" => QuasiCircularCorrections::ThreePointFivePn,
        "4.5pn-complete" => QuasiCircularCorrections::CompleteFourPointFivePn,
        "6pn-complete4.5" => QuasiCircularCorrections::SixPnWithComplete4p5Pn,
        other => anyhow::bail!("--qc-corrections {other}: expected 6pn, 3.5pn, 4.5pn-complete or 6pn-complete4.5"),
    })
}

/// The attachment radii scanned for t*_opt.
#[derive(Args, Debug)]
pub struct RadiusScanArgs {
    /// Smallest attachment radius scanned, M (the ax inspiral's end radius floor is 3M).
    #[arg(long, default_value_t = 3.05)]
    pub r_min: f64,
    /// Largest attachment radius scanned, M (the paper's window ends at 8M).
    #[arg(long, default_value_t = 8.0)]
    pub r_max: f64,
    /// Number of radii (the paper used 200).
    #[arg(long, default_value_t = 50)]
    pub n_r: usize,
}

impl RadiusScanArgs {
    /// r_min … r_max in n_r equal steps.
    fn radii(&self) -> Vec<f64> {
        let n = self.n_r;
        (0..n).map(|i| self.r_min + (self.r_max - self.r_min) * i as f64 / (n.max(2) - 1) as f64).collect()
    }
}

#[derive(Args, Debug)]
pub struct AttachMapCmd {
    /// Total masses, M☉.
    #[arg(long, value_delimiter = ',', default_value = "10,15,20,30,40,50,60,80,100")]
    pub mtotal: Vec<f64>,
    /// Mass ratios q = m1/m2 ≥ 1.
    #[arg(long, value_delimiter = ',', default_value = "1,1.5,2,3,4,6,8,10,15")]
    pub q: Vec<f64>,
    #[command(flatten)]
    pub radii: RadiusScanArgs,
    #[command(flatten)]
    pub psd: PsdArgs,
    #[command(flatten)]
    pub model: AxModelArgs,
    #[arg(long, default_value = "data/ax_attachment_map.csv")]
    pub out: PathBuf,
}

pub fn run_map(c: AttachMapCmd, out: Output) -> Result<()> {
    super::check_output_file(&c.out, &c.psd.input_files(), out)?;
    let (spec, psd) = c.psd.load()?;
    let radii = c.radii.radii();
    let s = c.model.settings()?;
    let jobs: Vec<(f64, f64)> = c.mtotal.iter().flat_map(|&m| c.q.iter().map(move |&q| (m, q))).collect();
    let points: Vec<_> =
        jobs.par_iter().map(|&(m, q)| (m, q, optimise_attachment(psd.as_ref(), m, q, &radii, &s))).collect();
    let comment = format!(
        "t*_opt map of the ax model: best attachment radius r*/M against {} ({}, f_lower {} Hz, {} Hz),\n\
         e0 = 0, radii {}..{} M in {} steps (only feasible radii count), inspiral {:?}, gIRS amplitude {:?}.\n\
         Written by `fitfactor ax-attach-map`.",
        s.reference.name(),
        spec.label(),
        s.f_lower_hz,
        s.sample_rate_hz,
        c.radii.r_min,
        c.radii.r_max,
        c.radii.n_r,
        s.qc_corrections,
        s.amplitude_form
    );
    let mut text = CsvWriter::new(&[comment], &["total_mass_msun", "mass_ratio", "r_attach_m", "overlap"]);
    let mut failures = Vec::new();
    for (m, q, p) in &points {
        match p {
            Ok(p) => {
                text.row([m.to_string(), q.to_string(), format!("{:.4}", p.r_attach_m), format!("{:.6}", p.overlap)])
            }
            Err(e) => failures.push(format!("M = {m}, q = {q}: {e}")),
        }
    }
    fitfactor::io::output::write_atomic(&c.out, &text.into_bytes())?;
    if out.json {
        println!(
            "{}",
            serde_json::json!({"out": c.out, "points": points.len() - failures.len(), "failures": failures})
        );
    } else if !out.quiet {
        eprintln!("wrote {} ({} points, {} failures)", c.out.display(), points.len() - failures.len(), failures.len());
        for f in failures {
            eprintln!("  {f}");
        }
    }
    Ok(())
}

#[derive(Args, Debug)]
pub struct ValidateCmd {
    /// Component masses on both axes, M☉.
    #[arg(long, value_delimiter = ',', default_value = "5,7.5,10,12.5,15,20,25,30,40,50")]
    pub masses: Vec<f64>,
    /// Initial eccentricity (at f_lower).
    #[arg(long, default_value_t = 0.0)]
    pub eccentricity: f64,
    /// The eccentric family compared: `ax` (the seed's model, with --qc-corrections and
    /// --girs-amplitude) or `axPhenomD`.
    #[arg(long, default_value = "ax")]
    pub approximant: String,
    /// Leave out pairs with m1/m2 above this (the seed's nice_fig goes to q = 15; default: keep all).
    #[arg(long)]
    pub max_mass_ratio: Option<f64>,
    /// Lower frequency cutoff of the overlap and start of the waveforms, Hz (the seed: 15 Hz with
    /// ZDHP, 25 Hz with the mid-aLIGO curve).
    #[arg(long, default_value_t = 15.0)]
    pub f_lower: f64,
    /// Instead of the committed t*_opt map, optimise the attachment radius for each pair over
    /// `--r-min`..`--r-max` (e0 = 0 only): the best the model can do at that pair.
    #[arg(long)]
    pub optimise: bool,
    #[command(flatten)]
    pub radii: RadiusScanArgs,
    #[command(flatten)]
    pub psd: PsdArgs,
    #[command(flatten)]
    pub model: AxModelArgs,
    #[arg(long, default_value = "results/ax_vs_phenomd.csv")]
    pub out: PathBuf,
}

pub fn run_validate(c: ValidateCmd, out: Output) -> Result<()> {
    super::check_output_file(&c.out, &c.psd.input_files(), out)?;
    let (spec, psd) = c.psd.load()?;
    let mut s = c.model.settings()?;
    fitfactor::input::positive("--f-lower (Hz)", c.f_lower)?;
    if let Some(q) = c.max_mass_ratio {
        fitfactor::input::at_least("--max-mass-ratio", q, 1.0)?;
    }
    s.f_lower_hz = c.f_lower;
    let family: Approximant = c.approximant.parse()?;
    if !family.is_eccentric() {
        anyhow::bail!("--approximant {family}: expected an eccentric family, ax or axPhenomD");
    }
    if family == Approximant::AxPhenomD
        && (c.model.qc_corrections != "6pn" || c.model.girs_amplitude != "energy-balance")
    {
        anyhow::bail!(
            "--qc-corrections and --girs-amplitude are ax's variants; axPhenomD's inspiral terms and merger are fixed by the family"
        );
    }
    if c.optimise && (c.eccentricity != 0.0 || family != Approximant::Ax) {
        anyhow::bail!("--optimise calibrates ax's gIRS attachment at e0 = 0; drop --eccentricity and --approximant");
    }
    let radii = c.radii.radii();
    let pairs: Vec<(f64, f64)> = mass_pairs(&c.masses)
        .into_iter()
        .filter(|&(a, b)| c.max_mass_ratio.is_none_or(|q| a.max(b) / a.min(b) <= q))
        .collect();
    // (mass1, mass2, (overlap, σ ratio where computed) or the error)
    type Row = (f64, f64, Result<(f64, Option<f64>), String>);
    let rows: Vec<Row> = pairs
        .par_iter()
        .map(|&(m1, m2)| {
            let o = if c.optimise {
                optimise_attachment(psd.as_ref(), m1 + m2, m1.max(m2) / m1.min(m2), &radii, &s)
                    .map(|p| (p.overlap, None))
            } else {
                compare_with_reference(psd.as_ref(), family, m1, m2, c.eccentricity, &s)
                    .map(|r| (r.overlap, Some(r.sigma_ratio)))
            };
            (m1, m2, o.map_err(|e| e.to_string()))
        })
        .collect();
    let model = match family {
        Approximant::Ax => format!(
            "ax IMR (e0 = {} at f_lower; inspiral {:?}, gIRS amplitude {:?}, attachment {})",
            c.eccentricity,
            s.qc_corrections,
            s.amplitude_form,
            if c.optimise { "optimised per pair" } else { "from the committed map" },
        ),
        _ => format!("{family} (e0 = {} at f_lower)", c.eccentricity),
    };
    let comment = format!(
        "{model} vs {}: {}, f_lower {} Hz, {} Hz; sigma_ratio = sigma(signal)/sigma(reference)",
        s.reference.name(),
        spec.label(),
        s.f_lower_hz,
        s.sample_rate_hz
    );
    let mut text = CsvWriter::new(&[comment], &["mass1", "mass2", "overlap", "sigma_ratio", "error"]);
    let mut ok = Vec::new();
    for (m1, m2, r) in &rows {
        match r {
            Ok((o, sr)) => {
                ok.push(*o);
                let sr = sr.map(|v| format!("{v:.6}")).unwrap_or_default();
                text.row([m1.to_string(), m2.to_string(), format!("{o:.6}"), sr, String::new()]);
            }
            Err(e) => text.row([m1.to_string(), m2.to_string(), String::new(), String::new(), e.clone()]),
        }
    }
    if let Some(dir) = c.out.parent() {
        std::fs::create_dir_all(dir)?;
    }
    fitfactor::io::output::write_atomic(&c.out, &text.into_bytes())?;
    let mean = ok.iter().sum::<f64>() / ok.len().max(1) as f64;
    let min = ok.iter().copied().fold(f64::INFINITY, f64::min);
    if out.json {
        println!(
            "{}",
            serde_json::json!({"out": c.out, "n": ok.len(), "failed": rows.len() - ok.len(), "mean": mean, "min": min})
        );
    } else if !out.quiet {
        println!(
            "{} points ({} failed): mean overlap {mean:.4}, min {min:.4} -> {}",
            ok.len(),
            rows.len() - ok.len(),
            c.out.display()
        );
    }
    Ok(())
}
