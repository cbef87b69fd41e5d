//! The strain a detector records from h₊, h× of a source at (α, δ, ψ) with geocentric
//! coalescence time t_c: what PyCBC 2.11's `InjectionSet.apply(strain, detector_name)` does for a
//! time-domain approximant, step for step.
//!
//! 1. **Epoch.** The polarisations' epoch relative to t_c (LAL's `LIGOTimeGPS`, stored by PyCBC
//!    as a float64) plus t_c in one f64 sum, converted back with `XLALGPSSetREAL8`
//!    (`pycbc.inject.projector`: `hp.start_time += tc`). The taper PyCBC applies when the
//!    injection row has a `taper` column is not reproduced here: taper h₊, h× before calling.
//! 2. **Projection** (`Detector.project_wave(method='lal')` →
//!    `XLALSimDetectorStrainREAL8TimeSeries`, lalsimulation/lib/LALSimulation.c): the x- and
//!    y-arm signals sₓ = Fₓ₊h₊ + Fₓ×h×, s_y = F_y₊h₊ + F_y×h× on the input grid, with the arm
//!    responses (`XLALComputeDetAMResponseParts`) refreshed every 0.25 s of the input; the
//!    output grid starts at the input epoch plus the geometric delay minus (L−1)/2 samples,
//!    rounded onto the sample lattice of the integer second, and has N + L − 1 + ⌈Δτ/Δt⌉ +
//!    round(4 ℓ) samples (L = 67 + 48 round(2ℓ) the kernel length, ℓ the mean arm length in
//!    samples, Δτ the change of delay over the signal). Output sample j at detector time t is
//!    the interpolation of sₓ and s_y at geocentre time t − τ(t) (τ refreshed every 0.25 s)
//!    with the beyond-long-wavelength kernel of Morisaki, LIGO-T1800394,
//!
//!    K(x) = [ (Si(π(x+T)) − Si(π(x+T cosθ)))/(T(1−cosθ)) + (Si(π(x+T cosθ)) − Si(π(x−T)))/(T(1+cosθ)) ]
//!    · (1 − (x/((L−1)/2+1))²) / 2π,
//!
//!    T the arm length in samples, cosθ the arm's direction cosine with the propagation
//!    direction, x = k + ρ for taps k = −(L−1)/2 … (L−1)/2 and residual ρ, cached as
//!    `XLALREAL8SequenceInterpEval` caches it ([`crate::numerics::interp`]).
//! 3. **Epoch through a float64** again (PyCBC wraps the result in its `TimeSeries`), and no
//!    resampling when the sample rates agree (`resample_to_delta_t` returns a copy).
//! 4. **Add** (`XLALSimAddInjectionREAL8TimeSeries`): if the signal starts more than 10⁻⁴
//!    samples off the target's lattice, the signal, padded with ≥ 32768 zeros each side to a
//!    power of two, is shifted by the fractional offset in the Fourier domain (factor
//!    e^{−2πi f δ Δt}, the DC bin made real and positive, the Nyquist bin real), 16384 samples
//!    are clipped from each end and a Tukey window with 32766-sample tapers applied; then the
//!    samples are added at the nearest sample (`XLALAddREAL8TimeSeries`).
//!
//! The Earth's rotation enters through the 0.25-s refreshes; UTC stands in for UT1 as in LAL.

use num_complex::Complex64;
use realfft::RealFftPlanner;

use crate::constants::C_SI;
use crate::error::DetectorError;
use crate::numerics::interp::CachedKernelInterpolator;
use crate::numerics::special::sine_integral;

use super::gps::GpsTime;
use super::sidereal::greenwich_mean_sidereal_time_rad;
use super::site::{Detector, DetectorName};

/// Mean radius of the Earth in m (`LAL_REARTH_SI`), for the length check LAL makes.
const REARTH_SI: f64 = 6378136.6;

/// Where a source is and how it is oriented on the sky.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SkyPosition {
    /// Right ascension α in rad.
    pub ra_rad: f64,
    /// Declination δ in rad.
    pub dec_rad: f64,
    /// Polarisation angle ψ in rad.
    pub polarization_rad: f64,
}

impl SkyPosition {
    fn check(&self) -> Result<(), DetectorError> {
        for (which, value) in [("ra", self.ra_rad), ("dec", self.dec_rad), ("polarization", self.polarization_rad)] {
            if !value.is_finite() {
                return Err(DetectorError::NonFiniteAngle { which, value });
            }
        }
        Ok(())
    }
}

