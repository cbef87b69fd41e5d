use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::Args;
use fitfactor::io::text::write_columns;

use super::{Output, PsdArgs};

#[derive(Args, Debug)]
pub struct PsdCmd {
    #[command(flatten)]
    pub psd: PsdArgs,
    /// Lowest frequency in Hz.
    #[arg(long, default_value_t = 10.0)]
    pub f_lower: f64,
    /// Highest frequency in Hz.
    #[arg(long, default_value_t = 4096.0)]
    pub f_upper: f64,
    /// Frequency spacing in Hz.
    #[arg(long, default_value_t = 0.25)]
    pub delta_f: f64,
    /// Write the two columns here instead of standard output.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the model names --psd accepts, one per line (with --json: a JSON array), and exit.
    #[arg(long)]
    pub list: bool,
}

pub fn run(c: PsdCmd, out: Output) -> Result<()> {
    if c.list {
        if out.json {
            println!("{}", serde_json::to_string(fitfactor::psd::PSD_NAMES)?);
        } else {
            println!("{}", fitfactor::psd::PSD_NAMES.join("\n"));
        }
        return Ok(());
    }
    fitfactor::input::positive("--delta-f (Hz)", c.delta_f)?;
    fitfactor::input::at_least("--f-lower (Hz)", c.f_lower, 0.0)?;
    if !(c.f_lower < c.f_upper) {
        bail!("--f-lower {} Hz must be below --f-upper {} Hz", c.f_lower, c.f_upper);
    }
    // two f64 columns per row, plus their text or JSON form
    let rows_needed = ((c.f_upper - c.f_lower) / c.delta_f).ceil() + 1.0;
    fitfactor::input::check_memory(
        format_args!("{rows_needed:.3e} PSD rows"),
        rows_needed.min(u128::MAX as f64) as u128,
        96,
        "; raise --delta-f or narrow [--f-lower, --f-upper]",
    )?;
    if let Some(o) = &c.out {
        super::check_output_file(o, &c.psd.input_files(), out)?;
    }
    let (spec, model) = c.psd.load()?;
    model.check_covers(c.f_lower, c.f_upper)?;
    let k0 = (c.f_lower / c.delta_f).ceil() as usize;
    let k1 = (c.f_upper / c.delta_f * (1.0 + 1e-14)).floor() as usize;
    let rows: Vec<Vec<f64>> = (k0..=k1)
        .map(|k| {
            let f = k as f64 * c.delta_f;
            vec![f, model.psd_unchecked(f)]
        })
        .collect();
    if out.json {
        let v = serde_json::json!({
            "psd": spec.label(),
            "delta_f_hz": c.delta_f,
            "f_hz": rows.iter().map(|r| r[0]).collect::<Vec<_>>(),
            "psd_per_hz": rows.iter().map(|r| r[1]).collect::<Vec<_>>(),
        });
        match &c.out {
            Some(p) => fitfactor::io::output::write_atomic(p, serde_json::to_string(&v)?.as_bytes())?,
            None => println!("{v}"),
        }
        return Ok(());
    }
    let header = format!("f [Hz]  S_n(f) [1/Hz]  ({})", spec.label());
    write_columns(c.out.as_deref(), &header, rows.into_iter())?;
    if let (Some(p), false) = (&c.out, out.quiet) {
        eprintln!("wrote {} ({} frequencies)", p.display(), k1 + 1 - k0);
    }
    Ok(())
}
