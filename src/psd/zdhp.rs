//! LALSimulation's analytic aLIGO Zero-Detuned High-Power noise model,
//! `XLALSimNoisePSDaLIGOZeroDetHighPower(f)` = quantum (`XLALSimNoisePSDQuantum` with the ZDHP
//! parameters) + thermal (`XLALSimNoisePSDSuspTherm` + `XLALSimNoisePSDMirrorTherm`).
//!
//! Transcribed from LALSimulation's `LALSimNoisePSD.c` (LALSuite), which implements
//! Buonanno & Chen, PRD 64, 042006 (2001), Eqs. 2.11–2.14 and
//! 5.8–5.13, with Kirk McKenzie's loss update (GWINC `shotrad.m`). It is a physical model, not a
//! fit, with no seismic wall: valid above about 9 Hz.

use num_complex::Complex64;

use crate::constants::{C_SI, HBAR_SI, K_SI};

use super::PsdModel;

/// Arm length in m.
const ARM_LENGTH_M: f64 = 3995.0;
/// Test-mass mirror mass in kg.
const MIRROR_MASS_KG: f64 = 40.0;
/// Temperature in K.
const TEMPERATURE_K: f64 = 290.0;

/// Suspension thermal noise (`XLALSimNoisePSDSuspTherm`), 1/Hz, docs/equations.md §2.1 "Thermal part":
/// S = 2 k_B T / (L² M Q (π f₀)³) (f₀/f)⁵, f₀ = 9 Hz, Q = 6e10.
fn suspension_thermal(f_hz: f64) -> f64 {
    let (f0, q) = (9.0, 6e10);
    let l = ARM_LENGTH_M;
    2.0 * K_SI * TEMPERATURE_K / (l * l * MIRROR_MASS_KG * q * (std::f64::consts::PI * f0).powi(3))
        * (f0 / f_hz).powi(5)
}

/// Mirror (coating) thermal noise (`XLALSimNoisePSDMirrorTherm`), 1/Hz, docs/equations.md §2.1 "Thermal part":
/// S = 2 k_B T / (L² M Q (π f₀)³) (f₀/f), f₀ = 1e4 Hz, Q = 6e6.
fn mirror_thermal(f_hz: f64) -> f64 {
    let (f0, q) = (1e4, 6e6);
    let l = ARM_LENGTH_M;
    2.0 * K_SI * TEMPERATURE_K / (l * l * MIRROR_MASS_KG * q * (std::f64::consts::PI * f0).powi(3)) * (f0 / f_hz)
}

/// Quantum noise of the signal-recycled interferometer, 1/Hz (`XLALSimNoisePSDQuantum` with the
/// ZDHP parameters of docs/equations.md §2.1: I₀ = 125 W, λ = 1.064 µm, A = 37.5 ppm, A_BS = 0.002, T_ITM = 0.014,
/// T_PRM = 0.027, T_SRM = 0.2, detuning 0, homodyne phase 116°, η_PD = 0.9).
fn quantum_zdhp(f_hz: f64) -> f64 {
    use std::f64::consts::PI;
    let i0: f64 = 125.0;
    let lambda: f64 = 1.064e-6;
    let l = ARM_LENGTH_M;
    let m = MIRROR_MASS_KG;
    let a: f64 = 37.5e-6;
    let a_bs: f64 = 0.002;
    let t_itm: f64 = 0.014;
    let t_prm: f64 = 0.027;
    let t_srm: f64 = 0.2;
    let ds: f64 = 0.0;
    let zeta = 116.0 * PI / 180.0;
    let eta_pd: f64 = 0.9;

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

/// The analytic aLIGO ZDHP PSD (LAL `aLIGOZeroDetHighPower`, PyCBC's name too), in 1/Hz.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ZdhpPsd;

impl ZdhpPsd {
    /// S_n(f) in 1/Hz, `XLALSimNoisePSDaLIGOZeroDetHighPower(f)`. Defined for f > 0.
    pub fn sn(f_hz: f64) -> f64 {
        quantum_zdhp(f_hz) + suspension_thermal(f_hz) + mirror_thermal(f_hz)
    }
}

impl PsdModel for ZdhpPsd {
    fn name(&self) -> String {
        "aLIGOZeroDetHighPower".into()
    }
    fn frequency_range_hz(&self) -> (f64, f64) {
        (f64::MIN_POSITIVE, f64::INFINITY)
    }
    fn psd_unchecked(&self, f_hz: f64) -> f64 {
        Self::sn(f_hz)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// docs/equations.md §2.1 spot values of `XLALSimNoisePSDaLIGOZeroDetHighPower` (13 digits
    /// printed there; the full-precision LAL comparison is in tests/psd.rs).
    #[test]
    fn reference_spot_values() {
        let spots = [
            (5.0, 2.397326927536e-43),
            (10.0, 9.466734353468e-45),
            (15.0, 1.509114004065e-45),
            (20.0, 4.286461090727e-46),
            (30.0, 8.675833346986e-47),
            (50.0, 2.475897902328e-47),
            (100.0, 1.523293093957e-47),
            (150.0, 1.373468185238e-47),
            (200.0, 1.316922579359e-47),
            (300.0, 1.310940165847e-47),
            (500.0, 1.506887439793e-47),
            (1000.0, 2.731538274975e-47),
            (2000.0, 7.847384300711e-47),
            (4000.0, 2.842373039083e-46),
            (8000.0, 1.107867911334e-45),
        ];
        for (f, want) in spots {
            let got = ZdhpPsd::sn(f);
            assert!((got / want - 1.0).abs() < 1e-11, "f = {f}: {got:e} vs {want:e}");
        }
    }
}
