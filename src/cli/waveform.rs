use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::Args;
use fitfactor::filter::cutoff_bins;
use fitfactor::io::text::write_columns;
use fitfactor::waveform::ax::imr::{ax_waveform, AxImrOptions};
use fitfactor::waveform::ax::EdotVariant;
use fitfactor::waveform::conditioning::{ax_params, taylort4_params};
use fitfactor::waveform::quasicircular::{FdGrid, QuasiCircularGenerator};
use fitfactor::waveform::taylort4::taylort4_polarizations;
use fitfactor::waveform::{Approximant, BinaryParams};

use super::Output;

/// Source parameters with LAL/PyCBC names and defaults.
#[derive(Args, Debug, Clone)]
pub struct SourceArgs {
    /// LAL approximant name: IMRPhenomD, IMRPhenomXAS, TaylorF2, TaylorT4; or an eccentric family,
    /// ax (the seed's model) or axPhenomD (its e0 → 0 limit is IMRPhenomD).
    #[arg(long, default_value = "IMRPhenomD")]
    pub approximant: String,
    /// Mass of the first component in solar masses.
    #[arg(long)]
    pub mass1: f64,
    /// Mass of the second component in solar masses.
    #[arg(long)]
    pub mass2: f64,
    /// Dimensionless spin of the first component along L.
    #[arg(long, default_value_t = 0.0)]
    pub spin1z: f64,
    /// Dimensionless spin of the second component along L.
    #[arg(long, default_value_t = 0.0)]
    pub spin2z: f64,
    /// Luminosity distance in Mpc.
    #[arg(long, default_value_t = 1.0)]
    pub distance: f64,
    /// Inclination in rad.
    #[arg(long, default_value_t = 0.0)]
    pub inclination: f64,
    /// Orbital reference phase in rad.
    #[arg(long, default_value_t = 0.0)]
    pub coa_phase: f64,
    /// Starting GW frequency in Hz.
    #[arg(long, default_value_t = 15.0)]
    pub f_lower: f64,
    /// Reference frequency in Hz (default: f_lower).
    #[arg(long)]
    pub f_ref: Option<f64>,
    /// Orbital eccentricity at f_ecc (ax only).
    #[arg(long, default_value_t = 0.0)]
    pub eccentricity: f64,
    /// GW frequency at which the eccentricity is given, in Hz (ax only).
    #[arg(long, default_value_t = 14.0)]
    pub f_ecc: f64,
    /// Mean (periastron) anomaly at f_ecc in rad (ax only; PyCBC's `mean_per_ano`).
    #[arg(long, alias = "mean-anomaly", default_value_t = 0.0)]
    pub mean_per_ano: f64,
}

impl SourceArgs {
    pub fn params(&self) -> Result<(Approximant, BinaryParams)> {
        let approximant: Approximant = self.approximant.parse()?;
        let mut p = BinaryParams::new(self.mass1, self.mass2);
        p.spin1z = self.spin1z;
        p.spin2z = self.spin2z;
        p.distance = self.distance;
        p.inclination = self.inclination;
        p.coa_phase = self.coa_phase;
        p.f_lower = self.f_lower;
        p.f_ref = self.f_ref.unwrap_or(self.f_lower);
        p.eccentricity = self.eccentricity;
        p.f_ecc = self.f_ecc;
        p.mean_per_ano = self.mean_per_ano;
        Ok((approximant, p))
    }
}

