//! Ordinary differential equations: the adaptive Dormand–Prince 5(4) integrator with its
//! continuous extension (Dormand & Prince 1980, J. Comput. Appl. Math. 6, 19; Hairer, Nørsett &
//! Wanner, *Solving Ordinary Differential Equations I*, 2nd ed., §II.4–II.6), and the classical
//! fourth-order Runge–Kutta step in the order of operations of GSL's `rk4` stepper.

/// The integration took `max_steps` steps without the callback stopping it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("no end after {max_steps} ODE steps")]
pub struct StepLimit {
    pub max_steps: usize,
}

// Butcher tableau of DOPRI5 (Dormand & Prince 1980; Hairer–Nørsett–Wanner I, Table II.5.2). The
// nodes c = (0, 1/5, 3/10, 4/5, 8/9, 1, 1) are not needed: the integrator takes autonomous systems
// y′ = f(y) (a time dependence is a component with derivative 1).
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Error coefficients b − b̂ (5th minus embedded 4th order).
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (Hairer–Nørsett–Wanner I, §II.6, DOPRI5's CONTD5 coefficients).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// One step's continuous extension: y(t₀ + θh) = c₀ + θ(c₁ + (1−θ)(c₂ + θ(c₃ + (1−θ)c₄))).
#[derive(Debug, Clone, Copy)]
pub struct Segment<const N: usize> {
    /// Start of the step.
    pub t0: f64,
    /// Step size (negative when integrating backwards).
    pub h: f64,
    /// The coefficients c₀ … c₄ of the continuous extension.
    pub c: [[f64; N]; 5],
}

impl<const N: usize> Segment<N> {
    /// Component i of y(t₀ + θh).
    #[inline(always)]
    pub fn eval_component(&self, th: f64, i: usize) -> f64 {
        let c = &self.c;
        let om = 1.0 - th;
        c[0][i] + th * (c[1][i] + om * (c[2][i] + th * (c[3][i] + om * c[4][i])))
    }

    #[inline(always)]
    pub fn eval_theta(&self, th: f64) -> [f64; N] {
        std::array::from_fn(|i| self.eval_component(th, i))
    }
}

/// The dense output of a whole integration (steps in time order, forward).
#[derive(Debug, Clone)]
pub struct Dense<const N: usize> {
    pub segments: Vec<Segment<N>>,
}

impl<const N: usize> Dense<N> {
    /// y(t) for t within the integrated range (binary search).
    pub fn eval(&self, t: f64) -> Option<[f64; N]> {
        let first = self.segments.first()?;
        let last = self.segments.last()?;
        if !(t >= first.t0 && t <= last.t0 + last.h) {
            return None;
        }
        let idx = self.segments.partition_point(|s| s.t0 + s.h < t).min(self.segments.len() - 1);
        let s = &self.segments[idx];
        Some(s.eval_theta((t - s.t0) / s.h))
    }
}

/// What the step callback tells the integrator.
pub enum Control {
    Continue,
    Stop,
}

/// How an integration ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ended {
    /// The callback asked to stop.
    Stopped,
    /// The right-hand side became invalid and the step could not be reduced further.
    Breakdown,
}

