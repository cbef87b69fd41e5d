//! The ax inspiral on its sample grid: from the dense output of the slow variables (x, e, l, λ),
//! each sample's Kepler solve, r, ṙ, φ̇, the oscillating phase W = ∫(φ̇ − x^{3/2}) dt and the
//! polarisations h₊, h× (Huerta et al. 2017 Eqs. `h_plus`, `h_cross`; docs/equations.md §8.6). The
//! physics these samplers evaluate is in [`super::orbit`] and [`super::radiation`]; the evolution
//! that feeds them is in [`super::inspiral`].
//!
//! # Method
//! - φ = λ + W with W = ∫(φ̇ − x^{3/2}) dt, the oscillating part, integrated on the (internal)
//!   sample grid by the sixth-order composite rule that integrates the quintic through six
//!   neighbouring samples over each interval (weights from the moment equations; one-sided
//!   stencils at the two ends). The error of this rule on the oscillating integrand is bounded,
//!   not secular; the internal grid is refined by an integer factor so that it has ≥ 16 points per
//!   orbit at the end (never needed at 8192 Hz above ~5 M☉). At e = 0, W ≡ 0. This is
//!   mathematically φ = ∫φ̇ dt (the ODE of the x-model); tests compare it with φ integrated as a
//!   fifth ODE component at tight tolerance.
//! - On the sample grid, u comes from a warm-started Halley solve of the 3PN Kepler equation, four
//!   samples at a time, one per lane ([`solve_kepler_lanes`], written once for f64 and for four
//!   lanes, [`crate::numerics::lanes`]; [`OrbitCoefficients::solve_kepler_near`] for the samples it
//!   leaves): a fourth-order predictor from the sample four before (the same lane of
//!   the previous group), cos u, sin u by rotation and V = v − u by the atan addition formula (no
//!   transcendental call per sample; re-synchronised every 256 samples), one or two steps; then
//!   r, ṙ (analytic,
//!   docs/equations.md §8.6) and φ̇. cos 2Φ, sin 2Φ for h₊, h× likewise come from a rotation by the phase
//!   increment (re-synchronised every 128 samples). No allocation per sample.
//! - The orbit coefficients (everything in r, φ̇ and the Kepler equation that depends on x and e
//!   only) are evaluated exactly at nodes spaced by 4e-4 of the radiation-reaction time scale and
//!   interpolated in time by cubic Lagrange polynomials in between (relative error ~1e-13; exact
//!   evaluation at every sample once the node spacing would drop below 4 samples, i.e. in the
//!   last few hundred orbits). Measured against exact evaluation at every sample, (5, 5) M☉,
//!   e₀ = 0.4: max |Δφ| 2e-13 rad, max |Δh|/max|h| 5e-13.

use std::f64::consts::{PI, TAU};

use num_complex::Complex64;

use super::kepler::{predicted_advance, solve_kepler_lanes, KeplerPoint, LaneStarts};
use super::orbit::{EtaOrbit, OrbitCoefficients, ORBIT_COEFFICIENT_COUNT};
use crate::numerics::lanes::{F4, LANES};
use crate::numerics::ode::{Dense, Segment};
use crate::numerics::quadrature::interval_weights;
use crate::numerics::trig::sin_cos_into;

/// Observer geometry of Huerta et al. 2017 Eqs. `h_plus`, `h_cross` (docs/equations.md §8.6).
#[derive(Debug, Clone, Copy)]
pub(super) struct Observer {
    /// η G M/(c² R) (strain).
    pub amplitude: f64,
    /// 1 + cos²ι.
    pub c2: f64,
    /// sin²ι.
    pub s2: f64,
    /// cos ι.
    pub ci: f64,
    /// Observer azimuth χ.
    pub chi: f64,
}

impl Observer {
    /// (h₊, h×) from r/M, dr/dt, M φ̇ and cos 2Φ, sin 2Φ (Φ = φ − χ).
    #[inline(always)]
    fn polarisations(&self, r: f64, rd: f64, pd: f64, cos2: f64, sin2: f64) -> (f64, f64) {
        let r2p2 = r * r * pd * pd;
        let ir = 1.0 / r;
        let a = -rd * rd + r2p2 + ir;
        let b = 2.0 * r * rd * pd;
        let cc = -rd * rd - r2p2 + ir;
        let hp = -self.amplitude * (self.c2 * (a * cos2 + b * sin2) + cc * self.s2);
        let hc = -2.0 * self.amplitude * self.ci * (a * sin2 - b * cos2);
        (hp, hc)
    }
}

