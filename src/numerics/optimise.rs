//! Optimisation and root finding: bisection for a bracketed monotone root, Brent's minimiser in one dimension (Brent 1973, *Algorithms for Minimization
//! without Derivatives*, ch. 5; the `localmin` procedure), Nelder–Mead in several (Nelder & Mead
//! 1965, Comput. J. 7, 308), and restarts of a stalled simplex search.

/// The root of `g` on [a, b] by bisection, g(a) < 0 ≤ g(b) (a monotone bracket), to an interval
/// of `tol` or 200 halvings; returns the interval's midpoint.
pub fn bisect_root(g: impl Fn(f64) -> f64, mut a: f64, mut b: f64, tol: f64) -> f64 {
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if g(m) < 0.0 {
            a = m;
        } else {
            b = m;
        }
        if b - a < tol {
            break;
        }
    }
    0.5 * (a + b)
}

/// Brent's method (parabolic interpolation with golden-section fallback) for the minimum of `f` on
/// [a, b]; returns (x, f(x)). Tolerance `tol` in x.
pub fn brent_minimize(mut f: impl FnMut(f64) -> f64, mut a: f64, mut b: f64, x0: f64, tol: f64) -> (f64, f64) {
    const CGOLD: f64 = 0.381_966_011_250_105_1;
    let (mut x, mut w, mut v) = (x0, x0, x0);
    let mut fx = f(x);
    let (mut fw, mut fv) = (fx, fx);
    let (mut d, mut e) = (0.0_f64, 0.0_f64);
    for _ in 0..100 {
        let xm = 0.5 * (a + b);
        let tol1 = tol + 1e-15 * x.abs();
        let tol2 = 2.0 * tol1;
        if (x - xm).abs() <= tol2 - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol1 {
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            let etemp = e;
            e = d;
            if p.abs() < (0.5 * q * etemp).abs() && p > q * (a - x) && p < q * (b - x) {
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = tol1.copysign(xm - x);
                }
                golden = false;
            }
        }
        if golden {
            e = if x >= xm { a - x } else { b - x };
            d = CGOLD * e;
        }
        let u = if d.abs() >= tol1 { x + d } else { x + tol1.copysign(d) };
        let fu = f(u);
        if fu <= fx {
            if u >= x {
                a = x;
            } else {
                b = x;
            }
            (v, w, x) = (w, x, u);
            (fv, fw, fx) = (fw, fx, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, w) = (w, u);
                (fv, fw) = (fw, fu);
            } else if fu <= fv || v == x || v == w {
                v = u;
                fv = fu;
            }
        }
    }
    (x, fx)
}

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

/// Minimise by `search` (a Nelder–Mead run from a simplex) from the simplex `simplex_at(x0)`,
/// where `x0` has the value `v0`, then again from each result with the fresh simplex
/// `simplex_at(result)`, while a round (the first one included) gains at least `min_gain`,
/// for at most `max_rounds` rounds. Returns the best point and value (never worse than `v0`).
pub fn minimise_with_restarts(
    mut search: impl FnMut(Vec<Vec<f64>>) -> (Vec<f64>, f64),
    simplex_at: impl Fn(&[f64]) -> Vec<Vec<f64>>,
    x0: Vec<f64>,
    v0: f64,
    min_gain: f64,
    max_rounds: usize,
) -> (Vec<f64>, f64) {
    let (mut x, mut v) = (x0, v0);
    for _ in 0..max_rounds {
        let (x_new, v_new) = search(simplex_at(&x));
        let gain = v - v_new;
        if gain > 0.0 {
            (x, v) = (x_new, v_new);
        }
        if !(gain >= min_gain) {
            break;
        }
    }
    (x, v)
}

#[cfg(test)]
mod tests {

    #[test]
    fn bisection_finds_a_bracketed_root() {
        let r = bisect_root(|x| x * x - 2.0, 0.0, 2.0, 1e-12);
        assert!((r - 2f64.sqrt()).abs() < 1e-12, "{r}");
    }

    use super::*;

    #[test]
    fn brent_finds_parabola_minimum() {
        let (x, fx) = brent_minimize(|x| (x - 0.3).powi(2) + 1.0, -1.0, 1.0, 0.0, 1e-10);
        assert!((x - 0.3).abs() < 1e-8 && (fx - 1.0).abs() < 1e-15);
    }

    /// cos on [2, 4]: the minimum at π, found to the tolerance.
    #[test]
    fn brent_finds_the_minimum_of_cos() {
        let (x, fx) = brent_minimize(f64::cos, 2.0, 4.0, 2.5, 1e-10);
        assert!((x - std::f64::consts::PI).abs() < 1e-8 && (fx + 1.0).abs() < 1e-15, "{x} {fx}");
    }

    #[test]
    fn nelder_mead_minimises_rosenbrock() {
        let rosen = |p: &[f64]| (1.0 - p[0]).powi(2) + 100.0 * (p[1] - p[0] * p[0]).powi(2);
        let simplex = vec![vec![-1.2, 1.0], vec![-1.0, 1.0], vec![-1.2, 1.2]];
        let (x, v) = nelder_mead(rosen, simplex, 1e-14, 2000);
        assert!(v < 1e-8 && (x[0] - 1.0).abs() < 1e-3, "{x:?} {v}");
    }

    /// McKinnon's (1998) function and starting simplex, on which Nelder–Mead converges to the
    /// non-stationary point (0, 0); a restart from there with a fresh simplex reaches the minimum
    /// f(0, −½) = −¼.
    #[test]
    fn restarts_rescue_a_stalled_nelder_mead() {
        let mckinnon =
            |p: &[f64]| if p[0] <= 0.0 { 360.0 * p[0] * p[0] } else { 6.0 * p[0] * p[0] } + p[1] + p[1] * p[1];
        let s33 = 33f64.sqrt();
        let start = vec![vec![0.0, 0.0], vec![1.0, 1.0], vec![(1.0 + s33) / 8.0, (1.0 - s33) / 8.0]];
        let (x1, v1) = nelder_mead(mckinnon, start.clone(), 1e-12, 2000);
        assert!(x1[0].abs() < 1e-3 && x1[1].abs() < 1e-3 && v1 > -1e-3, "one run stalls at (0, 0): {x1:?} {v1}");
        let mut first = Some(start);
        let search = |simplex: Vec<Vec<f64>>| nelder_mead(mckinnon, first.take().unwrap_or(simplex), 1e-12, 2000);
        let axis = |x: &[f64]| vec![x.to_vec(), vec![x[0] + 0.5, x[1]], vec![x[0], x[1] + 0.5]];
        let (x, v) = minimise_with_restarts(search, axis, vec![1.0, 1.0], mckinnon(&[1.0, 1.0]), 1e-5, 4);
        assert!((v + 0.25).abs() < 1e-6 && x[0].abs() < 1e-3 && (x[1] + 0.5).abs() < 1e-3, "{x:?} {v}");
    }
}
