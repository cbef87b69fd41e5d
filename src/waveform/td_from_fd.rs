//! Frequency-domain models in the time domain, conditioned as LALSimulation conditions them
//! (`XLALSimInspiralTDFromFD`, which calls `XLALSimInspiralFD`; LALSimInspiral.c): the duration
//! bounds that size the segment, a Hann taper of h̃ between a start frequency somewhat below f_min
//! and f_min, a time shift that keeps the merger and ringdown from wrapping around, the inverse
//! FFT, and the trim to the expected chirp length.
//!
//! The output is the face-on complex strain h = h₊ − i h× of the (2,2) mode (h₊ and h× follow at any
//! inclination ι as ½(1 + cos²ι) Re h and −cos ι Im h). For a face-on (2,2) model
//! h̃×(f) = −i h̃₊(f) at f > 0, so h has only negative-frequency content and
//! h(t) = conj(2 ∫₀^∞ h̃₊(f) e^{2πift} df): one complex inverse FFT of the one-sided h̃₊.
//!
//! LAL's last step, the Butterworth high-pass at f_min (`XLALHighPassREAL8TimeSeries`, order 8,
//! attenuation 0.99), is not applied: its only use here is the axPhenomD merger, which keeps the
//! segment only from a frequency well above f_min on (see [`crate::waveform::axphenomd`]), where
//! the filter passes everything.

use std::f64::consts::PI;

use num_complex::Complex64;
use rustfft::FftPlanner;

use super::params::{eta, total_mass, Approximant, BinaryParams};
use super::quasicircular::QuasiCircularGenerator;
use crate::constants::MTSUN_SI;
use crate::error::WaveformError;
use crate::input;
use crate::series::{Band, FdGrid};

/// Working memory per sample of the segment, bytes: h̃₊ and h̃× as generated (complex, half length),
/// the complex inverse-FFT buffer and its scratch, and the kept face-on series (twice for the
/// axPhenomD fit). An estimate for the up-front size check.
pub const TD_FROM_FD_BYTES_PER_SAMPLE: u64 = 128;

/// Fraction of the chirp time added before f_min for the taper (`extra_time_fraction` of
/// `XLALSimInspiralTDFromFD`).
pub const EXTRA_TIME_FRACTION: f64 = 0.1;
/// Cycles at f_min added against wrap-around (`extra_cycles` of `XLALSimInspiralTDFromFD`).
pub const EXTRA_CYCLES: f64 = 3.0;

/// Upper bound on the time from GW frequency `f_hz` to coalescence, in s
/// (`XLALSimInspiralChirpTimeBound`): the 2PN TaylorT2 time with the 1.5PN spin-orbit term bounded
/// by (226/15)χ, χ the larger |χ_i|: τ = (5M/(256η)) v⁻⁸ [1 + c₂v² + c₃v³ + c₄v⁴], v = (πMf)^{1/3},
/// c₂ = 743/252 + 11η/3, c₄ = 3058673/508032 + 5429η/504 + 617η²/72 (the 2PN TaylorT2 time to
/// coalescence, Blanchet, Living Rev. Relativ. 17, 2 (2014); Poisson & Will 1995 for the spin term).
pub fn chirp_time_bound_s(f_hz: f64, mass1_msun: f64, mass2_msun: f64, spin1z: f64, spin2z: f64) -> f64 {
    let m_s = total_mass(mass1_msun, mass2_msun) * MTSUN_SI;
    let eta = eta(mass1_msun, mass2_msun);
    let chi = if spin1z.abs() > spin2z.abs() { spin1z.abs() } else { spin2z.abs() };
    let c0 = 5.0 * m_s / (256.0 * eta);
    let c2 = 743.0 / 252.0 + 11.0 * eta / 3.0;
    let c3 = 226.0 / 15.0 * chi;
    let c4 = 3058673.0 / 508032.0 + 5429.0 / 504.0 * eta + 617.0 / 72.0 * eta * eta;
    let v = (PI * m_s * f_hz).cbrt();
    c0 * v.powi(-8) * (1.0 + (c2 + (c3 + c4 * v) * v) * v * v)
}

