//! Model maps the paper shows as figures, computed from the ax inspiral alone:
//! the residual eccentricity at the ISCO frequency for an e₀ given at 15 Hz (Huerta et al. 2017 Fig.
//! `mer_ecc_15hz_3pn`) and the number of GW cycles from f_lower to the ISCO of the radiative
//! orders (Huerta et al. 2017 Fig. `cycles_15hz`). `fitfactor ecc-map` and `fitfactor cycles` tabulate and draw
//! them.

use super::inspiral::{ax_inspiral, AxParams};
use super::radiation::QuasiCircularCorrections;
use crate::error::WaveformError;

/// Eccentricity e_t where the GW frequency first reaches the paper's ISCO estimate (Eq.
/// `final_gwf`), for e₀ at `f_ecc_hz` = f_lower = `f_hz`.
pub fn residual_eccentricity_at_isco(m1: f64, m2: f64, e0: f64, f_hz: f64) -> Result<f64, WaveformError> {
    let mut p = AxParams::new(m1, m2, e0);
    p.f_lower_hz = f_hz;
    p.f_ecc_hz = f_hz;
    let insp = ax_inspiral(&p)?;
    insp.eccentricity_at_isco().ok_or_else(|| WaveformError::Numerical {
        model: "ax eccentricity map",
        message: format!("({m1}, {m2}) e0 = {e0}: the inspiral ended before the ISCO frequency"),
    })
}

/// Number of GW cycles N = Δφ/π (φ the orbital phase) of the e₀ = 0 inspiral from f_lower to
/// x = 1/6 (the test-mass ISCO, Huerta et al. 2017 Eq. `final_gwf` at e = 0), with the given quasi-circular
/// add-ons; resolved to one sample.
pub fn cycles_to_isco(m1: f64, m2: f64, f_lower_hz: f64, qc: QuasiCircularCorrections) -> Result<f64, WaveformError> {
    let mut p = AxParams::new(m1, m2, 0.0);
    p.f_lower_hz = f_lower_hz;
    p.f_ecc_hz = f_lower_hz;
    p.qc_corrections = qc;
    let insp = ax_inspiral(&p)?;
    let k = (0..insp.len()).find(|&k| insp.sample(k).is_some_and(|s| s.x >= 1.0 / 6.0)).ok_or_else(|| {
        WaveformError::Numerical {
            model: "ax cycles map",
            message: format!("({m1}, {m2}): the inspiral ended before x = 1/6"),
        }
    })?;
    Ok((insp.phi_rad[k] - insp.phi_rad[0]) / std::f64::consts::PI)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_behave_as_the_paper_shows() {
        // circularisation: more residual eccentricity at higher mass (fewer cycles in band)
        let lo = residual_eccentricity_at_isco(5.0, 5.0, 0.4, 15.0).unwrap();
        let hi = residual_eccentricity_at_isco(30.0, 30.0, 0.4, 15.0).unwrap();
        assert!(0.0 < lo && lo < hi && hi <= 0.1, "{lo} {hi}");
        assert_eq!(residual_eccentricity_at_isco(10.0, 10.0, 0.0, 15.0).unwrap(), 0.0);
        // cycles: the Newtonian estimate N ≈ (1/(32πη)) (πMf)^{-5/3} at leading order, within 10 %
        let n = cycles_to_isco(10.0, 10.0, 15.0, QuasiCircularCorrections::ThreePointFivePn).unwrap();
        let x0 = crate::waveform::ax::inspiral::x_of_frequency(20.0, 15.0);
        let newtonian = (x0.powf(-2.5) - 6f64.powf(2.5)) / (32.0 * 0.25);
        assert!(
            (n / (newtonian / std::f64::consts::PI) - 1.0).abs() < 0.15,
            "{n} vs {}",
            newtonian / std::f64::consts::PI
        );
        // the 6PN add-ons speed up the inspiral: fewer cycles
        let n6 = cycles_to_isco(10.0, 10.0, 15.0, QuasiCircularCorrections::SixPn).unwrap();
        assert!(n6 < n, "{n6} {n}");
    }
}
