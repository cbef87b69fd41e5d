//! `fitfactor strain`: an injection set in one detector's data, as PyCBC's `InjectionSet.apply`
//! adds it to a zero series.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use fitfactor::detector::DetectorName;
use fitfactor::injection::apply::{apply, target_grid};
use fitfactor::injection::InjectionSet;
use fitfactor::io::text::write_columns;

use super::Output;

#[derive(Args, Debug)]
pub struct StrainCmd {
    /// Injection set with sky positions (ra, dec, tc): native, CSV, or PyCBC HDF5 (`hdf5` feature).
    #[arg(long, visible_alias = "injection-file")]
    pub injections: PathBuf,
    /// Detector: H1, L1 or V1.
    #[arg(long, default_value = "H1")]
    pub detector: String,
    /// GPS time of the first sample, s.
    #[arg(long)]
    pub gps_start_time: f64,
    /// Length of the data, s.
    #[arg(long)]
    pub duration: f64,
    /// Sample rate of the data, Hz.
    #[arg(long, default_value_t = 4096.0)]
    pub sample_rate: f64,
    /// Write the columns `t h` here instead of standard output.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(c: StrainCmd, out: Output) -> Result<()> {
    fitfactor::input::positive("--sample-rate (Hz)", c.sample_rate)?;
    fitfactor::input::positive("--duration (s)", c.duration)?;
    fitfactor::input::check_memory(
        format_args!("{} s of data at {} Hz", c.duration, c.sample_rate),
        (c.duration * c.sample_rate).ceil().min(u128::MAX as f64) as u128,
        64,
        "; shorten --duration or lower --sample-rate",
    )?;
    if let Some(o) = &c.out {
        super::check_output_file(o, &[c.injections.as_path()], out)?;
    }
    let detector: DetectorName = c.detector.parse()?;
    let set = InjectionSet::read(&c.injections)?;
    let grid = target_grid(c.gps_start_time, c.duration, c.sample_rate)?;
    let data = apply(&set, detector, &grid).with_context(|| format!("{} in {detector}", c.injections.display()))?;
    let t0 = grid.start.to_seconds();
    let rows = data.iter().enumerate().map(|(j, h)| vec![t0 + j as f64 * grid.delta_t_s, *h]);
    if !(out.json && c.out.is_none()) {
        write_columns(c.out.as_deref(), &format!("t [GPS s]  h ({detector})"), rows)?;
    }
    if out.json {
        let peak = data.iter().fold(0.0f64, |m, h| m.max(h.abs()));
        println!(
            "{}",
            serde_json::json!({"detector": detector.prefix(), "n_samples": data.len(), "n_injections": set.len(),
                "peak_abs_strain": peak, "out": c.out})
        );
    }
    Ok(())
}