/// Upper bound on the plunge and merger time, in s (`XLALSimInspiralMergeTimeBound`): one orbit at
/// r = 9M, 2πr/v with v = (M/r)^{1/2}.
pub fn merge_time_bound_s(mass1_msun: f64, mass2_msun: f64) -> f64 {
    let m_s = total_mass(mass1_msun, mass2_msun) * MTSUN_SI;
    let r = 9.0 * m_s;
    2.0 * PI * r / (m_s / r).sqrt()
}

/// Upper bound on the final black hole's spin (`XLALSimInspiralFinalBlackHoleSpinUpperBound`):
/// 0.686 + 0.15(χ₁ + χ₂), at least each |χ_i|, at most 0.998.
pub fn final_spin_upper_bound(spin1z: f64, spin2z: f64) -> f64 {
    (0.686 + 0.15 * (spin1z + spin2z)).max(spin1z.abs()).max(spin2z.abs()).min(0.998)
}

/// Upper bound on the ringdown time, in s (`XLALSimInspiralRingdownTimeBound`): 11 e-folds of the
/// fundamental quasi-normal mode, τ = 2Q/ω with Mω = 1.5251 − 1.1568(1 − s)^{0.1292} and
/// Q = 0.7 + 1.4187(1 − s)^{−0.4990} (Berti, Cardoso & Will 2006, Table VIII, l = m = 2 fit;
/// Echeverria 1989, Eq. 2.7).
pub fn ringdown_time_bound_s(total_mass_msun: f64, final_spin: f64) -> f64 {
    let omega = (1.5251 - 1.1568 * (1.0 - final_spin).powf(0.1292)) / (total_mass_msun * MTSUN_SI);
    let q = 0.7 + 1.4187 * (1.0 - final_spin).powf(-0.4990);
    11.0 * 2.0 * q / omega
}

/// Lower bound on the GW frequency a chirp of duration `tchirp_s` starts from, in Hz
/// (`XLALSimInspiralChirpStartFrequencyBound`): the Newtonian f = (1/(8πM))(5M/(η τ))^{3/8}.
pub fn chirp_start_frequency_bound_hz(tchirp_s: f64, mass1_msun: f64, mass2_msun: f64) -> f64 {
    let m_s = total_mass(mass1_msun, mass2_msun) * MTSUN_SI;
    let eta = eta(mass1_msun, mass2_msun);
    (5.0 * m_s / (eta * tchirp_s)).powf(3.0 / 8.0) / (8.0 * PI * m_s)
}

/// The lowest Kerr ISCO GW frequency 1/(9^{3/2} π M), in Hz: `XLALSimInspiralTDFromFD` lowers
/// f_min to it when f_min lies above.
pub fn lowest_kerr_isco_frequency_hz(total_mass_msun: f64) -> f64 {
    1.0 / (9.0_f64.powf(1.5) * PI * total_mass_msun * MTSUN_SI)
}

/// A face-on complex (2,2) strain h = h₊ − i h× on a uniform grid: sample k is at
/// `epoch_s + k·delta_t_s`, with t = 0 where the model puts its coalescence (for IMRPhenomD, close
/// to the peak of |h|).
#[derive(Debug, Clone, PartialEq)]
pub struct FaceOnSeries {
    /// h₊ − i h× (strain) at ι = 0.
    pub h: Vec<Complex64>,
    /// Sample spacing, s.
    pub delta_t_s: f64,
    /// Time of sample 0, s.
    pub epoch_s: f64,
}

impl FaceOnSeries {
    /// Time of sample k, s.
    pub fn time_s(&self, k: usize) -> f64 {
        self.epoch_s + k as f64 * self.delta_t_s
    }
}

/// The segment sizes of `XLALSimInspiralTDFromFD` for a binary from `f_min_hz`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TdFromFdPlan {
    /// f_min after lowering it to the lowest Kerr ISCO frequency where it was above, Hz.
    pub f_min_hz: f64,
    /// Start frequency of the generated h̃ (taper from it to f_min), Hz.
    pub f_start_hz: f64,
    /// Chirp time bound from `f_start_hz`, s (TDFromFD's revised estimate).
    pub tchirp_s: f64,
    /// Merger and ringdown time bound, s.
    pub tmerge_s: f64,
    /// Extra time, `EXTRA_CYCLES`/f_min, s.
    pub textra_s: f64,
    /// Samples of the inverse FFT: the power of two strictly above round((tchirp + tmerge +
    /// 2 textra)/Δt), as LAL rounds it.
    pub n_fft: usize,
}

