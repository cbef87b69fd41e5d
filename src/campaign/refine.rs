//! `--refine`: the bank-independent fitting factor. From the best bank templates, maximise the
//! overlap continuously over (m₁, m₂, χ₁, χ₂) with Nelder–Mead, in coordinates where the overlap
//! is smooth and the search box is simple: (ln 𝓜, δ, χ₁, χ₂) with δ = (m₁ − m₂)/M, η = (1 − δ²)/4.
//! δ runs over (−1, 1) (δ < 0 swaps the bodies' labels, so equal masses are inside the box, not
//! on its edge, where a simplex would collapse), and each search is restarted from its result with
//! a fresh simplex while a round gains at least [`RESTART_GAIN`], for at most [`MAX_ROUNDS`]
//! rounds (Nelder–Mead stalls on the curved 𝓜–η–χ ridge; restarting is the standard remedy).
//!
//! The paper needed banks of 10⁶–1.5×10⁶ templates to show its FFs had converged; a few hundred to
//! a few thousand waveform evaluations per injection (at most 2 starts × 4 rounds × 480) give that
//! maximum directly.

use num_complex::Complex64;
use rayon::prelude::*;

use super::profile::{ScanProfile, Stage};
use super::Template;
use crate::filter::relative_binning::{BinningRule, RelativeBinning, SurrogateScratch};
use crate::filter::{Overlap, PeakRefinement, SignalFilter};
use crate::numerics::optimise::{minimise_with_restarts, nelder_mead};
use crate::waveform::params::chirp_mass;
use crate::waveform::quasicircular::{QuasiCircularGenerator, SparseBins};
use crate::waveform::BinaryParams;

/// A restart of the search that raises the overlap by less than this ends it.
pub const RESTART_GAIN: f64 = 1e-5;

/// Most searches (the first and its restarts) from one start.
pub const MAX_ROUNDS: usize = 4;

/// A search point (ln 𝓜, δ) or (ln 𝓜, δ, χ₁, χ₂) as the full (ln 𝓜, δ, χ₁, χ₂), spins 0 when absent.
fn padded(c: &[f64]) -> [f64; 4] {
    [c[0], c[1], c.get(2).copied().unwrap_or(0.0), c.get(3).copied().unwrap_or(0.0)]
}

/// (ln 𝓜, δ, χ₁, χ₂) of a template, δ = (m₁ − m₂)/M.
fn to_coords(t: &Template) -> [f64; 4] {
    let delta = (t.mass1 - t.mass2) / (t.mass1 + t.mass2);
    [chirp_mass(t.mass1, t.mass2).ln(), delta, t.spin1z, t.spin2z]
}

/// The template at (ln 𝓜, δ, χ₁, χ₂) with m₁ ≥ m₂ (for δ < 0 the bodies, with their spins, swap
/// labels); `None` outside |δ| < 1, |χ| ≤ `spin_max`.
fn from_coords(c: &[f64], spin_max: f64) -> Option<Template> {
    let (mc, delta) = (c[0].exp(), c[1]);
    if !(delta.abs() < 1.0) || c[2].abs() > spin_max || c[3].abs() > spin_max {
        return None;
    }
    let eta = 0.25 * (1.0 - delta * delta);
    let m = mc / eta.powf(0.6);
    let (a, b) = (0.5 * m * (1.0 + delta), 0.5 * m * (1.0 - delta));
    Some(if delta >= 0.0 {
        Template { mass1: a, mass2: b, spin1z: c[2], spin2z: c[3] }
    } else {
        Template { mass1: b, mass2: a, spin1z: c[3], spin2z: c[2] }
    })
}

/// How the refinement evaluates the overlap while it searches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum RefineMethod {
    /// Relative binning ([`crate::filter::relative_binning`]) around a reference that moves to
    /// each search's optimum, which is then evaluated exactly; the exact search below where the
    /// surrogate and the exact overlap do not agree, and for TaylorF2 templates (their ISCO cut
    /// is a jump inside a bin).
    #[default]
    RelativeBinning,
    /// Every evaluation an exact overlap (template on the full grid, inverse FFT, exact peak).
    Exact,
}

impl RefineMethod {
    pub fn name(&self) -> &'static str {
        match self {
            RefineMethod::RelativeBinning => "relative-binning",
            RefineMethod::Exact => "exact",
        }
    }
}

/// Relative binning: at most this many reference moves per start.
pub const MAX_REBASES: usize = 16;

/// Relative binning: the surrogate at a search's optimum must equal the exact overlap there to
/// this, or the search falls back to exact evaluations.
pub const SURROGATE_TOLERANCE: f64 = 1e-6;

/// Relative binning: t_c is searched within this many lags of the reference's peak.
pub const TIME_WINDOW_LAGS: f64 = 8.0;

/// A restart of a relative-binning search that raises the surrogate by less than this ends it
/// (evaluations are cheap, so the search runs closer to the maximum than the exact one).
pub const SURROGATE_RESTART_GAIN: f64 = 1e-8;