/// The sky part of an injection row (PyCBC's `ra`, `dec`, `polarization`, `tc`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SkyInjection {
    pub sky: SkyPosition,
    /// Geocentric GPS time of coalescence in s (PyCBC's `tc`).
    pub tc_gps_s: f64,
}

/// h₊, h× on one grid, the epoch given relative to the time of coalescence (as the library's
/// waveform generators return them: `TimeSeries::epoch_s`).
#[derive(Debug, Clone, Copy)]
pub struct Polarizations<'a> {
    pub h_plus: &'a [f64],
    pub h_cross: &'a [f64],
    /// Sample spacing in s.
    pub delta_t_s: f64,
    /// Time of the first sample relative to t_c, in s.
    pub epoch_s: f64,
}

/// A detector-frame strain series with its GPS start.
#[derive(Debug, Clone, PartialEq)]
pub struct DetectorStrain {
    pub detector: DetectorName,
    /// Strain samples (dimensionless).
    pub data: Vec<f64>,
    /// Sample spacing in s.
    pub delta_t_s: f64,
    /// GPS time of the first sample.
    pub start: GpsTime,
}

/// A uniform target grid: `length` samples from GPS `start`, `delta_t_s` apart.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetGrid {
    pub start: GpsTime,
    pub delta_t_s: f64,
    pub length: usize,
}

/// The same sample spacing up to rounding (1e-12 relative: 1/(1/Δt) may differ from Δt in the
/// last bit); anything more is a different rate, which is refused, not resampled.
fn same_delta_t(a_s: f64, b_s: f64) -> bool {
    (a_s - b_s).abs() <= 1e-12 * b_s.abs()
}

fn check_delta_t(delta_t_s: f64) -> Result<(), DetectorError> {
    if !(delta_t_s.is_finite() && delta_t_s > 0.0) {
        return Err(DetectorError::BadDeltaT { delta_t_s });
    }
    Ok(())
}

fn check_series(which: &'static str, x: &[f64]) -> Result<(), DetectorError> {
    if x.is_empty() {
        return Err(DetectorError::EmptySeries { which });
    }
    if let Some(index) = x.iter().position(|v| !v.is_finite()) {
        return Err(DetectorError::NonFinite { which, index });
    }
    Ok(())
}

/// Geocentric GPS start of h₊, h× whose epoch relative to t_c is `epoch_s`, as PyCBC forms it:
/// the epoch as a `LIGOTimeGPS` read back as a float64, plus t_c, converted with
/// `XLALGPSSetREAL8`.
pub fn geocentric_start(epoch_s: f64, tc_gps_s: f64) -> Result<GpsTime, DetectorError> {
    let epoch = GpsTime::from_seconds(epoch_s)?.to_seconds();
    GpsTime::from_seconds(epoch + tc_gps_s)
}

/// The beyond-long-wavelength kernel of LIGO-T1800394 as LALSimulation's `highfreq_kernel`.
fn highfreq_kernel(kernel: &mut [f64], residual: f64, welch_factor: f64, t_samples: f64, armcos: f64) {
    let half = (kernel.len() as i64 - 1) / 2;
    for (k, w) in kernel.iter_mut().enumerate() {
        let x = (k as i64 - half) as f64 + residual;
        let y = welch_factor * x;
        *w = if y.abs() < 1.0 {
            let si1 = sine_integral(std::f64::consts::PI * (x + t_samples * armcos));
            let si2 = sine_integral(std::f64::consts::PI * (x + t_samples));
            let si3 = sine_integral(std::f64::consts::PI * (x - t_samples));
            ((si2 - si1) / (t_samples * (1.0 - armcos)) + (si1 - si3) / (t_samples * (1.0 + armcos))) * (1.0 - y * y)
                / std::f64::consts::TAU
        } else {
            0.0
        };
    }
}

