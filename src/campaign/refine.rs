//! `--refine`: the bank-independent fitting factor. From the best bank templates, maximise the
//! overlap continuously over (m₁, m₂, χ₁, χ₂) with Nelder–Mead, in coordinates where the overlap
//! is smooth and the search box is simple: (ln 𝓜, δ, χ₁, χ₂) with δ = (m₁ − m₂)/M, η = (1 − δ²)/4.
//! δ runs over (−1, 1) (δ < 0 swaps the bodies' labels, so equal masses are inside the box, not
//! on its edge, where a simplex would collapse), and each search is restarted from its result with
//! a fresh simplex while a round gains at least a set amount, for at most a set number of rounds
//! (Nelder–Mead stalls on the curved 𝓜–η–χ ridge; restarting is the standard remedy).
//!
//! Two ways to evaluate the overlap while searching ([`RefineMethod`]):
//! - **relative binning** (the default): the surrogate of [`crate::filter::relative_binning`]
//!   (templates at a few hundred bin edges, t_c searched on the edge sums) around a reference
//!   that moves to each search's optimum, evaluated exactly there; the exact search takes over
//!   where the surrogate and the exact overlap do not come to agree (docs/equations.md §10.1);
//! - **exact**: every evaluation a template on the full grid, an inverse FFT and the exact peak.
//!
//! Both begin with the same exploration (full-grid overlaps with the parabolic peak, t_c free
//! over the whole period, to a loose tolerance) and then search with the same rule (polish after
//! polish while one gains 1e-5; with relative binning each from a new reference), so they differ
//! only in how the overlap is evaluated near the optimum. With spins, each then searches again from
//! the other end of the line of constant χ_eff through its optimum (the overlap is nearly flat
//! along it and often has near-equal maxima at both ends of the spin box) where the overlap there
//! is within [`RIDGE_MARGIN`] of the optimum, and keeps the better.
//!
//! The paper needed banks of 10⁶–1.5×10⁶ templates to show its FFs had converged; the refinement
//! gives that maximum directly. Its FF is always an exact overlap of the template it reports.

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

/// Relative binning: a search on the surrogate that gains less than this over its reference (with
/// the surrogate agreeing with the exact overlap) ends the moves of the reference; the fallback's
/// rounds stop below it too.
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

/// An end of the line of constant χ_eff whose exact overlap is within this of the optimum is
/// searched from too. At fixed masses the overlap there is 0.003–0.015 below the optimum in the
/// cases measured (GW150914-like ax signals), and the search from it moves the masses as well.
pub const RIDGE_MARGIN: f64 = 0.02;