/// Result of a continuous maximisation.
pub struct Refined {
    pub fitting_factor: f64,
    pub template: Template,
    /// Overlaps evaluated (surrogate and exact).
    pub evaluations: usize,
    /// Searches that fell back from relative binning to exact evaluations.
    pub fallbacks: usize,
}

/// One start of a refinement: a bank template and its exact overlap.
#[derive(Debug, Clone, Copy)]
pub struct Start {
    pub template: Template,
    pub overlap: Overlap,
}

/// Maximise the overlap from each start (best bank templates, best first; the starts run in
/// parallel, each on its own copy of `sf`) by `method`; returns the best (the earliest on a tie).
/// The fitting factor returned is always an exact overlap. `spin_max` bounds |χ| (the template
/// model's limit); `spins` false keeps χ₁ = χ₂ = 0.
pub fn refine(
    starts: &[Start],
    generator: &QuasiCircularGenerator,
    sf: &SignalFilter,
    f_lower_hz: f64,
    spin_max: f64,
    spins: bool,
    method: RefineMethod,
    profile: &ScanProfile,
) -> Option<Refined> {
    let search = Search { generator, f_lower_hz, spin_max, dims: if spins { 4 } else { 2 }, profile };
    let relative_binning =
        method == RefineMethod::RelativeBinning && generator.approximant() != crate::waveform::Approximant::TaylorF2;
    let runs: Vec<Refined> = starts
        .par_iter()
        .map(|start| {
            let mut sf = sf.clone();
            if relative_binning {
                search.relative_binning(start, &mut sf)
            } else {
                search.exact(start.template, start.overlap.overlap, &mut sf)
            }
        })
        .collect();
    let evaluations = runs.iter().map(|r| r.evaluations).sum();
    let fallbacks = runs.iter().map(|r| r.fallbacks).sum();
    runs.into_iter().reduce(|best, r| if r.fitting_factor > best.fitting_factor { r } else { best }).map(|mut b| {
        b.evaluations = evaluations;
        b.fallbacks = fallbacks;
        b
    })
}

/// What every search of one refinement shares.
struct Search<'a> {
    generator: &'a QuasiCircularGenerator,
    f_lower_hz: f64,
    spin_max: f64,
    /// 2: (ln 𝓜, δ); 4: with (χ₁, χ₂).
    dims: usize,
    profile: &'a ScanProfile,
}

