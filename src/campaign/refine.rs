//! `--refine`: the bank-independent fitting factor. From the best bank templates, maximise the
//! overlap continuously over (m₁, m₂, χ₁, χ₂) with Nelder–Mead, in coordinates where the overlap
//! is smooth and the search box is simple: (ln 𝓜, η, χ₁, χ₂).
//!
//! The paper needed banks of 10⁶–1.5×10⁶ templates to show its FFs had converged; a few hundred
//! waveform evaluations per injection give that maximum directly.

use num_complex::Complex64;

use super::Template;
use crate::filter::{PeakRefinement, SignalFilter};
use crate::waveform::quasicircular::QuasiCircularGenerator;
use crate::waveform::BinaryParams;

/// Nelder–Mead (Nelder & Mead 1965) with the standard coefficients (reflection 1, expansion 2,
/// contraction ½, shrink ½), minimising `f` from the simplex `simplex` (n + 1 points in n
/// dimensions) until the spread of values is below `f_tol` or `max_evals` evaluations.
/// Returns the best point and its value; the best value never exceeds the best starting value.
pub fn nelder_mead(
    mut f: impl FnMut(&[f64]) -> f64,
    mut simplex: Vec<Vec<f64>>,
    f_tol: f64,
    max_evals: usize,
) -> (Vec<f64>, f64) {
    let n = simplex.len() - 1;
    let mut values: Vec<f64> = simplex.iter().map(|p| f(p)).collect();
    let mut evals = simplex.len();
    let combine =
        |a: &[f64], b: &[f64], t: f64| -> Vec<f64> { a.iter().zip(b).map(|(x, y)| x + t * (y - x)).collect() };
    while evals < max_evals {
        let mut order: Vec<usize> = (0..=n).collect();
        order.sort_by(|&i, &j| values[i].total_cmp(&values[j]));
        simplex = order.iter().map(|&i| simplex[i].clone()).collect();
        values = order.iter().map(|&i| values[i]).collect();
        if (values[n] - values[0]).abs() <= f_tol {
            break;
        }
        let centroid: Vec<f64> = (0..n).map(|d| simplex[..n].iter().map(|p| p[d]).sum::<f64>() / n as f64).collect();
        let reflected = combine(&centroid, &simplex[n], -1.0);
        let fr = f(&reflected);
        evals += 1;
        if fr < values[0] {
            let expanded = combine(&centroid, &simplex[n], -2.0);
            let fe = f(&expanded);
            evals += 1;
            if fe < fr {
                simplex[n] = expanded;
                values[n] = fe;
            } else {
                simplex[n] = reflected;
                values[n] = fr;
            }
        } else if fr < values[n - 1] {
            simplex[n] = reflected;
            values[n] = fr;
        } else {
            let (toward, f_toward) = if fr < values[n] { (reflected, fr) } else { (simplex[n].clone(), values[n]) };
            let contracted = combine(&centroid, &toward, 0.5);
            let fc = f(&contracted);
            evals += 1;
            if fc < f_toward {
                simplex[n] = contracted;
                values[n] = fc;
            } else {
                for i in 1..=n {
                    simplex[i] = combine(&simplex[0], &simplex[i], 0.5);
                    values[i] = f(&simplex[i]);
                    evals += 1;
                }
            }
        }
    }
    let best = (0..=n).min_by(|&i, &j| values[i].total_cmp(&values[j])).expect("non-empty simplex");
    (simplex[best].clone(), values[best])
}

/// (ln 𝓜, η, χ₁, χ₂) of a template.
fn to_coords(t: &Template) -> [f64; 4] {
    let m = t.mass1 + t.mass2;
    let eta = t.mass1 * t.mass2 / (m * m);
    [(eta.powf(0.6) * m).ln(), eta, t.spin1z, t.spin2z]
}

/// The template at (ln 𝓜, η, χ₁, χ₂), m₁ ≥ m₂; `None` outside η ∈ (0, ¼], |χ| ≤ `spin_max`.
fn from_coords(c: &[f64], spin_max: f64) -> Option<Template> {
    let (mc, eta) = (c[0].exp(), c[1]);
    if !(eta > 0.0 && eta <= 0.25) || c[2].abs() > spin_max || c[3].abs() > spin_max {
        return None;
    }
    let m = mc / eta.powf(0.6);
    let d = (1.0 - 4.0 * eta).max(0.0).sqrt();
    Some(Template { mass1: 0.5 * m * (1.0 + d), mass2: 0.5 * m * (1.0 - d), spin1z: c[2], spin2z: c[3] })
}

