//! From any approximant to the filter's frequency grid: the one place where time-domain models are
//! tapered and Fourier transformed, frequency-domain models are evaluated on the band bins, and the
//! polarisations are combined into the detector strain H = F₊h₊ + F×h× (Huerta et al. 2017 Eq. strain).

use num_complex::Complex64;

use crate::constants::MTSUN_SI;
use crate::detector::AntennaPattern;
use crate::error::WaveformError;
use crate::input::{self, InputError};
use crate::series::{taper_start, ForwardFft, Taper, TimeSeries};

use super::ax::imr::{ax_waveform, AxImrOptions};
use super::ax::AxParams;
use super::axphenomd::axphenomd_waveform;
use super::params::{eta, total_mass, Approximant, BinaryParams};
use super::quasicircular::{FdGrid, QuasiCircularGenerator};
use super::taylort4::{taylort4_polarizations, TaylorT4Params};

/// Leading-order (Newtonian) time to coalescence from GW frequency f, in s:
/// τ₀ = 5/(256 π f η) (π M_s f)^{−5/3} (Sathyaprakash & Dhurandhar 1991, Eq. 3.3 at 0PN).
pub fn newtonian_chirp_time_s(mass1_msun: f64, mass2_msun: f64, f_hz: f64) -> f64 {
    let m_s = total_mass(mass1_msun, mass2_msun) * MTSUN_SI;
    let eta = eta(mass1_msun, mass2_msun);
    5.0 / (256.0 * std::f64::consts::PI * f_hz * eta) * (std::f64::consts::PI * m_s * f_hz).powf(-5.0 / 3.0)
}

/// The default sample rate of every analysis grid (banks, scans, matches, waveforms), Hz: the
/// paper's 8192 Hz (Nyquist 4096 Hz). Campaign presets that trade the top of the band for speed
/// give 4096 Hz explicitly (above 2048 Hz the ZDHP noise and the amplitude of BBH/NSBH signals
/// change matches by < 1e-4).
pub const DEFAULT_SAMPLE_RATE_HZ: f64 = 8192.0;

/// The analysis grid for signals lasting up to `duration_s` (plus a 25 % and 2 s margin for the
/// merger, ringdown and taper), sampled at `sample_rate_hz`: a power-of-two length N, Δf = 1/(NΔt),
/// one-sided length N/2 + 1.
///
/// Refused (before anything is allocated) when the duration or rate is not positive and finite, or
/// when the grid's working set, about [`ANALYSIS_GRID_BYTES_PER_SAMPLE`] bytes per sample, exceeds
/// the available memory (a very low f_lower or mass, or a very high sample rate).
pub fn analysis_grid(duration_s: f64, sample_rate_hz: f64) -> Result<(f64, usize), InputError> {
    input::positive("signal duration (s)", duration_s)?;
    input::positive("sample_rate (Hz)", sample_rate_hz)?;
    let seconds = analysis_segment_s(duration_s);
    let samples = (seconds * sample_rate_hz).ceil();
    // 2^62 samples: beyond any memory, and the largest power of two a usize can hold safely
    let n = if samples < (1u64 << 62) as f64 { (samples as usize).next_power_of_two() } else { 1usize << 62 };
    grid_of_length(
        n,
        sample_rate_hz,
        format_args!("an analysis grid of {n} samples for a {duration_s:.3e} s signal at {sample_rate_hz} Hz"),
    )
}

/// The length in s an analysis grid needs for waveforms of `duration_s`: 1.25 × the duration + 2 s
/// (room for the merger, ringdown and tapers, so that nothing wraps around the segment), at least
/// 1 s.
pub fn analysis_segment_s(duration_s: f64) -> f64 {
    (1.25 * duration_s + 2.0).max(1.0)
}

/// The analysis grid with frequency spacing `delta_f_hz` (one that [`analysis_grid`] chose, e.g.
/// recorded by a scan): sample_rate/Δf must be a power of two.
pub fn analysis_grid_of_spacing(delta_f_hz: f64, sample_rate_hz: f64) -> Result<(f64, usize), InputError> {
    input::positive("delta_f (Hz)", delta_f_hz)?;
    input::positive("sample_rate (Hz)", sample_rate_hz)?;
    let ratio = sample_rate_hz / delta_f_hz;
    let n = ratio.round();
    let power_of_two = n >= 2.0 && n < (1u64 << 62) as f64 && (n as u64).is_power_of_two();
    if !(power_of_two && (ratio - n).abs() <= 1e-9 * n) {
        return Err(InputError::invalid(
            "delta_f (Hz)",
            delta_f_hz,
            format!("sample_rate/delta_f = {ratio} is not a power of two (the length of every analysis grid)"),
        ));
    }
    let n = n as usize;
    grid_of_length(n, sample_rate_hz, format_args!("an analysis grid of {n} samples (delta_f = {delta_f_hz} Hz)"))
}