/// Adaptive DOPRI5 from (t0, y0) with initial step h0 (its sign is the direction), until the
/// callback stops it or the RHS breaks down. `rhs` returns None where the model is invalid.
/// Error norm: RMS of err_i/(atol_i + rtol·max(|y_i|, |y_new,i|)) (Hairer's), step control with
/// the PI stabilisation β = 0.04 of DOPRI5. Returns (how it ended, RHS evaluations), or
/// [`StepLimit`] when `max_steps` accepted and rejected steps did not end it.
#[allow(clippy::too_many_arguments)] // the integrator's inputs; a struct would only rename them
pub fn dopri5<const N: usize>(
    rhs: &mut impl FnMut(&[f64; N]) -> Option<[f64; N]>,
    t0: f64,
    y0: [f64; N],
    h0: f64,
    rtol: f64,
    atol: [f64; N],
    max_steps: usize,
    on_step: &mut impl FnMut(&Segment<N>, &[f64; N]) -> Control,
) -> Result<(Ended, usize), StepLimit> {
    let mut n_eval = 0usize;
    let mut t = t0;
    let mut y = y0;
    let mut k1 = match rhs(&y) {
        Some(k) => k,
        None => return Ok((Ended::Breakdown, 1)),
    };
    n_eval += 1;
    let mut h = h0;
    let h_min = 1e-12 * h0.abs();
    let (beta, expo1) = (0.04, 0.2 - 0.04 * 0.75);
    let mut err_old: f64 = 1e-4;
    let mut rejected_last = false;
    let add = |y: &[f64; N], terms: &[(f64, &[f64; N])], h: f64| -> [f64; N] {
        let mut out = *y;
        for i in 0..N {
            let mut s = 0.0;
            for (a, k) in terms {
                s += a * k[i];
            }
            out[i] += h * s;
        }
        out
    };
    for _ in 0..max_steps {
        // Stages.
        let stages = (|| {
            let k2 = rhs(&add(&y, &[(A21, &k1)], h))?;
            let k3 = rhs(&add(&y, &[(A31, &k1), (A32, &k2)], h))?;
            let k4 = rhs(&add(&y, &[(A41, &k1), (A42, &k2), (A43, &k3)], h))?;
            let k5 = rhs(&add(&y, &[(A51, &k1), (A52, &k2), (A53, &k3), (A54, &k4)], h))?;
            let k6 = rhs(&add(&y, &[(A61, &k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)], h))?;
            let y_new = add(&y, &[(A71, &k1), (A73, &k3), (A74, &k4), (A75, &k5), (A76, &k6)], h);
            let k7 = rhs(&y_new)?;
            Some((k2, k3, k4, k5, k6, y_new, k7))
        })();
        n_eval += 6;
        let Some((_k2, k3, k4, k5, k6, y_new, k7)) = stages else {
            // Invalid model somewhere in the step: shrink.
            h *= 0.25;
            rejected_last = true;
            if h.abs() < h_min {
                return Ok((Ended::Breakdown, n_eval));
            }
            continue;
        };
        let mut err = 0.0;
        for i in 0..N {
            let ei = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            let sk = atol[i] + rtol * y[i].abs().max(y_new[i].abs());
            err += (ei / sk) * (ei / sk);
        }
        let err = (err / N as f64).sqrt();
        if !err.is_finite() {
            h *= 0.25;
            rejected_last = true;
            if h.abs() < h_min {
                return Ok((Ended::Breakdown, n_eval));
            }
            continue;
        }
        // Step-size factor (Hairer's DOPRI5 controller).
        let fac11 = err.powf(expo1);
        let mut fac = fac11 / err_old.powf(beta) / 0.9;
        fac = fac.clamp(1.0 / 10.0, 1.0 / 0.2);
        if err <= 1.0 {
            err_old = err.max(1e-4);
            let mut seg = Segment { t0: t, h, c: [[0.0; N]; 5] };
            for i in 0..N {
                let dy = y_new[i] - y[i];
                let bspl = h * k1[i] - dy;
                seg.c[0][i] = y[i];
                seg.c[1][i] = dy;
                seg.c[2][i] = bspl;
                seg.c[3][i] = dy - h * k7[i] - bspl;
                seg.c[4][i] = h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
            }
            t += h;
            y = y_new;
            k1 = k7;
            if let Control::Stop = on_step(&seg, &y) {
                return Ok((Ended::Stopped, n_eval));
            }
            let mut h_new = h / fac;
            if rejected_last {
                h_new = if h > 0.0 { h_new.min(h) } else { h_new.max(h) };
            }
            rejected_last = false;
            h = h_new;
        } else {
            h /= (fac11 / 0.9).min(1.0 / 0.2);
            rejected_last = true;
            if h.abs() < h_min {
                return Ok((Ended::Breakdown, n_eval));
            }
        }
    }
    Err(StepLimit { max_steps })
}

