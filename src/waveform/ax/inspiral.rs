//! The ax-model inspiral: integration of (x, e, l, φ) and the polarisations h₊, h×.
//!
//! # Model (seed §II "Waveform model construction"; ax-model-equations.md §1, §4.2)
//! State (x, e, l, φ) in geometric units (M = 1, time t/M):
//! M ẋ and M ė from [`RadiationReaction`] (eccentric 3PN + hereditary + the quasi-circular
//! add-ons), M l̇ = Mn(x, e), M φ̇ = M φ̇(x, e, u) with u from the 3PN Kepler equation at every
//! time. At e = 0 the evolution is exactly seed Eq. `dxdtT4` + `def_35pn` (+ a₄ … a₆ for
//! [`QuasiCircularCorrections::SixPn`]) with M φ̇ = x^{3/2}.
//!
//! # Initial conditions
//! e₀ and l₀ are given at the gravitational-wave frequency f_ecc, with f_GW = 2 × the mean orbital
//! frequency, i.e. x = (π M_s f_ecc)^{2/3} (reference §4.2 item 1). (x, e, l) are evolved from
//! f_ecc to f_lower (backwards in time if f_lower < f_ecc), and the waveform starts at f_lower.
//!
//! # Time and phase conventions
//! **t = 0 at f_lower** — the seed's convention ("for the inspiral evolution, h^inspiral(t), we
//! define t = 0 at 15 Hz", §II.E, with f_lower = 15 Hz its default). Sample k is at t_k = k Δt
//! (`epoch_s` = 0); the last sample is the first one at which r ≤ `r_end_m` (or the last valid
//! one if the PN evolution broke down first, see [`StopReason`]). The orbital phase is φ = 0 at
//! t = 0 and `coa_phase_rad` is the observer's azimuth χ of seed Eqs. `h_plus`, `h_cross`
//! (Φ = φ − χ), which for a face-on observer is the same as starting at φ(0) = −χ.
//!
//! # Numerical method (design and measured choices)
//! - The slow variables (x, e, l, λ) — λ the mean longitude, M λ̇ = x^{3/2} — are integrated with an
//!   adaptive Dormand–Prince 5(4) method (Dormand & Prince 1980, the Butcher tableau and the
//!   continuous extension of order 4 as in Hairer, Nørsett & Wanner, *Solving Ordinary Differential
//!   Equations I*, 2nd ed., §II.4–II.6, code DOPRI5), own implementation. Their right-hand sides do
//!   not depend on u, so the steps follow the radiation-reaction time scale (a few hundred steps),
//!   not the orbital one.
//! - φ = λ + W with W = ∫(φ̇ − x^{3/2}) dt, the oscillating part, integrated on the (internal)
//!   sample grid by the sixth-order composite rule that integrates the quintic through six
//!   neighbouring samples over each interval (weights from the moment equations; one-sided
//!   stencils at the two ends). The error of this rule on the oscillating integrand is bounded,
//!   not secular; the internal grid is refined by an integer factor so that it has ≥ 16 points per
//!   orbit at the end (never needed at 8192 Hz above ~5 M☉). At e = 0, W ≡ 0. This is
//!   mathematically φ = ∫φ̇ dt (the ODE of the x-model); tests compare it with φ integrated as a
//!   fifth ODE component at tight tolerance.
//! - On the sample grid, u comes from a warm-started Newton solve of the 3PN Kepler equation
//!   (one sin/cos and one atan per sample, [`OrbitCoefficients::solve_kepler_near`]), then r, ṙ
//!   (analytic, reference §2.5) and φ̇. No allocation per sample.

use std::f64::consts::{PI, TAU};

use num_complex::Complex64;

use super::orbit::{EtaOrbit, OrbitCoefficients};
use super::radiation::{EdotVariant, QuasiCircularCorrections, RadiationReaction};
use crate::constants::{MPC_SI, MRSUN_SI, MTSUN_SI};
use crate::error::{Bound, WaveformError};
use crate::series::TimeSeries;

/// Model name carried by every error of this module.
pub const MODEL: &str = "ax";

/// Largest initial eccentricity accepted (the seed validates e₀ ≤ 0.4; the enhancement-function
/// fits hold to 0.7, reference §5 item 7).
pub const MAX_ECCENTRICITY: f64 = 0.6;
/// Largest eccentricity the backward evolution from f_ecc down to f_lower may reach (the fits'
/// range, reference §5 item 7).
pub const MAX_EVOLVED_ECCENTRICITY: f64 = 0.7;
/// Eccentricity above which a warning says the seed did not validate the model (seed §II.C/D).
pub const SEED_VALIDATED_ECCENTRICITY: f64 = 0.4;
/// Largest mass ratio accepted (the seed's SEOBNRv2 comparison reaches q = 15, seed §III.A).
pub const MAX_MASS_RATIO: f64 = 15.0;
/// Mass ratio above which a warning is issued (gIRS is calibrated to q ≤ 10, seed §II.E).
pub const WARN_MASS_RATIO: f64 = 10.0;
/// Default end radius r/M of the integration: a little inside 5M, so that an attachment anywhere
/// in the seed's window r ∈ [5M, 8M] (seed §II.E) is possible.
pub const DEFAULT_R_END: f64 = 4.9;
/// Default relative tolerance of the slow ODE.
pub const DEFAULT_RTOL: f64 = 1e-10;
/// x at which the evolution is declared broken down (r ≈ 2M).
pub const X_BREAKDOWN: f64 = 1.0 / 3.0;
/// Largest number of output samples (2²⁷, as the TaylorT4 module).
const MAX_SAMPLES: f64 = (1u64 << 27) as f64;
/// Minimum internal samples per orbit (radial period) at the end of the inspiral.
const MIN_POINTS_PER_ORBIT: f64 = 16.0;

