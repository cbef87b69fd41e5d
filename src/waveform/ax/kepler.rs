//! The 3PN Kepler equation of the ax model's orbit, solved: l = u − e sin u + x²L₂ + x³L₃
//! (Huerta et al. 2017 Eq. `ecc_anom`; KG06's form, docs/equations.md §8.1, eq:L2, eq:L3KG,
//! eq:L3KG_P) for the eccentric anomaly u at a mean anomaly l, with cos u, sin u and V = v − u.
//! The formulas are the orbit's ([`super::orbit`]); this module holds the solvers: a robust one
//! ([`OrbitCoefficients::solve_kepler`]), a warm-started Halley solve for one sample
//! ([`OrbitCoefficients::solve_kepler_near`]) and the same for four samples at a time, one per lane
//! ([`solve_kepler_lanes`]), written once over [`Real`].

use std::f64::consts::{PI, TAU};

use super::orbit::OrbitCoefficients;
use crate::numerics::lanes::{Real, F4, LANES};

/// The Kepler equation and its u-derivative at one u (`T = f64`), or at one u per lane
/// (`T = `[`F4`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct KeplerPoint<T = f64> {
    /// Eccentric anomaly u.
    pub u: T,
    /// cos u.
    pub cos_u: T,
    /// sin u.
    pub sin_u: T,
    /// V = v − u (true minus eccentric anomaly, from e_φ).
    pub v_minus_u: T,
    /// l(u) (3PN Kepler equation).
    pub l: T,
    /// ∂l/∂u.
    pub dl_du: T,
    /// 1/(∂l/∂u).
    pub inv_dl_du: T,
    /// ∂²l/∂u² at the last Halley iterate (|δu| < 4e-7 from u; used only by the predictor).
    pub d2l_du2: T,
    /// 1/(1 − e cos u).
    pub inv_d: T,
}

impl KeplerPoint<F4> {
    /// Set lane j to `p`.
    #[inline(always)]
    pub fn set_lane(&mut self, j: usize, p: &KeplerPoint) {
        self.u.0[j] = p.u;
        self.cos_u.0[j] = p.cos_u;
        self.sin_u.0[j] = p.sin_u;
        self.v_minus_u.0[j] = p.v_minus_u;
        self.l.0[j] = p.l;
        self.dl_du.0[j] = p.dl_du;
        self.inv_dl_du.0[j] = p.inv_dl_du;
        self.inv_d.0[j] = p.inv_d;
        self.d2l_du2.0[j] = p.d2l_du2;
    }

    /// Lane j of `new` where `accept[j]`; the other lanes are left as they are.
    #[inline(always)]
    pub fn accept_lanes(&mut self, new: &KeplerPoint<F4>, accept: [bool; LANES]) {
        // A bitwise select, the same operation in every lane: per-lane branches or element
        // access here make the compiler split the solver's vectors into scalars.
        let mask: [u64; LANES] = accept.map(|a| (a as u64).wrapping_neg());
        let pick = |old: &mut F4, n: F4| {
            *old = F4(std::array::from_fn(|j| {
                f64::from_bits((n.0[j].to_bits() & mask[j]) | (old.0[j].to_bits() & !mask[j]))
            }))
        };
        pick(&mut self.u, new.u);
        pick(&mut self.cos_u, new.cos_u);
        pick(&mut self.sin_u, new.sin_u);
        pick(&mut self.v_minus_u, new.v_minus_u);
        pick(&mut self.l, new.l);
        pick(&mut self.dl_du, new.dl_du);
        pick(&mut self.inv_dl_du, new.inv_dl_du);
        pick(&mut self.d2l_du2, new.d2l_du2);
        pick(&mut self.inv_d, new.inv_d);
    }

    /// Lane j.
    #[inline(always)]
    pub fn lane(&self, j: usize) -> KeplerPoint {
        KeplerPoint {
            u: self.u.0[j],
            cos_u: self.cos_u.0[j],
            sin_u: self.sin_u.0[j],
            v_minus_u: self.v_minus_u.0[j],
            l: self.l.0[j],
            dl_du: self.dl_du.0[j],
            inv_dl_du: self.inv_dl_du.0[j],
            d2l_du2: self.d2l_du2.0[j],
            inv_d: self.inv_d.0[j],
        }
    }
}

