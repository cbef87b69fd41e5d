//! Reports of finished scans: `fitfactor report results/RUN` turns a run's result files into a
//! self-contained HTML page (`index.html`, pictures embedded as data URIs), a Markdown summary
//! (`report.md`), PNG and SVG pictures, and `tables.json` with the numbers of every table.
//!
//! The report reads result files and never recomputes physics: every number comes from the
//! [`InjectionResult`](crate::campaign::results::InjectionResult) records (through
//! [`Summary::of`](crate::campaign::results::Summary::of) for the signal recovery fraction and the
//! effective FF) and the run's identity and `summary.json`.
//!
//! - [`tables`]: the numbers (per e0, per total-mass bin, the paper's GW150914-/GW151226-like
//!   statements and quoted FFs, distributions, skipped injections, metadata).
//! - [`figures`]: which pictures, from those numbers and records; [`plots`] draws them.
//! - [`html`]: the page and the Markdown.
//! - [`colormap`]: the colour scales (`--colormap`).

pub mod colormap;
pub mod figures;
pub mod html;
pub mod markdown;
pub mod model_maps;
pub mod plots;
pub mod tables;

use std::path::{Path, PathBuf};

use thiserror::Error;

pub use colormap::Colormap;
pub use plots::Picture;
pub use tables::Tables;

use crate::campaign::results::ScanResults;
use crate::campaign::scan::{RESULTS_FILE, SUMMARY_JSON};
use crate::error::FormatError;

/// File names in the report directory.
pub const INDEX_HTML: &str = "index.html";
pub const REPORT_MD: &str = "report.md";
pub const TABLES_JSON: &str = "tables.json";

/// Faults of report generation.
#[derive(Debug, Error)]
pub enum ReportError {
    #[error("{path}: {message}")]
    Input { path: String, message: String },
    #[error(transparent)]
    Format(#[from] FormatError),
    #[error("cannot write {path}: {source}")]
    Io { path: String, source: std::io::Error },
    #[error("picture {name}: {message}")]
    Plot { name: String, message: String },
    #[error("invalid report option: {0}")]
    Option(String),
}

/// Which χ_eff of the best templates the χ_eff maps show.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ChiEffKind {
    /// Huerta et al. 2017's Eq. chi_eff, (m₁χ₁ + m₂χ₂)/M − (38η/113)(χ₁ + χ₂) (Fig. spin_and_ecc):
    /// the reduced spin χ_PN of Ajith 2011 (arXiv:1107.1267, Eq. 5.9).
    ChiPn,
    /// The mass-weighted (m₁χ₁ + m₂χ₂)/M.
    MassWeighted,
}

/// Settings of a report.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReportOptions {
    /// Colour map of the FF maps (and of the per-e0 line colours).
    pub colormap: Colormap,
    /// Floor of the FF colour scale; `None`: the lowest FF rounded down to 0.05 (at most 0.95).
    pub ff_min: Option<f64>,
    /// Colour map of the χ_eff maps (a diverging one: χ_eff = 0 in its middle).
    pub chi_colormap: Colormap,
    pub chi_eff: ChiEffKind,
    /// Total-mass bin edges in M☉, increasing; the last bin is open.
    pub mass_bins: Vec<f64>,
    /// Another run of the same injections to compare with, injection by injection (e.g. the
    /// non-spinning bank's run beside an aligned-spin one), or of the same systems with another
    /// injection family (axPhenomD beside ax).
    pub compare: Option<PathBuf>,
    /// Name of this run's injections in the tables (default: the family recorded in summary.json,
    /// e.g. axPhenomD).
    pub label: Option<String>,
    /// Name of the compared run's injections (default: its recorded family).
    pub compare_label: Option<String>,
    /// Write into an output directory that holds files a report does not write (they are left
    /// alone); without it such a directory is refused. (How to run, not what to report: not part
    /// of a campaign's recorded configuration.)
    #[serde(skip)]
    pub force: bool,
}

impl Default for ReportOptions {
    fn default() -> Self {
        Self {
            colormap: Colormap::VIRIDIS,
            ff_min: None,
            chi_colormap: Colormap::RDBU,
            chi_eff: ChiEffKind::ChiPn,
            mass_bins: tables::DEFAULT_MASS_BINS.to_vec(),
            compare: None,
            label: None,
            compare_label: None,
            force: false,
        }
    }
}

/// Whether `name` is a file a report writes: its pages and tables, and its pictures (PNG + SVG).
pub(crate) fn is_report_file(name: &str) -> bool {
    [INDEX_HTML, REPORT_MD, TABLES_JSON].contains(&name) || name.ends_with(".png") || name.ends_with(".svg")
}

impl ReportOptions {
    pub fn validate(&self) -> Result<(), ReportError> {
        if let Some(f) = self.ff_min {
            if !(0.0..1.0).contains(&f) {
                return Err(ReportError::Option(format!("--ff-min {f} must lie in [0, 1)")));
            }
        }
        if self.mass_bins.is_empty() {
            return Err(ReportError::Option("at least one total-mass bin edge is needed".into()));
        }
        if self.mass_bins.iter().any(|m| !m.is_finite() || *m < 0.0) {
            return Err(ReportError::Option(format!("mass bin edges {:?} must be finite and ≥ 0", self.mass_bins)));
        }
        if self.mass_bins.windows(2).any(|w| !(w[1] > w[0])) {
            return Err(ReportError::Option(format!("mass bin edges {:?} must increase", self.mass_bins)));
        }
        Ok(())
    }
}