// ---------------------------------------------------------------------------------------------
// Parameters
// ---------------------------------------------------------------------------------------------

/// Inputs of an ax inspiral. Units are in the field names.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AxParams {
    /// Mass of body 1 in M☉.
    pub mass1_msun: f64,
    /// Mass of body 2 in M☉.
    pub mass2_msun: f64,
    /// Time eccentricity e₀ = e_t (MH gauge) at `f_ecc_hz`, in [0, 0.6] (seed-validated ≤ 0.4).
    pub eccentricity: f64,
    /// Gravitational-wave frequency (2 × mean orbital frequency) at which e₀ and l₀ are given, Hz.
    pub f_ecc_hz: f64,
    /// Mean anomaly l₀ at `f_ecc_hz`, rad (0 = periastron).
    pub mean_anomaly_rad: f64,
    /// Starting gravitational-wave frequency of the waveform, Hz; t = 0 there.
    pub f_lower_hz: f64,
    /// Sample rate of the output, Hz.
    pub sample_rate_hz: f64,
    /// Distance R, Mpc.
    pub distance_mpc: f64,
    /// Inclination ι of seed Eqs. `h_plus`, `h_cross`, rad (0 = face-on).
    pub inclination_rad: f64,
    /// Observer azimuth χ of seed Eqs. `h_plus`, `h_cross` (Φ = φ − χ), rad; with φ(0) = 0 this is
    /// the same as an initial orbital phase −χ.
    pub coa_phase_rad: f64,
    /// ė/ẋ variant (reference §3.3, §3.5).
    pub edot_variant: EdotVariant,
    /// Quasi-circular add-ons (seed Eqs. `def_35pn`, `dxdtT4_byho`).
    pub qc_corrections: QuasiCircularCorrections,
    /// Relative tolerance of the adaptive slow-variable integration (absolute 1 rad·rtol for l, λ).
    pub rtol: f64,
    /// The 3PN logarithm constant x₀ (cancels; 1 by convention; reference §1, §3.7).
    pub x0_log_constant: f64,
    /// End radius r/M: the waveform stops at the first sample with r ≤ this.
    pub r_end_m: f64,
}

impl AxParams {
    /// (m1, m2) in M☉ and e₀, everything else at its default: f_ecc = 14 Hz, l₀ = 0,
    /// f_lower = 15 Hz, 8192 Hz, 1 Mpc, face-on, χ = 0, Variant C, 6PN add-ons, rtol 1e-10,
    /// x₀ = 1, r_end = 4.9M.
    pub fn new(mass1_msun: f64, mass2_msun: f64, eccentricity: f64) -> Self {
        Self {
            mass1_msun,
            mass2_msun,
            eccentricity,
            f_ecc_hz: 14.0,
            mean_anomaly_rad: 0.0,
            f_lower_hz: 15.0,
            sample_rate_hz: 8192.0,
            distance_mpc: 1.0,
            inclination_rad: 0.0,
            coa_phase_rad: 0.0,
            edot_variant: EdotVariant::Corrected,
            qc_corrections: QuasiCircularCorrections::SixPn,
            rtol: DEFAULT_RTOL,
            x0_log_constant: 1.0,
            r_end_m: DEFAULT_R_END,
        }
    }

    /// Total mass M in M☉.
    pub fn total_mass_msun(&self) -> f64 {
        self.mass1_msun + self.mass2_msun
    }

    /// Symmetric mass ratio η = m₁m₂/M².
    pub fn eta(&self) -> f64 {
        let m = self.total_mass_msun();
        self.mass1_msun * self.mass2_msun / (m * m)
    }
}

/// The seed's ISCO estimate f_ISCO = (1/(π M_s))[(1+e)/(6+2e)]^{3/2} in Hz (seed Eq. `final_gwf`),
/// M_s = M·GM☉/c³.
pub fn isco_frequency_hz(total_mass_msun: f64, e: f64) -> f64 {
    ((1.0 + e) / (6.0 + 2.0 * e)).powf(1.5) / (PI * total_mass_msun * MTSUN_SI)
}

/// x = (π M_s f)^{2/3} for a gravitational-wave frequency f (f_GW = 2 × mean orbital frequency).
pub fn x_of_frequency(total_mass_msun: f64, f_hz: f64) -> f64 {
    (PI * total_mass_msun * MTSUN_SI * f_hz).powf(2.0 / 3.0)
}

// ---------------------------------------------------------------------------------------------
// Output
// ---------------------------------------------------------------------------------------------

/// Why the inspiral ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum StopReason {
    /// r reached `r_end_m` (the normal end).
    EndRadius,
    /// The PN evolution broke down first (ẋ ≤ 0, x ≥ 1/3, e < 0, non-finite rates, or the
    /// quasi-Keplerian parametrisation invalid: e_φ ≥ 1, ∂l/∂u ≤ 0). The waveform ends at the last
    /// valid sample.
    Breakdown,
}

/// The slow state at one ODE step (geometric units).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AxStep {
    /// Time in s (t = 0 at f_lower).
    pub t_s: f64,
    /// x = (Mω)^{2/3}.
    pub x: f64,
    /// Time eccentricity e_t.
    pub e: f64,
    /// Mean anomaly l (rad, unreduced).
    pub l: f64,
    /// Mean longitude λ = ∫x^{3/2} dt/M (rad); φ = λ + W.
    pub lambda: f64,
}

