//! Detector response: antenna patterns and the strain a detector records.
//!
//! Two levels:
//!
//! * [`AntennaPattern`] in detector-frame angles (below), with the optimal orientation
//!   F₊ = 1, F× = 0 of Huerta et al. 2017 as the default;
//! * the sky projection of real detectors: [`site`] (H1, L1, V1 as LAL defines them), [`gps`]
//!   (GPS times with LAL's nanosecond arithmetic), [`sidereal`] (GMST as
//!   `XLALGreenwichMeanSiderealTime`), [`response`] (F₊, F× as `XLALComputeDetAMResponse`,
//!   the delay from the geocentre as `XLALTimeDelayFromEarthCenter`) and [`projection`]
//!   (h₊, h× at (α, δ, ψ, t_c) into each detector's data, as PyCBC 2.11's
//!   `InjectionSet.apply`).
//!
//! Huerta et al. 2017 Eqs. f+/fx (after Sathyaprakash & Schutz, Living Rev. Rel. 12, 2 (2009), Eq. 48), with
//! (θ, ϕ) the direction angles of the source in the detector frame and ψ the polarisation angle:
//!
//! F₊ = −½(1 + cos²θ) cos2ϕ cos2ψ − cosθ sin2ϕ sin2ψ,
//! F× = ½(1 + cos²θ) cos2ϕ sin2ψ − cosθ **sin2ϕ** cos2ψ.
//!
//! The paper prints cos2ϕ in the last term of F×; that is a typo: only with sin2ϕ is F₊² + F×²
//! independent of ψ, as it must be (a rotation of the polarisation basis cannot change the total
//! response). The test below checks that invariance.

pub mod gps;
pub mod projection;
pub mod response;
pub mod sidereal;
pub mod site;

pub use gps::GpsTime;
pub use projection::{
    add_injection, detector_strain, geocentric_start, DetectorStrain, Polarizations, SkyInjection, SkyPosition,
    TargetGrid,
};
pub use response::{antenna_response_tensor, time_delay_from_earth_center_s, ResponseParts};
pub use sidereal::greenwich_mean_sidereal_time_rad;
pub use site::{Detector, DetectorName};

/// Antenna-pattern factors F₊, F× (dimensionless).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AntennaPattern {
    pub f_plus: f64,
    pub f_cross: f64,
}

impl Default for AntennaPattern {
    /// Optimally oriented, as in Huerta et al. 2017: F₊ = 1, F× = 0.
    fn default() -> Self {
        Self::OPTIMAL
    }
}

impl AntennaPattern {
    /// F₊ = 1, F× = 0.
    pub const OPTIMAL: Self = Self { f_plus: 1.0, f_cross: 0.0 };

    /// Huerta et al. 2017 Eqs. f+ and fx (with the sin2ϕ correction above). Angles in radians.
    pub fn from_angles(theta_rad: f64, varphi_rad: f64, psi_rad: f64) -> Self {
        let c = theta_rad.cos();
        let a = 0.5 * (1.0 + c * c);
        let (s2p, c2p) = (2.0 * varphi_rad).sin_cos();
        let (s2s, c2s) = (2.0 * psi_rad).sin_cos();
        Self { f_plus: -a * c2p * c2s - c * s2p * s2s, f_cross: a * c2p * s2s - c * s2p * c2s }
    }

    /// Huerta et al. 2017 Eq. strain: H = F₊ h₊ + F× h×, sample by sample (time or frequency domain alike).
    pub fn strain<T>(&self, h_plus: &[T], h_cross: &[T]) -> Vec<T>
    where
        T: Copy + std::ops::Mul<f64, Output = T> + std::ops::Add<Output = T>,
    {
        h_plus.iter().zip(h_cross).map(|(&p, &x)| p * self.f_plus + x * self.f_cross).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn total_response_is_independent_of_polarisation_angle() {
        for &(theta, varphi) in &[(0.3, 1.1), (1.2, -0.4), (2.5, 2.9)] {
            let r0 = AntennaPattern::from_angles(theta, varphi, 0.0);
            for psi in [0.2, 0.9, 1.7, 3.0] {
                let r = AntennaPattern::from_angles(theta, varphi, psi);
                let (a, b) = (r0.f_plus.powi(2) + r0.f_cross.powi(2), r.f_plus.powi(2) + r.f_cross.powi(2));
                assert!((a - b).abs() < 1e-14, "θ={theta} ϕ={varphi} ψ={psi}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn overhead_source_has_unit_response() {
        // θ = 0, ϕ = 0, ψ = 0: F₊ = −1, F× = 0 (|F| = 1, the maximum).
        let r = AntennaPattern::from_angles(0.0, 0.0, 0.0);
        assert!((r.f_plus + 1.0).abs() < 1e-15 && r.f_cross.abs() < 1e-15);
        let h = AntennaPattern::OPTIMAL.strain(&[1.0, 2.0], &[5.0, 7.0]);
        assert_eq!(h, vec![1.0, 2.0]);
    }
}