/// The Kepler equation's parts at one u (see [`KeplerCoefficients::parts`]).
#[derive(Debug, Clone, Copy)]
struct KeplerParts<T> {
    lmu: T,
    dl: T,
    d2l: T,
    vp: T,
    vpp: T,
    id: T,
}

/// The coefficients of the 3PN Kepler equation l(u) of one orbit (`T = f64`) or of one orbit per
/// lane (`T = `[`F4`]): l = u − e sin u + k_s1 s/D + k_s3 s P(c)/D³ + k_v V (see
/// [`OrbitCoefficients`]), with β_φ for V.
#[derive(Debug, Clone, Copy)]
struct KeplerCoefficients<T> {
    e: T,
    beta_phi: T,
    k_s1: T,
    k_s3: T,
    k_v: T,
    kp: [T; 3],
}

/// A starting point for [`OrbitCoefficients::solve_kepler_near`]: u with its cos, sin and V.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeplerGuess {
    /// Eccentric anomaly u.
    pub u: f64,
    /// cos u.
    pub cos_u: f64,
    /// sin u.
    pub sin_u: f64,
    /// V = v − u at u.
    pub v_minus_u: f64,
}

/// (cos d, sin d) for |d| < 0.5 from their Taylor series, with as many terms as |d| needs: the
/// remainders are below 3e-17 absolute (|d| < 0.5) and below 1e-17·|d| for smaller |d|, where
/// the tiers are |d| < 1e-6 (cos to d², sin to d³: the per-sample Newton/Halley corrections),
/// < 0.005 (to d⁶, d⁵), < 0.03 (to d⁸, d⁷: the per-sample advance of the eccentric anomaly).
#[inline(always)]
pub fn small_angle_cos_sin(d: f64) -> (f64, f64) {
    let d2 = d * d;
    if d2 < 1e-12 {
        // Remainders d⁴/24 < 5e-26, d⁵/120 < 1e-32.
        return tiny_angle_cos_sin(d);
    }
    if d2 < 2.5e-5 {
        // Remainders d⁸/8! < 1e-23, d⁷/7! < 2e-20.
        let sn = 1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * (1.0 / 20.0));
        let cs = 1.0 - d2 * 0.5 * (1.0 - d2 * (1.0 / 12.0) * (1.0 - d2 * (1.0 / 30.0)));
        return (cs, d * sn);
    }
    if d2 < 9e-4 {
        // Remainders d¹⁰/10! < 2e-22, d⁹/9! < 6e-20.
        let sn = 1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * (1.0 / 20.0) * (1.0 - d2 * (1.0 / 42.0)));
        let cs = 1.0 - d2 * 0.5 * (1.0 - d2 * (1.0 / 12.0) * (1.0 - d2 * (1.0 / 30.0) * (1.0 - d2 * (1.0 / 56.0))));
        return (cs, d * sn);
    }
    cos_sin_series(d)
}

/// (cos d, sin d) = (1 − d²/2, d − d³/6): for |d| < 1e-5 the remainders are below 5e-22 absolute.
#[inline(always)]
fn tiny_angle_cos_sin<T: Real>(d: T) -> (T, T) {
    let d2 = d * d;
    (-(d2 * 0.5) + 1.0, d * (-(d2 * (1.0 / 6.0)) + 1.0))
}

/// (cos d, sin d) for |d| < 0.5 from their Taylor series to d¹⁴, d¹³ (remainders < 3e-17).
#[inline(always)]
fn cos_sin_series<T: Real>(d: T) -> (T, T) {
    const S: [f64; 6] = [1.0 / 6.0, 1.0 / 20.0, 1.0 / 42.0, 1.0 / 72.0, 1.0 / 110.0, 1.0 / 156.0];
    const C: [f64; 7] = [0.5, 1.0 / 12.0, 1.0 / 30.0, 1.0 / 56.0, 1.0 / 90.0, 1.0 / 132.0, 1.0 / 182.0];
    let d2 = d * d;
    let mut sn = T::splat(1.0);
    for k in (0..6).rev() {
        sn = -(d2 * S[k] * sn) + 1.0;
    }
    let mut cs = T::splat(1.0);
    for k in (0..7).rev() {
        cs = -(d2 * C[k] * cs) + 1.0;
    }
    (cs, d * sn)
}