impl Search<'_> {
    fn params(&self, t: &Template) -> BinaryParams {
        let mut p = BinaryParams::new(t.mass1, t.mass2).with_spins(t.spin1z, t.spin2z);
        p.f_lower = self.f_lower_hz;
        p
    }

    /// Nelder–Mead with restarts of `objective` (an overlap to maximise, `None` outside the
    /// model) from `start` (value `start_value`); the best point as a template and its value.
    fn maximise(
        &self,
        mut objective: impl FnMut(&Template) -> Option<f64>,
        start: &Template,
        start_value: f64,
        min_gain: f64,
        max_rounds: usize,
    ) -> (Template, f64) {
        let dims = self.dims;
        let spin_max = self.spin_max;
        let mut f = |c: &[f64]| -> f64 {
            from_coords(&padded(c), spin_max).and_then(|t| objective(&t)).map(|o| -o).unwrap_or(1.0)
        };
        let steps = [0.002, 0.02, 0.05, 0.05];
        let simplex_at = |x: &[f64]| -> Vec<Vec<f64>> {
            let mut simplex = vec![x.to_vec()];
            for d in 0..dims {
                let mut p = x.to_vec();
                // step towards the interior of the δ and spin boxes
                p[d] += if d >= 1 && p[d] > 0.0 { -steps[d] } else { steps[d] };
                simplex.push(p);
            }
            simplex
        };
        let search = |simplex| nelder_mead(&mut f, simplex, 1e-7, 120 * dims);
        let c0 = to_coords(start);
        let (x, v) =
            minimise_with_restarts(search, simplex_at, c0[..dims].to_vec(), -start_value, min_gain, max_rounds);
        match from_coords(&padded(&x), spin_max) {
            Some(t) if -v >= start_value => (t, -v),
            _ => (*start, start_value),
        }
    }

    /// The exact overlap of `t` (template on the full band, exact peak).
    fn exact_overlap(&self, t: &Template, sf: &mut SignalFilter, buf: &mut [Complex64]) -> Option<Overlap> {
        self.profile.time(Stage::RefineExact, || {
            self.generator.plus_band(&self.params(t), buf).ok()?;
            sf.overlap_band(buf, PeakRefinement::Exact).ok()
        })
    }

    /// Every evaluation exact, from `start` (overlap `start_ff`); never below the start.
    fn exact(&self, start: Template, start_ff: f64, sf: &mut SignalFilter) -> Refined {
        let mut buf = vec![Complex64::new(0.0, 0.0); self.generator.grid().band.len()];
        let mut evaluations = 0usize;
        let objective = |t: &Template| {
            evaluations += 1;
            self.exact_overlap(t, sf, &mut buf).map(|o| o.overlap)
        };
        let (template, fitting_factor) = self.maximise(objective, &start, start_ff, RESTART_GAIN, MAX_ROUNDS);
        Refined { fitting_factor, template, evaluations, fallbacks: 0 }
    }

    /// Relative binning around a reference that starts at the bank template and moves to each
    /// search's optimum (evaluated exactly there), until a search gains less than
    /// [`RESTART_GAIN`] with the surrogate agreeing with the exact overlap to
    /// [`SURROGATE_TOLERANCE`]; exact evaluations from the best point found where it does not.
    fn relative_binning(&self, start: &Start, sf: &mut SignalFilter) -> Refined {
        let band = self.generator.grid().band;
        let delta_f = self.generator.grid().delta_f_hz;
        let half_window = TIME_WINDOW_LAGS * sf.lag_spacing_s();
        let mut buf = vec![Complex64::new(0.0, 0.0); band.len()];
        let mut evaluations = 0usize;
        let (mut reference, mut reference_overlap) = (start.template, start.overlap);
        let mut agreed = false;
        for _ in 0..MAX_REBASES {
            // the summary data of the reference, on bins over its non-zero range
            let summary = self.profile.time(Stage::RefineSummaryData, || {
                self.summary_data(&reference, &reference_overlap, sf, &mut buf, delta_f)
            });
            let Some(summary) = summary else {
                break;
            };
            let Ok(edges) = SparseBins::new(delta_f, summary.edges().to_vec()) else { break };
            let mut at_edges = vec![Complex64::new(0.0, 0.0); edges.bins().len()];
            let mut scratch = SurrogateScratch::default();
            let objective = |t: &Template| {
                evaluations += 1;
                let p = self.params(t);
                let profile = self.profile;
                profile
                    .time(Stage::RefineSurrogateTemplates, || self.generator.plus_at_bins(&p, &edges, &mut at_edges))
                    .ok()?;
                profile
                    .time(Stage::RefineSurrogateOverlap, || summary.overlap(&at_edges, half_window, &mut scratch))
                    .map(|(o, _)| o)
            };
            let (found, surrogate) =
                self.maximise(objective, &reference, reference_overlap.overlap, SURROGATE_RESTART_GAIN, 2 * MAX_ROUNDS);
            evaluations += 1;
            let Some(exact) = self.exact_overlap(&found, sf, &mut buf) else { break };
            let gain = exact.overlap - reference_overlap.overlap;
            agreed = (surrogate - exact.overlap).abs() <= SURROGATE_TOLERANCE;
            if gain > 0.0 {
                (reference, reference_overlap) = (found, exact);
            }
            if gain < RESTART_GAIN && agreed {
                break;
            }
        }
        if agreed {
            return Refined {
                fitting_factor: reference_overlap.overlap,
                template: reference,
                evaluations,
                fallbacks: 0,
            };
        }
        let mut r = self.exact(reference, reference_overlap.overlap, sf);
        r.evaluations += evaluations;
        r.fallbacks = 1;
        r
    }

    /// Relative-binning summary data of the signal against `reference` (its overlap `overlap`),
    /// with bins by [`BinningRule::default`] over the band bins where the reference is non-zero.
    fn summary_data(
        &self,
        reference: &Template,
        overlap: &Overlap,
        sf: &SignalFilter,
        buf: &mut [Complex64],
        delta_f_hz: f64,
    ) -> Option<RelativeBinning> {
        self.generator.plus_band(&self.params(reference), buf).ok()?;
        let k_lower = self.generator.grid().band.k_lower;
        let first = buf.iter().position(|h| h.norm_sqr() > 0.0)?;
        let last = buf.iter().rposition(|h| h.norm_sqr() > 0.0)?;
        let edges = BinningRule::default().edges(delta_f_hz, k_lower + first, k_lower + last + 1).ok()?;
        RelativeBinning::new(sf, buf, overlap.t_c_s, edges).ok()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coordinates_round_trip() {
        let t = Template { mass1: 12.3, mass2: 4.5, spin1z: 0.3, spin2z: -0.2 };
        let back = from_coords(&to_coords(&t), 0.99).unwrap();
        assert!((back.mass1 - t.mass1).abs() < 1e-10 && (back.mass2 - t.mass2).abs() < 1e-10);
        assert!(from_coords(&[1.0, 1.0, 0.0, 0.0], 0.99).is_none());
        assert!(from_coords(&[1.0, 0.2, 1.2, 0.0], 0.99).is_none());
        // δ < 0 is the same binary with the labels (and spins) swapped: m₁ ≥ m₂ on the way out.
        let c = to_coords(&t);
        let mirrored = from_coords(&[c[0], -c[1], c[3], c[2]], 0.99).unwrap();
        assert!((mirrored.mass1 - t.mass1).abs() < 1e-10 && (mirrored.mass2 - t.mass2).abs() < 1e-10);
        assert_eq!((mirrored.spin1z, mirrored.spin2z), (t.spin1z, t.spin2z));
        // equal masses are inside the box
        let eq = to_coords(&Template { mass1: 10.0, mass2: 10.0, spin1z: 0.0, spin2z: 0.0 });
        assert_eq!(eq[1], 0.0);
    }
}