/// Along the line of constant χ_eff = (m₁χ₁ + m₂χ₂)/M at fixed masses (direction (m₂, −m₁) in
/// (χ₁, χ₂)), the overlap of aligned-spin templates is nearly flat (the leading spin-orbit phase
/// term depends on the spins through χ_eff and η alone; Ajith 2011, arXiv:1107.1267), and its
/// maximum often lies at one end of the spin box or the other, with near-equal values. The end of
/// that line farther from `t` inside |χ| ≤ `spin_max`; `None` when it is within 0.05 in spin.
fn ridge_end(t: &Template, spin_max: f64) -> Option<Template> {
    let (m1, m2, s1, s2) = (t.mass1, t.mass2, t.spin1z, t.spin2z);
    // (s1, s2) + s (m2, −m1) stays in the box for −down ≤ s ≤ up
    let up = ((spin_max - s1) / m2).min((s2 + spin_max) / m1).max(0.0);
    let down = ((s1 + spin_max) / m2).min((spin_max - s2) / m1).max(0.0);
    let s = if up >= down { up } else { -down };
    if s.abs() * m1.hypot(m2) < 0.05 {
        return None;
    }
    let clamp = |x: f64| x.clamp(-spin_max, spin_max); // rounding only: the line ends on the box
    Some(Template { mass1: m1, mass2: m2, spin1z: clamp(s1 + s * m2), spin2z: clamp(s2 - s * m1) })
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
pub const TIME_WINDOW_LAGS: f64 = 32.0;

/// A restart of the search after the exploration that raises its objective by less than this
/// ends it.
pub const SEARCH_RESTART_GAIN: f64 = 1e-8;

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

/// What a refinement searches over and how.
#[derive(Debug, Clone, Copy)]
pub struct RefineOptions {
    /// The templates' starting frequency and the overlaps' lower cutoff, Hz.
    pub f_lower_hz: f64,
    /// The largest |χ| searched (the template model's limit).
    pub spin_max: f64,
    /// Search the spins too (false keeps χ₁ = χ₂ = 0).
    pub spins: bool,
    pub method: RefineMethod,
}

/// Maximise the overlap from each start (best bank templates, best first; the starts run in
/// parallel, each on its own copy of `sf`); returns the best (the earliest on a tie). The fitting
/// factor returned is always an exact overlap.
pub fn refine(
    starts: &[Start],
    generator: &QuasiCircularGenerator,
    sf: &SignalFilter,
    options: RefineOptions,
    profile: &ScanProfile,
) -> Option<Refined> {
    let RefineOptions { f_lower_hz, spin_max, spins, method } = options;
    let search = Search { generator, f_lower_hz, spin_max, dims: if spins { 4 } else { 2 }, profile };
    let relative_binning =
        method == RefineMethod::RelativeBinning && generator.approximant() != crate::waveform::Approximant::TaylorF2;
    let runs: Vec<Refined> = starts
        .par_iter()
        .map(|start| {
            let mut sf = sf.clone();
            let (explored, explore_evaluations) = search.explore(start, &mut sf);
            let run = |from: &Start, sf: &mut SignalFilter| {
                if relative_binning {
                    search.relative_binning(from, sf)
                } else {
                    search.exact(from.template, from.overlap.overlap, sf)
                }
            };
            let mut r = run(&explored, &mut sf);
            r.evaluations += explore_evaluations;
            // the other end of the near-flat line of constant χ_eff through the optimum, searched
            // the same way where its overlap comes close
            if let Some(end) = spins.then(|| ridge_end(&r.template, spin_max)).flatten() {
                let mut buf = vec![Complex64::new(0.0, 0.0); generator.grid().band.len()];
                r.evaluations += 1;
                if let Some(overlap) = search.exact_overlap(&end, &mut sf, &mut buf) {
                    if overlap.overlap >= r.fitting_factor - RIDGE_MARGIN {
                        let other = run(&Start { template: end, overlap }, &mut sf);
                        let evaluations = r.evaluations + other.evaluations;
                        let fallbacks = r.fallbacks + other.fallbacks;
                        if other.fitting_factor > r.fitting_factor {
                            r = other;
                        }
                        (r.evaluations, r.fallbacks) = (evaluations, fallbacks);
                    }
                }
            }
            r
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

/// The exploration every start begins with (full-grid overlaps, parabolic peak): rounds to a
/// simplex spanning 1e-4, at most 40 evaluations per dimension each, restarted while a round gains
/// 1e-4, at most 4 rounds. (One round stopped short where the search has far to go from a coarse
/// bank: GW151226-like ax at e0 = 0 from a bank FF of 0.854 ended at 0.9425 on the surrogate's
/// branch of t_c peaks, against 0.9729 with restarts, which the exact method also reaches.)
const EXPLORE: SearchRule =
    SearchRule { f_tol: 1e-4, evaluations_per_dim: 40, min_gain: 1e-4, max_rounds: 4, step_scale: 1.0 };

/// The search after it, on the surrogate or on exact overlaps: rounds to a simplex spanning 1e-7,
/// restarted while a round gains [`SEARCH_RESTART_GAIN`], at most 2 × [`MAX_ROUNDS`] rounds.
const POLISH: SearchRule = SearchRule {
    f_tol: 1e-7,
    evaluations_per_dim: 120,
    min_gain: SEARCH_RESTART_GAIN,
    max_rounds: 2 * MAX_ROUNDS,
    step_scale: 1.0,
};

/// Where relative binning falls back, the exact search from its best point: restarts while a
/// round gains [`RESTART_GAIN`], at most [`MAX_ROUNDS`] rounds.
const FALLBACK: SearchRule = SearchRule { min_gain: RESTART_GAIN, max_rounds: MAX_ROUNDS, ..POLISH };

/// Then restarts with a simplex 6× larger, while they gain: the overlap is nearly flat along the
/// χ₁–χ₂ direction of constant χ_eff (and along 𝓜–η–χ_eff), where a small simplex stalls short
/// of the ridge's maximum.
const WIDE: SearchRule = SearchRule { step_scale: 6.0, max_rounds: MAX_ROUNDS, ..POLISH };

/// When one Nelder–Mead search (with restarts) stops.
#[derive(Debug, Clone, Copy)]
struct SearchRule {
    /// A simplex whose values span less than this has converged.
    f_tol: f64,
    /// At most this many evaluations per dimension per round.
    evaluations_per_dim: usize,
    /// A round that gains less than this ends the search.
    min_gain: f64,
    max_rounds: usize,
    /// The starting simplex's steps, in units of (0.002, 0.02, 0.05, 0.05) in (ln 𝓜, δ, χ₁, χ₂).
    step_scale: f64,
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
        rule: SearchRule,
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
                let step = steps[d] * rule.step_scale;
                p[d] += if d >= 1 && p[d] > 0.0 { -step } else { step };
                simplex.push(p);
            }
            simplex
        };
        let search = |simplex| nelder_mead(&mut f, simplex, rule.f_tol, rule.evaluations_per_dim * dims);
        let c0 = to_coords(start);
        let x0 = c0[..dims].to_vec();
        let (x, v) = minimise_with_restarts(search, simplex_at, x0, -start_value, rule.min_gain, rule.max_rounds);
        match from_coords(&padded(&x), spin_max) {
            Some(t) if -v >= start_value => (t, -v),
            _ => (*start, start_value),
        }
    }

    /// The search after the exploration: [`POLISH`], then [`WIDE`] restarts from its result.
    fn polish(
        &self,
        mut objective: impl FnMut(&Template) -> Option<f64>,
        start: &Template,
        start_value: f64,
    ) -> (Template, f64) {
        let (t, v) = self.maximise(&mut objective, start, start_value, POLISH);
        self.maximise(&mut objective, &t, v, WIDE)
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
        let (template, fitting_factor, evaluations) = self.exact_search(start, start_ff, sf, None);
        Refined { fitting_factor, template, evaluations, fallbacks: 0 }
    }

    /// A search on exact overlaps from `start` (overlap `start_ff`): by `rule`, or by
    /// [`Self::repeated_polish`] when `None`. Returns the best template, its overlap and the evaluations.
    fn exact_search(
        &self,
        start: Template,
        start_ff: f64,
        sf: &mut SignalFilter,
        rule: Option<SearchRule>,
    ) -> (Template, f64, usize) {
        let mut buf = vec![Complex64::new(0.0, 0.0); self.generator.grid().band.len()];
        let mut evaluations = 0usize;
        let objective = |t: &Template| {
            evaluations += 1;
            self.exact_overlap(t, sf, &mut buf).map(|o| o.overlap)
        };
        let (template, fitting_factor) = match rule {
            Some(rule) => self.maximise(objective, &start, start_ff, rule),
            None => self.repeated_polish(objective, start, start_ff),
        };
        (template, fitting_factor, evaluations)
    }

    /// [`Self::polish`] from its own result again while a polish gains at least [`RESTART_GAIN`],
    /// at most [`MAX_REBASES`] times: the exact method's form of the relative-binning loop (one
    /// polish per reference, until a search gains less than [`RESTART_GAIN`] over its reference),
    /// so the two methods run the same search and differ only in how they evaluate the overlap.
    fn repeated_polish(
        &self,
        mut objective: impl FnMut(&Template) -> Option<f64>,
        start: Template,
        start_ff: f64,
    ) -> (Template, f64) {
        let (mut template, mut value) = (start, start_ff);
        for _ in 0..MAX_REBASES {
            let (t, v) = self.polish(&mut objective, &template, value);
            let gain = v - value;
            (template, value) = (t, v);
            if !(gain >= RESTART_GAIN) {
                break;
            }
        }
        (template, value)
    }

    /// The exploration every start begins with: the surrogate is a local model, in the
    /// parameters and in t_c, while a search from a coarse bank may have to move far, to where
    /// the overlap peaks at another t_c. So the search first moves with full-grid overlaps whose
    /// t_c is free over the whole period (inverse FFT and parabolic peak), to a loose tolerance
    /// ([`EXPLORE`]). Returns the point reached with its exact overlap (the start if that is no
    /// better), and the evaluations it made.
    fn explore(&self, start: &Start, sf: &mut SignalFilter) -> (Start, usize) {
        let mut buf = vec![Complex64::new(0.0, 0.0); self.generator.grid().band.len()];
        let mut evaluations = 0usize;
        let explore = |t: &Template| {
            evaluations += 1;
            self.profile
                .time(Stage::RefineExplore, || {
                    self.generator.plus_band(&self.params(t), &mut buf).ok()?;
                    sf.overlap_band(&buf, PeakRefinement::Quadratic).ok()
                })
                .map(|o| o.overlap)
        };
        let (explored, _) = self.maximise(explore, &start.template, start.overlap.overlap, EXPLORE);
        let exact = self.exact_overlap(&explored, sf, &mut buf);
        match exact {
            Some(o) if o.overlap > start.overlap.overlap => (Start { template: explored, overlap: o }, evaluations + 1),
            _ => (*start, evaluations + 1),
        }
    }

    /// Relative binning around a reference that starts at the bank template and moves to each
    /// search's optimum (evaluated exactly there), until a search gains less than
    /// [`RESTART_GAIN`] over its reference with the surrogate agreeing with the exact overlap to
    /// [`SURROGATE_TOLERANCE`]; exact evaluations from the best point found where that does not
    /// happen within [`MAX_REBASES`] searches. Returns the best exact overlap met.
    fn relative_binning(&self, start: &Start, sf: &mut SignalFilter) -> Refined {
        let band = self.generator.grid().band;
        let delta_f = self.generator.grid().delta_f_hz;
        let half_window = TIME_WINDOW_LAGS * sf.lag_spacing_s();
        let mut buf = vec![Complex64::new(0.0, 0.0); band.len()];
        let mut evaluations = 0usize;
        let (mut reference, mut reference_overlap) = (start.template, start.overlap);
        let mut best = (start.template, start.overlap.overlap);
        let mut agreed = false;
        for _ in 0..MAX_REBASES {
            // the summary data of the reference, on bins over its non-zero range
            let summary = self.profile.time(Stage::RefineSummaryData, || {
                self.summary_data(&reference, &reference_overlap, sf, &mut buf, delta_f)
            });
            let Some(summary) = summary else { break };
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
            let (found, surrogate) = self.polish(objective, &reference, reference_overlap.overlap);
            evaluations += 1;
            let Some(exact) = self.exact_overlap(&found, sf, &mut buf) else {
                agreed = false;
                break;
            };
            agreed = (surrogate - exact.overlap).abs() <= SURROGATE_TOLERANCE;
            if exact.overlap > best.1 {
                best = (found, exact.overlap);
            }
            if agreed && exact.overlap - reference_overlap.overlap < RESTART_GAIN {
                break;
            }
            // the next summary data where this search ended: accurate there, whether the
            // surrogate was right (a further climb) or not (it is corrected around that point)
            (reference, reference_overlap) = (found, exact);
        }
        if agreed {
            return Refined { fitting_factor: best.1, template: best.0, evaluations, fallbacks: 0 };
        }
        self.profile.add(Stage::RefineFallbacks, std::time::Duration::ZERO);
        let (template, fitting_factor, exact_evaluations) = self.exact_search(best.0, best.1, sf, Some(FALLBACK));
        Refined { fitting_factor, template, evaluations: evaluations + exact_evaluations, fallbacks: 1 }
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
        // the other end of the constant-χ_eff line: same masses and χ_eff, a spin on the box
        let end = ridge_end(&t, 0.99).unwrap();
        let chi_eff = |t: &Template| (t.mass1 * t.spin1z + t.mass2 * t.spin2z) / (t.mass1 + t.mass2);
        assert!((chi_eff(&end) - chi_eff(&t)).abs() < 1e-12 && end.mass1 == t.mass1);
        assert!((end.spin1z.abs() - 0.99).abs() < 1e-12 || (end.spin2z.abs() - 0.99).abs() < 1e-12);
        assert!(end.spin1z.abs() <= 0.99 && end.spin2z.abs() <= 0.99);
        // from that end, the first end's side again; none at the corner χ₁ = χ₂ = χ_max (the line is a point)
        let back_end = ridge_end(&end, 0.99).unwrap();
        assert!((chi_eff(&back_end) - chi_eff(&t)).abs() < 1e-12);
        assert!((back_end.spin1z - end.spin1z).abs() > 0.05);
        let corner = Template { mass1: 10.0, mass2: 10.0, spin1z: 0.99, spin2z: 0.99 };
        assert!(ridge_end(&corner, 0.99).is_none());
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
