//! LALSimulation's component noise PSDs, strain²/Hz: the building blocks of its analytic
//! detector models (`LALSimNoisePSD.c`, "Routines to Generate Component Noise PSDs"):
//! `XLALSimNoisePSDSeismic`, `XLALSimNoisePSDSuspTherm`, `XLALSimNoisePSDMirrorTherm`,
//! `XLALSimNoisePSDShot` and `XLALSimNoisePSDQuantum`, each a function of f and a parameter struct
//! (docs/equations.md §2.1, §2.3). The detector configurations that fill the structs are in
//! [`super::analytic`].

use num_complex::Complex64;

use crate::constants::{C_SI, HBAR_SI, K_SI};

/// Inputs of the thermal-noise estimates (`XLALSimNoisePSDSuspTherm`, `XLALSimNoisePSDMirrorTherm`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThermalParameters {
    /// Arm length L in m.
    pub arm_length_m: f64,
    /// Test-mass mirror mass M in kg.
    pub mirror_mass_kg: f64,
    /// Temperature T in K.
    pub temperature_k: f64,
    /// Pendulum (suspension) frequency f₀ in Hz.
    pub suspension_frequency_hz: f64,
    /// Pendulum quality factor Q (1 / loss angle).
    pub suspension_quality: f64,
    /// Frequency of the mirror/coating internal modes f₀ in Hz.
    pub coating_frequency_hz: f64,
    /// Their quality factor Q.
    pub coating_quality: f64,
}

/// 2 k_B T / (L² M Q (π f₀)³), the common prefactor of the two thermal estimates.
fn thermal_prefactor(p: &ThermalParameters, f0_hz: f64, quality: f64) -> f64 {
    let l = p.arm_length_m;
    2.0 * K_SI * p.temperature_k / (l * l * p.mirror_mass_kg * quality * (std::f64::consts::PI * f0_hz).powf(3.0))
}

/// Suspension thermal noise above the pendulum frequency (`XLALSimNoisePSDSuspTherm`), 1/Hz:
/// S = 2 k_B T / (L² M Q (π f₀)³) (f₀/f)⁵ (docs/equations.md §2.1).
pub fn suspension_thermal(f_hz: f64, p: &ThermalParameters) -> f64 {
    let f0 = p.suspension_frequency_hz;
    thermal_prefactor(p, f0, p.suspension_quality) * (f0 / f_hz).powf(5.0)
}

/// Mirror (coating) thermal noise below the internal-mode frequency (`XLALSimNoisePSDMirrorTherm`),
/// 1/Hz: S = 2 k_B T / (L² M Q (π f₀)³) (f₀/f) (docs/equations.md §2.1).
pub fn mirror_thermal(f_hz: f64, p: &ThermalParameters) -> f64 {
    let f0 = p.coating_frequency_hz;
    thermal_prefactor(p, f0, p.coating_quality) * (f0 / f_hz)
}

/// Suspension plus mirror thermal noise, 1/Hz (LAL's `XLALSimNoisePSDiLIGOThermal` and
/// `XLALSimNoisePSDaLIGOThermal` with their parameters).
pub fn thermal(f_hz: f64, p: &ThermalParameters) -> f64 {
    suspension_thermal(f_hz, p) + mirror_thermal(f_hz, p)
}

/// Ad-hoc seismic noise through a pendulum and an isolation stack (`XLALSimNoisePSDSeismic`), 1/Hz:
/// S = L⁻² S_g(f) (f_pend/f)⁴ (f_stack/f)^{4 n_stack}, with the ground displacement spectrum
/// S_g = 10⁻¹⁸ m²/Hz, times (10 Hz/f)⁴ above 10 Hz (docs/equations.md §2.3). Meaningful only above
/// the pendulum and stack frequencies.
pub fn seismic(
    f_hz: f64,
    arm_length_m: f64,
    pendulum_frequency_hz: f64,
    stack_frequency_hz: f64,
    stack_layers: f64,
) -> f64 {
    let pendulum = (pendulum_frequency_hz / f_hz).powf(2.0);
    let stack = (stack_frequency_hz / f_hz).powf(2.0 * stack_layers);
    let mut ground = 1e-18;
    if f_hz > 10.0 {
        ground *= (10.0 / f_hz).powf(4.0);
    }
    ground * (pendulum * stack / arm_length_m).powf(2.0)
}

/// Inputs of the conventional shot-noise model of first-generation interferometers
/// (`XLALSimNoisePSDShot`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShotParameters {
    /// Laser power on the beam splitter in W.
    pub beam_splitter_power_w: f64,
    /// Laser wavelength in m.
    pub wavelength_m: f64,
    /// Arm length in m.
    pub arm_length_m: f64,
    /// Arm-cavity finesse.
    pub finesse: f64,
    /// Effective quantum efficiency of the photodiode.
    pub quantum_efficiency: f64,
}