/// One classical RK4 step of size `h` of the autonomous system y′ = f(y) from `y` with start
/// derivative `k1`, in the order of operations of GSL's `rk4_step` (y += h/6 k₁; y += h/3 k₂;
/// y += h/3 k₃; y += h/6 k₄), so that a port of a GSL-based LAL integrator reproduces its bits.
#[inline(always)]
pub fn rk4_step<const N: usize>(f: impl Fn(&[f64; N]) -> [f64; N], y: &mut [f64; N], k1: [f64; N], h: f64) {
    let y0 = *y;
    let h6 = h / 6.0;
    let h3 = h / 3.0;
    let half_h = 0.5 * h;
    let at = |k: &[f64; N], step: f64| -> [f64; N] {
        let mut p = y0;
        for i in 0..N {
            p[i] = y0[i] + step * k[i];
        }
        p
    };
    for i in 0..N {
        y[i] += h6 * k1[i];
    }
    let k2 = f(&at(&k1, half_h));
    for i in 0..N {
        y[i] += h3 * k2[i];
    }
    let k3 = f(&at(&k2, half_h));
    for i in 0..N {
        y[i] += h3 * k3[i];
    }
    let k4 = f(&at(&k3, h));
    for i in 0..N {
        y[i] += h6 * k4[i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn integrate<const N: usize>(
        rhs: &mut impl FnMut(&[f64; N]) -> Option<[f64; N]>,
        y0: [f64; N],
        h0: f64,
        rtol: f64,
        t_end: f64,
    ) -> (Dense<N>, usize) {
        let mut segments = Vec::new();
        let (ended, n) = dopri5(rhs, 0.0, y0, h0, rtol, [rtol; N], 1_000_000, &mut |s: &Segment<N>, _| {
            segments.push(*s);
            if s.t0 + s.h >= t_end {
                Control::Stop
            } else {
                Control::Continue
            }
        })
        .unwrap();
        assert_eq!(ended, Ended::Stopped);
        (Dense { segments }, n)
    }

    /// The DOPRI5 dense output is of order 4: it reproduces polynomial solutions of degree ≤ 4
    /// exactly, and on y′ = −y its mid-step error scales as h⁵.
    #[test]
    fn dopri5_dense_output_order() {
        // y′ = (1, 4 y₀³): y = (t, t⁴).
        let mut rhs = |y: &[f64; 2]| Some([1.0, 4.0 * y[0] * y[0] * y[0]]);
        let (d, _) = integrate(&mut rhs, [0.0, 0.0], 0.3, 1e-6, 2.0);
        for k in 0..200 {
            let t = 0.01 * k as f64;
            let y = d.eval(t).unwrap();
            assert!((y[0] - t).abs() < 1e-13 && (y[1] - t.powi(4)).abs() < 1e-12, "t={t}: {y:?}");
        }
        let err_for = |h: f64| {
            let mut rhs = |y: &[f64; 1]| Some([-y[0]]);
            let mut seg = None;
            let _ = dopri5(&mut rhs, 0.0, [1.0], h, 1.0, [1.0], 1, &mut |s, _| {
                seg = Some(*s);
                Control::Stop
            });
            let s = seg.unwrap();
            (s.eval_theta(0.5)[0] - (-0.5 * h).exp()).abs()
        };
        let ratio = err_for(0.2) / err_for(0.1);
        assert!((ratio - 32.0).abs() < 6.0, "dense output error ratio {ratio} (order 4 ⇒ 32)");
    }

    /// The harmonic oscillator y″ = −y over ten periods: the adaptive solution and its dense
    /// output follow (cos t, −sin t) within a small multiple of the tolerance, and a tighter
    /// tolerance gives a smaller error.
    #[test]
    fn dopri5_harmonic_oscillator() {
        let err_at = |rtol: f64| {
            let mut rhs = |y: &[f64; 2]| Some([y[1], -y[0]]);
            let t_end = 20.0 * std::f64::consts::PI;
            let (d, n) = integrate(&mut rhs, [1.0, 0.0], 0.01, rtol, t_end);
            let worst = (0..=1000)
                .map(|k| {
                    let t = t_end * k as f64 / 1000.0;
                    let y = d.eval(t).unwrap();
                    (y[0] - t.cos()).abs().max((y[1] + t.sin()).abs())
                })
                .fold(0.0, f64::max);
            (worst, n)
        };
        let (e6, n6) = err_at(1e-6);
        let (e10, n10) = err_at(1e-10);
        assert!(e6 < 1e-4 && e10 < 1e-8, "errors {e6:e} (rtol 1e-6), {e10:e} (rtol 1e-10)");
        assert!(e10 < e6 * 1e-2 && n10 > n6, "tightening the tolerance: {e6:e} → {e10:e}, {n6} → {n10} evaluations");
    }

    /// A right-hand side that becomes invalid (here beyond t = 1, blow-up of y′ = y² from y = 1)
    /// ends the integration as a breakdown at the singularity, not as a panic or NaN.
    #[test]
    fn dopri5_reports_breakdown() {
        let mut rhs = |y: &[f64; 1]| if y[0] < 1e8 { Some([y[0] * y[0]]) } else { None };
        let mut last_t = 0.0;
        let (ended, _) = dopri5(&mut rhs, 0.0, [1.0], 1e-3, 1e-10, [1e-10], 100_000, &mut |s, _| {
            last_t = s.t0 + s.h;
            Control::Continue
        })
        .unwrap();
        assert_eq!(ended, Ended::Breakdown);
        assert!((last_t - 1.0).abs() < 1e-6, "stopped at t = {last_t}, the singularity is at 1");
        let mut rhs = |y: &[f64; 1]| Some([-y[0]]);
        let limit = dopri5(&mut rhs, 0.0, [1.0], 1e-3, 1e-10, [1e-10], 10, &mut |_, _| Control::Continue);
        assert_eq!(limit, Err(StepLimit { max_steps: 10 }));
    }

    /// RK4 is fourth order: halving the step on y′ = −y divides the global error by ≈ 16.
    #[test]
    fn rk4_is_fourth_order() {
        let err_for = |n: usize| {
            let h = 1.0 / n as f64;
            let f = |y: &[f64; 2]| [-y[0], y[0]];
            let mut y = [1.0, 0.0];
            for _ in 0..n {
                let k1 = f(&y);
                rk4_step(f, &mut y, k1, h);
            }
            (y[0] - (-1f64).exp()).abs()
        };
        let ratio = err_for(20) / err_for(40);
        assert!((ratio - 16.0).abs() < 1.0, "error ratio {ratio} (order 4 ⇒ 16)");
    }
}
