//! `report`: HTML/Markdown report of a finished scan.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use fitfactor::report::{generate_from_run, ChiEffKind, Colormap, ReportOptions};

use super::Output;

/// Which χ_eff the χ_eff maps show.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ChiEffArg {
    /// Huerta et al. 2017's Eq. chi_eff, with the −38η(χ₁+χ₂)/113 term (Fig. spin_and_ecc): the
    /// reduced spin χ_PN of Ajith 2011 (`seed`, the name of earlier versions, is accepted).
    #[value(name = "chi-pn", alias = "seed")]
    ChiPn,
    /// The mass-weighted (m₁χ₁ + m₂χ₂)/M.
    Standard,
}

#[derive(Args, Debug)]
pub struct ReportCmd {
    /// Run directory of a finished or merged scan (results.ffr, summary.json), or its results.ffr.
    pub run: PathBuf,
    /// Report directory (default: RUN/report).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Colour map of the FF maps: viridis, magma, inferno, plasma, gray, rdbu (add _r to reverse).
    #[arg(long, default_value = "viridis", value_parser = parse_colormap)]
    pub colormap: Colormap,
    /// Floor of the FF colour scale (default: the lowest FF rounded down to 0.05).
    #[arg(long)]
    pub ff_min: Option<f64>,
    /// Colour map of the χ_eff maps (diverging, χ_eff = 0 in the middle).
    #[arg(long, default_value = "rdbu", value_parser = parse_colormap)]
    pub chi_colormap: Colormap,
    /// Which χ_eff of the best templates to map.
    #[arg(long, value_enum, default_value = "chi-pn")]
    pub chi_eff: ChiEffArg,
    /// Total-mass bin edges in M☉, increasing, comma-separated (the last bin is open).
    #[arg(long, value_delimiter = ',', default_value = "0,15,30,45,70,100")]
    pub mass_bins: Vec<f64>,
    /// Another run of the same injections (e.g. with non-spinning templates) to compare with,
    /// injection by injection: FF gain per e0, and the part of it that comes with eccentricity.
    /// Or a run of the same systems with another injection family (e.g. `ax` beside
    /// `axPhenomD`): FF and FF(e0) − FF(0) per system, side by side.
    #[arg(long, value_name = "RUN")]
    pub compare: Option<PathBuf>,
    /// Name of this run's injections in the tables (default: the family summary.json records).
    #[arg(long)]
    pub label: Option<String>,
    /// Name of the compared run's injections (default: the family its summary.json records).
    #[arg(long, requires = "compare")]
    pub compare_label: Option<String>,
}

fn parse_colormap(s: &str) -> Result<Colormap, String> {
    s.parse()
}

impl ReportCmd {
    /// The report's typed options.
    pub fn options(&self, force: bool) -> ReportOptions {
        ReportOptions {
            colormap: self.colormap,
            ff_min: self.ff_min,
            chi_colormap: self.chi_colormap,
            chi_eff: match self.chi_eff {
                ChiEffArg::ChiPn => ChiEffKind::ChiPn,
                ChiEffArg::Standard => ChiEffKind::MassWeighted,
            },
            mass_bins: self.mass_bins.clone(),
            compare: self.compare.clone(),
            label: self.label.clone(),
            compare_label: self.compare_label.clone(),
            force,
        }
    }
}

pub fn run(c: ReportCmd, out: Output) -> Result<()> {
    let opts = c.options(out.force);
    let rep = generate_from_run(&c.run, c.out.as_deref(), &opts)
        .with_context(|| format!("writing the report of {}", c.run.display()))?;
    let t = &rep.tables;
    for w in t.notes.iter().filter(|n| n.contains("impossible")) {
        eprintln!("warning: {w}");
    }
    if out.json {
        let per_e0: Vec<_> = t
            .per_e0
            .iter()
            .map(|g| {
                serde_json::json!({"e0": g.e0, "label": g.e0_label, "n_injections": g.n_injections,
                    "n_skipped": g.n_skipped, "effective_ff": g.effective_ff,
                    "signal_recovery_fraction": g.signal_recovery_fraction, "ff_min": g.ff_min, "ff_median": g.ff_median})
            })
            .collect();
        let systems: Vec<_> = t
            .systems
            .iter()
            .map(|s| {
                serde_json::json!({"name": s.name,
                    "ff": s.rows.iter().map(|r| serde_json::json!({"e0": r.e0, "ff": r.fitting_factor,
                        "injection_index": r.injection_index, "distance_msun": r.distance_msun})).collect::<Vec<_>>(),
                    "largest_e0_with_ff_at_least": s.largest_e0_with_ff_at_least})
            })
            .collect();
        println!(
            "{}",
            serde_json::json!({
                "out_dir": rep.out_dir,
                "index_html": rep.index_html,
                "report_md": rep.report_md,
                "tables_json": rep.tables_json,
                "png": rep.pictures.iter().map(|p| &p.png).collect::<Vec<_>>(),
                "svg": rep.pictures.iter().map(|p| &p.svg).collect::<Vec<_>>(),
                "n_injections": t.overall.n_injections,
                "n_skipped": t.overall.n_skipped,
                "effective_ff": t.overall.effective_ff,
                "per_e0": per_e0,
                "systems": systems,
                "seed_comparison": t.paper_comparison.iter().map(|c| serde_json::json!({"system": c.system,
                    "e0": c.e0, "seed_ff": c.paper_ff, "ff": c.row.as_ref().and_then(|r| r.fitting_factor),
                    "difference": c.difference})).collect::<Vec<_>>(),
            })
        );
    } else if !out.quiet {
        for f in fitfactor::report::html::findings(t) {
            println!("- {f}");
        }
        println!(
            "report in {} ({}, {}, {} and {} pictures as PNG + SVG)",
            rep.out_dir.display(),
            fitfactor::report::INDEX_HTML,
            fitfactor::report::REPORT_MD,
            fitfactor::report::TABLES_JSON,
            rep.pictures.len()
        );
    }
    Ok(())
}