/// Shot noise in strain units of a Fabry–Perot Michelson (`XLALSimNoisePSDShot`), 1/Hz
/// (docs/equations.md §2.3): with the storage time τ_s = L𝓕/(πc), the pole f_p = 1/(4πτ_s) and
/// S_DC = π ħ λ f_p² / (c η P_BS),
/// S = S_DC / |e^{2πifL/c} sinh(2π f_p L/c) / sinh((2π f_p L/c)(1 + i f/f_p))|².
pub fn shot(f_hz: f64, p: &ShotParameters) -> f64 {
    use std::f64::consts::PI;
    let l = p.arm_length_m;
    let storage_time_s = l * p.finesse / (PI * C_SI);
    let f_pole = 1.0 / (4.0 * PI * storage_time_s);
    let s_dc =
        (PI * HBAR_SI * p.wavelength_m * f_pole * f_pole) / (C_SI * p.quantum_efficiency * p.beam_splitter_power_w);
    let a = 2.0 * PI * f_pole * l / C_SI;
    let sensing = Complex64::from_polar(1.0, 2.0 * PI * f_hz * l / C_SI) * a.sinh()
        / (Complex64::new(a, 0.0) * Complex64::new(1.0, f_hz / f_pole)).sinh();
    s_dc / sensing.norm().powf(2.0)
}

/// Inputs of the signal-recycled interferometer's quantum noise (`XLALSimNoisePSDQuantum`). Only
/// mirror losses are modelled (SRC and coupling losses could enter as an effective A_BS).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuantumParameters {
    /// Input laser power I₀ in W.
    pub laser_power_w: f64,
    /// Laser wavelength λ in m.
    pub wavelength_m: f64,
    /// Arm length L in m.
    pub arm_length_m: f64,
    /// Test-mass mirror mass M in kg.
    pub mirror_mass_kg: f64,
    /// Average power loss per mirror A.
    pub mirror_loss: f64,
    /// Power loss at the beam splitter A_BS.
    pub beam_splitter_loss: f64,
    /// ITM power transmittance T_ITM.
    pub itm_transmittance: f64,
    /// PRM power transmittance T_PRM.
    pub prm_transmittance: f64,
    /// SRM power transmittance T_SRM (1: no signal-recycling mirror).
    pub srm_transmittance: f64,
    /// Signal-recycling detuning phase d_s in rad.
    pub detuning_rad: f64,
    /// Homodyne (demodulation/detection) phase ζ in rad.
    pub homodyne_phase_rad: f64,
    /// Photodiode quantum efficiency η.
    pub photodiode_efficiency: f64,
}