/// A finished run as the report sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct RunData {
    /// The run directory.
    pub dir: PathBuf,
    pub results: ScanResults,
    /// From summary.json (`None`: absent, or null as after a merge).
    pub wall_time_s: Option<f64>,
    pub pairs_per_s: Option<f64>,
    /// The injection family from summary.json (`None`: not recorded, as by versions before it
    /// was, or after a merge), or the name the report was told to use.
    pub injection_approximant: Option<String>,
    /// The template families (approximant from f_lower) summary.json lists: more than one for
    /// a PyCBC or sbank bank that mixes them (empty: not recorded, as before it was, or after a merge).
    pub template_families: Vec<String>,
    /// Problems with summary.json, reported in the notes.
    pub warnings: Vec<String>,
}

impl RunData {
    /// Read a run: `path` is the run directory (holding results.ffr and summary.json) or its
    /// results.ffr file.
    pub fn load(path: &Path) -> Result<Self, ReportError> {
        let (dir, results_path) = if path.is_dir() {
            (path.to_path_buf(), path.join(RESULTS_FILE))
        } else {
            (path.parent().map(Path::to_path_buf).unwrap_or_default(), path.to_path_buf())
        };
        if !results_path.exists() {
            return Err(ReportError::Input {
                path: results_path.display().to_string(),
                message: format!("no {RESULTS_FILE}: is this a finished (or merged) scan's directory?"),
            });
        }
        let results = ScanResults::read(&results_path)?;
        let mut run = RunData {
            dir: dir.clone(),
            results,
            wall_time_s: None,
            pairs_per_s: None,
            injection_approximant: None,
            template_families: Vec::new(),
            warnings: Vec::new(),
        };
        let summary_path = dir.join(SUMMARY_JSON);
        match crate::io::read_input_text(&summary_path) {
            Err(_) => run.warnings.push(format!("{SUMMARY_JSON} not found: wall time and pairs/s are not known")),
            Ok(text) => match serde_json::from_str::<serde_json::Value>(&text) {
                Err(e) => run.warnings.push(format!("{SUMMARY_JSON} is not valid JSON ({e}): ignored")),
                Ok(v) => {
                    run.wall_time_s = v.get("wall_time_s").and_then(serde_json::Value::as_f64);
                    run.pairs_per_s = v.get("pairs_per_s").and_then(serde_json::Value::as_f64);
                    run.injection_approximant =
                        v.get("injection_approximant").and_then(serde_json::Value::as_str).map(str::to_string);
                    if let Some(families) = v.get("template_families").and_then(serde_json::Value::as_array) {
                        run.template_families = families
                            .iter()
                            .filter_map(|f| {
                                let a = f.get("approximant")?.as_str()?;
                                let fl = f.get("f_lower_hz")?.as_f64()?;
                                Some(format!("{a} from {fl} Hz"))
                            })
                            .collect();
                    }
                    let n = v.pointer("/summary/n_injections").and_then(serde_json::Value::as_u64);
                    if n.is_some_and(|n| n as usize != run.results.results.len()) {
                        run.warnings.push(format!(
                            "{SUMMARY_JSON} counts {} injections, {RESULTS_FILE} holds {}: the tables use {RESULTS_FILE}",
                            n.unwrap_or(0),
                            run.results.results.len()
                        ));
                    }
                    if v.get("identity")
                        .is_some_and(|id| serde_json::to_value(&run.results.identity).is_ok_and(|mine| mine != *id))
                    {
                        run.warnings.push(format!("{SUMMARY_JSON}'s identity differs from {RESULTS_FILE}'s"));
                    }
                }
            },
        }
        run.warnings.extend(impossible_values(&run.results));
        Ok(run)
    }
}