/// The strain in `detector` from h₊, h× whose first sample passes the geocentre at GPS
/// `geocentric_start` (`XLALSimDetectorStrainREAL8TimeSeries`; see the module docs, step 2).
/// The output has its own grid, on the sample lattice of the integer GPS second.
pub fn detector_strain(
    detector: &Detector,
    h_plus: &[f64],
    h_cross: &[f64],
    delta_t_s: f64,
    geocentric_start: GpsTime,
    sky: &SkyPosition,
) -> Result<DetectorStrain, DetectorError> {
    check_delta_t(delta_t_s)?;
    sky.check()?;
    check_series("h+", h_plus)?;
    check_series("hx", h_cross)?;
    if h_plus.len() != h_cross.len() {
        return Err(DetectorError::PolarizationLengthMismatch { n_plus: h_plus.len(), n_cross: h_cross.len() });
    }
    let (ra, dec, psi) = (sky.ra_rad, sky.dec_rad, sky.polarization_rad);
    let n = h_plus.len();
    let dt = delta_t_s;
    let arm_length_samples = (detector.x_arm_midpoint_m + detector.y_arm_midpoint_m) as f64 / (C_SI * dt);
    let kernel_length = 67 + 48 * (2.0 * arm_length_samples).round() as i64;
    let interval = {
        let r = (0.25 / dt).round();
        if r < 1.0 {
            1
        } else {
            r as usize
        }
    };
    let limit = i32::MAX as usize;
    if n as f64 + kernel_length as f64 + 2.0 * REARTH_SI / C_SI / dt >= limit as f64 {
        return Err(DetectorError::SeriesTooLong { n_samples: n, limit });
    }
    let delay = |t: GpsTime| detector.time_delay_from_earth_center_s(ra, dec, t);

    // output length: Doppler change of the delay plus the kernel's ringing
    let t_end = geocentric_start.add_seconds(n as f64 * dt)?;
    let d_delay = delay(geocentric_start)? - delay(t_end)?;
    let out_len = n as f64 + (kernel_length - 1) as f64 + (d_delay / dt).ceil() + (4.0 * arm_length_samples).round();
    let out_len = out_len.max(0.0) as usize;

    // output epoch: the input epoch delayed to the detector, less half the kernel, on the lattice
    let half = ((kernel_length - 1) / 2) as f64;
    let mut start = geocentric_start.add_seconds(delay(geocentric_start)? - half * dt)?;
    let (_, frac) = start.modf();
    start = start.add_seconds((frac / dt).round() * dt - frac)?;

    // arm signals on the input grid
    let mut xs = vec![0.0; n];
    let mut ys = vec![0.0; n];
    let mut parts = None;
    for i in 0..n {
        if i % interval == 0 {
            let t = geocentric_start.add_seconds(i as f64 * dt)?;
            parts = Some(detector.response_parts(ra, dec, psi, greenwich_mean_sidereal_time_rad(t)?));
        }
        let p = parts.expect("set at i = 0");
        xs[i] = p.x_arm.f_plus * h_plus[i] + p.x_arm.f_cross * h_cross[i];
        ys[i] = p.y_arm.f_plus * h_plus[i] + p.y_arm.f_cross * h_cross[i];
    }

    let kl = kernel_length as usize;
    let welch_factor = 1.0 / ((kernel_length as f64 - 1.0) / 2.0 + 1.0);
    let mut xi = CachedKernelInterpolator::new(kl).expect("kernel length ≥ 67");
    let mut yi = CachedKernelInterpolator::new(kl).expect("kernel length ≥ 67");
    let mut out = vec![0.0; out_len];
    let (mut geometric_delay, mut t_samples, mut xcos, mut ycos) = (0.0, 0.0, 0.0, 0.0);
    for (i, h) in out.iter_mut().enumerate() {
        let mut t = start.add_seconds(i as f64 * dt)?;
        if i % interval == 0 {
            geometric_delay = -delay(t)?;
            let p = detector.response_parts(ra, dec, psi, greenwich_mean_sidereal_time_rad(t)?);
            xcos = p.x_arm_cos;
            ycos = p.y_arm_cos;
            t_samples = p.arm_length_m / (C_SI * dt);
        }
        t = t.add_seconds(geometric_delay)?;
        let x = t.diff_s(geocentric_start) / dt;
        let vx = xi.eval(&xs, x, |k, r| highfreq_kernel(k, r, welch_factor, t_samples, xcos));
        let vy = yi.eval(&ys, x, |k, r| highfreq_kernel(k, r, welch_factor, t_samples, ycos));
        *h = vx.expect("finite index") + vy.expect("finite index");
    }
    Ok(DetectorStrain { detector: detector.name, data: out, delta_t_s: dt, start })
}

