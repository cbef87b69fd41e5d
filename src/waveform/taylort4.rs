//! TaylorT4: non-spinning, quasi-circular, time-domain post-Newtonian inspiral, as LALSimulation's
//! `TaylorT4` approximant (`XLALSimInspiralTaylorT4PNEvolveOrbit`,
//! `XLALSimInspiralTaylorT4PNGenerator`, `XLALSimInspiralPNPolarizationWaveforms`).
//!
//! Source: LALSimulation's `LALSimInspiralTaylorT4.c` and `LALSimInspiralPNCoefficients.c`
//! (evolution equations, integration, termination, timing and reference phase) and
//! `XLALSimInspiralPNPolarizationWaveforms` (polarisations; Blanchet, Living Rev. Relativ. 17, 2
//! (2014), arXiv:1310.1528), checked against LAL's own numbers (`tests/taylort4.rs`). This is the
//! e → 0 reference of the ax model: Huerta et al. 2017 (arXiv:1609.05933) reduces to it through
//! Eqs. `dxdtT4`, `def_35pn` and `mphidot`.
//!
//! Units: inputs are in M☉, Mpc, Hz, s and rad (the unit is in each field name). Inside, the
//! evolution works in SI seconds with the geometric mass M_s = (M/M☉)·MTSUN_SI, exactly as LAL
//! does; [`TaylorT4Coefficients`] also offers the same right-hand sides in geometric units (M = 1)
//! for the eccentric model.
//!
//! Deliberate differences from LAL, none of which changes a sample by more than round-off:
//! - GSL's `rk4` stepper also takes one full step Δt for its error estimate; that estimate is never
//!   used by LAL's TaylorT4, so it is not computed here. The state kept is GSL's: two classical RK4
//!   steps of Δt/2 with GSL's order of operations.
//! - Multiple-angle harmonics cos kψ, sin kψ (k ≥ 3) come from angle-addition products of cos ψ,
//!   sin ψ, cos 2ψ, sin 2ψ instead of separate `cos(k ψ)` calls (≈ k ulp).
//! - Guards LAL lacks: a typed error instead of an endless loop if v ever stopped increasing, and
//!   a refusal (typed, before any work) of waveforms longer than about 2²⁷ samples.

use std::f64::consts::{LN_2, PI};

use crate::constants::{C_SI, EULER_GAMMA, G_SI, MPC_SI, MSUN_SI, MTSUN_SI};
use crate::error::WaveformError;
use crate::series::TimeSeries;

/// Model name carried by every error of this module.
const MODEL: &str = "TaylorT4";

/// Tail gauge constant v₀ of the 1.5PN/2.5PN/3PN amplitude phase shift (LAL's default, 1).
const TAIL_GAUGE_V0: f64 = 1.0;

/// Largest waveform (Newtonian chirp-time estimate, in samples) accepted before integrating.
const MAX_ESTIMATED_SAMPLES: f64 = (1u64 << 27) as f64;

/// Hard cap on stored samples during the integration (twice [`MAX_ESTIMATED_SAMPLES`]).
const MAX_SAMPLES: usize = 1 << 28;

/// Termination velocity: integration stops at the first step with v > 1/√6 (the Schwarzschild
/// ISCO), docs/equations.md §7 step 3. That state is not stored.
pub fn termination_velocity() -> f64 {
    1.0 / 6.0_f64.sqrt()
}

/// Schwarzschild ISCO gravitational-wave frequency 1/(6^{3/2} π M_s) in Hz for a total mass in M☉.
pub fn schwarzschild_isco_frequency_hz(total_mass_msun: f64) -> f64 {
    1.0 / (6.0_f64.powf(1.5) * PI * total_mass_msun * MTSUN_SI)
}

// ---------------------------------------------------------------------------------------------
// PN orders
// ---------------------------------------------------------------------------------------------

/// Post-Newtonian order of the phase evolution, in LAL's half-PN counting (`phaseO`).
///
/// 0.5PN (`phaseO` = 1) does not exist for TaylorT4 in LAL (`XLALSimInspiralTaylorT4Setup`
/// rejects it) and is refused here too.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub enum PnOrder {
    /// Newtonian (`phaseO` = 0).
    Newtonian,
    /// 1PN (`phaseO` = 2).
    OnePn,
    /// 1.5PN (`phaseO` = 3).
    OnePointFivePn,
    /// 2PN (`phaseO` = 4).
    TwoPn,
    /// 2.5PN (`phaseO` = 5).
    TwoPointFivePn,
    /// 3PN (`phaseO` = 6).
    ThreePn,
    /// 3.5PN (`phaseO` = 7, LAL's highest, and its −1 "highest available").
    #[default]
    ThreePointFivePn,
}

impl PnOrder {
    /// From twice the PN order (LAL's `phaseO`): 0, 2, 3, 4, 5, 6 or 7.
    pub fn from_half_orders(half_orders: u32) -> Result<Self, WaveformError> {
        Ok(match half_orders {
            0 => PnOrder::Newtonian,
            2 => PnOrder::OnePn,
            3 => PnOrder::OnePointFivePn,
            4 => PnOrder::TwoPn,
            5 => PnOrder::TwoPointFivePn,
            6 => PnOrder::ThreePn,
            7 => PnOrder::ThreePointFivePn,
            1 => {
                return Err(WaveformError::Invalid {
                    model: MODEL,
                    message: "phase_order = 1 (0.5PN) is not supported (LAL's TaylorT4 rejects \
                              it too); use 0, 2, 3, 4, 5, 6 or 7"
                        .into(),
                })
            }
            n => {
                return Err(WaveformError::Invalid {
                    model: MODEL,
                    message: format!(
                        "phase_order = {n} half-PN orders is not supported; the highest is 7 \
                         (3.5PN); use 0, 2, 3, 4, 5, 6 or 7"
                    ),
                })
            }
        })
    }

    /// Twice the PN order (LAL's `phaseO`).
    pub fn half_orders(self) -> u32 {
        match self {
            PnOrder::Newtonian => 0,
            PnOrder::OnePn => 2,
            PnOrder::OnePointFivePn => 3,
            PnOrder::TwoPn => 4,
            PnOrder::TwoPointFivePn => 5,
            PnOrder::ThreePn => 6,
            PnOrder::ThreePointFivePn => 7,
        }
    }
}

/// Which η² coefficient the 3.5PN term a₇ uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum A7Eta2 {
    /// 91495/1512 = 731960/12096: LAL, arXiv:0907.0700 Eq. 3.6 and a re-derivation from the 3.5PN
    /// flux and 2PN energy (docs/equations.md §8). Use this.
    #[default]
    Lal,
    /// 91945/1512: the digit transposition printed in Huerta et al. 2017's Eq. `def_35pn`. Only for
    /// comparison with the paper (1 − match ≈ 1e−7, docs/equations.md §8).
    PaperTypo,
}

// ---------------------------------------------------------------------------------------------
// Evolution equations (docs/equations.md §7)
// ---------------------------------------------------------------------------------------------

/// TaylorT4 energy-balance coefficients: dv/dt = (32/5)(η/M) v⁹ B(v) with the bracket
///
/// B(v) = 1 + a₂v² + a₃v³ + a₄v⁴ + a₅v⁵ + (a₆ + a₆ℓ ln v)v⁶ + a₇v⁷.
///
/// Values from arXiv:0907.0700 Eq. 3.6 with the 2005 errata, as LAL's
/// `XLALSimInspiralTaylorT4wdot_{2,3,4,5,6,6PNLog,7}PNCoeff` (docs/equations.md §8). Through 3PN they are
/// Huerta et al. 2017's Eq. `dxdtT4` (written there in x = v², where the logarithm reads
/// −(856/105) ln(16x)); a₇ is its Eq. `def_35pn` with the η² coefficient corrected to 91495/1512.
/// Terms above the chosen [`PnOrder`] are zero, as in `XLALSimInspiralTaylorT4Setup`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaylorT4Coefficients {
    /// Symmetric mass ratio η = m₁m₂/M².
    pub eta: f64,
    /// Order these coefficients were truncated at.
    pub order: PnOrder,
    /// 1PN: −(743 + 924η)/336.
    pub a2: f64,
    /// 1.5PN (tail): 4π.
    pub a3: f64,
    /// 2PN: (34103 + 122949η + 59472η²)/18144.
    pub a4: f64,
    /// 2.5PN: −(π/672)(4159 + 15876η).
    pub a5: f64,
    /// 3PN, non-logarithmic part (includes −(856/105) ln 16).
    pub a6: f64,
    /// 3PN coefficient of ln v: −1712/105.
    pub a6_log: f64,
    /// 3.5PN: (π/12096)(−13245 + 717350η + 731960η²).
    pub a7: f64,
}

impl TaylorT4Coefficients {
    /// Coefficients for symmetric mass ratio `eta`, truncated at `order` (LAL's values).
    pub fn new(eta: f64, order: PnOrder) -> Self {
        Self::with_a7_eta2(eta, order, A7Eta2::Lal)
    }

    /// As [`Self::new`], choosing the η² coefficient of a₇ (LAL's or Huerta et al. 2017's typo).
    pub fn with_a7_eta2(eta: f64, order: PnOrder, a7_eta2: A7Eta2) -> Self {
        let eta2 = eta * eta;
        let eta3 = eta2 * eta;
        let n = order.half_orders();
        let on = |k: u32, value: f64| if n >= k { value } else { 0.0 };
        // a₂ (`wdot_2PNCoeff`).
        let a2 = on(2, -(1.0 / 336.0) * (743.0 + 924.0 * eta));
        // a₃ (`wdot_3PNCoeff`).
        let a3 = on(3, 4.0 * PI);
        // a₄ (`wdot_4PNCoeff`).
        let a4 = on(4, (34103.0 + 122949.0 * eta + 59472.0 * eta2) / 18144.0);
        // a₅ (`wdot_5PNCoeff`); 15876 is the 2005-errata value.
        let a5 = on(5, -(1.0 / 672.0) * PI * (4159.0 + 15876.0 * eta));
        // a₆ and a₆ℓ (`wdot_6PNCoeff`, `wdot_6PNLogCoeff`).
        let a6 = on(
            6,
            16447322263.0 / 139708800.0 - 1712.0 / 105.0 * EULER_GAMMA - 856.0 / 105.0 * 16.0_f64.ln()
                + 16.0 / 3.0 * PI * PI
                + (-56198689.0 / 217728.0 + 451.0 / 48.0 * PI * PI) * eta
                + 541.0 / 896.0 * eta2
                - 5605.0 / 2592.0 * eta3,
        );
        let a6_log = on(6, -1712.0 / 105.0);
        // a₇ (`wdot_7PNCoeff`). LAL and the reference use 91495/1512 = 731960/12096 for η²; the paper
        // paper's Eq. `def_35pn` prints 91945/1512, a digit transposition (docs/equations.md §8).
        let a7 = on(
            7,
            match a7_eta2 {
                A7Eta2::Lal => (PI / 12096.0) * (-13245.0 + 717350.0 * eta + 731960.0 * eta2),
                A7Eta2::PaperTypo => PI * (-4415.0 / 4032.0 + 358675.0 / 6048.0 * eta + 91945.0 / 1512.0 * eta2),
            },
        );
        Self { eta, order, a2, a3, a4, a5, a6, a6_log, a7 }
    }