#[derive(Args, Debug)]
pub struct WaveformCmd {
    #[command(flatten)]
    pub source: SourceArgs,
    /// Frequency spacing in Hz (frequency-domain approximants).
    #[arg(long, default_value_t = 0.0625)]
    pub delta_f: f64,
    /// Highest frequency in Hz (frequency-domain approximants).
    #[arg(long, default_value_t = 4096.0)]
    pub f_upper: f64,
    /// Sample rate in Hz (time-domain approximants).
    #[arg(long, default_value_t = fitfactor::waveform::conditioning::DEFAULT_SAMPLE_RATE_HZ)]
    pub sample_rate: f64,
    /// Write the columns here instead of standard output.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// ax and axPhenomD: the eccentricity evolution, `corrected` (Variant C, default) or `published`
    /// (Variant P, the ax code lineage that produced the paper's figures).
    #[arg(long, default_value = "corrected")]
    pub ecc_variant: String,
    /// ax: the inspiral alone (no merger-ringdown, no e ≤ 0.05 condition at attachment).
    #[arg(long)]
    pub inspiral_only: bool,
    /// ax: quasi-circular add-ons of the inspiral, `6pn` (Huerta et al. 2017 Eq. dxdtT4_byho, the default),
    /// `3.5pn` (Eq. def_35pn only), or the diagnostics `4.5pn-complete` and `6pn-complete4.5`
    /// (as for `ax-validate`); default 6pn.
    #[arg(long)]
    pub qc_corrections: Option<String>,
    /// ax, with --inspiral-only: stop the inspiral at this separation r/M (default 4.9).
    #[arg(long, requires = "inspiral_only")]
    pub r_end: Option<f64>,
}

/// Write an eccentric family's polarisations (unless only JSON to stdout is asked for), its
/// warnings, and with --json the summary with the family's own fields `extra`.
fn render_eccentric(
    c: &WaveformCmd,
    out: Output,
    name: &str,
    (hp, hc): (&fitfactor::series::TimeSeries, &fitfactor::series::TimeSeries),
    warnings: &[String],
    start: std::time::Instant,
    extra: serde_json::Value,
) -> Result<()> {
    let generation_s = start.elapsed().as_secs_f64();
    if !(out.json && c.out.is_none()) {
        let rows = (0..hp.data.len()).map(|j| vec![hp.time_s(j), hp.data[j], hc.data[j]]);
        write_columns(c.out.as_deref(), &format!("t [s]  h+  hx  ({name}; t = 0 at f_lower)"), rows)?;
    }
    if !out.quiet {
        for warning in warnings {
            eprintln!("warning: {warning}");
        }
    }
    if out.json {
        let mut j = serde_json::json!({"approximant": name, "domain": "time", "generation_s": generation_s,
            "duration_s": hp.duration_s(), "n_samples": hp.data.len(), "warnings": warnings});
        if let (Some(m), serde_json::Value::Object(e)) = (j.as_object_mut(), extra) {
            m.extend(e);
        }
        println!("{j}");
    }
    Ok(())
}

/// The `--ecc-variant` of the eccentric families' ė.
fn edot_variant(name: &str) -> Result<EdotVariant> {
    Ok(match name {
        "corrected" => EdotVariant::Corrected,
        "published" => EdotVariant::Published,
        other => bail!("--ecc-variant must be corrected or published, not '{other}'"),
    })
}