/// Everything at one output sample, recomputed from the dense output (for attachment).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxSample {
    /// Time in s.
    pub t_s: f64,
    /// x.
    pub x: f64,
    /// e.
    pub e: f64,
    /// Mean anomaly l (unreduced).
    pub l: f64,
    /// Eccentric anomaly u (reduced to [−π, π] plus the 2πk of l).
    pub u: f64,
    /// r/M.
    pub r_over_m: f64,
    /// dr/dt (dimensionless).
    pub r_dot: f64,
    /// M dφ/dt.
    pub phi_dot: f64,
    /// Orbital phase φ (rad).
    pub phi_rad: f64,
    /// h₊ − i h× for a face-on observer at the same distance and χ (physical strain):
    /// −(2ηM/R) e^{−2iΦ}[M/r + r²φ̇² − ṙ² + 2i r ṙ φ̇] (reference §4.1).
    pub h_face_on: Complex64,
}

/// An ax inspiral: the polarisations, per-sample orbital phase, per-step diagnostics and a dense
/// output of the slow state for anything else.
#[derive(Debug, Clone)]
pub struct AxInspiral {
    /// h₊ (strain), t = 0 at f_lower, Δt = 1/sample rate.
    pub hplus: TimeSeries,
    /// h× (strain), same grid.
    pub hcross: TimeSeries,
    /// Orbital phase φ at every sample (rad).
    pub phi_rad: Vec<f64>,
    /// The accepted ODE steps (t, x, e, l, λ), starting at t = 0.
    pub steps: Vec<AxStep>,
    /// x, e and l at f_lower (t = 0).
    pub initial: AxStep,
    /// Why the inspiral ended.
    pub stop: StopReason,
    /// Non-fatal notes: q > 10, e₀ > 0.4, a sample rate below twice the ISCO frequency.
    pub warnings: Vec<String>,
    /// Total mass in M☉.
    pub total_mass_msun: f64,
    /// Symmetric mass ratio.
    pub eta: f64,
    /// Number of ODE right-hand-side evaluations (diagnostic).
    pub rhs_evaluations: usize,
    /// Internal sample-grid refinement factor used for W (1 unless the output rate is low).
    pub refinement: usize,
    amplitude: f64,
    chi: f64,
    m_s: f64,
    dense: Dense<4>,
    eta_orbit: EtaOrbit,
}

impl AxInspiral {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.hplus.data.len()
    }

    /// Whether there are no samples (never, for a successful generation).
    pub fn is_empty(&self) -> bool {
        self.hplus.data.is_empty()
    }

    /// Time of sample k in s.
    pub fn time_s(&self, k: usize) -> f64 {
        self.hplus.time_s(k)
    }

    /// Total mass in seconds (GM/c³).
    pub fn total_mass_s(&self) -> f64 {
        self.m_s
    }

    /// The slow state (x, e, l, λ) at time t in s from the dense output (None outside the
    /// integrated range).
    pub fn state_at_time_s(&self, t_s: f64) -> Option<AxStep> {
        let y = self.dense.eval(t_s / self.m_s)?;
        Some(AxStep { t_s, x: y[0], e: y[1], l: y[2], lambda: y[3] })
    }

    /// Everything at sample k, recomputed (robust Kepler solve) from the dense output and the
    /// stored φ. None for k ≥ len.
    pub fn sample(&self, k: usize) -> Option<AxSample> {
        let phi = *self.phi_rad.get(k)?;
        let st = self.state_at_time_s(self.time_s(k))?;
        let oc = OrbitCoefficients::new(&self.eta_orbit, st.x, st.e);
        let kp = oc.solve_kepler(st.l)?;
        let r = oc.separation(kp.cos_u);
        let r_dot = oc.r_dot(&kp);
        let phi_dot = oc.phi_dot(kp.cos_u);
        let big_phi = phi - self.chi;
        let a = -r_dot * r_dot + r * r * phi_dot * phi_dot + 1.0 / r;
        let b = 2.0 * r * r_dot * phi_dot;
        let h = -2.0 * self.amplitude * Complex64::new(a, b) * Complex64::from_polar(1.0, -2.0 * big_phi);
        Some(AxSample {
            t_s: self.time_s(k),
            x: st.x,
            e: st.e,
            l: st.l,
            u: kp.u,
            r_over_m: r,
            r_dot,
            phi_dot,
            phi_rad: phi,
            h_face_on: h,
        })
    }

    /// The face-on complex strain h₊ − i h× at every sample (allocates; see [`AxSample`]).
    pub fn h_face_on(&self) -> Vec<Complex64> {
        (0..self.len()).map(|k| self.sample(k).map_or(Complex64::new(0.0, 0.0), |s| s.h_face_on)).collect()
    }

    /// r/M at every sample (allocates).
    pub fn separation_m(&self) -> Vec<f64> {
        (0..self.len()).map(|k| self.sample(k).map_or(f64::NAN, |s| s.r_over_m)).collect()
    }

    /// Index of the first sample with r ≤ `r_over_m` (instantaneous separation), if any. Uses the
    /// steps to skip ahead: r ≥ periastron(x, e), so samples before the first step whose periastron
    /// is ≤ `r_over_m` are not examined.
    pub fn first_index_at_radius(&self, r_over_m: f64) -> Option<usize> {
        let dt = self.hplus.delta_t_s;
        let mut start = 0usize;
        for w in self.steps.windows(2) {
            let oc = OrbitCoefficients::new(&self.eta_orbit, w[1].x, w[1].e);
            if oc.periastron() <= r_over_m {
                start = ((w[0].t_s / dt).floor().max(0.0)) as usize;
                break;
            }
        }
        (start..self.len()).find(|&k| self.sample(k).is_some_and(|s| s.r_over_m <= r_over_m))
    }

    /// Eccentricity at the first sample with r ≤ `r_over_m` (e.g. 6M), if the inspiral reaches it.
    pub fn eccentricity_at_radius(&self, r_over_m: f64) -> Option<f64> {
        self.first_index_at_radius(r_over_m).and_then(|k| self.sample(k)).map(|s| s.e)
    }

    /// Eccentricity where the gravitational-wave frequency reaches the seed's ISCO estimate
    /// (seed Eq. `final_gwf`, Fig. `mer_ecc_15hz_3pn`): the first time with
    /// x ≥ (1+e)/(6+2e), found by bisection on the dense output. None if not reached.
    pub fn eccentricity_at_isco(&self) -> Option<f64> {
        let g = |t: f64| self.dense.eval(t).map(|y| y[0] - (1.0 + y[1]) / (6.0 + 2.0 * y[1]));
        let segs = &self.dense.segments;
        let mut a = segs.first()?.t0;
        if g(a)? >= 0.0 {
            return self.dense.eval(a).map(|y| y[1]);
        }
        let mut b = None;
        for s in segs {
            let t1 = s.t0 + s.h;
            if g(t1)? >= 0.0 {
                b = Some(t1);
                a = s.t0;
                break;
            }
        }
        let mut b = b?;
        for _ in 0..100 {
            let m = 0.5 * (a + b);
            if g(m)? >= 0.0 {
                b = m;
            } else {
                a = m;
            }
        }
        self.dense.eval(b).map(|y| y[1])
    }
}