    /// The bracket B(v) = 1 + a₂v² + a₃v³ + a₄v⁴ + a₅v⁵ + (a₆ + a₆ℓ ln v)v⁶ + a₇v⁷ (v > 0).
    #[inline]
    pub fn bracket(&self, v: f64) -> f64 {
        let v2 = v * v;
        let v3 = v2 * v;
        let v4 = v3 * v;
        let v5 = v4 * v;
        let v6 = v5 * v;
        let v7 = v6 * v;
        let log_term = if self.a6_log != 0.0 { self.a6_log * v.ln() } else { 0.0 };
        1.0 + self.a2 * v2 + self.a3 * v3 + self.a4 * v4 + self.a5 * v5 + (self.a6 + log_term) * v6 + self.a7 * v7
    }

    /// The bracket as a function of x = v² (B(√x); its 3PN log is −(856/105) ln(16x) − … as in the
    /// Huerta et al. 2017's Eq. `dxdtT4`).
    #[inline]
    pub fn bracket_x(&self, x: f64) -> f64 {
        self.bracket(x.sqrt())
    }

    /// M dv/dt = (32/5) η v⁹ B(v), geometric units (time in units of the total mass M).
    #[inline]
    pub fn dv_dt_geometric(&self, v: f64) -> f64 {
        let v3 = v * v * v;
        32.0 / 5.0 * self.eta * v3 * v3 * v3 * self.bracket(v)
    }

    /// M dx/dt = (64/5) η x⁵ B(√x): Huerta et al. 2017 Eqs. `dxdtT4` + `def_35pn` (with 91495/1512).
    #[inline]
    pub fn dx_dt_geometric(&self, x: f64) -> f64 {
        let x2 = x * x;
        64.0 / 5.0 * self.eta * x2 * x2 * x * self.bracket_x(x)
    }

    /// dv/dt in 1/s for the geometric mass `m_s` = (M/M☉)·MTSUN_SI in seconds.
    #[inline]
    pub fn dv_dt(&self, v: f64, m_s: f64) -> f64 {
        self.dv_dt_geometric(v) / m_s
    }
}

/// M dφ/dt = v³ = x^{3/2} for the orbital phase φ: Huerta et al. 2017 Eq. `mphidot` (e → 0).
#[inline]
pub fn dphi_dt_geometric(v: f64) -> f64 {
    v * v * v
}

// ---------------------------------------------------------------------------------------------
// Parameters and outputs
// ---------------------------------------------------------------------------------------------

/// Inputs of a TaylorT4 waveform, as `XLALSimInspiralChooseTDWaveform` takes them (no spins).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaylorT4Params {
    /// Mass of body 1 in M☉ (> 0). Not swapped with body 2: δ = (m₁ − m₂)/M keeps its sign.
    pub mass1_msun: f64,
    /// Mass of body 2 in M☉ (> 0).
    pub mass2_msun: f64,
    /// Luminosity distance in Mpc (> 0).
    pub distance_mpc: f64,
    /// Inclination ι in rad.
    pub inclination_rad: f64,
    /// Orbital reference phase φ_ref in rad (LAL's `phiRef` for TaylorT4), placed at f_ref.
    pub coa_phase_rad: f64,
    /// Starting GW frequency f_min in Hz (0 < f_min < ISCO).
    pub f_lower_hz: f64,
    /// Reference GW frequency in Hz: 0 (φ_ref at the last sample), or f_lower ≤ f_ref < ISCO.
    pub f_ref_hz: f64,
    /// Sample spacing Δt in s (also the fixed integration step).
    pub delta_t_s: f64,
    /// Twice the PN order of the phase evolution (LAL's `phaseO`): 0, 2, …, 7; default 7.
    pub phase_order: u32,
    /// Twice the PN order of the amplitude (LAL's `amplitudeO`): −1 (all terms, through 3PN) or
    /// 0 … 6; default 0, the restricted (Newtonian-amplitude) waveform fitfactor uses.
    pub amplitude_order: i32,
}

impl TaylorT4Params {
    /// Defaults: 1 Mpc, face-on (ι = 0), φ_ref = 0 at f_ref = 0 (the last sample), 3.5PN phase,
    /// Newtonian amplitude.
    pub fn new(mass1_msun: f64, mass2_msun: f64, f_lower_hz: f64, delta_t_s: f64) -> Self {
        Self {
            mass1_msun,
            mass2_msun,
            distance_mpc: 1.0,
            inclination_rad: 0.0,
            coa_phase_rad: 0.0,
            f_lower_hz,
            f_ref_hz: 0.0,
            delta_t_s,
            phase_order: 7,
            amplitude_order: 0,
        }
    }
}

/// The orbit: PN velocity v = (M ω_orb)^{1/3} and orbital phase φ, sample k at
/// t_k = epoch + kΔt = (k − N)Δt, so t = 0 is one step after the last sample.
#[derive(Debug, Clone, PartialEq)]
pub struct TaylorT4Orbit {
    /// PN velocity v (dimensionless), increasing, every sample ≤ 1/√6.
    pub v: Vec<f64>,
    /// Orbital phase φ in rad, shifted so that the reference sample holds φ_ref.
    pub phi_orb_rad: Vec<f64>,
    /// Sample spacing in s.
    pub delta_t_s: f64,
    /// Time of sample 0 in s, −NΔt.
    pub epoch_s: f64,
}

impl TaylorT4Orbit {
    /// Number of samples N.
    pub fn len(&self) -> usize {
        self.v.len()
    }

    /// True if there are no samples (never for an orbit this module returns).
    pub fn is_empty(&self) -> bool {
        self.v.is_empty()
    }
}

// ---------------------------------------------------------------------------------------------
// Validation
// ---------------------------------------------------------------------------------------------

/// Everything the orbit integration needs, derived once from validated parameters.
struct OrbitSetup {
    coefficients: TaylorT4Coefficients,
    /// (32/5) η / M_s in 1/s, with M_s = (M/M☉)·MTSUN_SI (LAL's `aatN`).
    v_rate_per_s: f64,
    /// c³/(G M_kg) in 1/s (LAL's `av`): dφ/dt = v³ · this.
    phi_rate_per_s: f64,
    /// v(0) = (π G M_kg f_min)^{1/3}/c.
    v_start: f64,
    /// Number of samples the Newtonian chirp time predicts (for the capacity reservation).
    estimated_samples: f64,
}

fn invalid(message: String) -> WaveformError {
    WaveformError::Invalid { model: MODEL, message }
}

fn check_finite(parameter: &str, value: f64) -> Result<(), WaveformError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(invalid(format!("{parameter} = {value} must be finite")))
    }
}

/// Total mass in kg as LAL's callers form it: m₁·M☉ + m₂·M☉.
fn total_mass_kg(p: &TaylorT4Params) -> f64 {
    p.mass1_msun * MSUN_SI + p.mass2_msun * MSUN_SI
}

/// Newtonian chirp time (5/256)(M_s/η) v⁻⁸ in s, v = (π M_s f)^{1/3}.
fn newtonian_chirp_time_s(m_s: f64, eta: f64, f_hz: f64) -> f64 {
    let v = (PI * m_s * f_hz).cbrt();
    let v4 = v * v * v * v;
    5.0 / 256.0 * m_s / (eta * v4 * v4)
}

fn validate_orbit(p: &TaylorT4Params) -> Result<OrbitSetup, WaveformError> {
    WaveformError::check_min(MODEL, "mass1_msun", p.mass1_msun, 0.0, true)?;
    WaveformError::check_min(MODEL, "mass2_msun", p.mass2_msun, 0.0, true)?;
    WaveformError::check_min(MODEL, "delta_t_s", p.delta_t_s, 0.0, true)?;
    check_finite("coa_phase_rad", p.coa_phase_rad)?;
    let order = PnOrder::from_half_orders(p.phase_order)?;

    let total_msun = p.mass1_msun + p.mass2_msun;
    let f_isco = schwarzschild_isco_frequency_hz(total_msun);
    WaveformError::check_min(MODEL, "f_lower_hz", p.f_lower_hz, 0.0, true)?;
    WaveformError::check_max(MODEL, "f_lower_hz", p.f_lower_hz, f_isco, true)?;
    if p.f_ref_hz != 0.0 {
        WaveformError::check_min(MODEL, "f_ref_hz", p.f_ref_hz, p.f_lower_hz, false)?;
        WaveformError::check_max(MODEL, "f_ref_hz", p.f_ref_hz, f_isco, true)?;
    }

    let m_kg = total_mass_kg(p);
    let eta = (p.mass1_msun * p.mass2_msun) / (total_msun * total_msun);
    // LAL: dv/dt uses M_s = (M_kg/M☉)·MTSUN_SI, dφ/dt uses G M_kg/c³ (docs/equations.md §8).
    let m_s = m_kg / MSUN_SI * MTSUN_SI;

    // Refuse waveforms too long to hold (> 2²⁷ samples by the Newtonian chirp time) before
    // allocating; the limit reported is the f_lower that would give 2²⁷ samples.
    let estimated_samples = newtonian_chirp_time_s(m_s, eta, p.f_lower_hz) / p.delta_t_s;
    if estimated_samples.is_nan() || estimated_samples > MAX_ESTIMATED_SAMPLES {
        let tau_max_s = MAX_ESTIMATED_SAMPLES * p.delta_t_s;
        let f_min_allowed = (5.0 * m_s / (256.0 * eta * tau_max_s)).powf(3.0 / 8.0) / (PI * m_s);
        return Err(WaveformError::OutOfRange {
            model: MODEL,
            parameter: "f_lower_hz",
            value: p.f_lower_hz,
            limit: f_min_allowed,
            bound: crate::error::Bound::Below,
        });
    }

    Ok(OrbitSetup {
        coefficients: TaylorT4Coefficients::new(eta, order),
        // LAL's aatN = wdot_0PNCoeff(η)/M_s/3 with wdot_0PNCoeff = (96/5)η.
        v_rate_per_s: 96.0 / 5.0 * eta / m_s / 3.0,
        phi_rate_per_s: C_SI.powi(3) / (G_SI * m_kg),
        v_start: (PI * G_SI * m_kg * p.f_lower_hz).cbrt() / C_SI,
        estimated_samples,
    })
}