/// Samples staged before their polarisations are computed a block at a time.
const STAGE_BLOCK: usize = 128;

/// The staged samples of one block and the block's scratch space.
struct Stage {
    len: usize,
    /// x of the samples (e = 0 only: the check x > 0).
    x: [f64; STAGE_BLOCK],
    phi: [f64; STAGE_BLOCK],
    r: [f64; STAGE_BLOCK],
    rd: [f64; STAGE_BLOCK],
    pd: [f64; STAGE_BLOCK],
    angle: [f64; STAGE_BLOCK],
    sin2: [f64; STAGE_BLOCK],
    cos2: [f64; STAGE_BLOCK],
    hp: [f64; STAGE_BLOCK],
    hc: [f64; STAGE_BLOCK],
}

/// The per-sample outputs being filled. Samples are staged and their polarisations computed a
/// block at a time (cos 2Φ, sin 2Φ by [`sin_cos_into`], which vectorises); a sample whose h₊, h×
/// or φ is not finite ends the output before it.
pub(super) struct Output {
    pub phi: Vec<f64>,
    pub hp: Vec<f64>,
    pub hc: Vec<f64>,
    /// The face-on h₊ − ih×, kept only for an inclined observer (face-on it is (hp, −hc)).
    pub face_on: Option<Vec<Complex64>>,
    face_on_observer: Observer,
    observer: Observer,
    stage: Box<Stage>,
    /// A staged sample was not finite: the output ended before it.
    failed: bool,
}

impl Output {
    /// Room for `capacity` samples (and `extra` more in h₊, h× for what is appended later).
    pub fn new(capacity: usize, extra: usize, observer: Observer) -> Self {
        let face_on_observer = Observer { c2: 2.0, s2: 0.0, ci: 1.0, ..observer };
        let inclined = observer.ci != 1.0 || observer.s2 != 0.0;
        let z = [0.0; STAGE_BLOCK];
        Self {
            phi: Vec::with_capacity(capacity),
            hp: Vec::with_capacity(capacity + extra),
            hc: Vec::with_capacity(capacity + extra),
            face_on: inclined.then(|| Vec::with_capacity(capacity)),
            face_on_observer,
            observer,
            stage: Box::new(Stage {
                len: 0,
                x: z,
                phi: z,
                r: z,
                rd: z,
                pd: z,
                angle: z,
                sin2: z,
                cos2: z,
                hp: z,
                hc: z,
            }),
            failed: false,
        }
    }

    /// Stage one sample (φ, r/M, dr/dt, M φ̇); false once a sample has been found not finite
    /// (then nothing more is kept; the check runs a block at a time, so it may come a block late).
    #[inline(always)]
    fn push(&mut self, phi: f64, r: f64, rd: f64, pd: f64) -> bool {
        let st = &mut *self.stage;
        let i = st.len;
        st.phi[i] = phi;
        st.r[i] = r;
        st.rd[i] = rd;
        st.pd[i] = pd;
        st.len = i + 1;
        if st.len == STAGE_BLOCK {
            self.flush();
        }
        !self.failed
    }

    /// Compute and append the staged block (only the samples before a non-finite one).
    fn flush(&mut self) {
        let st = &mut *self.stage;
        let n = st.len;
        st.len = 0;
        if n == 0 || self.failed {
            return;
        }
        let finite = polarisations_of_stage(&self.observer, st, n);
        let n_ok = if finite {
            n
        } else {
            self.failed = true;
            (0..n).position(|i| !(st.hp[i].is_finite() && st.hc[i].is_finite() && st.phi[i].is_finite())).unwrap_or(n)
        };
        self.phi.extend_from_slice(&st.phi[..n_ok]);
        self.hp.extend_from_slice(&st.hp[..n_ok]);
        self.hc.extend_from_slice(&st.hc[..n_ok]);
        if let Some(f) = &mut self.face_on {
            let fo = self.face_on_observer;
            f.extend((0..n_ok).map(|i| {
                let (fp, fc) = fo.polarisations(st.r[i], st.rd[i], st.pd[i], st.cos2[i], st.sin2[i]);
                Complex64::new(fp, -fc)
            }));
        }
    }