// ---------------------------------------------------------------------------------------------
// Dormand–Prince 5(4) with dense output
// ---------------------------------------------------------------------------------------------

// Butcher tableau of DOPRI5 (Dormand & Prince 1980; Hairer–Nørsett–Wanner I, Table II.5.2). The
// nodes c = (0, 1/5, 3/10, 4/5, 8/9, 1, 1) are not needed: the slow system is autonomous.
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
struct Segment<const N: usize> {
    t0: f64,
    h: f64,
    c: [[f64; N]; 5],
}

impl<const N: usize> Segment<N> {
    #[inline(always)]
    fn eval_theta(&self, th: f64) -> [f64; N] {
        let om = 1.0 - th;
        let mut y = [0.0; N];
        for i in 0..N {
            let c = &self.c;
            y[i] = c[0][i] + th * (c[1][i] + om * (c[2][i] + th * (c[3][i] + om * c[4][i])));
        }
        y
    }
}

/// The dense output of a whole integration (steps in time order, forward).
#[derive(Debug, Clone)]
struct Dense<const N: usize> {
    segments: Vec<Segment<N>>,
}

impl<const N: usize> Dense<N> {
    /// y(t) for t within the integrated range (binary search).
    fn eval(&self, t: f64) -> Option<[f64; N]> {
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
enum Control {
    Continue,
    Stop,
}

/// How an integration ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Ended {
    /// The callback asked to stop.
    Stopped,
    /// The right-hand side became invalid and the step could not be reduced further.
    Breakdown,
}

/// Adaptive DOPRI5 from (t0, y0) with initial step h0 (its sign is the direction), until the
/// callback stops it or the RHS breaks down. `rhs` returns None where the model is invalid.
/// Error norm: RMS of err_i/(atol_i + rtol·max(|y_i|, |y_new,i|)) (Hairer's), step control with
/// the PI stabilisation β = 0.04 of DOPRI5. Returns (how it ended, RHS evaluations).
fn dopri5<const N: usize>(
    rhs: &mut impl FnMut(&[f64; N]) -> Option<[f64; N]>,
    t0: f64,
    y0: [f64; N],
    h0: f64,
    rtol: f64,
    atol: [f64; N],
    max_steps: usize,
    on_step: &mut impl FnMut(&Segment<N>, &[f64; N]) -> Control,
) -> Result<(Ended, usize), WaveformError> {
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
    Err(WaveformError::Numerical { model: MODEL, message: format!("no end after {max_steps} ODE steps") })
}

// ---------------------------------------------------------------------------------------------
// The slow system
// ---------------------------------------------------------------------------------------------

/// Right-hand side of (x, e, l, λ): (M ẋ, M ė, Mn, x^{3/2}); None where the model is invalid.
#[inline]
fn slow_rhs(rr: &RadiationReaction, eo: &EtaOrbit, y: &[f64; 4]) -> Option<[f64; 4]> {
    let (x, e) = (y[0], y[1]);
    if !(x > 0.0 && x < X_BREAKDOWN && e >= 0.0 && e < 0.95) {
        return None;
    }
    let xd = rr.x_dot(x, e);
    let ed = rr.e_dot(x, e);
    let mn = OrbitCoefficients::mean_motion(eo, x, e);
    if !(xd > 0.0 && xd.is_finite() && ed.is_finite() && mn > 0.0 && mn.is_finite()) {
        return None;
    }
    Some([xd, ed, mn, x * x.sqrt()])
}

/// Quadrature weights w_j with Σ_j w_j g(o_j) = ∫₀¹ g for polynomials g of degree < n (the
/// moment equations Σ_j w_j o_j^m = 1/(m+1), solved by Gaussian elimination with pivoting).
fn interval_weights(offsets: &[f64]) -> Vec<f64> {
    let n = offsets.len();
    let mut a = vec![vec![0.0; n + 1]; n];
    for (m, row) in a.iter_mut().enumerate() {
        for j in 0..n {
            row[j] = offsets[j].powi(m as i32);
        }
        row[n] = 1.0 / (m as f64 + 1.0);
    }
    for col in 0..n {
        let piv = (col..n).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs())).unwrap_or(col);
        a.swap(col, piv);
        for r in 0..n {
            if r != col {
                let f = a[r][col] / a[col][col];
                for c in col..=n {
                    a[r][c] -= f * a[col][c];
                }
            }
        }
    }
    (0..n).map(|j| a[j][n] / a[j][j]).collect()
}