/// atan(w) for |w| < 0.1 from its Taylor series to w¹⁵ (remainder < 1e-18).
#[inline(always)]
pub fn small_atan<T: Real>(w: T) -> T {
    let w2 = w * w;
    let mut a = T::splat(1.0 / 15.0);
    for k in (0..7).rev() {
        a = -(w2 * a) + 1.0 / (2 * k + 1) as f64;
    }
    w * a
}

/// (cos, sin) of u + δ from (cos u, sin u) = (`c`, `s`) and (cos δ, sin δ) = (`cd`, `sd`).
#[inline(always)]
fn rotated<T: Real>(c: T, s: T, cd: T, sd: T) -> (T, T) {
    (c * cd - s * sd, s * cd + c * sd)
}

/// The fourth-order prediction of the eccentric anomaly's advance δu from a solved point `prev`
/// when l advances by `dl` and e by `de` (to `e`): the inverse-function derivatives u' = 1/l',
/// u'' = −l''/l'³, u''' = (3l''² − l'l''')/l'⁵, u'''' = (10l'l''l''' − l'²l'''' − 15l''³)/l'⁷ with
/// l' and l'' of the 3PN equation and the Newtonian l''' ≈ e cos u, l'''' ≈ −e sin u, plus the
/// drift of e, ∂u/∂e|_l = −(∂l/∂e)/l' ≈ sin u/l' (it dominates early in the inspiral: Δe ~ 5e-7
/// per sample at e = 0.4, 15 Hz, (5, 5) M☉, 8192 Hz).
#[inline(always)]
pub fn predicted_advance<T: Real>(prev: &KeplerPoint<T>, dl: T, e: T, de: T) -> T {
    let (l1, l2, l3, l4) = (prev.dl_du, prev.d2l_du2, e * prev.cos_u, -(e * prev.sin_u));
    let i1 = prev.inv_dl_du;
    let i2 = i1 * i1;
    let i3 = i2 * i1;
    let u2 = -l2 * i3;
    let u3 = (l2 * 3.0 * l2 - l1 * l3) * i3 * i2;
    let u4 = (l1 * 10.0 * l2 * l3 - l1 * l1 * l4 - l2 * 15.0 * l2 * l2) * i3 * i3 * i1;
    dl * (i1 + dl * (u2 * 0.5 + dl * (u3 * (1.0 / 6.0) + dl * (1.0 / 24.0) * u4))) + prev.sin_u * de * i1
}

/// The guess at u + δ from a solved point (`c`, `s`) = (cos u, sin u) of a nearby orbit with
/// β_φ = `prev_beta`, for the orbit with β_φ = `beta`: (cos, sin) at u + δ and
/// w = (z − z_prev)/(1 + z z_prev) with z = β sin u/(1 − β cos u), so that
/// V = V_prev + 2 atan w (the atan addition formula).
#[inline(always)]
fn rotated_guess<T: Real>(beta: T, c: T, s: T, prev_beta: T, cd: T, sd: T) -> (T, T, T) {
    let (c1, s1) = rotated(c, s, cd, sd);
    // z = n/d, z_p = n_p/d_p: w = (n d_p − n_p d)/(d d_p + n n_p).
    let (n, d) = (beta * s1, -(beta * c1) + 1.0);
    let (np, dp) = (prev_beta * s, -(prev_beta * c) + 1.0);
    let w = (n * dp - np * d) / (d * dp + n * np);
    (c1, s1, w)
}

impl<T: Real> KeplerParts<T> {
    /// V at u + δ by its second-order Taylor series (error ≲ |V'''|δ³/6 ≲ 1e-16 for |δ| < 1e-5).
    #[inline(always)]
    fn advanced_v(&self, v: T, du: T) -> T {
        v + du * (self.vp + self.vpp * 0.5 * du)
    }