/// (Δf, bins) of the grid of `n` time samples, after checking its memory.
fn grid_of_length(n: usize, sample_rate_hz: f64, what: std::fmt::Arguments<'_>) -> Result<(f64, usize), InputError> {
    input::check_memory(
        what,
        n as u128,
        ANALYSIS_GRID_BYTES_PER_SAMPLE,
        "; raise f_lower or the masses, or lower the sample rate",
    )?;
    Ok((sample_rate_hz / n as f64, n / 2 + 1))
}

/// Working memory of one analysis grid per time sample, bytes: the PSD weights, the whitened
/// signal, a template and its inverse-FFT buffers per worker (complex f64, about a dozen arrays of
/// N/2 + 1 bins). An estimate for the up-front size check, not an accounting.
pub const ANALYSIS_GRID_BYTES_PER_SAMPLE: u64 = 96;

/// Taper length used on the abrupt start of time-domain signals: a Planck edge over the first
/// 0.25 s (or a tenth of the signal when shorter). Quasi-circular signals at f_lower ≥ 10 Hz spend
/// ≥ 2 cycles in it; the start is below f_lower, where the filter does not look.
pub fn start_taper_samples(n_samples: usize, sample_rate_hz: f64) -> usize {
    ((0.25 * sample_rate_hz) as usize).min(n_samples / 10)
}

/// Detector strain of a time-domain model on the band bins of `grid`: H = F₊h₊ + F×h×, Planck-
/// tapered at its start, zero-padded to 2(n_bins − 1) samples, Fourier transformed.
pub fn time_domain_to_band(
    hp: &TimeSeries,
    hc: &TimeSeries,
    antenna: AntennaPattern,
    grid: &FdGrid,
) -> Result<Vec<Complex64>, WaveformError> {
    let mut h = antenna.strain(&hp.data, &hc.data);
    let n_taper = start_taper_samples(h.len(), hp.sample_rate_hz());
    taper_start(&mut h, n_taper, Taper::Planck);
    let n_fft = 2 * (grid.n_bins - 1);
    let ts = TimeSeries::new(h, hp.delta_t_s, hp.epoch_s)?;
    let mut fft = ForwardFft::new(n_fft, hp.delta_t_s)?;
    if (fft.delta_f_hz() - grid.delta_f_hz).abs() > 1e-9 * grid.delta_f_hz {
        return Err(WaveformError::Invalid {
            model: "conditioning",
            message: format!(
                "sample rate {} Hz and grid Δf {} Hz need {} samples, not {n_fft}",
                hp.sample_rate_hz(),
                grid.delta_f_hz,
                1.0 / (grid.delta_f_hz * hp.delta_t_s)
            ),
        });
    }
    let fs = fft.transform(&ts)?;
    Ok(fs.data[grid.band.range()].to_vec())
}

/// The detector strain h̃ of any approximant on the band bins of `grid` (time-domain models sampled
/// at 2(n_bins − 1)Δf = the grid's sample rate).
pub fn strain_band(
    approximant: Approximant,
    p: &BinaryParams,
    grid: &FdGrid,
    antenna: AntennaPattern,
) -> Result<Vec<Complex64>, WaveformError> {
    let sample_rate = 2.0 * (grid.n_bins - 1) as f64 * grid.delta_f_hz;
    match approximant {
        Approximant::IMRPhenomD | Approximant::IMRPhenomXAS | Approximant::TaylorF2 => {
            let generator = QuasiCircularGenerator::new(approximant, grid)?;
            let n = grid.band.len();
            let mut hp = vec![Complex64::new(0.0, 0.0); n];
            let mut hc = vec![Complex64::new(0.0, 0.0); n];
            generator.generate_band(p, &mut hp, &mut hc)?;
            Ok(antenna.strain(&hp, &hc))
        }
        Approximant::TaylorT4 => {
            let (hp, hc) = taylort4_polarizations(&taylort4_params(p, 1.0 / sample_rate)?)?;
            time_domain_to_band(&hp, &hc, antenna, grid)
        }
        Approximant::Ax => {
            let w = ax_waveform(&ax_params(p, sample_rate)?, &AxImrOptions::default())?;
            time_domain_to_band(&w.hplus, &w.hcross, antenna, grid)
        }
        Approximant::AxPhenomD => {
            let w = axphenomd_waveform(&ax_params(p, sample_rate)?)?;
            time_domain_to_band(&w.hplus, &w.hcross, antenna, grid)
        }
    }
}

