//! The ax inspiral through the public API only (the physics tests live next to the code in
//! `src/waveform/ax/`).

use fitfactor::waveform::ax::{
    ax_inspiral, isco_frequency_hz, kepler_l, kepler_u, mn, phi_dot, separation, x_dot, AxParams, EdotVariant,
    QuasiCircularCorrections, StopReason,
};
use fitfactor::{Bound, WaveformError};

#[test]
fn generates_a_finite_inspiral_with_the_documented_conventions() {
    let p = AxParams::new(10.0, 8.0, 0.2);
    let w = ax_inspiral(&p).expect("ax inspiral");
    assert_eq!(w.stop, StopReason::EndRadius);
    assert_eq!(w.hplus.epoch_s, 0.0, "t = 0 at f_lower");
    assert_eq!(w.hplus.data.len(), w.hcross.data.len());
    assert_eq!(w.phi_rad.len(), w.len());
    assert_eq!(w.phi_rad[0], 0.0);
    assert!(w.hplus.data.iter().chain(&w.hcross.data).all(|v| v.is_finite()));
    // x at t = 0 is the f_lower value; e there is below e0 (f_ecc = 14 Hz < f_lower = 15 Hz).
    let x_low = (std::f64::consts::PI * 18.0 * fitfactor::constants::MTSUN_SI * 15.0).powf(2.0 / 3.0);
    assert!((w.initial.x - x_low).abs() < 1e-12 * x_low);
    assert!(w.initial.e < 0.2 && w.initial.e > 0.15);
    let last = w.sample(w.len() - 1).unwrap();
    assert!(last.r_over_m <= p.r_end_m);
    assert!(w.eccentricity_at_radius(6.0).unwrap() < 0.05);
}

#[test]
fn pure_functions_are_exposed() {
    let (x, e, eta) = (0.1, 0.3, 0.25);
    assert!((mn(x, e, eta) - 0.019828274985618).abs() < 1e-14);
    let u = kepler_u(0.79120032638493, x, e, eta);
    assert!((u - 1.0).abs() < 1e-12, "{u}");
    assert!((kepler_l(1.0, x, e, eta) - 0.79120032638493).abs() < 1e-13);
    assert!((separation(1.0, x, e, eta) - 7.3088189502351).abs() < 1e-12);
    assert!((phi_dot(1.0, x, e, eta) - 0.044267129941618).abs() < 1e-15);
    let c = x_dot(x, e, eta, EdotVariant::Corrected, QuasiCircularCorrections::ThreePointFivePn, 1.0);
    assert!((c - (9.3622444994313e-5 + 5.567574545572082e-7)).abs() < 1e-16);
}

#[test]
fn refuses_out_of_range_inputs_with_typed_errors() {
    let mut p = AxParams::new(10.0, 10.0, 0.61);
    assert!(matches!(
        ax_inspiral(&p),
        Err(WaveformError::OutOfRange { parameter: "eccentricity", bound: Bound::Above, .. })
    ));
    p.eccentricity = 0.1;
    p.f_lower_hz = 1.01 * isco_frequency_hz(20.0, 0.1);
    match ax_inspiral(&p) {
        Err(WaveformError::OutOfRange { parameter, bound: Bound::Above, .. }) => assert!(parameter.contains("f_ISCO")),
        other => panic!("{other:?}"),
    }
    let p = AxParams::new(100.0, 5.0, 0.0);
    assert!(matches!(ax_inspiral(&p), Err(WaveformError::OutOfRange { parameter: "mass_ratio", .. })));
}