/// Quantum (shot + radiation-pressure) noise of a signal-recycled interferometer, 1/Hz
/// (`XLALSimNoisePSDQuantum`): Buonanno & Chen, PRD 64, 042006 (2001), Eqs. 2.11–2.14 and
/// 5.8–5.13, with Kirk McKenzie's loss update as in GWINC's `shotrad.m`; docs/equations.md §2.1.
pub fn quantum(f_hz: f64, p: &QuantumParameters) -> f64 {
    use std::f64::consts::PI;
    let i0 = p.laser_power_w;
    let lambda = p.wavelength_m;
    let l = p.arm_length_m;
    let m = p.mirror_mass_kg;
    let a = p.mirror_loss;
    let a_bs = p.beam_splitter_loss;
    let t_itm = p.itm_transmittance;
    let t_prm = p.prm_transmittance;
    let t_srm = p.srm_transmittance;
    let ds = p.detuning_rad;
    let zeta = p.homodyne_phase_rad;
    let eta_pd = p.photodiode_efficiency;

    let omega = 2.0 * PI * f_hz;
    let omega0 = 2.0 * PI * C_SI / lambda;
    let lambda_sr = a_bs;
    let lambda_pd = 1.0 - eta_pd;
    let tau = t_srm.sqrt();
    let rho = (1.0 - tau * tau).sqrt();
    let phi = (PI - ds) / 2.0;
    let lambda_arm = 2.0 * a;
    let gamma = t_itm * C_SI / (4.0 * l);
    let epsilon = lambda_arm / (2.0 * gamma * l / C_SI);
    let r1 = (1.0 - t_itm).sqrt();
    let r_arm = r1 - t_itm * (1.0 - 2.0 * a).sqrt() / (1.0 - r1 * (1.0 - 2.0 * a).sqrt());
    let g_prc = t_prm / (1.0 + (1.0 - t_prm).sqrt() * r_arm * (1.0 - a_bs).sqrt()).powi(2);
    let i_bs = g_prc * i0;
    let i_sql = m * l * l * gamma.powi(4) / (4.0 * omega0);
    let kappa = 2.0 * (i_bs / i_sql) * gamma.powi(4) / (omega * omega * (gamma * gamma + omega * omega));
    let beta = (omega / gamma).atan();
    let h_sql = (8.0 * HBAR_SI / (m * (omega * l).powi(2))).sqrt();
    let s = (1.0 - lambda_pd).sqrt();
    let e = |n: f64| Complex64::from_polar(1.0, n * beta);
    let (e1, em1, e2, em2, e4) = (e(1.0), e(-1.0), e(2.0), e(-2.0), e(4.0));

    let (sin_phi, cos_phi) = phi.sin_cos();
    let (sin_2phi, cos_2phi) = (2.0 * phi).sin_cos();
    let cos_2beta = (2.0 * beta).cos();
    let cos_beta = beta.cos();
    let cos2_beta = cos_beta * cos_beta;
    let one_rho2 = 1.0 + rho * rho;
    let c = |x: f64| Complex64::new(x, 0.0);

    let c11 = s
        * (c(one_rho2 * (cos_2phi + 0.5 * kappa * sin_2phi) - 2.0 * rho * cos_2beta)
            - 0.25
                * epsilon
                * (-2.0 * (1.0 + e2) * (1.0 + e2) * rho
                    + c(4.0 * one_rho2 * cos2_beta * cos_2phi)
                    + (3.0 + e2) * kappa * one_rho2 * sin_2phi)
            + lambda_sr * (e2 * rho - c(0.5 * one_rho2 * (cos_2phi + 0.5 * kappa * sin_2phi))));
    let c22 = c11;
    let c12 = s
        * tau
        * tau
        * (c(-(sin_2phi + kappa * sin_phi * sin_phi))
            + 0.5 * epsilon * sin_phi * ((3.0 + e2) * kappa * sin_phi + 4.0 * cos2_beta * cos_phi)
            + c(0.5 * lambda_sr * (sin_2phi + kappa * sin_phi * sin_phi)));
    let c21 = s
        * tau
        * tau
        * (c(sin_2phi - kappa * cos_phi * cos_phi)
            + 0.5 * epsilon * cos_phi * ((3.0 + e2) * kappa * sin_phi - 4.0 * cos2_beta * sin_phi)
            + c(0.5 * lambda_sr * (-sin_2phi + kappa * cos_phi * cos_phi)));
    let d1 = s
        * (-(1.0 + rho * e2) * sin_phi
            + 0.25 * epsilon * (3.0 + rho + 2.0 * rho * e4 + e2 * (1.0 + 5.0 * rho)) * sin_phi
            + 0.5 * lambda_sr * e2 * rho * sin_phi);
    let d2 = s
        * (-(-1.0 + rho * e2) * cos_phi
            + 0.25 * epsilon * (-3.0 + rho + 2.0 * rho * e4 + e2 * (-1.0 + 5.0 * rho)) * cos_phi
            + 0.5 * lambda_sr * e2 * rho * cos_phi);
    let sq_lsr = lambda_sr.sqrt();
    let p11 = 0.5 * s * sq_lsr * tau * (-2.0 * rho * e2 + c(2.0 * cos_2phi + kappa * sin_2phi));
    let p22 = p11;
    let p12 = c(-s * sq_lsr * tau * sin_phi * (2.0 * cos_phi + kappa * sin_phi));
    let p21 = c(s * sq_lsr * tau * cos_phi * (2.0 * sin_phi - kappa * cos_phi));
    let q11 = lambda_pd.sqrt()
        * (em2 + rho * rho * e2 - c(rho * (2.0 * cos_2phi + kappa * sin_2phi))
            + 0.5
                * epsilon
                * rho
                * (em2 * cos_2phi
                    + e2 * (-2.0 * rho - 2.0 * rho * cos_2beta + cos_2phi + kappa * sin_2phi)
                    + 2.0 * cos_2phi
                    + 3.0 * kappa * sin_2phi)
            - 0.5 * lambda_sr * rho * (2.0 * rho * e2 - c(2.0 * cos_2phi + kappa * sin_2phi)));
    let q22 = q11;
    let q12 = c(0.0);
    let q21 = c(0.0);
    let n11 = s
        * (epsilon / 2.0).sqrt()
        * tau
        * (kappa * (1.0 + rho * e2) * sin_phi
            + 2.0 * cos_beta * (em1 * cos_phi - rho * e1 * (cos_phi + kappa * sin_phi)));
    let n22 = -s * (2.0 * epsilon).sqrt() * tau * (-em1 + rho * e1) * cos_beta * cos_phi;
    let n12 = -s * (2.0 * epsilon).sqrt() * tau * (em1 + rho * e1) * cos_beta * sin_phi;
    let n21 = s
        * (2.0 * epsilon).sqrt()
        * tau
        * (c(-kappa * (1.0 + rho) * cos_phi) + 2.0 * cos_beta * (em1 + rho * e1) * cos_beta * sin_phi);

    let (sin_z, cos_z) = zeta.sin_cos();
    // |X, Y| ≡ |X sin ζ + Y cos ζ|²
    let bar = |x: Complex64, y: Complex64| (x * sin_z + y * cos_z).norm_sqr();
    let numerator = bar(c11, c21)
        + bar(c12, c22)
        + bar(p11, p21)
        + bar(p12, p22)
        + bar(q11, q21)
        + bar(q12, q22)
        + bar(n11, n21)
        + bar(n12, n22);
    h_sql * h_sql / (2.0 * kappa * tau * tau * bar(d1, d2)) * numerator
}