/// Cumulative W_k = ∫₀^{t_k} g dt of uniformly sampled g (spacing dt) with the composite rule of
/// the module docs (6 points per interval, one-sided at the ends; fewer when g is shorter).
fn cumulative_quadrature(g: &[f64], dt: f64, out: &mut Vec<f64>) {
    out.clear();
    out.push(0.0);
    let n = g.len();
    if n < 2 {
        return;
    }
    let p = n.min(6);
    // weights[s]: stencil start = k − s (s = 0 … p−1), for interval [k, k+1].
    let weights: Vec<Vec<f64>> =
        (0..p).map(|s| interval_weights(&(0..p).map(|j| j as f64 - s as f64).collect::<Vec<_>>())).collect();
    let half = (p - 1) / 2; // 2 for p = 6
    let mut w = 0.0;
    for k in 0..n - 1 {
        let start = k.saturating_sub(half).min(n - p);
        let ws = &weights[k - start];
        let mut s = 0.0;
        for j in 0..p {
            s += ws[j] * g[start + j];
        }
        w += dt * s;
        out.push(w);
    }
}

// ---------------------------------------------------------------------------------------------
// Generation
// ---------------------------------------------------------------------------------------------

fn out_of_range(parameter: &'static str, value: f64, limit: f64, bound: Bound) -> WaveformError {
    WaveformError::OutOfRange { model: MODEL, parameter, value, limit, bound }
}

/// Validate the parameters; returns the warnings.
fn validate(p: &AxParams) -> Result<Vec<String>, WaveformError> {
    let mut warnings = Vec::new();
    WaveformError::check_min(MODEL, "mass1_msun", p.mass1_msun, 0.0, true)?;
    WaveformError::check_min(MODEL, "mass2_msun", p.mass2_msun, 0.0, true)?;
    let q = p.mass1_msun.max(p.mass2_msun) / p.mass1_msun.min(p.mass2_msun);
    WaveformError::check_max(MODEL, "mass_ratio", q, MAX_MASS_RATIO, false)?;
    if q > WARN_MASS_RATIO {
        warnings.push(format!(
            "mass ratio q = {q:.3} > {WARN_MASS_RATIO}: beyond the gIRS calibration (q ≤ 10; the seed compares to \
             SEOBNRv2 up to q = 15)"
        ));
    }
    WaveformError::check_min(MODEL, "eccentricity", p.eccentricity, 0.0, false)?;
    WaveformError::check_max(MODEL, "eccentricity", p.eccentricity, MAX_ECCENTRICITY, false)?;
    if p.eccentricity > SEED_VALIDATED_ECCENTRICITY {
        warnings.push(format!(
            "e0 = {} > {SEED_VALIDATED_ECCENTRICITY}: beyond the eccentricities the seed validated",
            p.eccentricity
        ));
    }
    WaveformError::check_min(MODEL, "f_ecc_hz", p.f_ecc_hz, 0.0, true)?;
    WaveformError::check_min(MODEL, "f_lower_hz", p.f_lower_hz, 0.0, true)?;
    let m = p.total_mass_msun();
    let f_isco = isco_frequency_hz(m, p.eccentricity);
    WaveformError::check_max(MODEL, "f_ecc_hz (vs the seed's f_ISCO, Eq. final_gwf)", p.f_ecc_hz, f_isco, true)?;
    WaveformError::check_max(MODEL, "f_lower_hz (vs the seed's f_ISCO, Eq. final_gwf)", p.f_lower_hz, f_isco, true)?;
    WaveformError::check_min(MODEL, "sample_rate_hz", p.sample_rate_hz, 0.0, true)?;
    WaveformError::check_min(MODEL, "distance_mpc", p.distance_mpc, 0.0, true)?;
    WaveformError::check_min(MODEL, "rtol", p.rtol, 1e-15, false)?;
    WaveformError::check_max(MODEL, "rtol", p.rtol, 1e-3, false)?;
    WaveformError::check_min(MODEL, "x0_log_constant", p.x0_log_constant, 0.0, true)?;
    WaveformError::check_min(MODEL, "r_end_m", p.r_end_m, 1.0 / X_BREAKDOWN, true)?;
    for (name, v) in [("inclination_rad", p.inclination_rad), ("coa_phase_rad", p.coa_phase_rad), ("mean_anomaly_rad", p.mean_anomaly_rad)]
    {
        if !v.is_finite() {
            return Err(WaveformError::Invalid { model: MODEL, message: format!("{name} = {v} is not finite") });
        }
    }
    let f_isco0 = isco_frequency_hz(m, 0.0);
    if p.sample_rate_hz < 2.0 * f_isco0 {
        warnings.push(format!(
            "sample rate {} Hz is below twice the ISCO frequency {:.1} Hz: the signal is aliased",
            p.sample_rate_hz, f_isco0
        ));
    }
    // Newtonian chirp-time estimate of the length (5/256)(M_s/η)v⁻⁸ from the lower frequency.
    let m_s = m * MTSUN_SI;
    let eta = p.eta();
    let f_start = p.f_lower_hz;
    let v = (PI * m_s * f_start).cbrt();
    let tau = 5.0 / 256.0 * m_s / eta / v.powi(8);
    if !(tau * p.sample_rate_hz <= MAX_SAMPLES) {
        let tau_max = MAX_SAMPLES / p.sample_rate_hz;
        let f_min = (5.0 * m_s / (256.0 * eta * tau_max)).powf(3.0 / 8.0) / (PI * m_s);
        return Err(out_of_range("f_lower_hz", p.f_lower_hz, f_min, Bound::Below));
    }
    Ok(warnings)
}