// ---------------------------------------------------------------------------------------------
// Integration (docs/equations.md §7)
// ---------------------------------------------------------------------------------------------

/// Right-hand side of the TaylorT4 system y = (v, φ) in SI time.
#[derive(Clone, Copy)]
struct Rhs {
    coefficients: TaylorT4Coefficients,
    v_rate_per_s: f64,
    phi_rate_per_s: f64,
}

impl Rhs {
    /// (dv/dt, dφ/dt) at velocity v; the system is autonomous and independent of φ.
    #[inline]
    fn eval(&self, v: f64) -> [f64; 2] {
        let v3 = v * v * v;
        [self.v_rate_per_s * (v3 * v3 * v3) * self.coefficients.bracket(v), v3 * self.phi_rate_per_s]
    }

    /// One stored step Δt as GSL's `gsl_odeiv_step_rk4` returns it: two RK4 steps of Δt/2.
    /// `dydt` holds the derivative at `y` on entry and at the new `y` on exit (LAL passes
    /// `dydt_out` back as the next `dydt_in`).
    #[inline]
    fn step(&self, y: &mut [f64; 2], dydt: &mut [f64; 2], delta_t: f64) {
        let h = delta_t / 2.0;
        crate::numerics::ode::rk4_step(|y: &[f64; 2]| self.eval(y[0]), y, *dydt, h);
        let k_mid = self.eval(y[0]);
        crate::numerics::ode::rk4_step(|y: &[f64; 2]| self.eval(y[0]), y, k_mid, h);
        *dydt = self.eval(y[0]);
    }
}

fn numerical(message: String) -> WaveformError {
    WaveformError::Numerical { model: MODEL, message }
}

/// Integrate the orbit from v(0) until v > 1/√6, storing every state up to that one.
fn integrate(setup: &OrbitSetup, delta_t: f64) -> Result<(Vec<f64>, Vec<f64>), WaveformError> {
    let rhs = Rhs {
        coefficients: setup.coefficients,
        v_rate_per_s: setup.v_rate_per_s,
        phi_rate_per_s: setup.phi_rate_per_s,
    };
    let v_max = termination_velocity();
    // The 3.5PN duration is within a few per cent of the Newtonian estimate; 10 % head-room.
    let capacity = ((1.1 * setup.estimated_samples) as usize).saturating_add(16).min(MAX_SAMPLES);
    let mut v_out = Vec::with_capacity(capacity);
    let mut phi_out = Vec::with_capacity(capacity);

    let mut y = [setup.v_start, 0.0];
    let mut dydt = rhs.eval(y[0]);
    v_out.push(y[0]);
    phi_out.push(y[1]);
    loop {
        let v_prev = y[0];
        rhs.step(&mut y, &mut dydt, delta_t);
        if !(y[0].is_finite() && y[1].is_finite()) {
            return Err(numerical(format!(
                "non-finite state (v = {}, φ = {}) after sample {} (v = {v_prev})",
                y[0],
                y[1],
                v_out.len() - 1
            )));
        }
        if y[0] > v_max {
            break;
        }
        if y[0] <= v_prev {
            return Err(numerical(format!(
                "v stopped increasing at v = {v_prev} (sample {}) before reaching 1/√6",
                v_out.len() - 1
            )));
        }
        if v_out.len() >= MAX_SAMPLES {
            return Err(numerical(format!("more than {MAX_SAMPLES} samples without reaching v = 1/√6 (v = {})", y[0])));
        }
        v_out.push(y[0]);
        phi_out.push(y[1]);
    }
    Ok((v_out, phi_out))
}

/// Index of the sample that receives φ_ref (docs/equations.md §7 step 5): the last one for f_ref = 0, the first
/// for f_ref = f_min, otherwise the largest j with `v[1..=j]` ≤ v_ref (0 if `v[1]` > v_ref).
fn reference_index(v: &[f64], p: &TaylorT4Params, m_kg: f64) -> usize {
    if p.f_ref_hz == 0.0 {
        v.len() - 1
    } else if p.f_ref_hz == p.f_lower_hz {
        0
    } else {
        let v_ref = (PI * G_SI * m_kg * p.f_ref_hz).cbrt() / C_SI;
        let mut j = 0;
        while j + 1 < v.len() && v[j + 1] <= v_ref {
            j += 1;
        }
        j
    }
}

/// Orbit of a TaylorT4 binary, as `XLALSimInspiralTaylorT4PNEvolveOrbit` (docs/equations.md §8):
/// v(0) = (π G M_kg f_min)^{1/3}/c, φ(0) = 0; fixed steps Δt of GSL `rk4` (two classical RK4 half
/// steps); stop at the first v > 1/√6 without storing it; epoch −NΔt; then a constant is added to
/// φ so the reference sample holds φ_ref (`coa_phase_rad`).
///
/// # Errors
/// `OutOfRange` for masses ≤ 0, Δt ≤ 0, f_lower ≤ 0 or ≥ the ISCO frequency
/// ([`schwarzschild_isco_frequency_hz`]), f_ref ≠ 0 outside [f_lower, ISCO), or an f_lower so low that the
/// Newtonian chirp time exceeds 2²⁷ samples (the limit is then the lowest f_lower allowed);
/// `Invalid` for an unsupported `phase_order` or a non-finite φ_ref; `Numerical` if the evolution
/// ever produced a non-finite or non-increasing v (not expected for any η ∈ (0, ¼]).
pub fn taylort4_orbit(p: &TaylorT4Params) -> Result<TaylorT4Orbit, WaveformError> {
    let setup = validate_orbit(p)?;
    let (v, mut phi) = integrate(&setup, p.delta_t_s)?;
    let j_ref = reference_index(&v, p, total_mass_kg(p));
    let shift = crate::waveform::params::wrap_angle_rad(p.coa_phase_rad) - phi[j_ref];
    phi.iter_mut().for_each(|x| *x += shift);
    let epoch_s = -(v.len() as f64) * p.delta_t_s;
    Ok(TaylorT4Orbit { v, phi_orb_rad: phi, delta_t_s: p.delta_t_s, epoch_s })
}

// ---------------------------------------------------------------------------------------------
// Polarisations (docs/equations.md §7)
// ---------------------------------------------------------------------------------------------

/// Inclination and mass geometry of the amplitude terms.
#[derive(Debug, Clone, Copy)]
struct Geometry {
    /// cos ι.
    c: f64,
    /// sin ι.
    s: f64,
    /// η.
    eta: f64,
    /// δ = (m₁ − m₂)/M, sign as given.
    dm: f64,
}

/// Highest harmonic k of the orbital phase in the amplitude terms (cos 8ψ at 3PN).
const N_HARMONICS: usize = 8;