    /// Flush what is staged; whether every sample pushed was finite (and kept).
    pub fn finish(&mut self) -> bool {
        self.flush();
        !self.failed
    }
}

crate::numerics::simd::dispatch_avx2! {
    /// h₊, h× of the first `n` staged samples (cos 2Φ, sin 2Φ included); whether all (and φ) are
    /// finite.
    fn polarisations_of_stage(obs: &Observer, st: &mut Stage, n: usize) -> bool => polarisations_of_stage_body
}

#[inline(always)]
fn polarisations_of_stage_body(obs: &Observer, st: &mut Stage, n: usize) -> bool {
    for i in 0..n {
        st.angle[i] = 2.0 * (st.phi[i] - obs.chi);
    }
    sin_cos_into(&st.angle[..n], &mut st.sin2[..n], &mut st.cos2[..n]);
    let mut finite = true;
    for i in 0..n {
        let (hp, hc) = obs.polarisations(st.r[i], st.rd[i], st.pd[i], st.cos2[i], st.sin2[i]);
        st.hp[i] = hp;
        st.hc[i] = hc;
        finite &= hp.is_finite() & hc.is_finite() & st.phi[i].is_finite();
    }
    finite
}

/// e ≡ 0: r = 1/x + c₀ + c₁x + c₂x², M φ̇ = x^{3/2}, ṙ = 0, φ = λ (W ≡ 0). Fills `out` up to the
/// first sample with r ≤ r_end; returns whether that was reached.
pub(super) fn sample_circular(
    dense: &Dense<4>,
    eo: &EtaOrbit,
    n_out_cap: usize,
    dt_m: f64,
    r_end: f64,
    out: &mut Output,
) -> bool {
    let c = eo.circular_separation();
    let segs = &dense.segments;
    let mut seg_idx = 0usize;
    let mut j = 0usize;
    out.flush();
    while j < n_out_cap {
        // The segment of sample j: the first whose end is at or after t_j (the last one beyond).
        while seg_idx + 1 < segs.len() && j as f64 * dt_m > segs[seg_idx].t0 + segs[seg_idx].h {
            seg_idx += 1;
        }
        let sg = &segs[seg_idx];
        let last_segment = seg_idx + 1 == segs.len();
        // A run of samples j … j + m − 1 in this segment, evaluated together into the stage.
        let mut m = 0;
        while m < STAGE_BLOCK && j + m < n_out_cap && (last_segment || (j + m) as f64 * dt_m <= sg.t0 + sg.h) {
            m += 1;
        }
        circular_orbit_block(sg, c, j, m, dt_m, &mut out.stage);
        // Keep the samples before the first with x ≤ 0, up to and including the first at r ≤ r_end.
        let st = &out.stage;
        let bad = (0..m).position(|i| !(st.x[i] > 0.0)).unwrap_or(m);
        let end = (0..bad).position(|i| st.r[i] <= r_end);
        out.stage.len = end.map_or(bad, |i| i + 1);
        if !out.finish() {
            return false;
        }
        if end.is_some() {
            return true;
        }
        if bad < m {
            return false;
        }
        j += m;
    }
    false
}

crate::numerics::simd::dispatch_avx2! {
    /// Into the stage x, λ, r = 1/x + c₀ + c₁x + c₂x², ṙ = 0, M φ̇ = x^{3/2}, of samples
    /// j … j + m − 1 of segment `sg` (m ≤ [`STAGE_BLOCK`]).
    fn circular_orbit_block(sg: &Segment<4>, c: [f64; 3], j: usize, m: usize, dt_m: f64, st: &mut Stage)
        => circular_orbit_block_body
}

#[inline(always)]
#[allow(clippy::needless_range_loop)] // one index over five arrays: the form that vectorises
fn circular_orbit_block_body(sg: &Segment<4>, c: [f64; 3], j: usize, m: usize, dt_m: f64, st: &mut Stage) {
    let ih = 1.0 / sg.h;
    let [c0, c1, c2] = c;
    let k = &sg.c;
    for i in 0..m.min(STAGE_BLOCK) {
        let th = ((j + i) as f64 * dt_m - sg.t0) * ih;
        let om = 1.0 - th;
        let xi = k[0][0] + th * (k[1][0] + om * (k[2][0] + th * (k[3][0] + om * k[4][0])));
        st.x[i] = xi;
        st.phi[i] = k[0][3] + th * (k[1][3] + om * (k[2][3] + th * (k[3][3] + om * k[4][3])));
        st.r[i] = 1.0 / xi + c0 + xi * (c1 + xi * c2);
        st.rd[i] = 0.0;
        st.pd[i] = xi * xi.sqrt();
    }
}

