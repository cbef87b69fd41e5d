//! Figures of model maps (not of scan results): the residual eccentricity at the ISCO and the
//! cycle counts, drawn from the rows `fitfactor ecc-map` / `fitfactor cycles` computed and wrote.

use std::path::Path;

use super::plots::{render, MapFigure, MapPanel, MapPoint};
use super::{Colormap, Picture, ReportError};

/// One value on the (m₁, m₂) plane; `panel` groups the rows into panels (e.g. an e₀).
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneValue {
    pub panel: String,
    pub mass1: f64,
    pub mass2: f64,
    /// `None`: the model could not give a value there (drawn as skipped).
    pub value: Option<f64>,
}

/// What to call the map and its colour bar.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneMapLabels<'a> {
    pub name: &'a str,
    pub title: &'a str,
    pub colorbar: &'a str,
    pub caption: &'a str,
}

/// Draw `rows` over (m₁ ≥ m₂, m₂), one panel per distinct `panel` (in first-seen order), with a
/// colour scale over the finite values; PNG and SVG in `dir`.
pub fn plane_map(rows: &[PlaneValue], labels: &PlaneMapLabels, dir: &Path) -> Result<Picture, ReportError> {
    let mut panels: Vec<MapPanel> = Vec::new();
    for r in rows {
        let point = MapPoint { x: r.mass1.max(r.mass2), y: r.mass1.min(r.mass2), value: r.value };
        match panels.iter_mut().find(|p| p.title == r.panel) {
            Some(p) => p.points.push(point),
            None => panels.push(MapPanel { title: r.panel.clone(), points: vec![point] }),
        }
    }
    let values = rows.iter().filter_map(|r| r.value).filter(|v| v.is_finite());
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    let (lo, hi) = if lo < hi {
        (lo, hi)
    } else if lo.is_finite() {
        (lo - 0.5, lo + 0.5)
    } else {
        (0.0, 1.0)
    };
    let fig = MapFigure {
        title: labels.title.into(),
        x_label: "m₁ [M☉]".into(),
        y_label: "m₂ [M☉]".into(),
        colorbar_label: labels.colorbar.into(),
        colormap: Colormap::VIRIDIS,
        lo,
        hi,
        panels,
        markers: Vec::new(),
    };
    render(&fig, dir, labels.name, labels.title, labels.caption)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_png_and_svg_with_one_panel_per_group() {
        let dir = std::env::temp_dir().join(format!("fitfactor-model-map-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let rows: Vec<PlaneValue> = [("a", 10.0, 5.0, Some(0.1)), ("a", 20.0, 5.0, None), ("b", 10.0, 5.0, Some(0.3))]
            .iter()
            .map(|&(p, m1, m2, v)| PlaneValue { panel: p.into(), mass1: m1, mass2: m2, value: v })
            .collect();
        let labels = PlaneMapLabels { name: "t", title: "T", colorbar: "v", caption: "c" };
        let pic = plane_map(&rows, &labels, &dir).unwrap();
        assert!(std::fs::metadata(&pic.png).unwrap().len() > 1000);
        let svg = std::fs::read_to_string(&pic.svg).unwrap();
        assert!(svg.matches("<text").count() >= 10, "titles, axes and colour bar drawn");
        // two panels side by side: wider than one panel and its colour bar
        assert!(pic.width > 1000, "{}", pic.width);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