impl TdFromFdPlan {
    /// The plan for `p` (masses and spins) from `f_min_hz` at `sample_rate_hz`, refused when a
    /// parameter is not positive and finite or the segment would not fit in memory.
    pub fn new(p: &BinaryParams, f_min_hz: f64, sample_rate_hz: f64) -> Result<Self, WaveformError> {
        input::positive("f_min (Hz)", f_min_hz)?;
        input::positive("sample_rate (Hz)", sample_rate_hz)?;
        let f_min_hz = f_min_hz.min(lowest_kerr_isco_frequency_hz(total_mass(p.mass1, p.mass2)));
        let tchirp_min = chirp_time_bound_s(f_min_hz, p.mass1, p.mass2, p.spin1z, p.spin2z);
        let s = final_spin_upper_bound(p.spin1z, p.spin2z);
        let tmerge_s = merge_time_bound_s(p.mass1, p.mass2) + ringdown_time_bound_s(total_mass(p.mass1, p.mass2), s);
        let textra_s = EXTRA_CYCLES / f_min_hz;
        // the start frequency of the taper (XLALSimInspiralFD's), and the chirp time from it
        let f_start_hz = chirp_start_frequency_bound_hz((1.0 + EXTRA_TIME_FRACTION) * tchirp_min, p.mass1, p.mass2);
        let tchirp_s = chirp_time_bound_s(f_start_hz, p.mass1, p.mass2, p.spin1z, p.spin2z);
        let samples = ((tchirp_s + tmerge_s + 2.0 * textra_s) * sample_rate_hz).round();
        // LAL's frexp/ldexp: the power of two strictly above the length (an exact power doubles)
        let n = if samples < (1u64 << 60) as f64 { (samples as usize + 1).next_power_of_two() } else { 1usize << 61 };
        input::check_memory(
            format_args!("a time-domain segment of {n} samples from {f_min_hz} Hz"),
            n as u128,
            TD_FROM_FD_BYTES_PER_SAMPLE,
            "; raise the frequency",
        )?;
        let n_fft = n.max(2);
        Ok(Self { f_min_hz, f_start_hz, tchirp_s, tmerge_s, textra_s, n_fft })
    }
}