/// Smallest node spacing (internal samples) for which the orbit coefficients are interpolated;
/// below it they are evaluated exactly at every sample.
const MIN_NODE_SPACING: usize = 4;
/// Largest node spacing.
const MAX_NODE_SPACING: usize = 256;
/// Node spacing as a fraction of the radiation-reaction time scale τ (see [`CoefficientNodes`]).
const NODE_FRACTION: f64 = 4e-4;

/// The orbit coefficients along the inspiral by cubic Lagrange interpolation in time between
/// exact evaluations at nodes spaced by Δ = NODE_FRACTION·τ (τ = e/|ė| or x/ẋ at Newtonian order,
/// the shorter, with a safety factor 1.5): the interpolation error is ~(Δ/τ)⁴ ≈ 1e-13 relative.
/// Where Δ would be shorter than [`MIN_NODE_SPACING`] samples (the last few hundred orbits) every
/// sample is evaluated exactly.
struct CoefficientNodes<'a> {
    dense: &'a Dense<4>,
    eo: &'a EtaOrbit,
    dti_m: f64,
    t_max: f64,
    /// Internal sample index of the four nodes in use.
    node_k: [f64; 4],
    /// Their coefficients.
    node_c: [[f64; ORBIT_COEFFICIENT_COUNT]; 4],
    /// 1/Π_{m≠j}(k_j − k_m).
    inv_den: [f64; 4],
    /// Spacing from the last node to the next one.
    next_spacing: usize,
    exact: bool,
}

impl<'a> CoefficientNodes<'a> {
    fn new(dense: &'a Dense<4>, eo: &'a EtaOrbit, dti_m: f64, enabled: bool) -> Self {
        let t_max = dense.segments.last().map_or(0.0, |s| s.t0 + s.h);
        let mut me = Self {
            dense,
            eo,
            dti_m,
            t_max,
            node_k: [0.0; 4],
            node_c: [[0.0; ORBIT_COEFFICIENT_COUNT]; 4],
            inv_den: [0.0; 4],
            next_spacing: 0,
            exact: !enabled,
        };
        if enabled {
            let mut k = 0.0;
            for j in 0..4 {
                match me.node_at(k) {
                    Some((c, spacing)) => {
                        me.node_k[j] = k;
                        me.node_c[j] = c;
                        me.next_spacing = spacing;
                        k += spacing as f64;
                    }
                    None => {
                        me.exact = true;
                        break;
                    }
                }
            }
            me.update_denominators();
        }
        me
    }

    /// Exact coefficients at internal sample k and the spacing to the next node (None: switch to
    /// exact evaluation).
    fn node_at(&self, k: f64) -> Option<([f64; ORBIT_COEFFICIENT_COUNT], usize)> {
        let t = k * self.dti_m;
        if !(t <= self.t_max) {
            return None;
        }
        let y = self.dense.eval(t)?;
        let (x, e) = (y[0], y[1].max(0.0));
        let oc = OrbitCoefficients::new(self.eo, x, e);
        if !oc.is_valid() {
            return None;
        }
        let eta = self.eo.eta;
        let om = 1.0 - e * e;
        let x4 = x * x * x * x;
        // the Newtonian rates x⁴·ẋ_0PN and |ė_0PN|/e of [`super::radiation::x_dot_0pn`] and
        // [`super::radiation::e_dot_0pn`] (Peters 1964), written out so that ė/e stays finite at e = 0
        let rate_x =
            64.0 / 5.0 * eta * x4 * (1.0 + 73.0 / 24.0 * e * e + 37.0 / 96.0 * e.powi(4)) / (om.powi(3) * om.sqrt());
        let rate_e = 304.0 / 15.0 * eta * x4 * (1.0 + 121.0 / 304.0 * e * e) / (om * om * om.sqrt());
        let tau = 1.0 / (1.5 * rate_x.max(rate_e));
        let spacing = (NODE_FRACTION * tau / self.dti_m).floor();
        if !(spacing >= MIN_NODE_SPACING as f64) {
            return None;
        }
        Some((oc.to_array(), (spacing as usize).min(MAX_NODE_SPACING)))
    }