/// The amplitude terms H₊^(n/2) and H×^(n/2), n = 0 … 6, of Blanchet, Faye, Iyer & Sinha
/// (arXiv:0802.1249v3) Eqs. 8.8–8.10 without the memory terms, as LAL's
/// `XLALSimInspiralPNPolarizationWaveforms`: a literal transcription of docs/equations.md §8.
///
/// `cos[k]`, `sin[k]` hold cos kψ, sin kψ (k = 1 … 8, index 0 unused); `log16v2` is ln(16v²) (it
/// appears only in the 3PN terms). Every term is linear in the harmonics, which is what
/// [`AmplitudeTable`] relies on to tabulate them.
#[allow(clippy::too_many_lines)]
fn amplitude_terms(
    g: &Geometry,
    log16v2: f64,
    cos: &[f64; N_HARMONICS + 1],
    sin: &[f64; N_HARMONICS + 1],
) -> ([f64; 7], [f64; 7]) {
    let Geometry { c, s, eta, dm } = *g;
    let (c2, s2) = (c * c, s * s);
    let (c4, c6, c8) = (c2 * c2, c2 * c2 * c2, c2 * c2 * c2 * c2);
    let (s3, s4) = (s2 * s, s2 * s2);
    let (s5, s6) = (s4 * s, s4 * s2);
    let (eta2, eta3) = (eta * eta, eta * eta * eta);
    let pi2 = PI * PI;
    let ln3_2 = 1.5_f64.ln();
    let ln5_2 = 2.5_f64.ln();
    let gam = EULER_GAMMA;

    let mut hp = [0.0; 7];
    let mut hc = [0.0; 7];

    // H^(0).
    hp[0] = -(1.0 + c2) * cos[2];
    hc[0] = -2.0 * c * sin[2];

    // H^(1/2).
    hp[1] = -s * dm * (cos[1] * (5.0 / 8.0 + c2 / 8.0) - cos[3] * (9.0 / 8.0 + 9.0 / 8.0 * c2));
    hc[1] = s * c * dm * (-3.0 / 4.0 * sin[1] + 9.0 / 4.0 * sin[3]);

    // H^(1).
    hp[2] = cos[2] * (19.0 / 6.0 + 3.0 / 2.0 * c2 - c4 / 3.0 + eta * (-19.0 / 6.0 + 11.0 / 6.0 * c2 + c4))
        - cos[4] * (4.0 / 3.0 * s2 * (1.0 + c2) * (1.0 - 3.0 * eta));
    hc[2] = sin[2] * c * (17.0 / 3.0 - 4.0 / 3.0 * c2 + eta * (-13.0 / 3.0 + 4.0 * c2))
        + sin[4] * c * s2 * (-8.0 / 3.0 * (1.0 - 3.0 * eta));

    // H^(3/2).
    hp[3] =
        cos[1] * s * dm * (19.0 / 64.0 + c2 * 5.0 / 16.0 - c4 / 192.0 + eta * (-49.0 / 96.0 + c2 / 8.0 + c4 / 96.0))
            + cos[2] * (-2.0 * PI * (1.0 + c2))
            + cos[3]
                * s
                * dm
                * (-657.0 / 128.0 - c2 * 45.0 / 16.0
                    + c4 * 81.0 / 128.0
                    + eta * (225.0 / 64.0 - c2 * 9.0 / 8.0 - c4 * 81.0 / 64.0))
            + cos[5] * s * dm * (625.0 / 384.0 * s2 * (1.0 + c2) * (1.0 - 2.0 * eta));
    hc[3] = sin[1] * s * c * dm * (21.0 / 32.0 - c2 * 5.0 / 96.0 + eta * (-23.0 / 48.0 + c2 * 5.0 / 48.0))
        - 4.0 * PI * c * sin[2]
        + sin[3] * s * c * dm * (-603.0 / 64.0 + c2 * 135.0 / 64.0 + eta * (171.0 / 32.0 - c2 * 135.0 / 32.0))
        + sin[5] * s * c * dm * (625.0 / 192.0 * s2 * (1.0 - 2.0 * eta));

    // H^(2).
    hp[4] = cos[1] * PI * s * dm * (-5.0 / 8.0 - c2 / 8.0)
        + cos[2]
            * (11.0 / 60.0 + c2 * 33.0 / 10.0 + c4 * 29.0 / 24.0 - c6 / 24.0
                + eta * (353.0 / 36.0 - 3.0 * c2 - c4 * 251.0 / 72.0 + c6 * 5.0 / 24.0)
                + eta2 * (-49.0 / 12.0 + c2 * 9.0 / 2.0 - c4 * 7.0 / 24.0 - c6 * 5.0 / 24.0))
        + cos[3] * PI * s * dm * (27.0 / 8.0 * (1.0 + c2))
        + cos[4] * s2 * 2.0 / 15.0
            * (59.0 + c2 * 35.0 - c4 * 8.0 - eta * 5.0 / 3.0 * (131.0 + 59.0 * c2 + 24.0 * c4)
                + eta2 * 5.0 * (21.0 - 3.0 * c2 - 8.0 * c4))
        + cos[6] * (-81.0 / 40.0 * s4 * (1.0 + c2) * (1.0 - 5.0 * eta + 5.0 * eta2))
        + sin[1] * s * dm * (11.0 / 40.0 + 5.0 * LN_2 / 4.0 + c2 * (7.0 / 40.0 + LN_2 / 4.0))
        + sin[3] * s * dm * ((-189.0 / 40.0 + 27.0 / 4.0 * ln3_2) * (1.0 + c2));
    hc[4] = cos[1] * s * c * dm * (-9.0 / 20.0 - 3.0 / 2.0 * LN_2)
        + cos[3] * s * c * dm * (189.0 / 20.0 - 27.0 / 2.0 * ln3_2)
        - sin[1] * s * c * dm * 3.0 * PI / 4.0
        + sin[2]
            * c
            * (17.0 / 15.0 + c2 * 113.0 / 30.0 - c4 / 4.0
                + eta * (143.0 / 9.0 - c2 * 245.0 / 18.0 + c4 * 5.0 / 4.0)
                + eta2 * (-14.0 / 3.0 + c2 * 35.0 / 6.0 - c4 * 5.0 / 4.0))
        + sin[3] * s * c * dm * 27.0 * PI / 4.0
        + sin[4] * c * s2 * 4.0 / 15.0
            * (55.0 - 12.0 * c2 - eta * 5.0 / 3.0 * (119.0 - 36.0 * c2) + eta2 * 5.0 * (17.0 - 12.0 * c2))
        + sin[6] * c * (-81.0 / 20.0 * s4 * (1.0 - 5.0 * eta + 5.0 * eta2));

    // H^(5/2). Note c⁶/9126 (not 9216) in the cos ψ term of H₊: LAL's text, kept (docs/equations.md §8).
    hp[5] = cos[1]
        * s
        * dm
        * (1771.0 / 5120.0 - c2 * 1667.0 / 5120.0 + c4 * 217.0 / 9216.0 - c6 / 9126.0
            + eta * (681.0 / 256.0 + c2 * 13.0 / 768.0 - c4 * 35.0 / 768.0 + c6 / 2304.0)
            + eta2 * (-3451.0 / 9216.0 + c2 * 673.0 / 3072.0 - c4 * 5.0 / 9216.0 - c6 / 3072.0))
        + cos[2] * PI * (19.0 / 3.0 + 3.0 * c2 - c4 * 2.0 / 3.0 + eta * (-16.0 / 3.0 + c2 * 14.0 / 3.0 + 2.0 * c4))
        + cos[3]
            * s
            * dm
            * (3537.0 / 1024.0 - c2 * 22977.0 / 5120.0 - c4 * 15309.0 / 5120.0
                + c6 * 729.0 / 5120.0
                + eta * (-23829.0 / 1280.0 + c2 * 5529.0 / 1280.0 + c4 * 7749.0 / 1280.0 - c6 * 729.0 / 1280.0)
                + eta2 * (29127.0 / 5120.0 - c2 * 27267.0 / 5120.0 - c4 * 1647.0 / 5120.0 + c6 * 2187.0 / 5120.0))
        + cos[4] * (-16.0 * PI / 3.0 * (1.0 + c2) * s2 * (1.0 - 3.0 * eta))
        + cos[5]
            * s
            * dm
            * (-108125.0 / 9216.0 + c2 * 40625.0 / 9216.0 + c4 * 83125.0 / 9216.0 - c6 * 15625.0 / 9216.0
                + eta * (8125.0 / 256.0 - c2 * 40625.0 / 2304.0 - c4 * 48125.0 / 2304.0 + c6 * 15625.0 / 2304.0)
                + eta2 * (-119375.0 / 9216.0 + c2 * 40625.0 / 3072.0 + c4 * 44375.0 / 9216.0 - c6 * 15625.0 / 3072.0))
        + cos[7] * dm * (117649.0 / 46080.0 * s5 * (1.0 + c2) * (1.0 - 4.0 * eta + 3.0 * eta2))
        + sin[2] * (-9.0 / 5.0 + c2 * 14.0 / 5.0 + c4 * 7.0 / 5.0 + eta * (32.0 + c2 * 56.0 / 5.0 - c4 * 28.0 / 5.0))
        + sin[4] * s2 * (1.0 + c2) * (56.0 / 5.0 - 32.0 * LN_2 / 3.0 + eta * (-1193.0 / 30.0 + 32.0 * LN_2));
    hc[5] = cos[2] * c * (2.0 - c2 * 22.0 / 5.0 + eta * (-282.0 / 5.0 + c2 * 94.0 / 5.0))
        + cos[4] * c * s2 * (-112.0 / 5.0 + 64.0 * LN_2 / 3.0 + eta * (1193.0 / 15.0 - 64.0 * LN_2))
        + sin[1]
            * s
            * c
            * dm
            * (-913.0 / 7680.0 + c2 * 1891.0 / 11520.0 - c4 * 7.0 / 4608.0
                + eta * (1165.0 / 384.0 - c2 * 235.0 / 576.0 + c4 * 7.0 / 1152.0)
                + eta2 * (-1301.0 / 4608.0 + c2 * 301.0 / 2304.0 - c4 * 7.0 / 1536.0))
        + sin[2] * PI * c * (34.0 / 3.0 - c2 * 8.0 / 3.0 + eta * (-20.0 / 3.0 + 8.0 * c2))
        + sin[3]
            * s
            * c
            * dm
            * (12501.0 / 2560.0 - c2 * 12069.0 / 1280.0
                + c4 * 1701.0 / 2560.0
                + eta * (-19581.0 / 640.0 + c2 * 7821.0 / 320.0 - c4 * 1701.0 / 640.0)
                + eta2 * (18903.0 / 2560.0 - c2 * 11403.0 / 1280.0 + c4 * 5103.0 / 2560.0))
        + sin[4] * s2 * c * (-32.0 * PI / 3.0 * (1.0 - 3.0 * eta))
        + sin[5]
            * s
            * c
            * dm
            * (-101875.0 / 4608.0 + c2 * 6875.0 / 256.0 - c4 * 21875.0 / 4608.0
                + eta * (66875.0 / 1152.0 - c2 * 44375.0 / 576.0 + c4 * 21875.0 / 1152.0)
                + eta2 * (-100625.0 / 4608.0 + c2 * 83125.0 / 2304.0 - c4 * 21875.0 / 1536.0))
        + sin[7] * s5 * c * dm * (117649.0 / 23040.0 * (1.0 - 4.0 * eta + 3.0 * eta2));

    // H^(3).
    hp[6] = PI
        * dm
        * s
        * cos[1]
        * (19.0 / 64.0 + c2 * 5.0 / 16.0 - c4 / 192.0 + eta * (-19.0 / 96.0 + c2 * 3.0 / 16.0 + c4 / 96.0))
        + cos[2]
            * (-465497.0 / 11025.0 + (gam * 856.0 / 105.0 - 2.0 * pi2 / 3.0 + log16v2 * 428.0 / 105.0) * (1.0 + c2)
                - c2 * 3561541.0 / 88200.0
                - c4 * 943.0 / 720.0
                + c6 * 169.0 / 720.0
                - c8 / 360.0
                + eta
                    * (2209.0 / 360.0 - pi2 * 41.0 / 96.0 * (1.0 + c2) + c2 * 2039.0 / 180.0 + c4 * 3311.0 / 720.0
                        - c6 * 853.0 / 720.0
                        + c8 * 7.0 / 360.0)
                + eta2
                    * (12871.0 / 540.0 - c2 * 1583.0 / 60.0 - c4 * 145.0 / 108.0 + c6 * 56.0 / 45.0
                        - c8 * 7.0 / 180.0)
                + eta3
                    * (-3277.0 / 810.0 + c2 * 19661.0 / 3240.0 - c4 * 281.0 / 144.0 - c6 * 73.0 / 720.0
                        + c8 * 7.0 / 360.0))
        + PI * dm
            * s
            * cos[3]
            * (-1971.0 / 128.0 - c2 * 135.0 / 16.0
                + c4 * 243.0 / 128.0
                + eta * (567.0 / 64.0 - c2 * 81.0 / 16.0 - c4 * 243.0 / 64.0))
        + s2 * cos[4]
            * (-2189.0 / 210.0 + c2 * 1123.0 / 210.0 + c4 * 56.0 / 9.0 - c6 * 16.0 / 45.0
                + eta * (6271.0 / 90.0 - c2 * 1969.0 / 90.0 - c4 * 1432.0 / 45.0 + c6 * 112.0 / 45.0)
                + eta2 * (-3007.0 / 27.0 + c2 * 3493.0 / 135.0 + c4 * 1568.0 / 45.0 - c6 * 224.0 / 45.0)
                + eta3 * (161.0 / 6.0 - c2 * 1921.0 / 90.0 - c4 * 184.0 / 45.0 + c6 * 112.0 / 45.0))
        + dm * cos[5] * (PI * 3125.0 / 384.0 * s3 * (1.0 + c2) * (1.0 - 2.0 * eta))
        + s4 * cos[6]
            * (1377.0 / 80.0 + c2 * 891.0 / 80.0 - c4 * 729.0 / 280.0
                + eta * (-7857.0 / 80.0 - c2 * 891.0 / 16.0 + c4 * 729.0 / 40.0)
                + eta2 * (567.0 / 4.0 + c2 * 567.0 / 10.0 - c4 * 729.0 / 20.0)
                + eta3 * (-729.0 / 16.0 - c2 * 243.0 / 80.0 + c4 * 729.0 / 40.0))
        + cos[8] * (-1024.0 / 315.0 * s6 * (1.0 + c2) * (1.0 - 7.0 * eta + 14.0 * eta2 - 7.0 * eta3))
        + dm * s
            * sin[1]
            * (-2159.0 / 40320.0 - LN_2 * 19.0 / 32.0
                + (-95.0 / 224.0 - LN_2 * 5.0 / 8.0) * c2
                + (181.0 / 13440.0 + LN_2 / 96.0) * c4
                + eta
                    * (1369.0 / 160.0
                        + LN_2 * 19.0 / 48.0
                        + (-41.0 / 48.0 - LN_2 * 3.0 / 8.0) * c2
                        + (-313.0 / 480.0 - LN_2 / 48.0) * c4))
        + sin[2] * (-428.0 * PI / 105.0 * (1.0 + c2))
        + dm * s
            * sin[3]
            * (205119.0 / 8960.0 - ln3_2 * 1971.0 / 64.0
                + (1917.0 / 224.0 - ln3_2 * 135.0 / 8.0) * c2
                + (-43983.0 / 8960.0 + ln3_2 * 243.0 / 64.0) * c4
                + eta
                    * (-54869.0 / 960.0
                        + ln3_2 * 567.0 / 32.0
                        + (-923.0 / 80.0 - ln3_2 * 81.0 / 8.0) * c2
                        + (41851.0 / 2880.0 - ln3_2 * 243.0 / 32.0) * c4))
        + dm * s3
            * (1.0 + c2)
            * sin[5]
            * (-113125.0 / 5376.0 + ln5_2 * 3125.0 / 192.0 + eta * (17639.0 / 320.0 - ln5_2 * 3125.0 / 96.0));
    hc[6] = dm
        * s
        * c
        * cos[1]
        * (11617.0 / 20160.0
            + LN_2 * 21.0 / 16.0
            + (-251.0 / 2240.0 - LN_2 * 5.0 / 48.0) * c2
            + eta * (-2419.0 / 240.0 - LN_2 * 5.0 / 24.0 + (727.0 / 240.0 + LN_2 * 5.0 / 24.0) * c2))
        + c * cos[2] * (PI * 856.0 / 105.0)
        + dm * s
            * c
            * cos[3]
            * (-36801.0 / 896.0
                + ln3_2 * 1809.0 / 32.0
                + (65097.0 / 4480.0 - ln3_2 * 405.0 / 32.0) * c2
                + eta * (28445.0 / 288.0 - ln3_2 * 405.0 / 16.0 + (-7137.0 / 160.0 + ln3_2 * 405.0 / 16.0) * c2))
        + dm * s3
            * c
            * cos[5]
            * (113125.0 / 2688.0 - ln5_2 * 3125.0 / 96.0 + eta * (-17639.0 / 160.0 + ln5_2 * 3125.0 / 48.0))
        + PI * dm * s * c * sin[1] * (21.0 / 32.0 - c2 * 5.0 / 96.0 + eta * (-5.0 / 48.0 + c2 * 5.0 / 48.0))
        + c * sin[2]
            * (-3620761.0 / 44100.0 + gam * 1712.0 / 105.0 - 4.0 * pi2 / 3.0 + log16v2 * 856.0 / 105.0
                - c2 * 3413.0 / 1260.0
                + c4 * 2909.0 / 2520.0
                - c6 / 45.0
                + eta
                    * (743.0 / 90.0 - 41.0 * pi2 / 48.0 + c2 * 3391.0 / 180.0 - c4 * 2287.0 / 360.0 + c6 * 7.0 / 45.0)
                + eta2 * (7919.0 / 270.0 - c2 * 5426.0 / 135.0 + c4 * 382.0 / 45.0 - c6 * 14.0 / 45.0)
                + eta3 * (-6457.0 / 1620.0 + c2 * 1109.0 / 180.0 - c4 * 281.0 / 120.0 + c6 * 7.0 / 45.0))
        + PI * dm * s * c * sin[3] * (-1809.0 / 64.0 + c2 * 405.0 / 64.0 + eta * (405.0 / 32.0 - c2 * 405.0 / 32.0))
        + s2 * c
            * sin[4]
            * (-1781.0 / 105.0 + c2 * 1208.0 / 63.0 - c4 * 64.0 / 45.0
                + eta * (5207.0 / 45.0 - c2 * 536.0 / 5.0 + c4 * 448.0 / 45.0)
                + eta2 * (-24838.0 / 135.0 + c2 * 2224.0 / 15.0 - c4 * 896.0 / 45.0)
                + eta3 * (1703.0 / 45.0 - c2 * 1976.0 / 45.0 + c4 * 448.0 / 45.0))
        + dm * sin[5] * (3125.0 * PI / 192.0 * s3 * c * (1.0 - 2.0 * eta))
        + s4 * c
            * sin[6]
            * (9153.0 / 280.0 - c2 * 243.0 / 35.0
                + eta * (-7371.0 / 40.0 + c2 * 243.0 / 5.0)
                + eta2 * (1296.0 / 5.0 - c2 * 486.0 / 5.0)
                + eta3 * (-3159.0 / 40.0 + c2 * 243.0 / 5.0))
        + sin[8] * (-2048.0 / 315.0 * s6 * c * (1.0 - 7.0 * eta + 14.0 * eta2 - 7.0 * eta3));

    (hp, hc)
}