/// Evolve (x, e, l) from x_from to x_to (either direction); returns (e, l) at x_to.
fn evolve_between(
    rr: &RadiationReaction,
    eo: &EtaOrbit,
    x_from: f64,
    e_from: f64,
    l_from: f64,
    x_to: f64,
    rtol: f64,
) -> Result<(f64, f64, usize), WaveformError> {
    if x_to == x_from {
        return Ok((e_from, l_from, 0));
    }
    let forward = x_to > x_from;
    let y0 = [x_from, e_from, l_from, 0.0];
    let mut rhs = |y: &[f64; 4]| slow_rhs(rr, eo, y);
    let k = rhs(&y0).ok_or_else(|| WaveformError::Numerical {
        model: MODEL,
        message: format!("invalid rates at the initial state x = {x_from}, e = {e_from}"),
    })?;
    let h0 = 1e-3 * x_from / k[0] * if forward { 1.0 } else { -1.0 };
    let atol = [0.0, rtol * 1e-12, rtol, rtol];
    let mut found: Option<Segment<4>> = None;
    let mut e_too_large = None;
    let (ended, n) = dopri5(&mut rhs, 0.0, y0, h0, rtol, atol, 1_000_000, &mut |seg, y| {
        if y[1] > MAX_EVOLVED_ECCENTRICITY {
            e_too_large = Some(y[1]);
            return Control::Stop;
        }
        let crossed = if forward { y[0] >= x_to } else { y[0] <= x_to };
        if crossed {
            found = Some(*seg);
            Control::Stop
        } else {
            Control::Continue
        }
    })?;
    if let Some(e) = e_too_large {
        return Err(out_of_range("eccentricity at f_lower (evolved back from f_ecc)", e, MAX_EVOLVED_ECCENTRICITY, Bound::Above));
    }
    let Some(seg) = found else {
        return Err(WaveformError::Numerical {
            model: MODEL,
            message: format!(
                "the evolution from x = {x_from} to x = {x_to} broke down ({ended:?}) before reaching f_lower"
            ),
        });
    };
    // Bisection on θ for x(θ) = x_to (x is monotonic within a step).
    let (mut a, mut b) = (0.0_f64, 1.0_f64);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        let xm = seg.eval_theta(m)[0];
        if (xm < x_to) == forward {
            a = m;
        } else {
            b = m;
        }
        if b - a < 1e-16 {
            break;
        }
    }
    let y = seg.eval_theta(0.5 * (a + b));
    if y[1] > MAX_EVOLVED_ECCENTRICITY {
        return Err(out_of_range("eccentricity at f_lower (evolved back from f_ecc)", y[1], MAX_EVOLVED_ECCENTRICITY, Bound::Above));
    }
    Ok((y[1].max(0.0), y[2], n))
}