    fn update_denominators(&mut self) {
        for j in 0..4 {
            let mut d = 1.0;
            for m in 0..4 {
                if m != j {
                    d *= self.node_k[j] - self.node_k[m];
                }
            }
            self.inv_den[j] = 1.0 / d;
        }
    }

    /// The coefficients at internal sample k (called with non-decreasing k), at θ of segment `sg`,
    /// into `out`.
    #[inline(always)]
    fn at(&mut self, k: usize, sg: &Segment<4>, th: f64, out: &mut OrbitCoefficients) {
        let kf = k as f64;
        while !self.exact && kf >= self.node_k[2] {
            // Shift: drop the oldest node, append the next one.
            let k4 = self.node_k[3] + self.next_spacing as f64;
            match self.node_at(k4) {
                Some((c, spacing)) => {
                    self.node_k = [self.node_k[1], self.node_k[2], self.node_k[3], k4];
                    self.node_c = [self.node_c[1], self.node_c[2], self.node_c[3], c];
                    self.next_spacing = spacing;
                    self.update_denominators();
                }
                None => self.exact = true,
            }
        }
        if self.exact {
            *out = OrbitCoefficients::new(self.eo, sg.eval_component(th, 0), sg.eval_component(th, 1).max(0.0));
            return;
        }
        let t = [kf - self.node_k[0], kf - self.node_k[1], kf - self.node_k[2], kf - self.node_k[3]];
        let w = [
            t[1] * t[2] * t[3] * self.inv_den[0],
            t[0] * t[2] * t[3] * self.inv_den[1],
            t[0] * t[1] * t[3] * self.inv_den[2],
            t[0] * t[1] * t[2] * self.inv_den[3],
        ];
        weighted_sum_of_nodes(&w, &self.node_c, out);
    }
}

crate::numerics::simd::dispatch_avx2! {
    /// out = Σ_j w_j c_j, coefficient by coefficient (the Lagrange interpolation of the orbit
    /// coefficients).
    fn weighted_sum_of_nodes(
        w: &[f64; 4],
        c: &[[f64; ORBIT_COEFFICIENT_COUNT]; 4],
        out: &mut OrbitCoefficients,
    ) => weighted_sum_of_nodes_body
}

#[inline(always)]
fn weighted_sum_of_nodes_body(w: &[f64; 4], c: &[[f64; ORBIT_COEFFICIENT_COUNT]; 4], out: &mut OrbitCoefficients) {
    out.set_weighted_sum(w, c);
}

/// Ring-buffer size of the streaming quadrature (≥ the 6-point stencil + lag).
const RING: usize = 8;

/// The last solved group of samples of the eccentric inspiral, one sample per lane: each
/// lane's start for the next group. Between groups `kp` belongs to `l`, `beta`, `e`, `kr`; while a
/// group is solved `kp` is overwritten lane by lane (and left half-updated when the inspiral
/// ends inside a group, after which nothing reads it).
#[derive(Debug, Clone, Copy, Default)]
struct LaneChain {
    /// The solutions at the reduced l.
    kp: KeplerPoint<F4>,
    /// Mean anomaly l (not reduced), β_φ and e of the orbits, and the 2π branch of l.
    l: [f64; LANES],
    beta: [f64; LANES],
    e: [f64; LANES],
    kr: [f64; LANES],
}

