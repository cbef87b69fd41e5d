//! Which pictures a report has, built from the tables and the result records.

use std::path::Path;

use plotters::prelude::{RGBColor, SeriesLabelPosition};

use super::html::mass;
use super::plots::{
    palette, render, Guide, LineFigure, MapFigure, MapMarker, MapPanel, MapPoint, MarkerShape, Picture, Series,
    GW150914_COLOR, GW151226_COLOR,
};
use super::tables::{e0_groups, ff_axis_floor, SystemKind, Tables, LARGEST_E0_THRESHOLDS, SYSTEMS};
use super::{ChiEffKind, ReportError, ReportOptions, RunData};
use crate::campaign::results::InjectionResult;

/// One colour per entry of [`SYSTEMS`], in its order (BBH 5+5, BBH 10+10, NSBH after the events).
const SYSTEM_COLORS: [RGBColor; SYSTEMS.len()] =
    [GW150914_COLOR, GW151226_COLOR, RGBColor(148, 103, 189), RGBColor(31, 100, 200), RGBColor(214, 39, 40)];

fn markers_m1m2() -> Vec<MapMarker> {
    SYSTEMS
        .iter()
        .zip(SYSTEM_COLORS)
        .filter(|(s, _)| s.kind == SystemKind::Event)
        .map(|(s, c)| MapMarker {
            label: format!("{} ({} + {} M☉)", s.name, s.mass1, s.mass2),
            x: s.mass1,
            y: s.mass2,
            color: c,
        })
        .collect()
}

fn markers_mq() -> Vec<MapMarker> {
    markers_m1m2().into_iter().map(|m| MapMarker { x: m.x + m.y, y: m.x / m.y, ..m }).collect()
}

fn ordered(r: &InjectionResult) -> (f64, f64) {
    (r.mass1.max(r.mass2), r.mass1.min(r.mass2))
}

/// Panels of one quantity over a plane, one per e0 group.
fn panels(
    res: &[InjectionResult],
    plane: impl Fn(&InjectionResult) -> (f64, f64),
    value: impl Fn(&InjectionResult) -> Option<f64>,
) -> Vec<MapPanel> {
    e0_groups(res)
        .iter()
        .map(|g| {
            let skipped = g.members.iter().filter(|&&i| res[i].recovery().is_none()).count();
            let title = if skipped > 0 {
                format!("{}  ({} injections, {} skipped)", g.label, g.members.len(), skipped)
            } else {
                format!("{}  ({} injections)", g.label, g.members.len())
            };
            let points = g
                .members
                .iter()
                .map(|&i| {
                    let (x, y) = plane(&res[i]);
                    MapPoint { x, y, value: value(&res[i]) }
                })
                .collect();
            MapPanel { title, points }
        })
        .collect()
}

fn e0_range(tables: &Tables) -> (f64, f64) {
    let e: Vec<f64> = tables.per_e0.iter().filter_map(|g| g.e0).collect();
    let lo = e.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = e.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let span = (hi - lo).max(0.05);
    (lo - 0.06 * span, lo + span * 1.06)
}