    /// One Halley step toward l(u) = `lr` from u: δ = δ_N/(1 + ε), ε = l''δ_N/(2l') ≪ 1, expanded
    /// to ε³ (error ≲ 1e-20). Returns (δ, 1/l').
    #[inline(always)]
    fn halley_step(&self, u: T, lr: T) -> (T, T) {
        let f = u + self.lmu - lr;
        let idl = T::splat(1.0) / self.dl;
        let dn = -f * idl;
        let eps = self.d2l * 0.5 * dn * idl;
        (dn * (-(eps * (-(eps * (-eps + 1.0)) + 1.0)) + 1.0), idl)
    }
}

impl<T: Real> KeplerCoefficients<T> {
    /// (l − u, ∂l/∂u, ∂²l/∂u², ∂V/∂u, ∂²V/∂u², 1/D) with one division: with D = 1 − e c and
    /// B = 1 − 2βc + β², 1/D and 1/B come from 1/(D·B); ∂V/∂u = 2β(c − β)/B (docs/equations.md §8.6),
    /// ∂²V/∂u² = −2βs(1 − β²)/B². With h = s/D and g = sP(c)/D³ (P' = dP/dc):
    /// h' = (c − e)/D², h'' = −s[D + 2e(c − e)]/D³; g' = A/D³ − 3eB/D⁴ with A = cP − s²P',
    /// B = s²P, and g'' = A'/D³ − 3esA/D⁴ − 3eB'/D⁴ + 12e²sB/D⁵, A' = −sP − 3scP' + s³P'',
    /// B' = 2scP − s³P'.
    #[inline(always)]
    fn parts(&self, c: T, s: T, v: T) -> KeplerParts<T> {
        let e = self.e;
        let b = self.beta_phi;
        let d = -(e * c) + 1.0;
        let bb = -(b * 2.0 * c) + 1.0 + b * b;
        let inv = T::splat(1.0) / (d * bb);
        let id = bb * inv;
        let ib = d * inv;
        let id2 = id * id;
        let id3 = id2 * id;
        let id4 = id3 * id;
        let p = self.kp[0] + c * (self.kp[1] + c * self.kp[2]);
        let dp = self.kp[1] + c * 2.0 * self.kp[2];
        let ddp = self.kp[2] * 2.0;
        let s2 = s * s;
        let lmu = -e * s + self.k_s1 * s * id + self.k_s3 * s * p * id3 + self.k_v * v;
        let vp = b * 2.0 * (c - b) * ib;
        let vpp = -(b * 2.0) * s * (-(b * b) + 1.0) * ib * ib;
        let a_ = c * p - s2 * dp;
        let b_ = s2 * p;
        let dl =
            -(e * c) + 1.0 + self.k_s1 * (c - e) * id2 + self.k_s3 * (a_ * id3 - e * 3.0 * b_ * id4) + self.k_v * vp;
        let da = -s * p - s * 3.0 * c * dp + s2 * s * ddp;
        let db = s * 2.0 * c * p - s2 * s * dp;
        let g2 = da * id3 - e * 3.0 * s * a_ * id4 - e * 3.0 * db * id4 + e * 12.0 * e * s * b_ * id4 * id;
        let h2 = -s * (d + e * 2.0 * (c - e)) * id3;
        let d2l = e * s + self.k_s1 * h2 + self.k_s3 * g2 + self.k_v * vpp;
        KeplerParts { lmu, dl, d2l, vp, vpp, id }
    }

    /// The solved point after a last Halley step `du` (|du| < 4e-7, so the remaining error is
    /// ≲ |l'''|δ³ ≲ 1e-19) from u with `kp` = parts at u and `idl` = 1/l'(u): cos, sin and V at
    /// u + du by series, and l, l', 1/l', 1/D carried to u + du by Taylor series instead of a
    /// re-evaluation (errors ≲ |l'''|δ²/2 ≲ 1e-13).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)] // the state of one Halley iteration
    fn converged(&self, kp: &KeplerParts<T>, u: T, c: T, s: T, v: T, du: T, idl: T) -> KeplerPoint<T> {
        let (cd, sd) = tiny_angle_cos_sin(du);
        let (c1, s1) = rotated(c, s, cd, sd);
        let dl = kp.dl + kp.d2l * du;
        let dd = kp.d2l * du * idl;
        let inv_dl = idl * (-(dd * (-(dd * (-dd + 1.0)) + 1.0)) + 1.0);
        let ed = self.e * (c1 - c) * kp.id; // 1/D_new = (1/D)/(1 − e Δc/D)
        let inv_d = kp.id * (ed * (ed * (ed + 1.0) + 1.0) + 1.0);
        let l = u + kp.lmu + du * (kp.dl + kp.d2l * 0.5 * du);
        KeplerPoint {
            u: u + du,
            cos_u: c1,
            sin_u: s1,
            v_minus_u: kp.advanced_v(v, du),
            l,
            dl_du: dl,
            inv_dl_du: inv_dl,
            d2l_du2: kp.d2l,
            inv_d,
        }
    }
}