/// Highest amplitude half-order n included for LAL's `amplitudeO`: −1 (all, through 3PN) → 6, or
/// 0 … 6 itself; anything else (LAL refuses 7 and beyond) is `Invalid`.
fn amplitude_n_max(amplitude_order: i32) -> Result<usize, WaveformError> {
    match amplitude_order {
        -1 => Ok(6),
        0..=6 => Ok(amplitude_order as usize),
        o => Err(invalid(format!(
            "amplitude_order = {o} half-PN orders is not supported; use -1 (full, through 3PN) or 0 ... 6"
        ))),
    }
}

/// Phase shift of the tail terms (docs/equations.md §8), chosen by the amplitude order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum TailShift {
    /// Orders 0 … 2: ψ = φ.
    None,
    /// Orders 3, 4: ψ = φ − 3v³ ln(v²/v₀²).
    OnePointFivePn,
    /// Orders −1 and ≥ 5: ψ = φ − 3v³(1 − ηv²/2) ln(v²/v₀²).
    TwoPointFivePn,
}

/// The amplitude terms tabulated once per waveform as coefficients of cos kψ and sin kψ, for
/// orders n ≤ n_max (the rest zero), with the ln(16v²) part of the 3PN terms kept apart.
///
/// Built by evaluating [`amplitude_terms`] on unit harmonic vectors, so the formulas live in one
/// place and the per-sample work is a polynomial in v per harmonic.
struct AmplitudeTable {
    /// Highest amplitude half-order included (0 … 6).
    n_max: usize,
    tail: TailShift,
    eta: f64,
    /// `[n][k]`: coefficient of cos kψ (`plus_cos`, `cross_cos`) or sin kψ in H^(n/2).
    plus_cos: [[f64; N_HARMONICS + 1]; 7],
    plus_sin: [[f64; N_HARMONICS + 1]; 7],
    cross_cos: [[f64; N_HARMONICS + 1]; 7],
    cross_sin: [[f64; N_HARMONICS + 1]; 7],
    /// `[k]`: coefficient of ln(16v²)·cos kψ (or sin kψ) in H^(3); zero unless n_max = 6.
    plus_cos_log: [f64; N_HARMONICS + 1],
    plus_sin_log: [f64; N_HARMONICS + 1],
    cross_cos_log: [f64; N_HARMONICS + 1],
    cross_sin_log: [f64; N_HARMONICS + 1],
    /// Highest harmonic with a non-zero coefficient.
    k_max: usize,
    /// Whether any odd harmonic is present (then cos ψ, sin ψ are needed).
    has_odd: bool,
}

