//! `ax-attach-map` (rebuild the t*_opt map) and `ax-validate` (the zero-eccentricity comparison
//! with IMRPhenomD over m1, m2 ∈ [5, 50] M☉).

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use fitfactor::waveform::ax::calibration::{optimise_attachment, overlap_with_reference, ReferenceSettings};
use rayon::prelude::*;

use super::{Output, PsdArgs};

#[derive(Args, Debug)]
pub struct AttachMapCmd {
    /// Total masses, M☉.
    #[arg(long, value_delimiter = ',', default_value = "10,15,20,30,40,50,60,80,100")]
    pub mtotal: Vec<f64>,
    /// Mass ratios q = m1/m2 ≥ 1.
    #[arg(long, value_delimiter = ',', default_value = "1,1.5,2,3,4,6,8,10,15")]
    pub q: Vec<f64>,
    /// Smallest attachment radius scanned, M (the ax inspiral's end radius floor is 3M).
    #[arg(long, default_value_t = 3.05)]
    pub r_min: f64,
    /// Largest attachment radius scanned, M (the seed's window ends at 8M).
    #[arg(long, default_value_t = 8.0)]
    pub r_max: f64,
    /// Number of radii (the seed used 200).
    #[arg(long, default_value_t = 50)]
    pub n_r: usize,
    #[command(flatten)]
    pub psd: PsdArgs,
    #[arg(long, default_value = "data/ax_attachment_map.csv")]
    pub out: PathBuf,
}

pub fn run_map(c: AttachMapCmd, out: Output) -> Result<()> {
    let (spec, psd) = c.psd.load()?;
    let radii: Vec<f64> =
        (0..c.n_r).map(|i| c.r_min + (c.r_max - c.r_min) * i as f64 / (c.n_r.max(2) - 1) as f64).collect();
    let s = ReferenceSettings::default();
    let jobs: Vec<(f64, f64)> = c.mtotal.iter().flat_map(|&m| c.q.iter().map(move |&q| (m, q))).collect();
    let points: Vec<_> =
        jobs.par_iter().map(|&(m, q)| (m, q, optimise_attachment(psd.as_ref(), m, q, &radii, &s))).collect();
    let mut text = format!(
        "# t*_opt map of the ax model: best attachment radius r*/M against {} ({}, f_lower {} Hz, {} Hz),\n\
         # e0 = 0, radii {}..{} M in {} steps (only feasible radii count). Written by `fitfactor ax-attach-map`.\n\
         total_mass_msun,mass_ratio,r_attach_m,overlap\n",
        s.reference.name(),
        spec.label(),
        s.f_lower_hz,
        s.sample_rate_hz,
        c.r_min,
        c.r_max,
        c.n_r
    );
    let mut failures = Vec::new();
    for (m, q, p) in &points {
        match p {
            Ok(p) => text.push_str(&format!("{m},{q},{:.4},{:.6}\n", p.r_attach_m, p.overlap)),
            Err(e) => failures.push(format!("M = {m}, q = {q}: {e}")),
        }
    }
    std::fs::write(&c.out, text)?;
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
    #[arg(long, value_delimiter = ',', default_value = "5,7.5,10,15,20,25,30,40,50")]
    pub masses: Vec<f64>,
    /// Initial eccentricity (at f_lower).
    #[arg(long, default_value_t = 0.0)]
    pub eccentricity: f64,
    #[command(flatten)]
    pub psd: PsdArgs,
    #[arg(long, default_value = "results/ax_vs_phenomd.csv")]
    pub out: PathBuf,
}

pub fn run_validate(c: ValidateCmd, out: Output) -> Result<()> {
    let (spec, psd) = c.psd.load()?;
    let s = ReferenceSettings::default();
    let mut pairs = Vec::new();
    for (i, &m1) in c.masses.iter().enumerate() {
        for &m2 in &c.masses[..=i] {
            pairs.push((m1, m2));
        }
    }
    let rows: Vec<(f64, f64, Result<f64, String>)> = pairs
        .par_iter()
        .map(|&(m1, m2)| {
            (m1, m2, overlap_with_reference(psd.as_ref(), m1, m2, c.eccentricity, &s).map_err(|e| e.to_string()))
        })
        .collect();
    let mut text = format!(
        "# ax IMR (e0 = {} at f_lower) vs {}: {}, f_lower {} Hz, {} Hz\nmass1,mass2,overlap,error\n",
        c.eccentricity,
        s.reference.name(),
        spec.label(),
        s.f_lower_hz,
        s.sample_rate_hz
    );
    let mut ok = Vec::new();
    for (m1, m2, r) in &rows {
        match r {
            Ok(o) => {
                ok.push(*o);
                text.push_str(&format!("{m1},{m2},{o:.6},\n"));
            }
            Err(e) => text.push_str(&format!("{m1},{m2},,\"{}\"\n", e.replace('"', "'"))),
        }
    }
    if let Some(dir) = c.out.parent() {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(&c.out, text)?;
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