pub fn run(c: WaveformCmd, out: Output) -> Result<()> {
    if let Some(o) = &c.out {
        super::check_output_file(o, &[], out)?;
    }
    let (approximant, p) = c.source.params()?;
    if !approximant.is_frequency_domain() {
        fitfactor::input::positive("--sample-rate (Hz)", c.sample_rate)?;
    }
    fitfactor::waveform::conditioning::check_params(approximant, &p, c.sample_rate)?;
    if approximant != Approximant::Ax && (c.qc_corrections.is_some() || c.r_end.is_some() || c.inspiral_only) {
        // axPhenomD's inspiral terms and end are fixed by the family
        bail!(
            "--qc-corrections, --r-end and --inspiral-only are options of the ax model, not of {}",
            approximant.name()
        );
    }
    if !approximant.is_eccentric() && c.ecc_variant != "corrected" {
        bail!("--ecc-variant is an option of the eccentric families (ax, axPhenomD), not of {}", approximant.name());
    }
    let start = std::time::Instant::now();
    match approximant {
        Approximant::IMRPhenomD | Approximant::IMRPhenomXAS | Approximant::TaylorF2 => {
            fitfactor::input::positive("--delta-f (Hz)", c.delta_f)?;
            fitfactor::input::positive("--f-upper (Hz)", c.f_upper)?;
            let bins = (c.f_upper / c.delta_f).floor() + 2.0;
            fitfactor::input::check_memory(
                format_args!("{bins:.3e} frequency bins"),
                bins.min(u128::MAX as f64) as u128,
                2 * 16 + 96,
                "; raise --delta-f or lower --f-upper",
            )?;
            let n_bins = bins as usize;
            let band = cutoff_bins(p.f_lower, Some(c.f_upper), c.delta_f, n_bins)?;
            let grid = FdGrid::new(c.delta_f, n_bins, fitfactor::filter::Band { k_upper: band.k_upper + 1, ..band })?;
            let generator = QuasiCircularGenerator::new(approximant, &grid)?;
            let (hp, hc) = generator.generate_full(&p)?;
            let generation_s = start.elapsed().as_secs_f64();
            let rows = grid
                .band
                .range()
                .map(|k| vec![k as f64 * c.delta_f, hp.data[k].re, hp.data[k].im, hc.data[k].re, hc.data[k].im]);
            if out.json && c.out.is_none() {
                println!(
                    "{}",
                    serde_json::json!({"approximant": approximant.name(), "domain": "frequency",
                        "delta_f_hz": c.delta_f, "n_bins": grid.band.len(), "generation_s": generation_s})
                );
                return Ok(());
            }
            write_columns(c.out.as_deref(), "f [Hz]  re(h+)  im(h+)  re(hx)  im(hx)  [strain/Hz]", rows)?;
            if out.json {
                println!(
                    "{}",
                    serde_json::json!({"approximant": approximant.name(), "domain": "frequency",
                        "delta_f_hz": c.delta_f, "n_bins": grid.band.len(), "generation_s": generation_s})
                );
            }
        }
        Approximant::TaylorT4 => {
            let (hp, hc) = taylort4_polarizations(&taylort4_params(&p, 1.0 / c.sample_rate)?)?;
            let generation_s = start.elapsed().as_secs_f64();
            let rows = (0..hp.data.len()).map(|j| vec![hp.time_s(j), hp.data[j], hc.data[j]]);
            if !(out.json && c.out.is_none()) {
                write_columns(c.out.as_deref(), "t [s]  h+  hx", rows)?;
            }
            if out.json {
                println!(
                    "{}",
                    serde_json::json!({"approximant": approximant.name(), "domain": "time",
                        "generation_s": generation_s, "duration_s": hp.duration_s(), "n_samples": hp.data.len()})
                );
            }
        }
        Approximant::Ax => {
            let mut a = ax_params(&p, c.sample_rate)?;
            a.edot_variant = edot_variant(&c.ecc_variant)?;
            a.qc_corrections = super::ax::parse_qc_corrections(c.qc_corrections.as_deref().unwrap_or("6pn"))?;
            if let Some(r_end) = c.r_end {
                a.r_end_m = r_end;
            }
            let opts = AxImrOptions { inspiral_only: c.inspiral_only, ..AxImrOptions::default() };
            let w = ax_waveform(&a, &opts)?;
            let extra = serde_json::json!({
                "eccentricity_at_attachment": w.attachment.map(|a| a.eccentricity),
                "time_at_attachment_s": w.attachment.map(|a| a.t_s),
                "r_attach_m": w.attachment.map(|a| a.r_over_m),
            });
            render_eccentric(&c, out, "ax", (&w.hplus, &w.hcross), &w.warnings, start, extra)?;
        }
        Approximant::AxPhenomD => {
            let mut a = ax_params(&p, c.sample_rate)?;
            a.edot_variant = edot_variant(&c.ecc_variant)?;
            let w = fitfactor::waveform::axphenomd::axphenomd_waveform(&a)?;
            let extra = serde_json::json!({ "join": w.join });
            render_eccentric(&c, out, "axPhenomD", (&w.hplus, &w.hcross), &w.warnings, start, extra)?;
        }
    }
    Ok(())
}
