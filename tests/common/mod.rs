//! Helpers shared by the integration tests.
#![allow(dead_code)]

use fitfactor::series::{taper_end, taper_start, Taper, TimeSeries};
use num_complex::Complex64;

/// A chirp-like test signal: f(t) = f0 (1 − t/τ)^(−3/8) (the Newtonian frequency law), amplitude
/// ∝ f^(2/3), Planck-tapered at both ends, sampled at `sample_rate_hz` for `n` samples.
pub fn newtonian_chirp(f0_hz: f64, tau_s: f64, sample_rate_hz: f64, n: usize, f_stop_hz: f64) -> TimeSeries {
    let dt = 1.0 / sample_rate_hz;
    let mut data = Vec::with_capacity(n);
    let mut phase = 0.0;
    let mut last = 0;
    for j in 0..n {
        let t = j as f64 * dt;
        let f = if t < tau_s { f0_hz * (1.0 - t / tau_s).powf(-0.375) } else { f64::INFINITY };
        if f > f_stop_hz {
            data.push(0.0);
            continue;
        }
        phase += 2.0 * std::f64::consts::PI * f * dt;
        data.push((f / f0_hz).powf(2.0 / 3.0) * phase.cos());
        last = j;
    }
    taper_start(&mut data, (0.1 * sample_rate_hz) as usize, Taper::Planck);
    taper_end(&mut data[..=last], 16, Taper::Planck);
    TimeSeries::new(data, dt, 0.0).unwrap()
}

/// Apply a time shift t0 (s) and phase rotation φ0 to a one-sided series: ã e^{−2πi f t0 + iφ0}.
pub fn shift(data: &[Complex64], delta_f_hz: f64, t0_s: f64, phi0_rad: f64) -> Vec<Complex64> {
    data.iter()
        .enumerate()
        .map(|(k, c)| {
            c * Complex64::from_polar(1.0, -2.0 * std::f64::consts::PI * k as f64 * delta_f_hz * t0_s + phi0_rad)
        })
        .collect()
}

/// Deterministic pseudo-random numbers in [−1, 1) (SplitMix64), so tests need no RNG crate.
pub struct SplitMix(pub u64);
impl SplitMix {
    pub fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// Send SIGTERM to a running child and wait for it to exit, failing the test if that takes
/// longer than `limit` (a scheduler's grace period).
pub fn sigterm_and_wait(child: &mut std::process::Child, limit: std::time::Duration) -> std::process::ExitStatus {
    // SAFETY: a signal to our own, not yet reaped, child
    unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGTERM) };
    let sent = std::time::Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return s;
        }
        assert!(sent.elapsed() < limit, "no exit {limit:?} after SIGTERM");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}