/// Iteration limit of the Kepler solvers.
const KEPLER_MAX_ITER: usize = 60;

impl OrbitCoefficients {
    /// The solved point at (u, cos u, sin u, V).
    #[inline(always)]
    fn point(&self, u: f64, c: f64, s: f64, v: f64) -> KeplerPoint {
        let kp = self.kepler_parts_v(c, s, v);
        KeplerPoint {
            u,
            cos_u: c,
            sin_u: s,
            v_minus_u: v,
            l: u + kp.lmu,
            dl_du: kp.dl,
            inv_dl_du: 1.0 / kp.dl,
            inv_d: kp.id,
            d2l_du2: kp.d2l,
        }
    }

    /// The coefficients of the Kepler equation alone.
    #[inline(always)]
    fn kepler_coefficients(&self) -> KeplerCoefficients<f64> {
        let (e, beta_phi, k_s1, k_s3, k_v, kp) = (self.e, self.beta_phi, self.k_s1, self.k_s3, self.k_v, self.kp);
        KeplerCoefficients { e, beta_phi, k_s1, k_s3, k_v, kp }
    }

    /// [`KeplerCoefficients::parts`] of this orbit.
    #[inline(always)]
    fn kepler_parts_v(&self, c: f64, s: f64, v: f64) -> KeplerParts<f64> {
        self.kepler_coefficients().parts(c, s, v)
    }

    /// The 3PN Kepler equation l(u) and ∂l/∂u (Huerta et al. 2017 Eq. `ecc_anom`; docs/equations.md §8.1, §2.5).
    pub fn kepler_point(&self, u: f64) -> KeplerPoint {
        let (s, c) = u.sin_cos();
        let v = self.v_minus_u(c, s);
        self.point(u, c, s, v)
    }

    /// ∂²l/∂u² at u (tests; exact, docs/equations.md §8.1 differentiated twice).
    pub fn d2l_du2(&self, u: f64) -> f64 {
        let (s, c) = u.sin_cos();
        self.kepler_parts_v(c, s, self.v_minus_u(c, s)).d2l
    }

    /// Solve the Kepler equation for u given the mean anomaly `l` (any real value): reduce l to
    /// l_r ∈ [−π, π] (l(u + 2π) = l(u) + 2π), bracket u_r in [−π, π] (l(±π) = ±π exactly), and
    /// iterate Newton's method safeguarded by bisection, from the Newtonian starter u = l_r +
    /// e sin l_r/(1 − e cos l_r)... to |δu| ≤ 4e-16·max(1, |u|). Returns `None` only if the
    /// iteration fails to converge (the orbit functions are not finite).
    pub fn solve_kepler(&self, l: f64) -> Option<KeplerPoint> {
        let k = (l / TAU).round();
        let lr = l - k * TAU;
        let (mut lo, mut hi) = (-PI, PI);
        let e = self.e;
        // Starter: one Newton step on the Newtonian equation from u = l_r + e sin l_r.
        let u0 = lr + e * lr.sin();
        let mut u = (u0 - (u0 - e * u0.sin() - lr) / (1.0 - e * u0.cos())).clamp(lo, hi);
        for _ in 0..KEPLER_MAX_ITER {
            let kp = self.kepler_point(u);
            let f = kp.l - lr;
            if !f.is_finite() || !kp.dl_du.is_finite() {
                return None;
            }
            if f == 0.0 {
                return Some(self.shift(kp, k));
            }
            if f < 0.0 {
                lo = u;
            } else {
                hi = u;
            }
            let mut un = u - f / kp.dl_du;
            if !(un > lo && un < hi && kp.dl_du > 0.0) {
                un = 0.5 * (lo + hi);
            }
            let du = un - u;
            u = un;
            if du.abs() <= 4e-16 * u.abs().max(1.0) || hi - lo <= 4e-16 {
                let kp = self.kepler_point(u);
                return Some(self.shift(kp, k));
            }
        }
        None
    }