/// Check `p` against `approximant`'s validity range (and what the model cannot represent: spins of
/// a non-spinning model, eccentricity of a quasi-circular one) without generating anything, so a
/// refused parameter costs no grid or evolution.
pub fn check_params(approximant: Approximant, p: &BinaryParams, sample_rate_hz: f64) -> Result<(), WaveformError> {
    p.check_supported_by(approximant)?;
    match approximant {
        Approximant::IMRPhenomD | Approximant::IMRPhenomXAS | Approximant::TaylorF2 => {
            super::quasicircular::validate(approximant, p)
        }
        Approximant::TaylorT4 => super::taylort4::validate_params(&taylort4_params(p, 1.0 / sample_rate_hz)?),
        Approximant::Ax => super::ax::inspiral::validate_params(&ax_params(p, sample_rate_hz)?).map(|_| ()),
        Approximant::AxPhenomD => {
            super::ax::inspiral::validate_params(&super::axphenomd::inspiral_params(&ax_params(p, sample_rate_hz)?))?;
            super::axphenomd::check_merger_params(p)
        }
    }
}

/// ax-model parameters (of ax and of axPhenomD's inspiral) from the shared parameter set (defaults for everything the set does not
/// name: corrected ė, 6PN quasi-circular terms, default tolerance). Spins are refused: the model
/// is non-spinning.
pub fn ax_params(p: &BinaryParams, sample_rate_hz: f64) -> Result<AxParams, WaveformError> {
    p.check_supported_by(Approximant::Ax)?;
    let mut a = AxParams::new(p.mass1, p.mass2, p.eccentricity);
    a.f_ecc_hz = p.f_ecc;
    a.mean_anomaly_rad = p.mean_per_ano;
    a.f_lower_hz = p.f_lower;
    a.sample_rate_hz = sample_rate_hz;
    a.distance_mpc = p.distance;
    a.inclination_rad = p.inclination;
    a.coa_phase_rad = p.coa_phase;
    Ok(a)
}

/// TaylorT4 parameters from the shared parameter set (restricted amplitude, 3.5PN phase). Spins
/// and eccentricity are refused: the model is non-spinning and quasi-circular.
pub fn taylort4_params(p: &BinaryParams, delta_t_s: f64) -> Result<TaylorT4Params, WaveformError> {
    p.check_supported_by(Approximant::TaylorT4)?;
    let mut t = TaylorT4Params::new(p.mass1, p.mass2, p.f_lower, delta_t_s);
    t.distance_mpc = p.distance;
    t.inclination_rad = p.inclination;
    t.coa_phase_rad = p.coa_phase;
    t.f_ref_hz = p.f_ref;
    Ok(t)
}

/// Rough duration in s of a signal from f_lower (Newtonian chirp time; for eccentric signals the
/// quasi-circular value, an upper bound since eccentricity shortens the inspiral).
pub fn duration_estimate_s(p: &BinaryParams) -> f64 {
    newtonian_chirp_time_s(p.mass1, p.mass2, p.f_lower.min(if p.f_ecc > 0.0 { p.f_ecc } else { p.f_lower }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chirp_time_of_a_binary_neutron_star() {
        // 1.4 + 1.4 from 40 Hz: τ₀ ≈ 25 s (LAL's TaylorT4 waveform for this binary
        // lasts 25.38 s, the Newtonian estimate a little more)
        let t = newtonian_chirp_time_s(1.4, 1.4, 40.0);
        assert!((t - 25.0).abs() < 1.5, "{t}");
    }

    #[test]
    fn analysis_grid_is_a_power_of_two() {
        let (df, n_bins) = analysis_grid(40.0, 8192.0).unwrap();
        let n = 2 * (n_bins - 1);
        assert!(n.is_power_of_two() && n as f64 / 8192.0 >= 52.0);
        assert!((df * n as f64 - 8192.0).abs() < 1e-9);
    }
}
