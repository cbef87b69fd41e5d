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

use super::Template;
use crate::filter::{PeakRefinement, SignalFilter};
use crate::numerics::optimise::{minimise_with_restarts, nelder_mead};
use crate::waveform::params::chirp_mass;
use crate::waveform::quasicircular::QuasiCircularGenerator;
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

/// Result of a continuous maximisation.
pub struct Refined {
    pub fitting_factor: f64,
    pub template: Template,
    pub evaluations: usize,
}

/// Maximise the exact overlap from each start (best bank templates, best first; the starts run in
/// parallel, each on its own copy of `sf`); returns the best (the earliest on a tie).
/// `spin_max` bounds |χ| (the template model's limit); `spins` false keeps χ₁ = χ₂ = 0.
pub fn refine(
    starts: &[(Template, f64)],
    generator: &QuasiCircularGenerator,
    sf: &SignalFilter,
    f_lower_hz: f64,
    spin_max: f64,
    spins: bool,
) -> Option<Refined> {
    let runs: Vec<Refined> = starts
        .par_iter()
        .map(|&(start, start_ff)| refine_from(start, start_ff, generator, sf.clone(), f_lower_hz, spin_max, spins))
        .collect();
    let evaluations = runs.iter().map(|r| r.evaluations).sum();
    runs.into_iter().reduce(|best, r| if r.fitting_factor > best.fitting_factor { r } else { best }).map(|mut b| {
        b.evaluations = evaluations;
        b
    })
}

/// One start of [`refine`]: Nelder–Mead with restarts from `start` (overlap `start_ff`); never
/// below the start.
fn refine_from(
    start: Template,
    start_ff: f64,
    generator: &QuasiCircularGenerator,
    mut sf: SignalFilter,
    f_lower_hz: f64,
    spin_max: f64,
    spins: bool,
) -> Refined {
    let mut buf = vec![Complex64::new(0.0, 0.0); generator.grid().band.len()];
    let mut evaluations = 0usize;
    let c0 = to_coords(&start);
    let mut objective = |c: &[f64]| -> f64 {
        evaluations += 1;
        let Some(t) = from_coords(&padded(c), spin_max) else { return 1.0 };
        let mut p = BinaryParams::new(t.mass1, t.mass2).with_spins(t.spin1z, t.spin2z);
        p.f_lower = f_lower_hz;
        if generator.plus_band(&p, &mut buf).is_err() {
            return 1.0;
        }
        sf.overlap_band(&buf, PeakRefinement::Exact).map(|o| -o.overlap).unwrap_or(1.0)
    };
    let dims = if spins { 4 } else { 2 };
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
    let search = |simplex| nelder_mead(&mut objective, simplex, 1e-7, 120 * dims);
    let (x, v) = minimise_with_restarts(search, simplex_at, c0[..dims].to_vec(), -start_ff, RESTART_GAIN, MAX_ROUNDS);
    let (fitting_factor, template) = match from_coords(&padded(&x), spin_max) {
        Some(t) if -v >= start_ff => (-v, t),
        _ => (start_ff, start),
    };
    Refined { fitting_factor, template, evaluations }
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