/// e > 0: on the internal grid t_k = k·dti (k < n_int_max), solve the Kepler equation, evaluate
/// r, ṙ, φ̇ and g = φ̇ − x^{3/2}; integrate W = ∫g dt with the six-point rule as soon as each
/// interval's stencil is complete (lag of three samples; one-sided stencils at both ends), and
/// emit every `refinement`-th sample with φ = λ + W. Stops at the first output sample with
/// r ≤ r_end (returns true) or at the first invalid point (returns false).
#[allow(clippy::too_many_arguments)] // private kernel; its inputs are the grid and the orbit
pub(super) fn sample_eccentric(
    dense: &Dense<4>,
    eo: &EtaOrbit,
    n_int_max: usize,
    refinement: usize,
    dti_m: f64,
    r_end: f64,
    interpolate: bool,
    out: &mut Output,
) -> bool {
    let segs = &dense.segments;
    let mut seg_idx = 0usize;
    let mut ih = 1.0 / segs[0].h;
    let mut coefs = CoefficientNodes::new(dense, eo, dti_m, interpolate);
    // Interval weights for stencil starts s = 0 … 5 samples before the interval.
    let mut wts = [[0.0; 6]; 6];
    for (sft, w) in wts.iter_mut().enumerate() {
        let offs: Vec<f64> = (0..6).map(|j| j as f64 - sft as f64).collect();
        w.copy_from_slice(&interval_weights(&offs));
    }
    let mut ring_g = [0.0; RING];
    let mut ring_o = [[0.0; 4]; RING]; // r, ṙ, φ̇, λ of output samples
    let mut w_next = 0usize; // next interval [w_next, w_next + 1] to integrate
    let mut w_val = 0.0; // W at w_next
    let mut reached = false;
    let mut n_valid = 0usize;
    let mut failed_emit = false;
    // 2π branch of l at the current sample.
    let mut kr = 0.0_f64;
    // The samples are solved in groups of LANES, lane j predicted from lane j of the previous
    // group (`chain`), four Kepler solves at once (`solve_kepler_lanes`); in the first group each
    // sample is predicted from the one before.
    // (updated field by field: building a new chain each group cost two 416-byte copies)
    let (mut chain, mut have_chain) = (LaneChain::default(), false);
    let mut ring_is_out = [false; RING];
    let mut out_countdown = 0usize; // internal samples until the next output sample
    let emit = |i: usize, w: f64, ring_o: &[[f64; 4]; RING], ring_is_out: &[bool; RING], out: &mut Output| -> bool {
        if !ring_is_out[i % RING] {
            return true;
        }
        let [r, rd, pd, lam] = ring_o[i % RING];
        out.push(lam + w, r, rd, pd)
    };
    // The group's orbits, l, λ, reduced l and 2π branch of l.
    let mut orbits = [OrbitCoefficients::default(); LANES];
    let (mut ls, mut lambdas, mut lrs, mut branch) = ([0.0; LANES], [0.0; LANES], [0.0; LANES], [0.0; LANES]);
    let mut k0 = 0usize;
    'groups: while k0 < n_int_max {
        let kn = LANES.min(n_int_max - k0);
        // The orbit at each sample of the group, up to the first invalid one.
        let mut n_ok = 0;
        for j in 0..kn {
            let t = (k0 + j) as f64 * dti_m;
            while seg_idx + 1 < segs.len() && t > segs[seg_idx].t0 + segs[seg_idx].h {
                seg_idx += 1;
                ih = 1.0 / segs[seg_idx].h;
            }
            let sg = &segs[seg_idx];
            let th = (t - sg.t0) * ih;
            let (l, lambda) = (sg.eval_component(th, 2), sg.eval_component(th, 3));
            coefs.at(k0 + j, sg, th, &mut orbits[j]);
            if !orbits[j].is_valid() {
                break;
            }
            // 2π branch of l (l increases slowly: adjust the previous branch instead of rounding).
            let mut lr = l - kr * TAU;
            while lr > PI {
                kr += 1.0;
                lr -= TAU;
            }
            while lr < -PI {
                kr -= 1.0;
                lr += TAU;
            }
            (ls[j], lambdas[j], lrs[j], branch[j]) = (l, lambda, lr, kr);
            n_ok = j + 1;
        }
        // The Kepler solves: four at once where every lane has its predecessor, else (and for
        // lanes the vector step leaves) one by one. Each predecessor's u is shifted into the
        // current 2π branch. The cos/sin/V carried along each lane's chain are re-synchronised
        // with direct evaluations every 256 samples.
        // The group is solved in place in `chain.kp`. With a previous group, lane j holds its
        // predecessor (that group's lane j) until lane j is solved; the four-lane solver leaves a
        // lane it refuses as it was. In the first group the predecessor of lane j is lane j − 1,
        // solved just before it.
        let resync = k0 % 256 < LANES;
        let ok = if n_ok == LANES && !resync && have_chain {
            let starts = LaneStarts {
                orbits: &orbits,
                lr: lrs,
                u_shift: std::array::from_fn(|j| (branch[j] - chain.kr[j]) * TAU),
                prev_beta: chain.beta,
                dl: std::array::from_fn(|j| ls[j] - chain.l[j]),
                de: std::array::from_fn(|j| orbits[j].e - chain.e[j]),
            };
            solve_kepler_lanes(&starts, &mut chain.kp)
        } else {
            [false; LANES]
        };
        let sol = &mut chain.kp;
        for j in 0..n_ok {
            let (oc, lr) = (&orbits[j], lrs[j]);
            if !ok[j] {
                // (solution, l, β_φ, e, 2π branch) of the predecessor.
                let from = if have_chain {
                    Some((sol.lane(j), chain.l[j], chain.beta[j], chain.e[j], chain.kr[j]))
                } else if j > 0 {
                    Some((sol.lane(j - 1), ls[j - 1], orbits[j - 1].beta_phi, orbits[j - 1].e, branch[j - 1]))
                } else {
                    None
                };
                let kp = match from {
                    Some((p, l_p, beta_p, e_p, kr_p)) => {
                        let b = KeplerPoint { u: p.u - (branch[j] - kr_p) * TAU, ..p };
                        let du = predicted_advance(&b, ls[j] - l_p, oc.e, oc.e - e_p);
                        let guess = if resync { oc.guess_at(b.u + du) } else { oc.guess_from(&b, beta_p, du) };
                        oc.solve_kepler_near(lr, &guess)
                    }
                    None => oc.solve_kepler(lr),
                };
                let Some(kp) = kp else {
                    n_ok = j;
                    break;
                };
                sol.set_lane(j, &kp);
            }
            if !(sol.dl_du.0[j] > 0.0) {
                n_ok = j;
                break;
            }
        }
        // Everything else, sample by sample.
        for j in 0..n_ok {
            let k = k0 + j;
            let (oc, lambda, kp) = (&orbits[j], lambdas[j], sol.lane(j));
            let pd = oc.phi_dot_at(&kp);
            ring_g[k % RING] = pd - oc.x32();
            n_valid = k + 1;
            let is_out = out_countdown == 0;
            out_countdown = if is_out { refinement - 1 } else { out_countdown - 1 };
            ring_is_out[k % RING] = is_out;
            let mut rk = f64::INFINITY;
            if is_out {
                rk = oc.separation(kp.cos_u);
                ring_o[k % RING] = [rk, oc.r_dot(&kp), pd, lambda];
            }
            if k == 0 && !emit(0, 0.0, &ring_o, &ring_is_out, out) {
                failed_emit = true;
                break 'groups;
            }
            // Intervals whose interior stencil (j−2 … j+3, or 0 … 5 for j < 2) is complete.
            while k >= 5 && w_next + 3 <= k {
                let j = w_next;
                let st = j.saturating_sub(2);
                let ws = &wts[j - st];
                let mut acc = 0.0;
                for q in 0..6 {
                    acc += ws[q] * ring_g[(st + q) % RING];
                }
                w_val += dti_m * acc;
                w_next += 1;
                if !emit(w_next, w_val, &ring_o, &ring_is_out, out) {
                    failed_emit = true;
                    break 'groups;
                }
            }
            if is_out && rk <= r_end {
                reached = true;
                break 'groups;
            }
        }
        if n_ok < kn {
            break; // an invalid orbit or a failed Kepler solve ends the inspiral here
        }
        for j in 0..LANES {
            (chain.l[j], chain.beta[j], chain.e[j], chain.kr[j]) = (ls[j], orbits[j].beta_phi, orbits[j].e, branch[j]);
        }
        have_chain = true;
        k0 += kn;
    }
    if failed_emit || n_valid == 0 {
        return false;
    }
    // Flush: the remaining intervals up to the last output sample, with one-sided stencils.
    let last_out = (n_valid - 1) / refinement * refinement;
    if w_next < last_out {
        let p = n_valid.min(6);
        let tail_w: Vec<Vec<f64>> =
            (0..p).map(|sft| interval_weights(&(0..p).map(|j| j as f64 - sft as f64).collect::<Vec<_>>())).collect();
        for j in w_next..last_out {
            let st = j.saturating_sub(2).min(n_valid - p);
            let ws = &tail_w[j - st];
            let mut acc = 0.0;
            for q in 0..p {
                acc += ws[q] * ring_g[(st + q) % RING];
            }
            w_val += dti_m * acc;
            if !emit(j + 1, w_val, &ring_o, &ring_is_out, out) {
                return false;
            }
        }
    }
    reached
}