impl AmplitudeTable {
    /// Table for amplitude half-orders 0 … `n_max` (from [`amplitude_n_max`]).
    fn new(g: &Geometry, n_max: usize) -> Self {
        assert!(n_max <= 6, "amplitude half-order {n_max} > 6");
        let tail = match n_max {
            0..=2 => TailShift::None,
            3 | 4 => TailShift::OnePointFivePn,
            _ => TailShift::TwoPointFivePn,
        };
        let zeros = [[0.0; N_HARMONICS + 1]; 7];
        let mut t = Self {
            n_max,
            tail,
            eta: g.eta,
            plus_cos: zeros,
            plus_sin: zeros,
            cross_cos: zeros,
            cross_sin: zeros,
            plus_cos_log: [0.0; N_HARMONICS + 1],
            plus_sin_log: [0.0; N_HARMONICS + 1],
            cross_cos_log: [0.0; N_HARMONICS + 1],
            cross_sin_log: [0.0; N_HARMONICS + 1],
            k_max: 0,
            has_odd: false,
        };
        let zero = [0.0; N_HARMONICS + 1];
        for k in 1..=N_HARMONICS {
            let mut unit = zero;
            unit[k] = 1.0;
            let (pc, xc) = amplitude_terms(g, 0.0, &unit, &zero);
            let (ps, xs) = amplitude_terms(g, 0.0, &zero, &unit);
            let (pc1, xc1) = amplitude_terms(g, 1.0, &unit, &zero);
            let (ps1, xs1) = amplitude_terms(g, 1.0, &zero, &unit);
            for n in 0..=n_max {
                t.plus_cos[n][k] = pc[n];
                t.plus_sin[n][k] = ps[n];
                t.cross_cos[n][k] = xc[n];
                t.cross_sin[n][k] = xs[n];
            }
            if n_max == 6 {
                t.plus_cos_log[k] = pc1[6] - pc[6];
                t.plus_sin_log[k] = ps1[6] - ps[6];
                t.cross_cos_log[k] = xc1[6] - xc[6];
                t.cross_sin_log[k] = xs1[6] - xs[6];
            }
            let used = (0..=n_max).any(|n| {
                t.plus_cos[n][k] != 0.0
                    || t.plus_sin[n][k] != 0.0
                    || t.cross_cos[n][k] != 0.0
                    || t.cross_sin[n][k] != 0.0
            });
            if used {
                t.k_max = k;
                t.has_odd |= k % 2 == 1;
            }
        }
        t
    }

    /// ψ from the orbital phase φ and v (the tail-gauge shift), docs/equations.md §8.
    #[inline]
    fn psi(&self, phi: f64, v: f64) -> f64 {
        let v2 = v * v;
        let v3 = v2 * v;
        match self.tail {
            TailShift::None => phi,
            TailShift::OnePointFivePn => phi - 3.0 * v3 * (v2 / (TAIL_GAUGE_V0 * TAIL_GAUGE_V0)).ln(),
            TailShift::TwoPointFivePn => {
                phi - 3.0 * v3 * (1.0 - 0.5 * self.eta * v2) * (v2 / (TAIL_GAUGE_V0 * TAIL_GAUGE_V0)).ln()
            }
        }
    }

    /// Σ_n vⁿ (H₊^(n/2), H×^(n/2)) at velocity v and orbital phase φ (before the v² prefactor).
    #[inline]
    fn sum(&self, phi: f64, v: f64) -> (f64, f64) {
        let psi = self.psi(phi, v);
        let mut cos = [0.0; N_HARMONICS + 1];
        let mut sin = [0.0; N_HARMONICS + 1];
        let (s2, c2) = (2.0 * psi).sin_cos();
        cos[2] = c2;
        sin[2] = s2;
        if self.has_odd {
            let (s1, c1) = psi.sin_cos();
            cos[1] = c1;
            sin[1] = s1;
        }
        // e^{ikψ} = e^{i(k−2)ψ} e^{2iψ}, from k = 1 (odd) and k = 2 (even).
        for k in 3..=self.k_max {
            let (ca, sa) = (cos[k - 2], sin[k - 2]);
            cos[k] = ca * c2 - sa * s2;
            sin[k] = sa * c2 + ca * s2;
        }
        let log16v2 = if self.n_max == 6 { (16.0 * v * v).ln() } else { 0.0 };
        let mut hp = 0.0;
        let mut hc = 0.0;
        for k in 1..=self.k_max {
            // Horner in v over the amplitude orders, top order first (it carries the log).
            let n = self.n_max;
            let mut pc = self.plus_cos[n][k] + log16v2 * self.plus_cos_log[k];
            let mut ps = self.plus_sin[n][k] + log16v2 * self.plus_sin_log[k];
            let mut xc = self.cross_cos[n][k] + log16v2 * self.cross_cos_log[k];
            let mut xs = self.cross_sin[n][k] + log16v2 * self.cross_sin_log[k];
            for m in (0..n).rev() {
                pc = self.plus_cos[m][k] + v * pc;
                ps = self.plus_sin[m][k] + v * ps;
                xc = self.cross_cos[m][k] + v * xc;
                xs = self.cross_sin[m][k] + v * xs;
            }
            hp += pc * cos[k] + ps * sin[k];
            hc += xc * cos[k] + xs * sin[k];
        }
        (hp, hc)
    }
}

/// Every check [`taylort4_polarizations`] makes, without integrating (the length limit included).
pub fn validate_params(p: &TaylorT4Params) -> Result<(), WaveformError> {
    validate_strain(p)?;
    validate_orbit(p).map(|_| ())
}

/// Checks of the inputs that only the polarisations use; returns the highest amplitude half-order.
fn validate_strain(p: &TaylorT4Params) -> Result<usize, WaveformError> {
    WaveformError::check_min(MODEL, "distance_mpc", p.distance_mpc, 0.0, true)?;
    check_finite("inclination_rad", p.inclination_rad)?;
    amplitude_n_max(p.amplitude_order)
}

/// h₊ and h× from an orbit already computed for the same `p` (masses, Δt; `p.f_*` and the phase
/// order are not re-read), as `XLALSimInspiralPNPolarizationWaveforms` (docs/equations.md §8):
/// h = (2 G M_kg η/(c² r)) v² Σ_{n ≤ amplitude order} vⁿ H^(n/2)(ψ), r = distance_mpc·MPC_SI.
pub fn taylort4_polarizations_from_orbit(
    orbit: &TaylorT4Orbit,
    p: &TaylorT4Params,
) -> Result<(TimeSeries, TimeSeries), WaveformError> {
    WaveformError::check_min(MODEL, "mass1_msun", p.mass1_msun, 0.0, true)?;
    WaveformError::check_min(MODEL, "mass2_msun", p.mass2_msun, 0.0, true)?;
    let n_max = validate_strain(p)?;
    if orbit.v.len() != orbit.phi_orb_rad.len() || orbit.v.is_empty() {
        return Err(invalid(format!(
            "orbit has {} velocity and {} phase samples",
            orbit.v.len(),
            orbit.phi_orb_rad.len()
        )));
    }
    let m1 = p.mass1_msun * MSUN_SI;
    let m2 = p.mass2_msun * MSUN_SI;
    let m_kg = m1 + m2;
    let eta = m1 * m2 / (m_kg * m_kg);
    let geometry = Geometry { c: p.inclination_rad.cos(), s: p.inclination_rad.sin(), eta, dm: (m1 - m2) / m_kg };
    let table = AmplitudeTable::new(&geometry, n_max);
    let r_m = p.distance_mpc * MPC_SI;
    let amplitude = 2.0 * G_SI * m_kg * eta / (C_SI * C_SI * r_m);

    let n = orbit.v.len();
    let mut hplus = Vec::with_capacity(n);
    let mut hcross = Vec::with_capacity(n);
    for (&v, &phi) in orbit.v.iter().zip(&orbit.phi_orb_rad) {
        let (sp, sc) = table.sum(phi, v);
        let a = amplitude * v * v;
        hplus.push(a * sp);
        hcross.push(a * sc);
    }
    let to_series =
        |data: Vec<f64>| TimeSeries::new(data, orbit.delta_t_s, orbit.epoch_s).map_err(|e| numerical(e.to_string()));
    Ok((to_series(hplus)?, to_series(hcross)?))
}