/// Generate the ax inspiral (module docs: conventions, method).
///
/// # Errors
/// `OutOfRange` for masses ≤ 0, a mass ratio > 15, e₀ outside [0, 0.6], f_ecc or f_lower ≤ 0 or
/// ≥ the seed's f_ISCO(e₀) (Eq. `final_gwf`), an eccentricity above 0.7 when evolving back from
/// f_ecc to a lower f_lower (or f_lower ≥ f_ISCO at the evolved e), non-positive sample rate,
/// distance, x₀, rtol outside [1e-15, 1e-3], r_end ≤ 3M, or a waveform longer than 2²⁷ samples;
/// `Invalid` for non-finite angles; `Numerical` if the evolution fails to reach f_lower or breaks
/// down before the first sample.
pub fn ax_inspiral(p: &AxParams) -> Result<AxInspiral, WaveformError> {
    let mut warnings = validate(p)?;
    let m = p.total_mass_msun();
    let eta = p.eta();
    let m_s = m * MTSUN_SI;
    let rr = RadiationReaction::new(eta, p.edot_variant, p.qc_corrections, p.x0_log_constant);
    let eo = EtaOrbit::new(eta);
    let rtol = p.rtol;

    // --- f_ecc → f_lower ---
    let x_ecc = x_of_frequency(m, p.f_ecc_hz);
    let x_low = x_of_frequency(m, p.f_lower_hz);
    let (e_low, l_low, mut n_eval) = evolve_between(&rr, &eo, x_ecc, p.eccentricity, p.mean_anomaly_rad, x_low, rtol)?;
    WaveformError::check_max(
        MODEL,
        "f_lower_hz (vs the seed's f_ISCO at the evolved e, Eq. final_gwf)",
        p.f_lower_hz,
        isco_frequency_hz(m, e_low),
        true,
    )?;
    if e_low > SEED_VALIDATED_ECCENTRICITY && p.eccentricity <= SEED_VALIDATED_ECCENTRICITY {
        warnings.push(format!(
            "eccentricity at f_lower = {e_low:.4} > {SEED_VALIDATED_ECCENTRICITY}: beyond the seed's validated range"
        ));
    }

    // --- main slow integration from f_lower, t = 0 ---
    let y0 = [x_low, e_low, l_low, 0.0];
    let mut rhs = |y: &[f64; 4]| slow_rhs(&rr, &eo, y);
    let k0 = rhs(&y0).ok_or_else(|| WaveformError::Numerical {
        model: MODEL,
        message: format!("invalid rates at f_lower (x = {x_low}, e = {e_low})"),
    })?;
    let h0 = 1e-3 * x_low / k0[0];
    let atol = [0.0, rtol * 1e-12, rtol, rtol];
    let mut segments: Vec<Segment<4>> = Vec::with_capacity(512);
    let mut steps = vec![AxStep { t_s: 0.0, x: x_low, e: e_low, l: l_low, lambda: 0.0 }];
    let r_end = p.r_end_m;
    let (ended, n) = dopri5(&mut rhs, 0.0, y0, h0, rtol, atol, 1_000_000, &mut |seg, y| {
        segments.push(*seg);
        steps.push(AxStep { t_s: (seg.t0 + seg.h) * m_s, x: y[0], e: y[1], l: y[2], lambda: y[3] });
        let oc = OrbitCoefficients::new(&eo, y[0], y[1]);
        if oc.apastron() <= r_end || !oc.is_valid() {
            Control::Stop
        } else {
            Control::Continue
        }
    })?;
    n_eval += n;
    let dense = Dense { segments };
    let t_end_m = dense.segments.last().map_or(0.0, |s| s.t0 + s.h);
    let ode_reached_end = ended == Ended::Stopped;

    // --- the sample grid ---
    let dt_s = 1.0 / p.sample_rate_hz;
    let dt_m = dt_s / m_s;
    let x_max = steps.iter().map(|s| s.x).fold(x_low, f64::max);
    let f_orb_max_per_m = x_max * x_max.sqrt() / TAU; // orbital frequency × M (upper bound of n/2π)
    let refinement = ((MIN_POINTS_PER_ORBIT * f_orb_max_per_m * dt_m).ceil() as usize).max(1);
    let dti_m = dt_m / refinement as f64;
    let n_out_max = (t_end_m / dt_m).floor() as usize + 1;
    let n_int_max = (n_out_max - 1) * refinement + 1;

    let sampled = sample_grid(&dense, &eo, e_low == 0.0, n_int_max, refinement, dti_m, r_end);
    let SampledOrbit { n_out, g, r, r_dot, phi_dot, lambda, reached_end: sample_reached_end } = sampled;
    if n_out == 0 {
        return Err(WaveformError::Numerical {
            model: MODEL,
            message: format!("the quasi-Keplerian orbit is invalid at f_lower (x = {x_low}, e = {e_low})"),
        });
    }
    let stop = if sample_reached_end && ode_reached_end { StopReason::EndRadius } else { StopReason::Breakdown };

    // --- φ = λ + W ---
    let mut phi = Vec::with_capacity(n_out);
    if let Some(g) = &g {
        let mut w = Vec::with_capacity(g.len());
        cumulative_quadrature(g, dti_m, &mut w);
        for j in 0..n_out {
            phi.push(lambda[j] + w[j * refinement]);
        }
    } else {
        phi.extend_from_slice(&lambda[..n_out]);
    }

    // --- polarisations (seed Eqs. h_plus, h_cross; reference §4.1) ---
    let amplitude = eta * m * MRSUN_SI / (p.distance_mpc * MPC_SI);
    let (si, ci) = p.inclination_rad.sin_cos();
    let (c2, s2) = (1.0 + ci * ci, si * si);
    let chi = p.coa_phase_rad;
    let mut hp = Vec::with_capacity(n_out);
    let mut hc = Vec::with_capacity(n_out);
    for j in 0..n_out {
        let (rj, rdj, pdj) = (r[j], r_dot.as_ref().map_or(0.0, |v| v[j]), phi_dot[j]);
        let (sn, cs) = (2.0 * (phi[j] - chi)).sin_cos();
        let r2p2 = rj * rj * pdj * pdj;
        let a = -rdj * rdj + r2p2 + 1.0 / rj;
        let b = 2.0 * rj * rdj * pdj;
        let cc = -rdj * rdj - r2p2 + 1.0 / rj;
        hp.push(-amplitude * (c2 * (a * cs + b * sn) + cc * s2));
        hc.push(-2.0 * amplitude * ci * (a * sn - b * cs));
    }
    let hplus = TimeSeries::new(hp, dt_s, 0.0)
        .map_err(|e| WaveformError::Numerical { model: MODEL, message: format!("h+: {e}") })?;
    let hcross = TimeSeries::new(hc, dt_s, 0.0)
        .map_err(|e| WaveformError::Numerical { model: MODEL, message: format!("h×: {e}") })?;

    Ok(AxInspiral {
        hplus,
        hcross,
        phi_rad: phi,
        initial: steps[0],
        steps,
        stop,
        warnings,
        total_mass_msun: m,
        eta,
        rhs_evaluations: n_eval,
        refinement,
        amplitude,
        chi,
        m_s,
        dense,
        eta_orbit: eo,
    })
}