/// LAL's Tukey window (`XLALCreateTukeyREAL8Window`): cos² tapers over round(βL) samples in all.
fn lal_tukey_window(length: usize, beta: f64) -> Vec<f64> {
    let transition = (beta * length as f64).round() as usize;
    let mut w = vec![0.0; length];
    let y = |len: usize, i: usize| {
        let l = len as f64 - 1.0;
        if l > 0.0 {
            (2.0 * i as f64 - l) / l
        } else {
            0.0
        }
    };
    let mut i = 0;
    while i < transition.div_ceil(2).min(length) {
        let c = (std::f64::consts::FRAC_PI_2 * y(transition, i)).cos();
        w[i] = c * c;
        w[length - 1 - i] = c * c;
        i += 1;
    }
    while i < length.div_ceil(2) {
        w[i] = 1.0;
        w[length - 1 - i] = 1.0;
        i += 1;
    }
    w
}

/// Add `signal` into `target` (whose first sample is at GPS `target_start`, spacing
/// `target_delta_t_s`) as `XLALSimAddInjectionREAL8TimeSeries` with no response function: a
/// Fourier-domain shift when the signal starts more than 10⁻⁴ samples off the target's
/// lattice, then the add at the nearest sample. Samples outside the target are dropped.
pub fn add_injection(
    target: &mut [f64],
    target_start: GpsTime,
    target_delta_t_s: f64,
    signal: &DetectorStrain,
) -> Result<(), DetectorError> {
    check_delta_t(target_delta_t_s)?;
    if !same_delta_t(signal.delta_t_s, target_delta_t_s) {
        return Err(DetectorError::DeltaTMismatch { signal_s: signal.delta_t_s, target_s: target_delta_t_s });
    }
    let dt = target_delta_t_s;
    const NOOP_THRESHOLD: f64 = 1e-4; // samples
    const BUFFER: usize = 32768; // aperiodicity suppression padding
    let offset = signal.start.diff_s(target_start) / dt;
    let mut start_int = offset.trunc();
    let mut frac = offset - start_int;
    if frac < -0.5 {
        frac += 1.0;
        start_int -= 1.0;
    } else if frac > 0.5 {
        frac -= 1.0;
        start_int += 1.0;
    }
    let shifted;
    let (data, start): (&[f64], GpsTime) = if frac.abs() > NOOP_THRESHOLD {
        let len = signal.data.len();
        let n_fft = (len + 2 * BUFFER).next_power_of_two();
        let pad = (n_fft - len) / 2;
        start_int -= pad as f64;
        let mut buf = vec![0.0; n_fft];
        buf[pad..pad + len].copy_from_slice(&signal.data);
        let mut planner = RealFftPlanner::<f64>::new();
        let fwd = planner.plan_fft_forward(n_fft);
        let inv = planner.plan_fft_inverse(n_fft);
        let mut spec = fwd.make_output_vec();
        fwd.process(&mut buf, &mut spec).expect("lengths fixed at planning");
        let delta_f = 1.0 / (dt * n_fft as f64);
        for (k, c) in spec.iter_mut().enumerate() {
            let f = k as f64 * delta_f;
            *c *= Complex64::from_polar(1.0, -std::f64::consts::TAU * f * frac * dt);
        }
        spec[0] = Complex64::new(spec[0].norm(), 0.0);
        let last = spec.len() - 1;
        spec[last] = Complex64::new(spec[last].re, 0.0);
        inv.process(&mut spec, &mut buf).expect("lengths fixed at planning");
        let scale = 1.0 / n_fft as f64;
        let kept = n_fft - BUFFER;
        let window = lal_tukey_window(kept, (BUFFER - 2) as f64 / kept as f64);
        shifted =
            buf[BUFFER / 2..BUFFER / 2 + kept].iter().zip(&window).map(|(x, w)| x * scale * w).collect::<Vec<_>>();
        // the epoch set from the integer offset, then moved by the clip (XLALResizeREAL8TimeSeries)
        let start = target_start.add_seconds(start_int * dt)?.add_seconds((BUFFER / 2) as f64 * dt)?;
        (&shifted[..], start)
    } else {
        (&signal.data[..], signal.start)
    };
    // XLALAddREAL8TimeSeries: nearest-sample alignment
    let delta_epoch = start.diff_s(target_start);
    let (i0, j0) = if delta_epoch >= 0.0 {
        ((delta_epoch / dt + 0.5).floor() as usize, 0)
    } else {
        (0, (-delta_epoch / dt + 0.5).floor() as usize)
    };
    for (t, s) in target.iter_mut().skip(i0).zip(data.iter().skip(j0)) {
        *t += s;
    }
    Ok(())
}