/// Draw every picture of the report into `dir`.
pub fn render_all(
    run: &RunData,
    tables: &Tables,
    opts: &ReportOptions,
    dir: &Path,
) -> Result<Vec<Picture>, ReportError> {
    let res = &run.results.results;
    let mut out = Vec::new();
    let auto_floor = ff_axis_floor(res);
    let floor = opts.ff_min.unwrap_or(auto_floor);
    let ff = |r: &InjectionResult| r.recovery().map(|x| x.reported_fitting_factor());
    let floor_note = match opts.ff_min {
        Some(f) => format!("colour scale [{f}, 1] (--ff-min)"),
        None => format!("colour scale [{floor:.2}, 1] (the lowest FF rounded down to 0.05; set with --ff-min)"),
    };
    let marker_note = "stars mark the GW150914-like (36 + 29 M☉, black) and GW151226-like (14.2 + 7.5 M☉, green) \
                       masses; grey crosses are skipped injections";

    let fig = MapFigure {
        title: "Fitting factor over the component masses".into(),
        x_label: "m₁ [M☉]".into(),
        y_label: "m₂ [M☉]".into(),
        colorbar_label: "fitting factor FF".into(),
        colormap: opts.colormap,
        lo: floor,
        hi: 1.0,
        panels: panels(res, ordered, ff),
        markers: markers_m1m2(),
    };
    out.push(render(
        &fig,
        dir,
        "ff_map_m1m2",
        "FF over (m₁, m₂), one panel per e0",
        &format!(
            "Fitting factor of each injection against the bank (seed Figs. nice_fig_v1–v3), m₁ ≥ m₂; cells for \
             grid injections, dots for off-grid or scattered ones; {floor_note}, {} colour map; {marker_note}.",
            opts.colormap
        ),
    )?);

    let fig = MapFigure {
        title: "Fitting factor over total mass and mass ratio".into(),
        x_label: "total mass M [M☉]".into(),
        y_label: "mass ratio q = m₁/m₂".into(),
        panels: panels(
            res,
            |r| {
                let (a, b) = ordered(r);
                (a + b, a / b)
            },
            ff,
        ),
        markers: markers_mq(),
        ..fig
    };
    out.push(render(
        &fig,
        dir,
        "ff_map_mq",
        "FF over (M, q), one panel per e0",
        &format!("As above over total mass and mass ratio q = m₁/m₂ ≥ 1; {floor_note}; {marker_note}."),
    )?);

    let chi = |r: &InjectionResult| {
        r.recovery().map(|x| match opts.chi_eff {
            ChiEffKind::ChiPn => x.reported_chi_pn(),
            ChiEffKind::MassWeighted => x.reported_chi_eff(),
        })
    };
    let chi_max = res.iter().filter_map(chi).map(f64::abs).fold(0.0, f64::max);
    // a non-spinning bank's templates all have χ_eff = 0: no map to draw (the report says so)
    let spinning = chi_max > 0.0;
    let chi_lim = ((chi_max / 0.05).ceil() * 0.05).clamp(0.05, 1.0);
    let (chi_name, chi_def) = match opts.chi_eff {
        ChiEffKind::ChiPn => ("χ_eff (seed Eq. chi_eff)", "the seed's Eq. chi_eff, (m₁χ₁ + m₂χ₂)/M − 38η(χ₁ + χ₂)/113"),
        ChiEffKind::MassWeighted => ("χ_eff = (m₁χ₁ + m₂χ₂)/M", "the mass-weighted (m₁χ₁ + m₂χ₂)/M"),
    };
    if spinning {
        let fig = MapFigure {
            title: "Effective spin of the best-matching templates".into(),
            x_label: "m₁ [M☉]".into(),
            y_label: "m₂ [M☉]".into(),
            colorbar_label: format!("{chi_name} of the best template"),
            colormap: opts.chi_colormap,
            lo: -chi_lim,
            hi: chi_lim,
            panels: panels(res, ordered, chi),
            markers: markers_m1m2(),
        };
        out.push(render(
            &fig,
            dir,
            "chi_eff_map_m1m2",
            "χ_eff of the best templates over (m₁, m₂)",
            &format!(
                "χ_eff of the template that recovered each injection (seed Fig. spin_and_ecc), {chi_def}; symmetric \
                 scale ±{chi_lim:.2}, {} colour map; {marker_note}.",
                opts.chi_colormap
            ),
        )?);
    }

    // FF against e0 for the systems the paper discusses.
    let mut series: Vec<Series> = Vec::new();
    let mut y_lo: f64 = 1.0;
    // systems whose rows are the same injections share one line (no line drawn over another)
    let mut drawn: Vec<(Vec<usize>, usize)> = Vec::new();
    for table in &tables.systems {
        let Some(k) = SYSTEMS.iter().position(|s| s.name == table.name) else { continue };
        let (spec, color) = (&SYSTEMS[k], SYSTEM_COLORS[k]);
        let pts: Vec<(f64, f64)> = table.rows.iter().filter_map(|r| r.fitting_factor.map(|f| (r.e0, f))).collect();
        y_lo = pts.iter().map(|p| p.1).fold(y_lo, f64::min);
        let name = format!("{} ({} + {} M☉)", spec.name, mass(spec.mass1), mass(spec.mass2));
        let injections: Vec<usize> = table.rows.iter().map(|r| r.injection_index).collect();
        let mut color = color;
        if let Some(&(_, at)) = drawn.iter().find(|(inj, _)| *inj == injections) {
            series[at].label = format!("{} = {name}: the same injections", series[at].label);
            color = series[at].color; // its quoted values in the colour of the line it shares
        } else if !pts.is_empty() {
            let near = table.rows.iter().all(|r| r.near);
            drawn.push((injections, series.len()));
            series.push(Series {
                label: format!("{name}{}", if near { "" } else { " — nearest injection not near at some e0" }),
                color,
                points: pts,
                line: true,
                width: 2,
                marker: MarkerShape::Dot,
            });
        }
        if !spec.paper_ff.is_empty() {
            y_lo = spec.paper_ff.iter().map(|p| p.1).fold(y_lo, f64::min);
            series.push(Series {
                label: format!("{} — seed's quoted FF", spec.name),
                color,
                points: spec.paper_ff.to_vec(),
                line: false,
                width: 1,
                marker: MarkerShape::Diamond,
            });
        }
    }
    let y0 = ((y_lo - 0.02) / 0.05).floor() * 0.05;
    let fig = LineFigure {
        title: "FF against e0 for the systems the seed paper discusses".into(),
        x_label: "eccentricity e0 at 14 Hz".into(),
        y_label: "fitting factor FF".into(),
        x_range: e0_range(tables),
        y_range: (y0.min(0.9), 1.005),
        series,
        guides: LARGEST_E0_THRESHOLDS
            .iter()
            .map(|&t| Guide { vertical: false, at: t, label: format!("FF = {t}") })
            .collect(),
        legend: SeriesLabelPosition::LowerLeft,
        width: 1000,
        height: 620,
    };
    out.push(render(
        &fig,
        dir,
        "ff_vs_e0_systems",
        "FF against e0: GW150914-like, GW151226-like, 10 + 10 M☉ BBH, 10 M☉ q = 8 NSBH",
        "FF of the injection nearest to each system at each e0 present (dots and lines), and the values the seed \
         quotes at e0 = 0.1 and 0.2 (hollow diamonds, SEOBNRv2 banks); dashed lines at FF = 0.97 and 0.95.",
    )?);

    // Effective FF per e0 and total-mass bin.
    let bins: Vec<(f64, Option<f64>)> = {
        let mut b: Vec<(f64, Option<f64>)> = tables.per_mass_bin.iter().map(|m| (m.mtotal_min, m.mtotal_max)).collect();
        b.sort_by(|p, q| p.0.total_cmp(&q.0));
        b.dedup();
        b
    };
    let colors = palette(opts.colormap, bins.len());
    let mut series = vec![Series {
        label: "all masses".into(),
        color: RGBColor(0, 0, 0),
        points: tables.per_e0.iter().filter_map(|g| Some((g.e0?, g.effective_ff?))).collect(),
        line: true,
        width: 3,
        marker: MarkerShape::Dot,
    }];
    for (&(lo, hi), color) in bins.iter().zip(colors) {
        series.push(Series {
            label: match hi {
                Some(h) => format!("{lo} ≤ M < {h} M☉"),
                None => format!("M ≥ {lo} M☉"),
            },
            color,
            points: tables
                .per_mass_bin
                .iter()
                .filter(|m| m.mtotal_min == lo && m.mtotal_max == hi)
                .filter_map(|m| Some((m.e0, m.effective_ff?)))
                .collect(),
            line: true,
            width: 2,
            marker: MarkerShape::Dot,
        });
    }
    let eff_lo = series.iter().flat_map(|s| s.points.iter().map(|p| p.1)).fold(1.0, f64::min);
    let fig = LineFigure {
        title: "Effective fitting factor per e0 and total-mass bin".into(),
        x_label: "eccentricity e0 at 14 Hz".into(),
        y_label: "effective FF = (Σ(FF σ)³ / Σσ³)^(1/3)".into(),
        x_range: e0_range(tables),
        y_range: ((((eff_lo - 0.02) / 0.05).floor() * 0.05).min(0.9), 1.005),
        series,
        guides: vec![Guide { vertical: false, at: 0.97, label: "FF = 0.97".into() }],
        legend: SeriesLabelPosition::LowerLeft,
        width: 1000,
        height: 620,
    };
    out.push(render(
        &fig,
        dir,
        "effective_ff_vs_e0",
        "Effective FF per e0 and total-mass bin",
        "Effective FF (cube root of the signal recovery fraction Σ(FF σ)³/Σσ³) of all recovered injections (black) \
         and of each total-mass bin.",
    )?);

    // Histograms and cumulative fractions per e0.
    let colors = palette(opts.colormap, tables.ff_distribution.len());
    let mut hist = Vec::new();
    let mut cum = Vec::new();
    let mut count_max = 1usize;
    for (d, color) in tables.ff_distribution.iter().zip(&colors) {
        let mut pts = Vec::new();
        if let Some(&first) = d.bin_edges.first() {
            pts.push((first, 0.0));
        }
        for (k, &c) in d.counts.iter().enumerate() {
            pts.push((d.bin_edges[k], c as f64));
            pts.push((d.bin_edges[k + 1], c as f64));
            count_max = count_max.max(c);
        }
        if let Some(&last) = d.bin_edges.last() {
            pts.push((last, 0.0));
        }
        let label = format!("{} (n = {})", d.e0_label, d.n_recovered);
        hist.push(Series {
            label: label.clone(),
            color: *color,
            points: pts,
            line: true,
            width: 2,
            marker: MarkerShape::None,
        });
        let mut ff: Vec<f64> = e0_groups(res)
            .into_iter()
            .find(|g| g.label == d.e0_label)
            .map(|g| g.members.iter().filter_map(|&i| res[i].recovery()).map(|x| x.reported_fitting_factor()).collect())
            .unwrap_or_default();
        ff.sort_by(f64::total_cmp);
        let n = ff.len().max(1) as f64;
        let mut steps = vec![(auto_floor, 0.0)];
        for (k, &f) in ff.iter().enumerate() {
            steps.push((f, k as f64 / n));
            steps.push((f, (k + 1) as f64 / n));
        }
        steps.push((1.0, if ff.is_empty() { 0.0 } else { 1.0 }));
        cum.push(Series { label, color: *color, points: steps, line: true, width: 2, marker: MarkerShape::None });
    }
    let fig = LineFigure {
        title: "FF distribution per e0".into(),
        x_label: "fitting factor FF".into(),
        y_label: "injections per 0.01 in FF".into(),
        x_range: (auto_floor, 1.0),
        y_range: (0.0, count_max as f64 * 1.15 + 0.5),
        series: hist,
        guides: LARGEST_E0_THRESHOLDS.iter().map(|&t| Guide { vertical: true, at: t, label: format!("{t}") }).collect(),
        legend: SeriesLabelPosition::UpperLeft,
        width: 1000,
        height: 560,
    };
    out.push(render(
        &fig,
        dir,
        "ff_histogram",
        "FF histograms per e0",
        "Number of recovered injections per FF bin of width 0.01 (the last bin includes FF = 1), one outline per e0.",
    )?);
    let fig = LineFigure {
        title: "Cumulative FF distribution per e0".into(),
        x_label: "fitting factor FF".into(),
        y_label: "fraction of injections with FF ≤ x".into(),
        x_range: (auto_floor, 1.0),
        y_range: (0.0, 1.02),
        series: cum,
        guides: LARGEST_E0_THRESHOLDS.iter().map(|&t| Guide { vertical: true, at: t, label: format!("{t}") }).collect(),
        legend: SeriesLabelPosition::UpperLeft,
        width: 1000,
        height: 560,
    };
    out.push(render(
        &fig,
        dir,
        "ff_cumulative",
        "Cumulative FF fractions per e0",
        "Fraction of the recovered injections of each e0 with FF ≤ x (read 1 − y at x = 0.97 for the fraction \
         recovered with FF > 0.97).",
    )?);
    Ok(out)
}
