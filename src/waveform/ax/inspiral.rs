//! The ax-model inspiral: integration of (x, e, l, φ) and the polarisations h₊, h×.
//!
//! # Model (Huerta et al. 2017 §II "Waveform model construction"; docs/equations.md §8, §4.2)
//! State (x, e, l, φ) in geometric units (M = 1, time t/M):
//! M ẋ and M ė from [`RadiationReaction`] (eccentric 3PN + hereditary + the quasi-circular
//! add-ons), M l̇ = Mn(x, e), M φ̇ = M φ̇(x, e, u) with u from the 3PN Kepler equation at every
//! time. At e = 0 the evolution is exactly Huerta et al. 2017 Eq. `dxdtT4` + `def_35pn` (+ a₄ … a₆ for
//! [`QuasiCircularCorrections::SixPn`]) with M φ̇ = x^{3/2}.
//!
//! # Initial conditions
//! e₀ and l₀ are given at the gravitational-wave frequency f_ecc, with f_GW = 2 × the mean orbital
//! frequency, i.e. x = (π M_s f_ecc)^{2/3} (docs/equations.md §8.6 item 1). (x, e, l) are evolved from
//! f_ecc to f_lower (backwards in time if f_lower < f_ecc), and the waveform starts at f_lower.
//!
//! # Time and phase conventions
//! **t = 0 at f_lower** — the paper's convention ("for the inspiral evolution, h^inspiral(t), we
//! define t = 0 at 15 Hz", §II.E, with f_lower = 15 Hz its default). Sample k is at t_k = k Δt
//! (`epoch_s` = 0); the last sample is the first one at which r ≤ `r_end_m` (or the last valid
//! one if the PN evolution broke down first, see [`StopReason`]). The orbital phase is φ = 0 at
//! t = 0 and `coa_phase_rad` is the observer's azimuth χ of Huerta et al. 2017 Eqs. `h_plus`, `h_cross`
//! (Φ = φ − χ), which for a face-on observer is the same as starting at φ(0) = −χ.
//!
//! # Numerical method (design and measured choices)
//! - The slow variables (x, e, l, λ) — λ the mean longitude, M λ̇ = x^{3/2} — are integrated with an
//!   adaptive Dormand–Prince 5(4) method (Dormand & Prince 1980, the Butcher tableau and the
//!   continuous extension of order 4 as in Hairer, Nørsett & Wanner, *Solving Ordinary Differential
//!   Equations I*, 2nd ed., §II.4–II.6, code DOPRI5), own implementation. Their right-hand sides do
//!   not depend on u, so the steps follow the radiation-reaction time scale (a few hundred steps),
//!   not the orbital one.
//! - The samples (the Kepler solve at each, the phase W = φ − λ, the polarisations) are computed
//!   by the `sampling` module from the dense output of this integration.
//! - Accuracy (tests): rtol → rtol/100 changes φ by ≤ 2e-7 rad (1 − overlap ~1e-14); φ = λ + W vs
//!   φ as an ODE component at rtol 1e-12: ≤ 1e-8 rad; e₀ = 0 vs the TaylorT4 module: ≤ 2e-7 rad.

use std::f64::consts::{PI, TAU};

use num_complex::Complex64;

use super::orbit::{EtaOrbit, OrbitCoefficients};
use super::radiation::{EdotVariant, QuasiCircularCorrections, RadiationReaction};
use super::sampling::{sample_circular, sample_eccentric, Observer, Output};
use crate::constants::{MPC_SI, MRSUN_SI, MTSUN_SI};
use crate::error::{Bound, WaveformError};
use crate::numerics::ode::{dopri5, Control, Dense, Segment, StepLimit};
use crate::series::TimeSeries;
use crate::waveform::params::wrap_angle_rad;

/// Model name carried by every error of this module.
pub const MODEL: &str = "ax";

/// Largest initial eccentricity accepted (the paper validates e₀ ≤ 0.4; the enhancement-function
/// fits hold to 0.7, docs/equations.md §8 item 7).
pub const MAX_ECCENTRICITY: f64 = 0.6;
/// Lowest f_ecc and f_lower, Hz: below 1 Hz the evolution from f_ecc spans more than 10⁵ years
/// for stellar masses, far outside any ground-based band (and the backward evolution's rates lose
/// their precision).
pub const MIN_FREQUENCY_HZ: f64 = 1.0;
/// Smallest luminosity distance, Mpc (3 km): below it the strain amplitude overflows.
pub const MIN_DISTANCE_MPC: f64 = 1e-10;
/// Largest eccentricity the backward evolution from f_ecc down to f_lower may reach (the fits'
/// range, docs/equations.md §8 item 7).
pub const MAX_EVOLVED_ECCENTRICITY: f64 = 0.7;
/// Eccentricity above which a warning says the paper did not validate the model (Huerta et al. 2017 §II.C/D).
pub const PAPER_VALIDATED_ECCENTRICITY: f64 = 0.4;
/// Largest mass ratio accepted (the paper's SEOBNRv2 comparison reaches q = 15, Huerta et al. 2017 §III.A).
pub const MAX_MASS_RATIO: f64 = 15.0;
/// Mass ratio above which a warning is issued (gIRS is calibrated to q ≤ 10, Huerta et al. 2017 §II.E).
pub const WARN_MASS_RATIO: f64 = 10.0;
/// Default end radius r/M of the integration: a little inside 5M, so that an attachment anywhere
/// in the paper's window r ∈ [5M, 8M] (Huerta et al. 2017 §II.E) is possible.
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
    /// Time eccentricity e₀ = e_t (MH gauge) at `f_ecc_hz`, in [0, 0.6] (Huerta et al. 2017-validated ≤ 0.4).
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
    /// Inclination ι of Huerta et al. 2017 Eqs. `h_plus`, `h_cross`, rad (0 = face-on).
    pub inclination_rad: f64,
    /// Observer azimuth χ of Huerta et al. 2017 Eqs. `h_plus`, `h_cross` (Φ = φ − χ), rad; with φ(0) = 0 this is
    /// the same as an initial orbital phase −χ.
    pub coa_phase_rad: f64,
    /// ė/ẋ variant (docs/equations.md §8.2, docs/equations.md §8.4).
    pub edot_variant: EdotVariant,
    /// Quasi-circular add-ons (Huerta et al. 2017 Eqs. `def_35pn`, `dxdtT4_byho`).
    pub qc_corrections: QuasiCircularCorrections,
    /// Relative tolerance of the adaptive slow-variable integration (absolute 1 rad·rtol for l, λ).
    pub rtol: f64,
    /// The 3PN logarithm constant x₀ (cancels; 1 by convention; docs/equations.md §8, docs/equations.md §8.4).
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