    /// Add 2πk to u and l of a solved point.
    fn shift(&self, mut kp: KeplerPoint, k: f64) -> KeplerPoint {
        kp.u += k * TAU;
        kp.l += k * TAU;
        kp
    }

    /// Fast Kepler solve for per-sample use: given the reduced mean anomaly `lr` and a nearby
    /// guess (u, cos u, sin u, V at u — consistent to rounding, |u − u*| ≲ 1e-3), do Halley steps
    /// (exact l'', third order) updating cos u, sin u by angle addition ([`small_angle_cos_sin`],
    /// exact to rounding) and V by its second-order Taylor series when |δ| < 1e-5 (error ≲ 1e-16;
    /// otherwise V is recomputed with atan). After the step with |δ| < 4e-7 the point is returned
    /// with l, ∂l/∂u and 1/D carried to the new u by Taylor series (errors ≲ 1e-13), which saves a
    /// re-evaluation. Falls back to [`Self::solve_kepler`] for a poor guess. Returns the point at
    /// the reduced u.
    pub fn solve_kepler_near(&self, lr: f64, guess: &KeplerGuess) -> Option<KeplerPoint> {
        let (mut c, mut s, mut v, mut u) = (guess.cos_u, guess.sin_u, guess.v_minus_u, guess.u);
        let k = self.kepler_coefficients();
        for _ in 0..4 {
            let kp = k.parts(c, s, v);
            let (du, idl) = kp.halley_step(u, lr);
            if !(du.abs() < 2e-3) {
                break; // poor guess or non-finite: robust path
            }
            if du.abs() < 4e-7 {
                return Some(k.converged(&kp, u, c, s, v, du, idl));
            }
            let (cd, sd) = small_angle_cos_sin(du);
            (c, s) = rotated(c, s, cd, sd);
            u += du;
            v = if du.abs() < 1e-5 { kp.advanced_v(v, du) } else { self.v_minus_u(c, s) };
        }
        self.solve_kepler(lr)
    }

    /// A [`KeplerGuess`] at u computed directly (sin_cos and atan).
    pub fn guess_at(&self, u: f64) -> KeplerGuess {
        let (s, c) = u.sin_cos();
        KeplerGuess { u, cos_u: c, sin_u: s, v_minus_u: self.v_minus_u(c, s) }
    }

    /// The guess at u + δ from a solved point `prev` of a nearby orbit (previous sample, slightly
    /// different x, e): (cos, sin) rotated by δ, V by the atan addition formula
    /// V = V_prev + 2 atan[(z − z_prev)/(1 + z z_prev)] with z = β sin u/(1 − β cos u) and
    /// `prev_beta` the β_φ of `prev`. No transcendental calls for |δ| < 0.5 and a small change of
    /// V; otherwise computed directly.
    pub fn guess_from(&self, prev: &KeplerPoint, prev_beta: f64, delta: f64) -> KeplerGuess {
        if !(delta.abs() < 0.5) {
            return self.guess_at(prev.u + delta);
        }
        let (cd, sd) = small_angle_cos_sin(delta);
        let (c, s, w) = rotated_guess(self.beta_phi, prev.cos_u, prev.sin_u, prev_beta, cd, sd);
        let v = if w.abs() < 0.1 { prev.v_minus_u + small_atan(w) * 2.0 } else { self.v_minus_u(c, s) };
        KeplerGuess { u: prev.u + delta, cos_u: c, sin_u: s, v_minus_u: v }
    }
}