/// Result of a continuous maximisation.
pub struct Refined {
    pub fitting_factor: f64,
    pub template: Template,
    pub evaluations: usize,
}

/// Maximise the exact overlap from each start (best bank templates, best first); returns the best.
/// `spin_max` bounds |χ| (the template model's limit); `spins` false keeps χ₁ = χ₂ = 0.
pub fn refine(
    starts: &[(Template, f64)],
    generator: &QuasiCircularGenerator,
    sf: &mut SignalFilter,
    f_lower_hz: f64,
    spin_max: f64,
    spins: bool,
) -> Option<Refined> {
    let band_len = generator.grid().band.len();
    let mut buf = vec![Complex64::new(0.0, 0.0); band_len];
    let mut evaluations = 0usize;
    let mut best: Option<Refined> = None;
    for &(start, start_ff) in starts {
        let c0 = to_coords(&start);
        let mut objective = |c: &[f64]| -> f64 {
            evaluations += 1;
            let full = [c[0], c[1], if spins { c[2] } else { 0.0 }, if spins { c[3] } else { 0.0 }];
            let Some(t) = from_coords(&full, spin_max) else { return 1.0 };
            let mut p = BinaryParams::new(t.mass1, t.mass2).with_spins(t.spin1z, t.spin2z);
            p.f_lower = f_lower_hz;
            if generator.plus_band(&p, &mut buf).is_err() {
                return 1.0;
            }
            sf.overlap_band(&buf, PeakRefinement::Exact).map(|o| -o.overlap).unwrap_or(1.0)
        };
        let dims = if spins { 4 } else { 2 };
        let steps = [0.002, 0.01, 0.05, 0.05];
        let mut simplex = vec![c0[..dims].to_vec()];
        for d in 0..dims {
            let mut p = c0[..dims].to_vec();
            // step towards the interior of the η and spin boxes
            let toward = if (d == 1 && p[1] + steps[1] > 0.25) || (d >= 2 && p[d] > 0.0) { -1.0 } else { 1.0 };
            p[d] += toward * steps[d];
            simplex.push(p);
        }
        let (x, v) = nelder_mead(&mut objective, simplex, 1e-7, 120 * dims);
        let mut full = [x[0], x[1], 0.0, 0.0];
        if spins {
            full[2] = x[2];
            full[3] = x[3];
        }
        let (ff, template) = match from_coords(&full, spin_max) {
            Some(t) if -v >= start_ff => (-v, t),
            _ => (start_ff, start),
        };
        if best.as_ref().is_none_or(|b| ff > b.fitting_factor) {
            best = Some(Refined { fitting_factor: ff, template, evaluations: 0 });
        }
    }
    best.map(|mut b| {
        b.evaluations = evaluations;
        b
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nelder_mead_minimises_rosenbrock() {
        let rosen = |p: &[f64]| (1.0 - p[0]).powi(2) + 100.0 * (p[1] - p[0] * p[0]).powi(2);
        let simplex = vec![vec![-1.2, 1.0], vec![-1.0, 1.0], vec![-1.2, 1.2]];
        let (x, v) = nelder_mead(rosen, simplex, 1e-14, 2000);
        assert!(v < 1e-8 && (x[0] - 1.0).abs() < 1e-3, "{x:?} {v}");
    }

    #[test]
    fn coordinates_round_trip() {
        let t = Template { mass1: 12.3, mass2: 4.5, spin1z: 0.3, spin2z: -0.2 };
        let back = from_coords(&to_coords(&t), 0.99).unwrap();
        assert!((back.mass1 - t.mass1).abs() < 1e-10 && (back.mass2 - t.mass2).abs() < 1e-10);
        assert!(from_coords(&[1.0, 0.3, 0.0, 0.0], 0.99).is_none());
        assert!(from_coords(&[1.0, 0.2, 1.2, 0.0], 0.99).is_none());
    }
}
