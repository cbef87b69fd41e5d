//! `ecc-map` and `cycles`: model maps of the ax inspiral over (m1, m2), as CSV and pictures.

use fitfactor::io::csv::CsvWriter;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use fitfactor::report::model_maps::{plane_map, PlaneMapLabels, PlaneValue};
use fitfactor::waveform::ax::maps::{cycles_to_isco, residual_eccentricity_at_isco};
use fitfactor::waveform::ax::radiation::QuasiCircularCorrections;
use rayon::prelude::*;

use super::{mass_pairs as pairs, Output};

#[derive(Args, Debug)]
pub struct EccMapCmd {
    /// Component masses on both axes, M☉.
    #[arg(long, value_delimiter = ',', default_value = "5,7.5,10,15,20,25,30,35,40,45,50")]
    pub masses: Vec<f64>,
    /// Eccentricities e0 at --f-ecc, one panel each.
    #[arg(long, value_delimiter = ',', default_value = "0.1,0.2,0.4")]
    pub eccentricity: Vec<f64>,
    /// GW frequency at which e0 is given and the evolution starts, Hz.
    #[arg(long, default_value_t = 15.0)]
    pub f_ecc: f64,
    /// Output folder: ecc_map.csv, ecc_map.png, ecc_map.svg.
    #[arg(long, default_value = "results/model_maps")]
    pub out: PathBuf,
}

pub fn run_ecc_map(c: EccMapCmd, out: Output) -> Result<()> {
    std::fs::create_dir_all(&c.out)?;
    let jobs: Vec<(f64, f64, f64)> =
        c.eccentricity.iter().flat_map(|&e| pairs(&c.masses).into_iter().map(move |(a, b)| (e, a, b))).collect();
    let values: Vec<_> = jobs
        .par_iter()
        .map(|&(e, a, b)| residual_eccentricity_at_isco(a, b, e, c.f_ecc).map_err(|x| x.to_string()))
        .collect();
    let mut csv = CsvWriter::new(
        &[format!(
            "residual eccentricity e_t at the ISCO frequency (seed Eq. final_gwf) of the ax inspiral, e0 at {} Hz",
            c.f_ecc
        )],
        &["mass1", "mass2", "e0", "e_isco", "error"],
    );
    let mut rows = Vec::new();
    for (&(e, a, b), v) in jobs.iter().zip(&values) {
        match v {
            Ok(x) => csv.row([a.to_string(), b.to_string(), e.to_string(), format!("{x:.6}"), String::new()]),
            Err(m) => csv.row([a.to_string(), b.to_string(), e.to_string(), String::new(), m.clone()]),
        }
        rows.push(PlaneValue {
            panel: format!("e0 = {e} at {} Hz", c.f_ecc),
            mass1: a,
            mass2: b,
            value: v.clone().ok(),
        });
    }
    fitfactor::io::output::write_atomic(&c.out.join("ecc_map.csv"), &csv.into_bytes())?;
    let labels = PlaneMapLabels {
        name: "ecc_map",
        title: "Residual eccentricity at the ISCO frequency",
        colorbar: "e_t at f_ISCO",
        caption: "Eccentricity of the ax inspiral where its GW frequency reaches the ISCO estimate of seed Eq. \
                  final_gwf (seed Fig. mer_ecc_15hz_3pn), one panel per initial eccentricity.",
    };
    let pic = plane_map(&rows, &labels, &c.out)?;
    let max = values.iter().filter_map(|v| v.as_ref().ok()).copied().fold(0.0, f64::max);
    report(&out, &pic.png, rows.len(), max, "largest e_ISCO")
}

#[derive(Args, Debug)]
pub struct CyclesCmd {
    /// Component masses on both axes, M☉.
    #[arg(long, value_delimiter = ',', default_value = "5,7.5,10,15,20,25,30,35,40,45,50")]
    pub masses: Vec<f64>,
    /// Lower GW frequency, Hz.
    #[arg(long, default_value_t = 15.0)]
    pub f_lower: f64,
    /// Output folder: cycles.csv, cycles.png, cycles.svg.
    #[arg(long, default_value = "results/model_maps")]
    pub out: PathBuf,
}

pub fn run_cycles(c: CyclesCmd, out: Output) -> Result<()> {
    std::fs::create_dir_all(&c.out)?;
    let ps = pairs(&c.masses);
    let values: Vec<_> = ps
        .par_iter()
        .map(|&(a, b)| {
            let n35 = cycles_to_isco(a, b, c.f_lower, QuasiCircularCorrections::ThreePointFivePn)?;
            let n6 = cycles_to_isco(a, b, c.f_lower, QuasiCircularCorrections::SixPn)?;
            Ok::<_, fitfactor::error::WaveformError>((n35, n6))
        })
        .collect();
    let mut csv = CsvWriter::new(
        &[format!(
            "GW cycles of the e0 = 0 ax inspiral from {} Hz to x = 1/6: 3.5PN (Eq. def_35pn) and 6PN (Eq. dxdtT4_byho)",
            c.f_lower
        )],
        &["mass1", "mass2", "cycles_3p5pn", "cycles_6pn", "difference", "error"],
    );
    let mut rows = Vec::new();
    for (&(a, b), v) in ps.iter().zip(&values) {
        match v {
            Ok((n35, n6)) => csv.row([
                a.to_string(),
                b.to_string(),
                format!("{n35:.3}"),
                format!("{n6:.3}"),
                format!("{:.3}", n35 - n6),
                String::new(),
            ]),
            Err(e) => {
                csv.row([a.to_string(), b.to_string(), String::new(), String::new(), String::new(), e.to_string()])
            }
        }
        let v = v.as_ref().ok();
        rows.push(PlaneValue { panel: "N(3.5PN) − N(6PN)".into(), mass1: a, mass2: b, value: v.map(|(x, y)| x - y) });
        rows.push(PlaneValue { panel: "N(6PN)".into(), mass1: a, mass2: b, value: v.map(|x| x.1) });
    }
    fitfactor::io::output::write_atomic(&c.out.join("cycles.csv"), &csv.into_bytes())?;
    // two quantities of different scale: one picture each
    for (name, panel, bar) in
        [("cycles_difference", "N(3.5PN) − N(6PN)", "ΔN (GW cycles)"), ("cycles_6pn", "N(6PN)", "GW cycles to x = 1/6")]
    {
        let sub: Vec<PlaneValue> = rows.iter().filter(|r| r.panel == panel).cloned().collect();
        let caption = format!(
            "GW cycles of the e0 = 0 ax inspiral from {} Hz to x = 1/6 (seed Fig. cycles_15hz): {panel}.",
            c.f_lower
        );
        let labels = PlaneMapLabels { name, title: panel, colorbar: bar, caption: &caption };
        plane_map(&sub, &labels, &c.out)?;
    }
    let max = values.iter().filter_map(|v| v.as_ref().ok()).map(|(a, b)| a - b).fold(0.0, f64::max);
    report(&out, &c.out.join("cycles_difference.png"), ps.len(), max, "largest cycle difference")
}

fn report(out: &Output, png: &std::path::Path, n: usize, max: f64, what: &str) -> Result<()> {
    if out.json {
        println!("{}", serde_json::json!({"picture": png, "points": n, "max": max}));
    } else if !out.quiet {
        println!("{n} points, {what} {max:.4} -> {}", png.display());
    }
    Ok(())
}