/// The starts of four Kepler solves, one per lane j: the orbit `orbits[j]` and the reduced mean
/// anomaly `lr[j]`; lane j of the point passed with them to [`solve_kepler_lanes`] is a solved
/// point of a nearby orbit whose u less `u_shift[j]` is in the 2π branch of `lr[j]`, with β_φ
/// `prev_beta[j]`, its mean anomaly behind by `dl[j]` and its eccentricity behind by `de[j]`.
#[derive(Debug, Clone, Copy)]
pub struct LaneStarts<'a> {
    pub orbits: &'a [OrbitCoefficients; LANES],
    pub lr: [f64; LANES],
    pub u_shift: [f64; LANES],
    pub prev_beta: [f64; LANES],
    pub dl: [f64; LANES],
    pub de: [f64; LANES],
}

crate::numerics::simd::dispatch_avx2! {
    /// Four Kepler solves at once, one per lane, from `starts`: [`predicted_advance`], the guess by
    /// rotation and the atan addition formula (as [`OrbitCoefficients::guess_from`]), then one or
    /// two Halley steps as in [`OrbitCoefficients::solve_kepler_near`]. Lane j is flagged false
    /// where that is not enough (the prediction is more than 0.5 rad, the change of V too large for
    /// the series, the first Halley step ≥ 2e-3, the last ≥ 4e-7, or anything non-finite): solve it
    /// with [`OrbitCoefficients::solve_kepler_near`].
    ///
    /// `point` holds the starts on entry (see [`LaneStarts`]); on return each accepted lane holds
    /// its solution and each refused lane still holds its start, for the scalar path. (Solving in
    /// place saves the caller two copies of the point per group.)
    pub fn solve_kepler_lanes(starts: &LaneStarts<'_>, point: &mut KeplerPoint<F4>) -> [bool; LANES] => solve_kepler_lanes_body
}

#[inline(always)]
fn solve_kepler_lanes_body(starts: &LaneStarts<'_>, point: &mut KeplerPoint<F4>) -> [bool; LANES] {
    let LaneStarts { orbits, lr, u_shift, prev_beta, dl, de } = *starts;
    let prev = *point;
    let k = KeplerCoefficients {
        e: F4::gather(orbits, |o| o.e),
        beta_phi: F4::gather(orbits, |o| o.beta_phi),
        k_s1: F4::gather(orbits, |o| o.k_s1),
        k_s3: F4::gather(orbits, |o| o.k_s3),
        k_v: F4::gather(orbits, |o| o.k_v),
        kp: [F4::gather(orbits, |o| o.kp[0]), F4::gather(orbits, |o| o.kp[1]), F4::gather(orbits, |o| o.kp[2])],
    };
    let lr = F4(lr);
    let p = KeplerPoint { u: prev.u - F4(u_shift), ..prev };
    let du0 = predicted_advance(&p, F4(dl), k.e, F4(de));
    let (cd, sd) = cos_sin_series(du0);
    let (c, s, w) = rotated_guess(k.beta_phi, p.cos_u, p.sin_u, F4(prev_beta), cd, sd);
    let v = p.v_minus_u + small_atan(w) * 2.0;
    let u = p.u + du0;
    let kp = k.parts(c, s, v);
    let (du1, idl) = kp.halley_step(u, lr);
    let (solution, last_step) = if du1.abs().all_below(4e-7) {
        (k.converged(&kp, u, c, s, v, du1, idl), du1)
    } else {
        // A second step, from u + δ₁ with V by the atan addition formula (|δ₁| < 2e-3).
        let (cd, sd) = cos_sin_series(du1);
        let (c2, s2, w2) = rotated_guess(k.beta_phi, c, s, k.beta_phi, cd, sd);
        let (u2, v2) = (u + du1, v + small_atan(w2) * 2.0);
        let kp2 = k.parts(c2, s2, v2);
        let (du2, idl2) = kp2.halley_step(u2, lr);
        (k.converged(&kp2, u2, c2, s2, v2, du2, idl2), du2)
    };
    let (du0, w, du1, last_step) = (du0.abs().0, w.abs().0, du1.abs().0, last_step.abs().0);
    let finite = (solution.l + solution.inv_dl_du + solution.inv_d + solution.v_minus_u).0;
    // |w₂| ≤ |δ₁| < 2e-3 needs no check.
    let ok = std::array::from_fn(|j| {
        du0[j] < 0.5 && w[j] < 0.1 && du1[j] < 2e-3 && last_step[j] < 4e-7 && finite[j].is_finite()
    });
    point.accept_lanes(&solution, ok);
    ok
}