/// `approximant` (IMRPhenomD, IMRPhenomXAS or TaylorF2; face-on, (2,2)) in the time domain from
/// `f_min_hz` at `sample_rate_hz`, conditioned as `XLALSimInspiralTDFromFD` does (module
/// documentation), shifted by `delay_s`: sample k holds h(epoch + k Δt + `delay_s`), the delay
/// applied exactly to the band-limited signal (a phase e^{2πif·delay} on h̃₊).
pub fn face_on_time_domain(
    approximant: Approximant,
    p: &BinaryParams,
    f_min_hz: f64,
    sample_rate_hz: f64,
    delay_s: f64,
) -> Result<FaceOnSeries, WaveformError> {
    let plan = TdFromFdPlan::new(p, f_min_hz, sample_rate_hz)?;
    let n = plan.n_fft;
    let dt = 1.0 / sample_rate_hz;
    let df = sample_rate_hz / n as f64;
    let n_bins = n / 2 + 1;
    let k0 = (plan.f_start_hz / df).round() as usize;
    let k1 = (plan.f_min_hz / df).round() as usize;
    if k0 == 0 || k0 >= n_bins - 1 {
        return Err(WaveformError::Invalid {
            model: approximant.name(),
            message: format!(
                "start frequency {} Hz outside the segment's band (Δf {df} Hz, Nyquist {} Hz)",
                plan.f_start_hz,
                sample_rate_hz / 2.0
            ),
        });
    }
    let grid = FdGrid::new(df, n_bins, Band { k_lower: k0, k_upper: n_bins - 1 })?;
    let mut q = p.clone();
    q.f_lower = plan.f_start_hz;
    q.inclination = 0.0;
    // f_ref passes through as the caller gave it (LAL: 0 means the model's own start frequency,
    // here f_start)
    let generator = QuasiCircularGenerator::new(approximant, &grid)?;
    let (hp, _) = generator.generate_full(&q)?;
    // LAL: Hann taper between f_start and f_min; zero below f_start and at Nyquist; the shift
    // t_shift = round(t_merge/Δt)Δt (XLALSimInspiralFD) + round(t_extra/Δt)Δt (TDFromFD) moves the
    // merger and ringdown before the segment's end, so nothing wraps around.
    let tshift = (plan.tmerge_s / dt).round() * dt + (plan.textra_s / dt).round() * dt;
    let mut z = vec![Complex64::new(0.0, 0.0); n];
    for (k, hk) in hp.data.iter().enumerate().take(n_bins - 1).skip(k0) {
        let w = if k < k1 { 0.5 - 0.5 * (PI * (k - k0) as f64 / (k1 - k0) as f64).cos() } else { 1.0 };
        let f = k as f64 * df;
        z[k] = 2.0 * df * w * hk * Complex64::from_polar(1.0, 2.0 * PI * f * (tshift + delay_s));
    }
    FftPlanner::<f64>::new().plan_fft_inverse(n).process(&mut z);
    // Sample m now holds the model's time (m − n)Δt + t_shift; the last t_extra of the segment is
    // after the ringdown bound and is cut, as is everything before the expected chirp length
    // tchirp(f_start) + tmerge.
    let chirplen = (((plan.tchirp_s + plan.tmerge_s) / dt).round() as usize).min(n);
    let end = n - (plan.textra_s / dt).round() as usize;
    let begin = end.saturating_sub(chirplen);
    let h: Vec<Complex64> = z[begin..end].iter().map(|v| v.conj()).collect();
    let epoch_s = (begin as f64 - n as f64) * dt + tshift;
    Ok(FaceOnSeries { h, delta_t_s: dt, epoch_s })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn duration_bounds_are_ordered_and_scale_with_mass() {
        // A 10+10 binary from 15 Hz: the 2PN chirp time bound exceeds the Newtonian one, the merger
        // bound is one r = 9M orbit (2π·27 M), the ringdown 11 e-folds of τ_QNM.
        let t = chirp_time_bound_s(15.0, 10.0, 10.0, 0.0, 0.0);
        let t0 = super::super::conditioning::newtonian_chirp_time_s(10.0, 10.0, 15.0);
        assert!(t > t0 && t < 1.3 * t0, "{t} vs {t0}");
        let m_s = 20.0 * MTSUN_SI;
        assert!((merge_time_bound_s(10.0, 10.0) / (2.0 * PI * 27.0 * m_s) - 1.0).abs() < 1e-12);
        assert!((ringdown_time_bound_s(40.0, 0.7) / ringdown_time_bound_s(20.0, 0.7) - 2.0).abs() < 1e-12);
        // the start-frequency bound inverts the Newtonian chirp time
        let tn = super::super::conditioning::newtonian_chirp_time_s(10.0, 10.0, 15.0);
        assert!((chirp_start_frequency_bound_hz(tn, 10.0, 10.0) / 15.0 - 1.0).abs() < 1e-12);
        assert_eq!(final_spin_upper_bound(0.0, 0.0), 0.686);
        assert_eq!(final_spin_upper_bound(0.99, 0.99), 0.99);
        assert_eq!(final_spin_upper_bound(0.999, 0.999), 0.998);
    }

    #[test]
    fn time_domain_phenomd_is_a_chirp_ending_in_a_ringdown() {
        let p = BinaryParams::new(20.0, 10.0);
        let s = face_on_time_domain(Approximant::IMRPhenomD, &p, 30.0, 4096.0, 0.0).unwrap();
        let peak = (0..s.h.len()).max_by(|&a, &b| s.h[a].norm().total_cmp(&s.h[b].norm())).unwrap();
        // the peak of |h| close to t = 0 (IMRPhenomD's time convention)
        assert!(s.time_s(peak).abs() < 5e-3, "peak at {} s", s.time_s(peak));
        // the phase −arg h increases (h ∝ e^{−iΦ}), before and after the peak
        for k in [peak / 2, peak - 10, peak + 10] {
            let dphi = -(s.h[k + 1] / s.h[k]).arg();
            assert!(dphi > 0.0, "sample {k}: {dphi}");
        }
        // a delay of 3 samples is the same as a shift by 3 samples
        let d = face_on_time_domain(Approximant::IMRPhenomD, &p, 30.0, 4096.0, 3.0 / 4096.0).unwrap();
        let scale = s.h[peak].norm();
        for k in [peak - 400, peak - 3, peak + 20] {
            assert!((d.h[k] - s.h[k + 3]).norm() < 1e-6 * scale, "{k}");
        }
    }
}