/// One warning per injection whose recorded numbers cannot come from a scan: an eccentricity
/// outside [0, 1) or a non-positive mass; for a recovered one also a fitting factor or runner-up
/// overlap outside [0, 1] (overlaps of normalised signals; 1e-9 allowed for rounding) or not
/// finite, a non-finite or non-positive σ, non-finite t_c or φ_c, a template with a non-positive
/// mass or |χ| > 1, |χ_eff| > 1. The report still shows them, flagged.
pub fn impossible_values(results: &ScanResults) -> Vec<String> {
    let mut out = Vec::new();
    for r in &results.results {
        let mut problems = Vec::new();
        if !(0.0..1.0).contains(&r.eccentricity) {
            problems.push(format!("eccentricity {}", r.eccentricity));
        }
        if !(r.mass1 > 0.0 && r.mass2 > 0.0 && r.mass1.is_finite() && r.mass2.is_finite()) {
            problems.push(format!("masses {}, {}", r.mass1, r.mass2));
        }
        let Some(x) = r.recovery() else {
            if !problems.is_empty() {
                out.push(format!(
                    "injection {}: impossible {}: the results file was damaged or edited",
                    r.injection_index,
                    problems.join(", ")
                ));
            }
            continue;
        };
        let overlap_ok = |v: f64| (0.0..=1.0 + 1e-9).contains(&v);
        if !overlap_ok(x.fitting_factor) {
            problems.push(format!("fitting factor {}", x.fitting_factor));
        }
        if let Some(v) = x.fitting_factor_refined.filter(|v| !overlap_ok(*v)) {
            problems.push(format!("refined fitting factor {v}"));
        }
        if !(x.sigma_signal > 0.0 && x.sigma_signal.is_finite()) {
            problems.push(format!("sigma {}", x.sigma_signal));
        }
        if !(x.chi_eff.abs() <= 1.0) {
            problems.push(format!("chi_eff {}", x.chi_eff));
        }
        if !overlap_ok(x.runner_up_overlap) {
            problems.push(format!("runner-up overlap {}", x.runner_up_overlap));
        }
        if !(x.t_c_s.is_finite() && x.phi_c_rad.is_finite()) {
            problems.push(format!("t_c {} s, phi_c {} rad", x.t_c_s, x.phi_c_rad));
        }
        for t in [Some(x.template), x.template_refined].into_iter().flatten() {
            if t.validate().is_err() {
                problems.push(format!(
                    "template (mass1 {}, mass2 {}, spin1z {}, spin2z {})",
                    t.mass1, t.mass2, t.spin1z, t.spin2z
                ));
            }
        }
        if !problems.is_empty() {
            out.push(format!(
                "injection {}: impossible {} (a fitting factor lies in [0, 1], sigma > 0, |chi_eff| <= 1): the results \
                 file was damaged or edited",
                r.injection_index,
                problems.join(", ")
            ));
        }
    }
    out
}

/// What a report wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportOutput {
    pub out_dir: PathBuf,
    pub index_html: PathBuf,
    pub report_md: PathBuf,
    pub tables_json: PathBuf,
    pub pictures: Vec<Picture>,
    pub tables: Tables,
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<(), ReportError> {
    crate::io::output::write_atomic(path, bytes).map_err(|e| match e {
        crate::FormatError::Io { source, .. } => ReportError::Io { path: path.display().to_string(), source },
        other => ReportError::Io { path: path.display().to_string(), source: std::io::Error::other(other.to_string()) },
    })
}

/// Write the report of `run` into `out_dir` (created if needed).
pub fn generate(run: &RunData, out_dir: &Path, opts: &ReportOptions) -> Result<ReportOutput, ReportError> {
    opts.validate()?;
    if run.results.results.is_empty() {
        return Err(ReportError::Input {
            path: run.dir.display().to_string(),
            message: "the run has no results".into(),
        });
    }
    // locked while the report is written; a report's own files are replaced, other files refused
    // unless forced (a run directory in use by a scan is refused by its lock)
    let claim = crate::io::output::ClaimOptions { resume: true, force: opts.force };
    let _dir = crate::io::output::RunDirectory::claim_with(out_dir, &is_report_file, &|_| false, claim)?;
    let relabel = |mut r: RunData, label: &Option<String>| {
        if label.is_some() {
            r.injection_approximant.clone_from(label);
        }
        r
    };
    let other = opts.compare.as_deref().map(RunData::load).transpose()?.map(|o| relabel(o, &opts.compare_label));
    let labelled;
    let run = if opts.label.is_some() {
        labelled = relabel(run.clone(), &opts.label);
        &labelled
    } else {
        run
    };
    let mut tables = tables::build(run, &opts.mass_bins, other.as_ref());
    if let Some(o) = &other {
        tables.notes.extend(o.warnings.iter().map(|w| format!("compared run: {w}")));
    }
    tables.notes.extend(run.warnings.iter().cloned());
    let pictures = figures::render_all(run, &tables, opts, out_dir)?;
    let tables_json = out_dir.join(TABLES_JSON);
    write_file(&tables_json, serde_json::to_string_pretty(&tables).expect("JSON of plain data").as_bytes())?;
    let report_md = out_dir.join(REPORT_MD);
    write_file(&report_md, markdown::markdown(&tables, &pictures, opts).as_bytes())?;
    let index_html = out_dir.join(INDEX_HTML);
    write_file(&index_html, html::page(&tables, &pictures, opts)?.as_bytes())?;
    Ok(ReportOutput { out_dir: out_dir.to_path_buf(), index_html, report_md, tables_json, pictures, tables })
}

/// [`RunData::load`] then [`generate`]; `out_dir` defaults to `RUN/report`.
pub fn generate_from_run(
    run_path: &Path,
    out_dir: Option<&Path>,
    opts: &ReportOptions,
) -> Result<ReportOutput, ReportError> {
    let run = RunData::load(run_path)?;
    let out = out_dir.map(Path::to_path_buf).unwrap_or_else(|| run.dir.join("report"));
    generate(&run, &out, opts)
}