/// TaylorT4 polarisations (h₊, h×) at distance `distance_mpc`, as
/// `XLALSimInspiralChooseTDWaveform(…, TaylorT4)` with zero spins: the orbit of
/// [`taylort4_orbit`] and the amplitude of [`taylort4_polarizations_from_orbit`]. Raw, untapered;
/// sample k at (k − N)Δt.
///
/// # Errors
/// Those of [`taylort4_orbit`], plus `OutOfRange` for distance ≤ 0 and `Invalid` for a non-finite
/// inclination or an `amplitude_order` outside −1 … 6, all checked before integrating.
pub fn taylort4_polarizations(p: &TaylorT4Params) -> Result<(TimeSeries, TimeSeries), WaveformError> {
    validate_strain(p)?; // before integrating
    let orbit = taylort4_orbit(p)?;
    taylort4_polarizations_from_orbit(&orbit, p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Bound;

    const DT: f64 = 1.0 / 4096.0;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    /// LAL's TaylorT4 test vectors (`XLALSimInspiralTaylorT4PNEvolveOrbit`): (m1, m2, f_min, N, epoch, [(k, v, φ)]).
    #[allow(clippy::type_complexity)]
    fn orbit_cases() -> Vec<(f64, f64, f64, usize, f64, Vec<(usize, f64, f64)>)> {
        vec![
            (
                10.0,
                5.0,
                30.0,
                14903,
                -3.638427734375,
                vec![
                    (0, 0.19095775661256997, 0.0),
                    (1, 0.19095932253220801, 0.023009994847713825),
                    (10, 0.19097342105266568, 0.23012542883678988),
                    (7451, 0.20774258146477942, 192.28962179234006),
                    (14901, 0.4039040499570836, 526.6991280248723),
                    (14902, 0.4062133245179817, 526.9187204165672),
                ],
            ),
            (
                1.4,
                1.4,
                40.0,
                103958,
                -25.38037109375,
                vec![
                    (0, 0.12011736784878277, 0.0),
                    (1, 0.12011751236751848, 0.030679671125744913),
                    (10, 0.12011881310642544, 0.3068016945998258),
                    (51979, 0.13098834296540132, 1794.1669836581545),
                    (103956, 0.39542439905909854, 5073.5982109339975),
                    (103957, 0.40774862277602875, 5074.741988824101),
                ],
            ),
        ]
    }

    /// (m1, m2, f_min, amplitude order, [(k, h+, h×)]) at r = 100 Mpc, ι = 0.5, φ_ref = 0.3, f_ref = 0.
    #[allow(clippy::type_complexity)]
    fn strain_cases() -> Vec<(f64, f64, f64, i32, Vec<(usize, f64, f64)>)> {
        vec![
            (
                10.0,
                5.0,
                30.0,
                -1,
                vec![
                    (0, 1.4893210534743525e-22, -1.260622567860516e-22),
                    (7451, 1.7388962048843916e-22, 1.496601593854518e-22),
                    (14902, -2.666401640331996e-22, -8.83653620954994e-22),
                ],
            ),
            (
                10.0,
                5.0,
                30.0,
                0,
                vec![
                    (0, 1.428932644553112e-22, -1.4702635165229374e-22),
                    (7451, 2.1376236283704326e-22, 1.160760854263118e-22),
                    (14902, -7.6909093451391775e-22, -5.217089387300029e-22),
                ],
            ),
            (
                1.4,
                1.4,
                40.0,
                -1,
                vec![
                    (0, -1.2395667709215379e-24, 1.6563681031974892e-23),
                    (51979, -1.3106356567349191e-23, 1.4813399277563298e-23),
                    (103957, -4.5431194691482836e-23, -1.9220419531504603e-22),
                ],
            ),
            (
                1.4,
                1.4,
                40.0,
                0,
                vec![
                    (0, -5.318844323894877e-25, 1.6957717274379954e-23),
                    (51979, -1.2575919148620487e-23, 1.586115092324791e-23),
                    (103957, -1.6273226257392965e-22, -1.103886058133266e-22),
                ],
            ),
        ]
    }

    #[test]
    fn orbit_reproduces_lal_spot_values() {
        for (m1, m2, f_min, n, epoch, samples) in orbit_cases() {
            let mut p = TaylorT4Params::new(m1, m2, f_min, DT);
            p.f_ref_hz = f_min;
            p.coa_phase_rad = 0.0;
            let orbit = taylort4_orbit(&p).unwrap();
            assert_eq!(orbit.len(), n, "N for {m1}+{m2}");
            assert_eq!(orbit.phi_orb_rad.len(), n);
            assert!((orbit.epoch_s - epoch).abs() < 1e-12, "epoch {}", orbit.epoch_s);
            assert_eq!(orbit.delta_t_s, DT);
            let (mut worst_v, mut worst_phi) = (0.0_f64, 0.0_f64);
            for (k, v, phi) in samples {
                let dv = rel(orbit.v[k], v);
                let dphi = (orbit.phi_orb_rad[k] - phi).abs();
                worst_v = worst_v.max(dv);
                worst_phi = worst_phi.max(dphi);
                assert!(dv < 1e-12, "{m1}+{m2} k = {k}: v {} vs {v} (rel {dv:e})", orbit.v[k]);
                assert!(dphi < 1e-10, "{m1}+{m2} k = {k}: φ {} vs {phi} (abs {dphi:e})", orbit.phi_orb_rad[k]);
            }
            println!("{m1}+{m2} from {f_min} Hz: N = {n}; worst v rel {worst_v:.1e}, worst φ abs {worst_phi:.1e} rad");
        }
    }

    #[test]
    fn strain_reproduces_lal_spot_values() {
        for (m1, m2, f_min, amp_order, samples) in strain_cases() {
            let mut p = TaylorT4Params::new(m1, m2, f_min, DT);
            p.distance_mpc = 100.0;
            p.inclination_rad = 0.5;
            p.coa_phase_rad = 0.3;
            p.f_ref_hz = 0.0;
            p.amplitude_order = amp_order;
            let (hp, hc) = taylort4_polarizations(&p).unwrap();
            let n = hp.data.len();
            assert_eq!(hc.data.len(), n);
            assert_eq!(hp.epoch_s, -(n as f64) * DT);
            let mut worst = 0.0_f64;
            for (k, want_p, want_c) in samples {
                let (dp, dc) = (rel(hp.data[k], want_p), rel(hc.data[k], want_c));
                worst = worst.max(dp).max(dc);
                assert!(dp < 1e-10, "{m1}+{m2} amp {amp_order} k {k}: h+ {} vs {want_p} ({dp:e})", hp.data[k]);
                assert!(dc < 1e-10, "{m1}+{m2} amp {amp_order} k {k}: hx {} vs {want_c} ({dc:e})", hc.data[k]);
            }
            println!("{m1}+{m2} amplitude order {amp_order}: worst h rel {worst:.1e}");
        }
    }

    #[test]
    fn reference_phase_at_last_sample_by_default() {
        let mut p = TaylorT4Params::new(10.0, 5.0, 30.0, DT);
        p.coa_phase_rad = 0.3;
        let orbit = taylort4_orbit(&p).unwrap();
        // φ_ref − φ[N−1] is added to every sample, so φ[N−1] = 0.3 up to the rounding of φ ≈ 527.
        assert!((orbit.phi_orb_rad.last().unwrap() - 0.3).abs() < 1e-12);
    }

    #[test]
    fn reference_phase_index_rule_between_f_min_and_isco() {
        let mut p = TaylorT4Params::new(10.0, 5.0, 30.0, DT);
        p.f_ref_hz = 60.0;
        p.coa_phase_rad = -1.25;
        let orbit = taylort4_orbit(&p).unwrap();
        let m_kg = 15.0 * MSUN_SI;
        let v_ref = (PI * G_SI * m_kg * 60.0).cbrt() / C_SI;
        let j = orbit.v.iter().rposition(|&v| v <= v_ref).unwrap();
        assert!(j > 0 && orbit.v[j + 1] > v_ref);
        assert!((orbit.phi_orb_rad[j] + 1.25).abs() < 1e-12);
        // A reference just above f_min but below sample 1's frequency falls on sample 0.
        p.f_ref_hz = 30.0 * (1.0 + 1e-9);
        let orbit = taylort4_orbit(&p).unwrap();
        assert!((orbit.phi_orb_rad[0] + 1.25).abs() < 1e-15);
    }

    #[test]
    fn termination_at_one_over_sqrt6() {
        for (m1, m2, f_min) in [(10.0, 5.0, 30.0), (1.4, 1.4, 40.0), (30.0, 3.0, 12.0)] {
            let p = TaylorT4Params::new(m1, m2, f_min, DT);
            let setup = validate_orbit(&p).unwrap();
            let orbit = taylort4_orbit(&p).unwrap();
            let n = orbit.len();
            let v_max = termination_velocity();
            assert!(orbit.v[n - 1] <= v_max);
            assert!(orbit.v.windows(2).all(|w| w[1] > w[0]));
            let rhs = Rhs {
                coefficients: setup.coefficients,
                v_rate_per_s: setup.v_rate_per_s,
                phi_rate_per_s: setup.phi_rate_per_s,
            };
            let mut y = [orbit.v[n - 1], orbit.phi_orb_rad[n - 1]];
            let mut dydt = rhs.eval(y[0]);
            rhs.step(&mut y, &mut dydt, DT);
            assert!(y[0] > v_max, "{m1}+{m2}: next v {} ≤ 1/√6", y[0]);
            // And the stored samples follow from the same stepping.
            let mut y = [orbit.v[n - 3], 0.0];
            let mut dydt = rhs.eval(y[0]);
            rhs.step(&mut y, &mut dydt, DT);
            assert_eq!(y[0], orbit.v[n - 2]);
        }
    }

    #[test]
    fn a7_matches_both_forms_and_paper_typo_differs() {
        for eta in [0.01, 0.1, 2.0 / 9.0, 0.25] {
            let a = TaylorT4Coefficients::new(eta, PnOrder::ThreePointFivePn);
            let form1 = PI * (-4415.0 / 4032.0 + 358675.0 / 6048.0 * eta + 91495.0 / 1512.0 * eta * eta);
            let form2 = (PI / 12096.0) * (-13245.0 + 717350.0 * eta + 731960.0 * eta * eta);
            assert!(rel(a.a7, form1) < 1e-14, "η = {eta}: {} vs {form1}", a.a7);
            assert!(rel(a.a7, form2) < 1e-15, "η = {eta}: {} vs {form2}", a.a7);
            let seed = TaylorT4Coefficients::with_a7_eta2(eta, PnOrder::ThreePointFivePn, A7Eta2::PaperTypo);
            let diff = seed.a7 - a.a7;
            assert!(rel(diff, PI * 450.0 / 1512.0 * eta * eta) < 1e-9, "η = {eta}: {diff}");
            assert_eq!(seed.a6, a.a6);
        }
    }

    #[test]
    fn coefficients_are_the_reference_table_and_truncate_by_order() {
        let eta = 0.2;
        let a = TaylorT4Coefficients::new(eta, PnOrder::ThreePointFivePn);
        assert!(rel(a.a2, -743.0 / 336.0 - 11.0 / 4.0 * eta) < 1e-15);
        assert_eq!(a.a3, 4.0 * PI);
        assert!(rel(a.a4, 34103.0 / 18144.0 + 13661.0 / 2016.0 * eta + 59.0 / 18.0 * eta * eta) < 1e-15);
        assert!(rel(a.a5, -(4159.0 / 672.0) * PI - 189.0 / 8.0 * PI * eta) < 1e-15);
        assert_eq!(a.a6_log, -1712.0 / 105.0);
        // Huerta et al. 2017's ln(16x) form at x = v²: a₆ + a₆ℓ ln v = … − (856/105) ln(16 v²).
        let v: f64 = 0.3;
        let paper_a6 = 16447322263.0 / 139708800.0 - 1712.0 * EULER_GAMMA / 105.0 + 16.0 * PI * PI / 3.0
            - 856.0 / 105.0 * (16.0 * v * v).ln()
            + (-56198689.0 / 217728.0 + 451.0 * PI * PI / 48.0) * eta
            + 541.0 / 896.0 * eta * eta
            - 5605.0 / 2592.0 * eta * eta * eta;
        assert!(rel(a.a6 + a.a6_log * v.ln(), paper_a6) < 1e-13);

        let expect_nonzero = |c: &TaylorT4Coefficients| {
            [c.a2 != 0.0, c.a3 != 0.0, c.a4 != 0.0, c.a5 != 0.0, c.a6 != 0.0, c.a6_log != 0.0, c.a7 != 0.0]
        };
        let table: [(u32, [bool; 7]); 7] = [
            (0, [false; 7]),
            (2, [true, false, false, false, false, false, false]),
            (3, [true, true, false, false, false, false, false]),
            (4, [true, true, true, false, false, false, false]),
            (5, [true, true, true, true, false, false, false]),
            (6, [true, true, true, true, true, true, false]),
            (7, [true; 7]),
        ];
        for (half, mask) in table {
            let order = PnOrder::from_half_orders(half).unwrap();
            assert_eq!(order.half_orders(), half);
            assert_eq!(expect_nonzero(&TaylorT4Coefficients::new(eta, order)), mask, "order {half}");
        }
        assert_eq!(PnOrder::default(), PnOrder::ThreePointFivePn);
    }

    #[test]
    fn rates_in_v_and_x_agree() {
        let a = TaylorT4Coefficients::new(0.24, PnOrder::ThreePointFivePn);
        for v in [0.05, 0.2, 0.4] {
            let x = v * v;
            // dx/dt = 2v dv/dt.
            assert!(rel(a.dx_dt_geometric(x), 2.0 * v * a.dv_dt_geometric(v)) < 1e-14);
            assert!(rel(a.bracket_x(x), a.bracket(v)) < 1e-15);
            assert_eq!(a.dv_dt(v, 2.0), a.dv_dt_geometric(v) / 2.0);
            assert_eq!(dphi_dt_geometric(v), v * v * v);
        }
        let newtonian = TaylorT4Coefficients::new(0.24, PnOrder::Newtonian);
        assert_eq!(newtonian.bracket(0.3), 1.0);
    }

    /// Values of the docs/equations.md §7 text itself (parsed mechanically from the Markdown and evaluated in
    /// Python), at (ι, η, δ, ψ, v): an independent check of the transcription, including the
    /// tabulation.
    #[test]
    fn amplitude_terms_match_reference_text() {
        #[allow(clippy::type_complexity)]
        let cases: [((f64, f64, f64, f64, f64), [[f64; 7]; 2]); 3] = [
            (
                (0.5, 2.0 / 9.0, 1.0 / 3.0, 1.234, 0.3),
                [
                    [
                        1.3835246946692747,
                        -0.3076575925161891,
                        -3.0617495627574565,
                        9.654882951622229,
                        -5.6645050977064395,
                        -14.195639447605252,
                        52.47577616980818,
                    ],
                    [
                        -1.0948684467090462,
                        -0.26700001093282477,
                        2.562422424092261,
                        -6.269473748462419,
                        -0.33397934462533646,
                        25.79790503648439,
                        -57.37763097849682,
                    ],
                ],
            ),
            (
                (2.1, 0.1, 0.7745966692414834, -4.5, 0.2),
                [
                    [
                        1.1433496575570412,
                        0.6541492790840264,
                        -3.5500758602834668,
                        4.241274470342382,
                        9.046939360481435,
                        -20.602742178643126,
                        18.950526304794536,
                    ],
                    [
                        -0.4161128238157894,
                        0.8579632161270373,
                        1.5666763531714554,
                        -5.425560622019534,
                        3.128393195127892,
                        14.27975682648818,
                        -25.03924541089009,
                    ],
                ],
            ),
            (
                (1.0, 0.25, 0.0, 0.7, 0.4),
                [
                    [
                        -0.21958506993291588,
                        0.0,
                        0.7869417018132174,
                        -1.379693685078499,
                        -0.47768847236898726,
                        14.462146724631657,
                        -25.53963500273715,
                    ],
                    [
                        -1.0648815228598014,
                        0.0,
                        2.3031038485563378,
                        -6.690847938319727,
                        3.09458468074566,
                        13.241817650958701,
                        -38.60446715171432,
                    ],
                ],
            ),
        ];
        for ((iota, eta, dm, psi, v), [want_p, want_c]) in cases {
            let g = Geometry { c: iota.cos(), s: iota.sin(), eta, dm };
            let mut cos = [0.0; N_HARMONICS + 1];
            let mut sin = [0.0; N_HARMONICS + 1];
            for k in 1..=N_HARMONICS {
                cos[k] = (k as f64 * psi).cos();
                sin[k] = (k as f64 * psi).sin();
            }
            let (hp, hc) = amplitude_terms(&g, (16.0 * v * v).ln(), &cos, &sin);
            for n in 0..7 {
                assert!(
                    (hp[n] - want_p[n]).abs() < 1e-12 * (1.0 + want_p[n].abs()),
                    "H+ n={n}: {} vs {}",
                    hp[n],
                    want_p[n]
                );
                assert!(
                    (hc[n] - want_c[n]).abs() < 1e-12 * (1.0 + want_c[n].abs()),
                    "Hx n={n}: {} vs {}",
                    hc[n],
                    want_c[n]
                );
            }
            // The table reproduces Σ vⁿ H^(n/2)(ψ) at every order (tail shift aside: compare at ψ).
            for n_max in 0..=6 {
                let mut table = AmplitudeTable::new(&g, n_max);
                table.tail = TailShift::None;
                let (sp, sc) = table.sum(psi, v);
                let order = n_max;
                let (wp, wc) = (0..=n_max)
                    .fold((0.0, 0.0), |(a, b), n| (a + v.powi(n as i32) * want_p[n], b + v.powi(n as i32) * want_c[n]));
                assert!((sp - wp).abs() < 1e-12 * (1.0 + wp.abs()), "order {order}: {sp} vs {wp}");
                assert!((sc - wc).abs() < 1e-12 * (1.0 + wc.abs()), "order {order}: {sc} vs {wc}");
            }
        }
    }

    #[test]
    fn every_supported_order_gives_finite_output() {
        let base = TaylorT4Params::new(12.0, 3.0, 40.0, DT);
        for phase_order in [0, 2, 3, 4, 5, 6, 7] {
            for amplitude_order in -1..=6 {
                let mut p = base;
                p.phase_order = phase_order;
                p.amplitude_order = amplitude_order;
                p.inclination_rad = 1.0;
                let (hp, hc) = taylort4_polarizations(&p).unwrap();
                assert!(hp.data.iter().chain(&hc.data).all(|x| x.is_finite()));
                assert!(hp.data.iter().any(|&x| x != 0.0));
            }
        }
    }

    fn out_of_range(e: WaveformError) -> (&'static str, f64, Bound) {
        match e {
            WaveformError::OutOfRange { parameter, limit, bound, .. } => (parameter, limit, bound),
            other => panic!("expected OutOfRange, got {other:?}"),
        }
    }

    #[test]
    fn bad_inputs_give_typed_errors() {
        let good = TaylorT4Params::new(10.0, 5.0, 30.0, DT);
        let f_isco = schwarzschild_isco_frequency_hz(15.0);
        let with = |f: &dyn Fn(&mut TaylorT4Params)| {
            let mut p = good;
            f(&mut p);
            taylort4_polarizations(&p).unwrap_err()
        };
        assert_eq!(out_of_range(with(&|p| p.mass1_msun = 0.0)), ("mass1_msun", 0.0, Bound::Below));
        assert_eq!(out_of_range(with(&|p| p.mass2_msun = -1.0)), ("mass2_msun", 0.0, Bound::Below));
        assert_eq!(out_of_range(with(&|p| p.mass2_msun = f64::NAN)), ("mass2_msun", 0.0, Bound::Below));
        assert_eq!(out_of_range(with(&|p| p.f_lower_hz = 0.0)), ("f_lower_hz", 0.0, Bound::Below));
        assert_eq!(out_of_range(with(&|p| p.delta_t_s = 0.0)), ("delta_t_s", 0.0, Bound::Below));
        assert_eq!(out_of_range(with(&|p| p.distance_mpc = 0.0)), ("distance_mpc", 0.0, Bound::Below));
        assert_eq!(out_of_range(with(&|p| p.f_lower_hz = 400.0)), ("f_lower_hz", f_isco, Bound::Above));
        let e = with(&|p| p.f_lower_hz = 400.0);
        let text = e.to_string();
        assert!(text.contains("above the maximum") && text.contains("(by "), "{text}");
        assert_eq!(out_of_range(with(&|p| p.f_ref_hz = 20.0)), ("f_ref_hz", 30.0, Bound::Below));
        assert_eq!(out_of_range(with(&|p| p.f_ref_hz = -1.0)), ("f_ref_hz", 30.0, Bound::Below));
        assert_eq!(out_of_range(with(&|p| p.f_ref_hz = f_isco)), ("f_ref_hz", f_isco, Bound::Above));
        for bad_phase in [1, 8, 99] {
            assert!(matches!(with(&|p| p.phase_order = bad_phase), WaveformError::Invalid { .. }));
        }
        for bad_amp in [-2, 7] {
            assert!(matches!(with(&|p| p.amplitude_order = bad_amp), WaveformError::Invalid { .. }));
        }
        assert!(matches!(with(&|p| p.inclination_rad = f64::INFINITY), WaveformError::Invalid { .. }));
        assert!(matches!(with(&|p| p.coa_phase_rad = f64::NAN), WaveformError::Invalid { .. }));
        // Too long to hold: says which f_lower would do.
        let (parameter, limit, bound) = out_of_range(with(&|p| p.f_lower_hz = 1e-3));
        assert!(parameter == "f_lower_hz" && bound == Bound::Below && limit > 1e-3 && limit < 30.0);
        // The orbit alone checks its own inputs too.
        let mut p = good;
        p.phase_order = 1;
        assert!(matches!(taylort4_orbit(&p), Err(WaveformError::Invalid { .. })));
    }

    /// `cargo test --release --lib taylort4_timing -- --ignored --nocapture`
    #[test]
    #[ignore]
    fn taylort4_timing_5_5_from_15hz_at_8192hz() {
        for amplitude_order in [0, -1] {
            let mut p = TaylorT4Params::new(5.0, 5.0, 15.0, 1.0 / 8192.0);
            p.amplitude_order = amplitude_order;
            let reps = 10;
            let start = std::time::Instant::now();
            let mut n = 0;
            for _ in 0..reps {
                n = taylort4_polarizations(&p).unwrap().0.data.len();
            }
            let per = start.elapsed().as_secs_f64() / reps as f64;
            let start = std::time::Instant::now();
            for _ in 0..reps {
                n = taylort4_orbit(&p).unwrap().len();
            }
            let orbit = start.elapsed().as_secs_f64() / reps as f64;
            println!(
                "TaylorT4 (5,5) from 15 Hz at 8192 Hz, amplitude order {amplitude_order}: {n} samples, \
                 polarisations {:.2} ms, orbit alone {:.2} ms",
                per * 1e3,
                orbit * 1e3
            );
        }
    }
}