impl SkyInjection {
    /// The strain in `detector` on the polarisations' own grid, as PyCBC's
    /// `make_strain_from_inj_object` returns it (steps 1–3 of the module docs): its start is on
    /// the sample lattice of the integer GPS second, after PyCBC's float64 round trip.
    pub fn project(&self, detector: DetectorName, pol: &Polarizations<'_>) -> Result<DetectorStrain, DetectorError> {
        let start = geocentric_start(pol.epoch_s, self.tc_gps_s)?;
        let mut s = detector_strain(&detector.detector(), pol.h_plus, pol.h_cross, pol.delta_t_s, start, &self.sky)?;
        s.start = s.start.through_f64()?;
        Ok(s)
    }

    /// The strain in `detector` on `grid`, zero where the signal is absent: what
    /// `InjectionSet.apply` adds to a zero series of that grid.
    pub fn strain_on_grid(
        &self,
        detector: DetectorName,
        pol: &Polarizations<'_>,
        grid: &TargetGrid,
    ) -> Result<Vec<f64>, DetectorError> {
        let mut out = vec![0.0; grid.length];
        self.add_to(detector, pol, &mut out, grid.start, grid.delta_t_s)?;
        Ok(out)
    }

    /// Add the strain in `detector` into `target` (first sample at GPS `target_start`), as
    /// `InjectionSet.apply` adds one injection into existing data.
    pub fn add_to(
        &self,
        detector: DetectorName,
        pol: &Polarizations<'_>,
        target: &mut [f64],
        target_start: GpsTime,
        target_delta_t_s: f64,
    ) -> Result<(), DetectorError> {
        check_delta_t(target_delta_t_s)?;
        if !same_delta_t(pol.delta_t_s, target_delta_t_s) {
            return Err(DetectorError::DeltaTMismatch { signal_s: pol.delta_t_s, target_s: target_delta_t_s });
        }
        let s = self.project(detector, pol)?;
        add_injection(target, target_start, target_delta_t_s, &s)
    }

    /// The strain in each of `detectors` on `grid`.
    pub fn strains_on_grid(
        &self,
        detectors: &[DetectorName],
        pol: &Polarizations<'_>,
        grid: &TargetGrid,
    ) -> Result<Vec<(DetectorName, Vec<f64>)>, DetectorError> {
        detectors.iter().map(|&d| Ok((d, self.strain_on_grid(d, pol, grid)?))).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tukey_window_matches_lal_shape() {
        let w = lal_tukey_window(11, 0.4);
        // transition round(4.4) = 4 samples: (4+1)/2 = 2 on each side
        assert_eq!(w.len(), 11);
        assert!(w[0] < 1e-30 && w[10] < 1e-30);
        assert!((w[1] - (std::f64::consts::FRAC_PI_2 * (2.0 - 3.0) / 3.0).cos().powi(2)).abs() < 1e-15);
        assert!(w[2..9].iter().all(|&x| x == 1.0));
    }

    #[test]
    fn bad_input_is_refused() {
        let sky = SkyPosition { ra_rad: 1.0, dec_rad: 0.2, polarization_rad: 0.3 };
        let d = DetectorName::H1.detector();
        let t = GpsTime::new(1e9 as i32, 0).unwrap();
        assert!(matches!(
            detector_strain(&d, &[1.0, 2.0], &[1.0], 1.0 / 2048.0, t, &sky),
            Err(DetectorError::PolarizationLengthMismatch { .. })
        ));
        assert!(matches!(detector_strain(&d, &[], &[], 1.0 / 2048.0, t, &sky), Err(DetectorError::EmptySeries { .. })));
        assert!(matches!(detector_strain(&d, &[1.0], &[1.0], 0.0, t, &sky), Err(DetectorError::BadDeltaT { .. })));
        let bad = SkyPosition { ra_rad: f64::NAN, ..sky };
        assert!(matches!(detector_strain(&d, &[1.0], &[1.0], 1.0, t, &bad), Err(DetectorError::NonFiniteAngle { .. })));
        let inj = SkyInjection { sky, tc_gps_s: 1e9 };
        let pol = Polarizations { h_plus: &[1.0; 8], h_cross: &[0.0; 8], delta_t_s: 1.0 / 2048.0, epoch_s: -0.004 };
        let grid = TargetGrid { start: t, delta_t_s: 1.0 / 4096.0, length: 16 };
        assert!(matches!(inj.strain_on_grid(DetectorName::L1, &pol, &grid), Err(DetectorError::DeltaTMismatch { .. })));
    }
}