/// The paper's ISCO estimate f_ISCO = (1/(π M_s))[(1+e)/(6+2e)]^{3/2} in Hz (Huerta et al. 2017 Eq. `final_gwf`),
/// M_s = M·GM☉/c³.
pub fn isco_frequency_hz(total_mass_msun: f64, e: f64) -> f64 {
    ((1.0 + e) / (6.0 + 2.0 * e)).powf(1.5) / (PI * total_mass_msun * MTSUN_SI)
}

/// x = (π M_s f)^{2/3} for a gravitational-wave frequency f (f_GW = 2 × mean orbital frequency).
pub fn x_of_frequency(total_mass_msun: f64, f_hz: f64) -> f64 {
    (PI * total_mass_msun * MTSUN_SI * f_hz).powf(2.0 / 3.0)
}

/// The inverse of [`x_of_frequency`]: the gravitational-wave frequency x^{3/2}/(π M_s) in Hz.
pub fn frequency_of_x(total_mass_msun: f64, x: f64) -> f64 {
    x.powf(1.5) / (PI * total_mass_msun * MTSUN_SI)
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
    /// −(2ηM/R) e^{−2iΦ}[M/r + r²φ̇² − ṙ² + 2i r ṙ φ̇] (docs/equations.md §8.6).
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
    /// Face-on h₊ − ih× when the observer is inclined (None face-on: it is then hplus − i hcross).
    face_on: Option<Vec<Complex64>>,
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

    /// The face-on complex strain h₊ − i h× (same distance and χ; docs/equations.md §8.6, the (2,2)-like
    /// strain used for attachment) at every sample: hplus − i·hcross for a face-on observer, else
    /// the face-on values stored during generation. O(N), no recomputation.
    pub fn h_face_on(&self) -> Vec<Complex64> {
        match &self.face_on {
            Some(f) => f.clone(),
            None => self.hplus.data.iter().zip(&self.hcross.data).map(|(&p, &c)| Complex64::new(p, -c)).collect(),
        }
    }

    /// The face-on complex strain at sample k (see [`Self::h_face_on`]).
    pub fn h_face_on_at(&self, k: usize) -> Option<Complex64> {
        match &self.face_on {
            Some(f) => f.get(k).copied(),
            None => Some(Complex64::new(*self.hplus.data.get(k)?, -self.hcross.data[k])),
        }
    }

    /// r/M at every sample (allocates; recomputes every sample with [`Self::sample`], ~1 µs each).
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

    /// Eccentricity where the gravitational-wave frequency reaches the paper's ISCO estimate
    /// (Huerta et al. 2017 Eq. `final_gwf`, Fig. `mer_ecc_15hz_3pn`): the first time with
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
// The slow system
// ---------------------------------------------------------------------------------------------

/// Right-hand side of (x, e, l, λ): (M ẋ, M ė, Mn, x^{3/2}); None where the model is invalid.
#[inline]
fn slow_rhs(rr: &RadiationReaction, eo: &EtaOrbit, y: &[f64; 4]) -> Option<[f64; 4]> {
    let (x, e) = (y[0], y[1]);
    if !(x > 0.0 && x < X_BREAKDOWN && (0.0..0.95).contains(&e)) {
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

// ---------------------------------------------------------------------------------------------
// Generation
// ---------------------------------------------------------------------------------------------

/// The ODE step limit as the model's numerical error.
fn step_limit(e: StepLimit) -> WaveformError {
    WaveformError::Numerical { model: MODEL, message: e.to_string() }
}

fn out_of_range(parameter: &'static str, value: f64, limit: f64, bound: Bound) -> WaveformError {
    WaveformError::OutOfRange { model: MODEL, parameter, value, limit, bound }
}

/// Every check the ax inspiral makes before evolving (masses, mass ratio, eccentricity, frequencies
/// against the ISCO, the length limit); returns the warnings it would attach.
pub fn validate_params(p: &AxParams) -> Result<Vec<String>, WaveformError> {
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
    if p.eccentricity > PAPER_VALIDATED_ECCENTRICITY {
        warnings.push(format!(
            "e0 = {} > {PAPER_VALIDATED_ECCENTRICITY}: beyond the eccentricities the seed validated",
            p.eccentricity
        ));
    }
    WaveformError::check_min(MODEL, "f_ecc_hz", p.f_ecc_hz, MIN_FREQUENCY_HZ, false)?;
    WaveformError::check_min(MODEL, "f_lower_hz", p.f_lower_hz, MIN_FREQUENCY_HZ, false)?;
    let m = p.total_mass_msun();
    let f_isco = isco_frequency_hz(m, p.eccentricity);
    WaveformError::check_max(MODEL, "f_ecc_hz (vs the seed's f_ISCO, Eq. final_gwf)", p.f_ecc_hz, f_isco, true)?;
    WaveformError::check_max(MODEL, "f_lower_hz (vs the seed's f_ISCO, Eq. final_gwf)", p.f_lower_hz, f_isco, true)?;
    WaveformError::check_min(MODEL, "sample_rate_hz", p.sample_rate_hz, 0.0, true)?;
    WaveformError::check_min(MODEL, "distance_mpc", p.distance_mpc, MIN_DISTANCE_MPC, false)?;
    WaveformError::check_min(MODEL, "rtol", p.rtol, 1e-15, false)?;
    WaveformError::check_max(MODEL, "rtol", p.rtol, 1e-3, false)?;
    WaveformError::check_min(MODEL, "x0_log_constant", p.x0_log_constant, 0.0, true)?;
    WaveformError::check_min(MODEL, "r_end_m", p.r_end_m, 1.0 / X_BREAKDOWN, true)?;
    for (name, v) in [
        ("inclination_rad", p.inclination_rad),
        ("coa_phase_rad", p.coa_phase_rad),
        ("mean_anomaly_rad", p.mean_anomaly_rad),
    ] {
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
    })
    .map_err(step_limit)?;
    if let Some(e) = e_too_large {
        return Err(out_of_range(
            "eccentricity at f_lower (evolved back from f_ecc)",
            e,
            MAX_EVOLVED_ECCENTRICITY,
            Bound::Above,
        ));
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
        return Err(out_of_range(
            "eccentricity at f_lower (evolved back from f_ecc)",
            y[1],
            MAX_EVOLVED_ECCENTRICITY,
            Bound::Above,
        ));
    }
    Ok((y[1].max(0.0), y[2], n))
}

/// Generate the ax inspiral (module docs: conventions, method).
///
/// # Errors
/// `OutOfRange` for masses ≤ 0, a mass ratio > 15, e₀ outside [0, 0.6], f_ecc or f_lower ≤ 0 or
/// ≥ the paper's f_ISCO(e₀) (Eq. `final_gwf`), an eccentricity above 0.7 when evolving back from
/// f_ecc to a lower f_lower (or f_lower ≥ f_ISCO at the evolved e), non-positive sample rate,
/// distance, x₀, rtol outside [1e-15, 1e-3], r_end ≤ 3M, a periastron at f_lower inside r_end, or
/// a waveform longer than 2²⁷ samples;
/// `Invalid` for non-finite angles; `Numerical` if the evolution fails to reach f_lower or breaks
/// down before the first sample.
pub fn ax_inspiral(p: &AxParams) -> Result<AxInspiral, WaveformError> {
    ax_inspiral_with(p, &Internals::default())
}

/// [`ax_inspiral`] with room for `extra_samples` more in the polarisations, so that the merger
/// appended after it does not move them.
pub(super) fn ax_inspiral_reserving(p: &AxParams, extra_samples: usize) -> Result<AxInspiral, WaveformError> {
    ax_inspiral_with(p, &Internals { extra_capacity: extra_samples, ..Internals::default() })
}

/// Switches of the numerical method (for tests that check the method against slower variants).
#[derive(Debug, Clone, Copy)]
struct Internals {
    /// Interpolate the orbit coefficients in time ([`CoefficientNodes`]) instead of evaluating them
    /// at every sample.
    interpolate_coefficients: bool,
    /// Extra capacity of the output polarisations (for the merger-ringdown).
    extra_capacity: usize,
}

impl Default for Internals {
    fn default() -> Self {
        Self { interpolate_coefficients: true, extra_capacity: 0 }
    }
}

fn ax_inspiral_with(p: &AxParams, opts: &Internals) -> Result<AxInspiral, WaveformError> {
    let mut warnings = validate_params(p)?;
    let m = p.total_mass_msun();
    let eta = p.eta();
    let m_s = m * MTSUN_SI;
    let rr = RadiationReaction::new(eta, p.edot_variant, p.qc_corrections, p.x0_log_constant);
    let eo = EtaOrbit::new(eta);
    let rtol = p.rtol;

    // --- f_ecc → f_lower ---
    let x_ecc = x_of_frequency(m, p.f_ecc_hz);
    let x_low = x_of_frequency(m, p.f_lower_hz);
    let (e_low, l_low, mut n_eval) =
        evolve_between(&rr, &eo, x_ecc, p.eccentricity, wrap_angle_rad(p.mean_anomaly_rad), x_low, rtol)?;
    WaveformError::check_max(
        MODEL,
        "f_lower_hz (vs the seed's f_ISCO at the evolved e, Eq. final_gwf)",
        p.f_lower_hz,
        isco_frequency_hz(m, e_low),
        true,
    )?;
    // The orbit must start outside the end radius (else the waveform would end at its first
    // periastron passage, or at once).
    let oc_low = OrbitCoefficients::new(&eo, x_low, e_low);
    if !oc_low.is_valid() {
        return Err(WaveformError::Numerical {
            model: MODEL,
            message: format!("the quasi-Keplerian orbit is invalid at f_lower (x = {x_low}, e = {e_low}, e_φ ≥ 1)"),
        });
    }
    WaveformError::check_min(
        MODEL,
        "periastron separation r_p/M at f_lower (must exceed r_end_m)",
        oc_low.periastron(),
        p.r_end_m,
        true,
    )?;
    if e_low > PAPER_VALIDATED_ECCENTRICITY && p.eccentricity <= PAPER_VALIDATED_ECCENTRICITY {
        warnings.push(format!(
            "eccentricity at f_lower = {e_low:.4} > {PAPER_VALIDATED_ECCENTRICITY}: beyond the seed's validated range"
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
    let dt_s = 1.0 / p.sample_rate_hz;
    let dt_m = dt_s / m_s;
    // Once the apastron is inside r_end, every later sample has r ≤ r_end: integrate one more
    // sample interval so that the first such sample is covered by the dense output.
    let mut stop_at: Option<f64> = None;
    let (_ended, n) = dopri5(&mut rhs, 0.0, y0, h0, rtol, atol, 1_000_000, &mut |seg, y| {
        segments.push(*seg);
        let t1 = seg.t0 + seg.h;
        steps.push(AxStep { t_s: t1 * m_s, x: y[0], e: y[1], l: y[2], lambda: y[3] });
        let oc = OrbitCoefficients::new(&eo, y[0], y[1]);
        if !oc.is_valid() {
            return Control::Stop;
        }
        if stop_at.is_none() && oc.apastron() <= r_end {
            stop_at = Some(t1 + dt_m);
        }
        match stop_at {
            Some(ts) if t1 >= ts => Control::Stop,
            _ => Control::Continue,
        }
    })
    .map_err(step_limit)?;
    n_eval += n;
    let dense = Dense { segments };
    let t_end_m = dense.segments.last().map_or(0.0, |s| s.t0 + s.h);

    // --- the sample grid ---
    let x_max = steps.iter().map(|s| s.x).fold(x_low, f64::max);
    let f_orb_max_per_m = x_max * x_max.sqrt() / TAU; // orbital frequency × M (upper bound of n/2π)
    let refinement = ((MIN_POINTS_PER_ORBIT * f_orb_max_per_m * dt_m).ceil() as usize).max(1);
    let dti_m = dt_m / refinement as f64;
    let n_out_max = (t_end_m / dt_m).floor() as usize + 1;
    let n_int_max = (n_out_max - 1) * refinement + 1;

    let amplitude = eta * m * MRSUN_SI / (p.distance_mpc * MPC_SI);
    let (si, ci) = p.inclination_rad.sin_cos();
    let chi = wrap_angle_rad(p.coa_phase_rad);
    let observer = Observer { amplitude, c2: 1.0 + ci * ci, s2: si * si, ci, chi };
    let n_out_cap = (n_int_max - 1) / refinement + 1;
    let mut out = Output::new(n_out_cap, opts.extra_capacity, observer);
    let reached_end = if e_low == 0.0 {
        sample_circular(&dense, &eo, n_out_cap, dt_m, r_end, &mut out)
    } else {
        sample_eccentric(&dense, &eo, n_int_max, refinement, dti_m, r_end, opts.interpolate_coefficients, &mut out)
    };
    let sample_reached_end = out.finish() && reached_end;
    if out.phi.is_empty() {
        return Err(WaveformError::Numerical {
            model: MODEL,
            message: format!("the quasi-Keplerian orbit is invalid at f_lower (x = {x_low}, e = {e_low})"),
        });
    }
    // r ≤ r_end reached on the grid is the normal end, whatever the ODE did afterwards; otherwise
    // the samples ended at an invalid point or at the end of a broken-down ODE.
    let stop = if sample_reached_end { StopReason::EndRadius } else { StopReason::Breakdown };
    // Every value pushed is finite by construction (checked per sample).
    let Output { phi, hp, hc, face_on, .. } = out;
    let hplus = TimeSeries { data: hp, delta_t_s: dt_s, epoch_s: 0.0 };
    let hcross = TimeSeries { data: hc, delta_t_s: dt_s, epoch_s: 0.0 };

    Ok(AxInspiral {
        hplus,
        hcross,
        phi_rad: phi,
        face_on,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::quadrature::interval_weights;
    use crate::waveform::taylort4::{taylort4_orbit, TaylorT4Params};

    /// Normalised zero-lag overlap Σab/√(Σa²Σb²) over the common length.
    fn overlap(a: &[f64], b: &[f64]) -> f64 {
        let n = a.len().min(b.len());
        let (mut ab, mut aa, mut bb) = (0.0, 0.0, 0.0);
        for k in 0..n {
            ab += a[k] * b[k];
            aa += a[k] * a[k];
            bb += b[k] * b[k];
        }
        ab / (aa * bb).sqrt()
    }

    fn params(m1: f64, m2: f64, e0: f64) -> AxParams {
        AxParams::new(m1, m2, e0)
    }

    /// The composite six-point rule of the phase quadrature (interval weights in
    /// [`crate::numerics::quadrature`]) is exact for quintics, one-sided ends included.
    #[test]
    fn quadrature_weights_and_exactness() {
        let dt = 0.1;
        let g: Vec<f64> = (0..40)
            .map(|k| {
                let t = k as f64 * dt;
                1.0 - 2.0 * t + 0.3 * t.powi(3) - 0.01 * t.powi(5)
            })
            .collect();
        let mut out = Vec::new();
        cumulative_quadrature(&g, dt, &mut out);
        for (k, &v) in out.iter().enumerate() {
            let t = k as f64 * dt;
            let exact = t - t * t + 0.075 * t.powi(4) - 0.01 / 6.0 * t.powi(6);
            assert!((v - exact).abs() < 1e-12, "k={k}: {v} vs {exact}");
        }
    }

    /// Brief item 1: e0 = 0 is TaylorT4 3.5PN (Huerta et al. 2017 Eqs. dxdtT4 + def_35pn, 91495/1512, M φ̇ =
    /// x^{3/2}): the orbit agrees with the independent TaylorT4 module (LAL-style fixed-step RK4)
    /// sample by sample.
    #[test]
    fn circular_limit_matches_taylort4_orbit() {
        let (m1, m2) = (10.0, 10.0);
        let mut p = params(m1, m2, 0.0);
        p.qc_corrections = QuasiCircularCorrections::ThreePointFivePn;
        p.f_ecc_hz = p.f_lower_hz;
        p.sample_rate_hz = 4096.0;
        let w = ax_inspiral(&p).unwrap();
        let t4 = taylort4_orbit(&TaylorT4Params::new(m1, m2, p.f_lower_hz, 1.0 / 4096.0)).unwrap();
        let n = t4.len().min(w.len());
        assert!(n > 10_000, "{n}");
        let (mut dphi, mut dx) = (0.0_f64, 0.0_f64);
        for k in 0..n {
            let st = w.state_at_time_s(w.time_s(k)).unwrap();
            dx = dx.max((st.x / (t4.v[k] * t4.v[k]) - 1.0).abs());
            dphi = dphi.max((w.phi_rad[k] - (t4.phi_orb_rad[k] - t4.phi_orb_rad[0])).abs());
            assert!((w.phi_rad[k] - st.lambda).abs() < 1e-9);
        }
        eprintln!("ax(e0=0) vs TaylorT4 over {n} samples: max |Δφ| = {dphi:.2e} rad, max |Δx/x| = {dx:.2e}");
        assert!(dphi < 1e-5 && dx < 1e-7, "Δφ {dphi}, Δx/x {dx}");
    }

    /// Brief item 1: x₀ cancels — the waveform is the same for x₀ = 1 and x₀ = 7.3.
    #[test]
    fn x0_does_not_change_the_evolution() {
        for e0 in [0.0, 0.3] {
            let mut p = params(20.0, 12.0, e0);
            let a = ax_inspiral(&p).unwrap();
            p.x0_log_constant = 7.3;
            let b = ax_inspiral(&p).unwrap();
            assert_eq!(a.len(), b.len());
            let scale = a.hplus.data.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let d = a.hplus.data.iter().zip(&b.hplus.data).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
            let dphi = a.phi_rad.iter().zip(&b.phi_rad).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
            eprintln!("x0 = 1 vs 7.3, e0 = {e0}: max |Δh+|/max|h+| = {:.1e}, max |Δφ| = {dphi:.1e}", d / scale);
            assert!(d / scale < 1e-9 && dphi < 1e-8, "{} {dphi}", d / scale);
        }
    }

    /// Brief item 3: tightening rtol 100× changes the waveform negligibly.
    #[test]
    fn convergence_in_rtol() {
        for e0 in [0.0, 0.4] {
            let mut p = params(10.0, 10.0, e0);
            let a = ax_inspiral(&p).unwrap();
            p.rtol = DEFAULT_RTOL / 100.0;
            let b = ax_inspiral(&p).unwrap();
            let ov = overlap(&a.hplus.data, &b.hplus.data);
            let dphi = a.phi_rad.iter().zip(&b.phi_rad).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
            eprintln!(
                "rtol {DEFAULT_RTOL:e} vs {:e}, e0 = {e0}: overlap 1 − {:.2e}, max |Δφ| = {dphi:.2e} rad, lengths {} / {}",
                DEFAULT_RTOL / 100.0,
                1.0 - ov,
                a.len(),
                b.len()
            );
            assert!(ov > 1.0 - 1e-6, "overlap {ov}");
            assert!(dphi < 1e-3);
        }
    }

    /// The time interpolation of the orbit coefficients changes nothing measurable.
    #[test]
    fn coefficient_interpolation_is_exact_enough() {
        let p = params(10.0, 10.0, 0.4);
        let a = ax_inspiral(&p).unwrap();
        let b = ax_inspiral_with(&p, &Internals { interpolate_coefficients: false, ..Internals::default() }).unwrap();
        assert_eq!(a.len(), b.len());
        let ov = overlap(&a.hplus.data, &b.hplus.data);
        let dphi = a.phi_rad.iter().zip(&b.phi_rad).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
        let scale = b.hplus.data.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let dh = a.hplus.data.iter().zip(&b.hplus.data).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs())) / scale;
        eprintln!("interpolated vs exact coefficients: 1 − overlap = {:.1e}, max |Δφ| = {dphi:.1e}, max |Δh|/max|h| = {dh:.1e}", 1.0 - ov);
        assert!(dphi < 1e-7 && dh < 1e-8, "{dphi} {dh}");
    }

    /// φ = λ + W (W by the six-point rule on the sample grid) equals φ integrated as a fifth ODE
    /// component, M φ̇(x, e, u(l)), at tight tolerance.
    #[test]
    fn phase_split_matches_direct_phase_ode() {
        let p = params(20.0, 20.0, 0.4);
        let w = ax_inspiral(&p).unwrap();
        let eta = p.eta();
        let rr = RadiationReaction::new(eta, p.edot_variant, p.qc_corrections, p.x0_log_constant);
        let eo = EtaOrbit::new(eta);
        let mut rhs = |y: &[f64; 5]| {
            let s4 = slow_rhs(&rr, &eo, &[y[0], y[1], y[2], y[3]])?;
            let oc = OrbitCoefficients::new(&eo, y[0], y[1]);
            let kp = oc.solve_kepler(y[2])?;
            Some([s4[0], s4[1], s4[2], s4[3], oc.phi_dot(kp.cos_u)])
        };
        let y0 = [w.initial.x, w.initial.e, w.initial.l, 0.0, 0.0];
        let t_end = (w.len() - 1) as f64 * w.hplus.delta_t_s / w.total_mass_s();
        let mut segs = Vec::new();
        let _ = dopri5(&mut rhs, 0.0, y0, 1.0, 1e-12, [0.0, 1e-24, 1e-12, 1e-12, 1e-12], 10_000_000, &mut |s, _| {
            segs.push(*s);
            if s.t0 + s.h > t_end {
                Control::Stop
            } else {
                Control::Continue
            }
        })
        .unwrap();
        let d = Dense { segments: segs };
        let mut worst = 0.0_f64;
        for k in 0..w.len() {
            let y = d.eval(k as f64 * w.hplus.delta_t_s / w.total_mass_s()).unwrap();
            worst = worst.max((y[4] - w.phi_rad[k]).abs());
        }
        eprintln!(
            "φ = λ + W vs φ as an ODE component over {} samples ({} steps): max |Δφ| = {worst:.2e} rad",
            w.len(),
            d.segments.len()
        );
        assert!(worst < 1e-6, "{worst}");
    }

    /// A low output rate refines the internal grid; φ agrees with the 8192 Hz run.
    #[test]
    fn low_sample_rate_uses_a_refined_grid() {
        let mut p = params(5.0, 5.0, 0.3);
        p.f_lower_hz = 30.0;
        p.f_ecc_hz = 30.0;
        let fine = ax_inspiral(&p).unwrap();
        p.sample_rate_hz = 512.0;
        let coarse = ax_inspiral(&p).unwrap();
        assert!(coarse.refinement > 1, "refinement {}", coarse.refinement);
        let mut worst = 0.0_f64;
        for (k, phi) in coarse.phi_rad.iter().enumerate() {
            if 16 * k < fine.len() {
                worst = worst.max((phi - fine.phi_rad[16 * k]).abs());
            }
        }
        eprintln!("512 Hz (refinement {}) vs 8192 Hz: max |Δφ| = {worst:.2e}", coarse.refinement);
        assert!(worst < 1e-6);
        assert!(coarse.warnings.iter().any(|w| w.contains("aliased")));
    }

    /// Brief item 4: e0 = 0.4 at 15 Hz circularises (Huerta et al. 2017 Fig. `mer_ecc_15hz_3pn`), and the
    /// signal is about half as long as its e0 = 0 twin.
    #[test]
    fn eccentricity_at_6m_and_length_ratio() {
        for &(m1, m2) in
            &[(5.0, 5.0), (10.0, 10.0), (5.0, 20.0), (20.0, 20.0), (10.0, 30.0), (30.0, 30.0), (50.0, 50.0)]
        {
            let mut p = params(m1, m2, 0.4);
            p.f_ecc_hz = 15.0;
            let w = ax_inspiral(&p).unwrap();
            let e6 = w.eccentricity_at_radius(6.0);
            let eisco = w.eccentricity_at_isco().unwrap();
            let c = ax_inspiral(&params(m1, m2, 0.0)).unwrap();
            let ratio = w.len() as f64 / c.len() as f64;
            eprintln!(
                "({m1}, {m2}) e0 = 0.4 at 15 Hz: e(first r ≤ 6M) = {e6:?}, e(f_ISCO, Eq. final_gwf) = {eisco:.4}, length ratio e0=0.4/e0=0 = {ratio:.3}"
            );
            assert_eq!(w.stop, StopReason::EndRadius);
            assert!(w.hplus.data.iter().all(|v| v.is_finite()));
            if m1 + m2 <= 40.0 {
                assert!(e6.unwrap() <= 0.1 && eisco <= 0.1);
            }
            if (m1, m2) == (5.0, 5.0) {
                assert!((0.4..0.6).contains(&ratio), "{ratio}");
            }
        }
    }

    /// e0 given above f_lower: the backward evolution is consistent with starting at f_lower.
    #[test]
    fn f_ecc_above_f_lower_is_consistent() {
        let mut p = params(12.0, 8.0, 0.25);
        p.f_ecc_hz = 20.0;
        p.mean_anomaly_rad = 1.0;
        let a = ax_inspiral(&p).unwrap();
        assert!(a.initial.e > 0.25, "{}", a.initial.e);
        let mut q = p.clone();
        q.f_ecc_hz = q.f_lower_hz;
        q.eccentricity = a.initial.e;
        q.mean_anomaly_rad = a.initial.l;
        let b = ax_inspiral(&q).unwrap();
        let ov = overlap(&a.hplus.data, &b.hplus.data);
        eprintln!(
            "e(15 Hz) = {:.6} from e0 = 0.25 at 20 Hz; overlap with the direct start 1 − {:.1e}",
            a.initial.e,
            1.0 - ov
        );
        assert!(ov > 1.0 - 1e-9);
        // And forward: f_ecc below f_lower lowers e.
        p.f_ecc_hz = 12.0;
        assert!(ax_inspiral(&p).unwrap().initial.e < 0.25);
    }

    /// Polarisations: face-on h₊ − ih× equals the (2,2)-like formula of docs/equations.md §8.6 (and the
    /// recomputed sample), ι = π/2 has h× = 0, and χ rotates the face-on strain by e^{2iδ}.
    #[test]
    fn polarisation_conventions() {
        let mut p = params(15.0, 10.0, 0.3);
        p.distance_mpc = 100.0;
        let w = ax_inspiral(&p).unwrap();
        for k in [0, 1000, w.len() / 2, w.len() - 1] {
            let s = w.sample(k).unwrap();
            let h = Complex64::new(w.hplus.data[k], -w.hcross.data[k]);
            assert!((h - s.h_face_on).norm() < 1e-9 * s.h_face_on.norm(), "k={k}: {h} vs {}", s.h_face_on);
            // Amplitude scale: η M/R.
            let amp = w.eta * w.total_mass_msun * MRSUN_SI / (100.0 * MPC_SI);
            let bracket = 1.0 / s.r_over_m + s.r_over_m * s.r_over_m * s.phi_dot * s.phi_dot - s.r_dot * s.r_dot;
            let want = -2.0
                * amp
                * Complex64::new(bracket, 2.0 * s.r_over_m * s.r_dot * s.phi_dot)
                * Complex64::from_polar(1.0, -2.0 * s.phi_rad);
            assert!((want - h).norm() < 1e-9 * h.norm());
        }
        let mut q = p.clone();
        q.inclination_rad = std::f64::consts::FRAC_PI_2;
        let edge = ax_inspiral(&q).unwrap();
        let (fa, fb) = (w.h_face_on(), edge.h_face_on());
        for k in [0, w.len() / 3, w.len() - 1] {
            assert!((fa[k] - fb[k]).norm() <= 1e-12 * fa[k].norm(), "face-on strain of an inclined run");
            assert_eq!(edge.h_face_on_at(k), Some(fb[k]));
        }
        assert!(edge.hcross.data.iter().all(|v| v.abs() < 1e-12 * w.hplus.data[0].abs().max(1e-30)));
        let mut r = p.clone();
        r.coa_phase_rad = 0.4;
        let rot = ax_inspiral(&r).unwrap();
        for k in [0, 5000, w.len() - 1] {
            let h0 = Complex64::new(w.hplus.data[k], -w.hcross.data[k]);
            let h1 = Complex64::new(rot.hplus.data[k], -rot.hcross.data[k]);
            assert!((h1 - h0 * Complex64::from_polar(1.0, 0.8)).norm() < 1e-9 * h0.norm());
        }
    }

    /// The end: the last sample is the first with r ≤ r_end (instantaneous), no NaN anywhere,
    /// epoch 0 at f_lower, a custom end radius, and the radius/eccentricity accessors.
    #[test]
    fn stopping_and_accessors() {
        for e0 in [0.0, 0.2] {
            let mut p = params(10.0, 15.0, e0);
            let w = ax_inspiral(&p).unwrap();
            assert_eq!(w.stop, StopReason::EndRadius);
            assert_eq!(w.hplus.epoch_s, 0.0);
            assert_eq!(w.hplus.delta_t_s, 1.0 / 8192.0);
            let last = w.sample(w.len() - 1).unwrap();
            let before = w.sample(w.len() - 2).unwrap();
            assert!(last.r_over_m <= p.r_end_m && before.r_over_m > p.r_end_m, "{} {}", last.r_over_m, before.r_over_m);
            assert!(w.hplus.data.iter().chain(&w.hcross.data).chain(&w.phi_rad).all(|v| v.is_finite()));
            let k8 = w.first_index_at_radius(8.0).unwrap();
            assert!(w.sample(k8).unwrap().r_over_m <= 8.0 && w.sample(k8 - 1).unwrap().r_over_m > 8.0);
            p.r_end_m = 7.0;
            let short = ax_inspiral(&p).unwrap();
            assert!(short.len() < w.len());
            assert!(short.sample(short.len() - 1).unwrap().r_over_m <= 7.0);
            // Identical up to the shorter end.
            let n = short.len() - 1;
            assert!((short.phi_rad[n - 1] - w.phi_rad[n - 1]).abs() < 1e-6);
        }
    }

    /// Brief item 5: bad inputs give the right typed errors, never NaN.
    #[test]
    fn bad_inputs_give_typed_errors() {
        let ok = params(10.0, 10.0, 0.1);
        let oor = |p: &AxParams, name: &str, bound: Bound| match ax_inspiral(p) {
            Err(WaveformError::OutOfRange { parameter, bound: b, value, limit, .. }) => {
                assert!(parameter.contains(name), "{parameter} vs {name}");
                assert_eq!(b, bound, "{parameter}");
                (value, limit)
            }
            other => panic!("{name}: expected OutOfRange, got {other:?}"),
        };
        let mut p = ok.clone();
        p.eccentricity = 0.65;
        assert_eq!(oor(&p, "eccentricity", Bound::Above), (0.65, MAX_ECCENTRICITY));
        p.eccentricity = -0.01;
        oor(&p, "eccentricity", Bound::Below);
        p.eccentricity = f64::NAN;
        oor(&p, "eccentricity", Bound::Below);
        let mut p = ok.clone();
        p.mass1_msun = 0.0;
        oor(&p, "mass1_msun", Bound::Below);
        p.mass1_msun = -3.0;
        oor(&p, "mass1_msun", Bound::Below);
        let mut p = ok.clone();
        p.mass2_msun = f64::NAN;
        oor(&p, "mass2_msun", Bound::Below);
        let mut p = params(80.0, 5.0, 0.0);
        assert_eq!(oor(&p, "mass_ratio", Bound::Above), (16.0, 15.0));
        p.mass1_msun = 60.0; // q = 12: allowed with a warning
        let w = ax_inspiral(&p).unwrap();
        assert!(w.warnings.iter().any(|s| s.contains("mass ratio")), "{:?}", w.warnings);
        // Frequencies above the paper's ISCO estimate (M = 20: f_ISCO(e = 0.1) ≈ 230 Hz).
        let mut p = ok.clone();
        p.f_ecc_hz = 300.0;
        let (v, lim) = oor(&p, "f_ecc_hz", Bound::Above);
        assert!((lim - isco_frequency_hz(20.0, 0.1)).abs() < 1e-9 && v == 300.0);
        let mut p = ok.clone();
        p.f_lower_hz = 400.0;
        oor(&p, "f_lower_hz", Bound::Above);
        let mut p = ok.clone();
        p.f_lower_hz = 0.0;
        oor(&p, "f_lower_hz", Bound::Below);
        let mut p = ok.clone();
        p.sample_rate_hz = -1.0;
        oor(&p, "sample_rate_hz", Bound::Below);
        let mut p = ok.clone();
        p.rtol = 0.0;
        oor(&p, "rtol", Bound::Below);
        let mut p = ok.clone();
        p.inclination_rad = f64::INFINITY;
        assert!(matches!(ax_inspiral(&p), Err(WaveformError::Invalid { .. })));
        // Backward from a high f_ecc with a large e: e grows above 0.7 before f_lower.
        let mut p = params(10.0, 10.0, 0.6);
        p.f_ecc_hz = 60.0;
        p.f_lower_hz = 10.0;
        let (v, lim) = oor(&p, "eccentricity at f_lower", Bound::Above);
        assert!(v > 0.7 && lim == MAX_EVOLVED_ECCENTRICITY);
        // A waveform too long for 2²⁷ samples.
        let mut p = params(1.0, 1.0, 0.0);
        p.f_lower_hz = 2.0;
        p.f_ecc_hz = 2.0;
        oor(&p, "f_lower_hz", Bound::Below);
        // A periastron inside r_end already at f_lower.
        let mut p = params(50.0, 50.0, 0.6);
        p.f_ecc_hz = 15.0;
        let (v, lim) = oor(&p, "periastron", Bound::Below);
        assert!(v < lim && lim == DEFAULT_R_END);
        // e0 > 0.4 is allowed with a warning.
        let w = ax_inspiral(&params(10.0, 10.0, 0.5)).unwrap();
        assert!(w.warnings.iter().any(|s| s.contains("validated")));
    }

    /// A sweep over masses, e₀ (incl. 1e-7 and 0.6) and f_ecc above/below f_lower: every case is
    /// either a finite waveform ending at r_end or at a clean breakdown, or a typed OutOfRange.
    #[test]
    fn parameter_sweep_is_finite_or_typed() {
        let mut n_ok = 0;
        for &(m1, m2) in &[(5.0, 5.0), (50.0, 50.0), (75.0, 5.0), (40.0, 4.0)] {
            for &e0 in &[0.0, 1e-7, 0.1, 0.4, 0.6] {
                for &(fe, fl) in &[(14.0, 15.0), (30.0, 15.0), (10.0, 20.0)] {
                    let mut p = params(m1, m2, e0);
                    p.f_ecc_hz = fe;
                    p.f_lower_hz = fl;
                    match ax_inspiral(&p) {
                        Ok(w) => {
                            n_ok += 1;
                            assert!(w.len() > 100);
                            assert!(w.hplus.data.iter().chain(&w.hcross.data).chain(&w.phi_rad).all(|v| v.is_finite()));
                            if w.stop == StopReason::EndRadius {
                                assert!(w.sample(w.len() - 1).unwrap().r_over_m <= p.r_end_m);
                            }
                        }
                        Err(WaveformError::OutOfRange { .. }) => {}
                        Err(e) => panic!("({m1}, {m2}) e0 = {e0}, f_ecc = {fe}, f_lower = {fl}: {e}"),
                    }
                }
            }
        }
        assert!(n_ok >= 50, "{n_ok}");
        // A light binary needs a refined internal grid at 8192 Hz.
        let w = ax_inspiral(&params(2.0, 1.4, 0.1)).unwrap();
        assert_eq!(w.refinement, 2);
        assert_eq!(w.stop, StopReason::EndRadius);
    }

    /// Brief item 6: generation times in release (run with `--release -- --ignored --nocapture`).
    /// Reports the best of 20 (or `AX_TIMING_REPS`) wall-clock and thread-CPU times.
    #[test]
    #[ignore]
    fn timing_5_5_from_15hz() {
        fn cpu_ns() -> Option<u64> {
            std::fs::read_to_string("/proc/thread-self/schedstat").ok()?.split_whitespace().next()?.parse().ok()
        }
        let reps: usize = std::env::var("AX_TIMING_REPS").ok().and_then(|v| v.parse().ok()).unwrap_or(20);
        for e0 in [0.4, 0.0] {
            let p = params(5.0, 5.0, e0);
            let (mut wall, mut cpu) = (f64::INFINITY, f64::INFINITY);
            let mut n = 0;
            for _ in 0..reps {
                let c0 = cpu_ns();
                let t = std::time::Instant::now();
                let w = ax_inspiral(&p).unwrap();
                wall = wall.min(t.elapsed().as_secs_f64());
                if let (Some(a), Some(b)) = (c0, cpu_ns()) {
                    cpu = cpu.min((b - a) as f64 * 1e-9);
                }
                n = w.len();
                std::hint::black_box(w);
            }
            eprintln!(
                "ax inspiral (5, 5) M☉, e0 = {e0}, 15 Hz, 8192 Hz, {n} samples: best wall {:.2} ms, best thread CPU {:.2} ms",
                wall * 1e3,
                cpu * 1e3
            );
        }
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
        let weights: Vec<Vec<f64>> =
            (0..p).map(|s| interval_weights(&(0..p).map(|j| j as f64 - s as f64).collect::<Vec<_>>())).collect();
        let half = (p - 1) / 2;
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
}