/// Per-sample orbit on the internal grid (see [`sample_grid`]).
struct SampledOrbit {
    /// Number of output samples.
    n_out: usize,
    /// φ̇ − x^{3/2} on the internal grid up to the last output sample (None at e ≡ 0).
    g: Option<Vec<f64>>,
    /// r/M at the output samples.
    r: Vec<f64>,
    /// dr/dt at the output samples (None at e ≡ 0, where it is 0).
    r_dot: Option<Vec<f64>>,
    /// M φ̇ at the output samples.
    phi_dot: Vec<f64>,
    /// λ at the output samples.
    lambda: Vec<f64>,
    /// Whether r ≤ r_end was reached.
    reached_end: bool,
}

/// Evaluate the orbit on the internal grid t_k = k·dti (k < n_int_max) until the first output
/// sample (every `refinement`-th) with r ≤ r_end, or the first invalid point.
fn sample_grid(
    dense: &Dense<4>,
    eo: &EtaOrbit,
    circular: bool,
    n_int_max: usize,
    refinement: usize,
    dti_m: f64,
    r_end: f64,
) -> SampledOrbit {
    let n_out_cap = (n_int_max - 1) / refinement + 1;
    let mut r = Vec::with_capacity(n_out_cap);
    let mut phi_dot = Vec::with_capacity(n_out_cap);
    let mut lambda = Vec::with_capacity(n_out_cap);
    let mut seg_idx = 0usize;
    let segs = &dense.segments;
    let mut reached_end = false;
    if circular {
        // e ≡ 0: r = 1/x + c₀ + c₁x + c₂x², φ̇ = x^{3/2}, ṙ = 0, W = 0.
        let [c0, c1, c2] = eo.circular_separation();
        for j in 0..n_out_cap {
            let t = (j * refinement) as f64 * dti_m;
            while seg_idx + 1 < segs.len() && t > segs[seg_idx].t0 + segs[seg_idx].h {
                seg_idx += 1;
            }
            let s = &segs[seg_idx];
            let y = s.eval_theta((t - s.t0) / s.h);
            let x = y[0];
            let rj = 1.0 / x + c0 + x * (c1 + x * c2);
            if !(rj.is_finite() && x > 0.0) {
                break;
            }
            r.push(rj);
            phi_dot.push(x * x.sqrt());
            lambda.push(y[3]);
            if rj <= r_end {
                reached_end = true;
                break;
            }
        }
        let n_out = r.len();
        return SampledOrbit { n_out, g: None, r, r_dot: None, phi_dot, lambda, reached_end };
    }
    let mut g = Vec::with_capacity(n_int_max);
    let mut r_dot = Vec::with_capacity(n_out_cap);
    // Warm start of the Kepler solve.
    let mut prev: Option<(f64, f64, f64, f64)> = None; // (l, u unreduced, dl/du, e sin u)
    for k in 0..n_int_max {
        let t = k as f64 * dti_m;
        while seg_idx + 1 < segs.len() && t > segs[seg_idx].t0 + segs[seg_idx].h {
            seg_idx += 1;
        }
        let s = &segs[seg_idx];
        let y = s.eval_theta((t - s.t0) / s.h);
        let (x, e, l) = (y[0], y[1].max(0.0), y[2]);
        let oc = OrbitCoefficients::new(eo, x, e);
        if !oc.is_valid() {
            break;
        }
        let kr = (l / TAU).round();
        let lr = l - kr * TAU;
        let kp = match prev {
            Some((lp, up, dlp, esp)) => {
                // Second-order predictor: du/dl = 1/l', d²u/dl² = −l''/l'³ with l'' ≈ e sin u.
                let dl = l - lp;
                let ug = up + dl / dlp - 0.5 * esp * dl * dl / (dlp * dlp * dlp) - kr * TAU;
                oc.solve_kepler_near(lr, ug)
            }
            None => oc.solve_kepler(lr),
        };
        let Some(kp) = kp else { break };
        if !(kp.dl_du > 0.0) {
            break;
        }
        prev = Some((l, kp.u + kr * TAU, kp.dl_du, e * kp.sin_u));
        let pd = oc.phi_dot(kp.cos_u);
        g.push(pd - x * x.sqrt());
        if k % refinement == 0 {
            let rk = oc.separation(kp.cos_u);
            r.push(rk);
            r_dot.push(oc.r_dot(&kp));
            phi_dot.push(pd);
            lambda.push(y[3]);
            if rk <= r_end {
                reached_end = true;
                break;
            }
        }
    }
    let n_out = r.len();
    // Keep g only up to the last output sample.
    if n_out > 0 {
        g.truncate((n_out - 1) * refinement + 1);
    }
    SampledOrbit { n_out, g: Some(g), r, r_dot: Some(r_dot), phi_dot, lambda, reached_end }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn explore() {
        for &(m1, m2, e0) in &[(5.0, 5.0, 0.4), (5.0, 5.0, 0.0), (50.0, 50.0, 0.4), (5.0, 50.0, 0.4)] {
            let mut p = AxParams::new(m1, m2, e0);
            p.f_ecc_hz = 15.0;
            let t = std::time::Instant::now();
            let w = ax_inspiral(&p).unwrap();
            let el = t.elapsed();
            eprintln!(
                "({m1},{m2}) e0={e0}: {:?}, n={} ({:.2} s), steps={}, rhs={}, refine={}, stop={:?}, e@6M={:?}, e@isco={:?}, last r={:?}",
                el,
                w.len(),
                w.len() as f64 / p.sample_rate_hz,
                w.steps.len(),
                w.rhs_evaluations,
                w.refinement,
                w.stop,
                w.eccentricity_at_radius(6.0),
                w.eccentricity_at_isco(),
                w.sample(w.len() - 1).map(|s| (s.r_over_m, s.x, s.e))
            );
        }
    }
}
