//! The single-precision screen: the overlap of [`super::SignalFilter`] (Huerta et al. 2017
//! Eq. over, maximised over t_c by an inverse FFT and a parabola between lags) computed with the
//! whitened signal, the product and the inverse FFT in complex64, as PyCBC's matched filter
//! (`pycbc.filter.matched_filter` on complex64 series) computes it.
//!
//! What stays in f64: the template the generator writes (so a generator is unchanged), the
//! product of each template bin with the signal before it is rounded to f32, σ_a² of the template
//! (the same bits as the f64 path), and the parabola through the three f32 samples around the
//! peak. The value is approximate — [`SCREEN_OVERLAP_TOLERANCE`] — and is meant for ranking
//! templates only; every reported overlap comes from the f64 filter
//! ([`super::SignalFilter::overlap_band`] with [`super::PeakRefinement::Exact`]).
//!
//! Range: the f32 product is scaled by a power of two 2^−e with 2^e ≈ σ_a (kept from the previous
//! template, the pass redone when a template's σ_a is more than 2^20 away), so |z| ≲ 1 and neither
//! the product nor |z|² leaves f32's normal range whatever the template's units; a power of two
//! scales exactly, so the result does not depend on it.

use std::sync::Arc;

use num_complex::{Complex32, Complex64};
use rustfft::Fft;

use super::{kernels, parabolic_peak, NoiseWeighting, Overlap};
use crate::error::FilterError;

/// Bound on |overlap_screen − overlap_f64 quadratic| (both with the parabolic peak), measured on
/// IMRPhenomD templates against IMRPhenomD and TaylorF2 signals (ZDHP PSD, 15 Hz, 4096 and
/// 8192 Hz, `tests/screen_f32.rs`, worst measured 9.7e-8 over 200 template–signal pairs, n_fft 2^14 … 2^20):
/// the rounding of the product and of the inverse FFT to f32
/// (unit roundoff 6e-8, grown ~log₂ n_fft through the transform) and of the signal.
pub const SCREEN_OVERLAP_TOLERANCE: f64 = 1e-5;

/// One signal, whitened and normalised once, filtered in single precision: the screening stage
/// of a scan. The same calls as [`super::SignalFilter`]'s slot API: the generator writes the
/// template (complex128, band bins) into [`Self::template_slot`], then [`Self::overlap_slot`].
///
/// Clone it per thread (rayon `map_init`): clones share the signal and the FFT plan and own their
/// scratch buffers.
pub struct ScreenFilter {
    weighting: Arc<NoiseWeighting>,
    ifft: Arc<dyn Fft<f32>>,
    /// f32(4 Δf s̃_k/(S_k σ_s)) on the band bins.
    signal_weighted: Arc<Vec<Complex32>>,
    sigma_sq_signal: f64,
    /// The template on the band bins, as the generator writes it.
    template: Vec<Complex64>,
    /// The inverse FFT's input (the product on the band, zero outside); the out-of-place
    /// transform uses it as workspace.
    input: Vec<Complex32>,
    /// The inverse FFT's output: z(t_j), unnormalised.
    lags: Vec<Complex32>,
    scratch: Vec<Complex32>,
    /// 2^−e, the product's scale (≈ 1/σ_a of the last template).
    scale: f64,
}

impl Clone for ScreenFilter {
    fn clone(&self) -> Self {
        let zero = Complex32::new(0.0, 0.0);
        Self {
            weighting: self.weighting.clone(),
            ifft: self.ifft.clone(),
            signal_weighted: self.signal_weighted.clone(),
            sigma_sq_signal: self.sigma_sq_signal,
            template: vec![Complex64::new(0.0, 0.0); self.template.len()],
            input: vec![zero; self.input.len()],
            lags: vec![zero; self.lags.len()],
            scratch: vec![zero; self.scratch.len()],
            scale: self.scale,
        }
    }
}

impl ScreenFilter {
    /// From the f64 whitened signal on the band bins (rounded here to complex64), its σ_s², and
    /// an f32 inverse-FFT plan of the f64 filter's length.
    pub(super) fn new(
        weighting: Arc<NoiseWeighting>,
        ifft: Arc<dyn Fft<f32>>,
        signal_weighted: &[Complex64],
        sigma_sq_signal: f64,
    ) -> Result<Self, FilterError> {
        let signal: Vec<Complex32> = signal_weighted.iter().map(|s| Complex32::new(s.re as f32, s.im as f32)).collect();
        if let Some(index) = signal.iter().position(|c| !(c.re.is_finite() && c.im.is_finite())) {
            return Err(FilterError::NonFinite {
                which: "signal (single precision)",
                index: index + weighting.band.k_lower,
            });
        }
        let n_fft = ifft.len();
        let zero = Complex32::new(0.0, 0.0);
        Ok(Self {
            template: vec![Complex64::new(0.0, 0.0); weighting.band.len()],
            input: vec![zero; n_fft],
            lags: vec![zero; n_fft],
            scratch: vec![zero; ifft.get_outofplace_scratch_len()],
            weighting,
            ifft,
            signal_weighted: Arc::new(signal),
            sigma_sq_signal,
            scale: 1.0,
        })
    }

    pub fn weighting(&self) -> &NoiseWeighting {
        &self.weighting
    }

    /// σ² of the signal, (s|s) (f64).
    pub fn sigma_sq_signal(&self) -> f64 {
        self.sigma_sq_signal
    }

    /// Inverse-FFT length (the f64 filter's).
    pub fn n_fft(&self) -> usize {
        self.lags.len()
    }

    /// Lag spacing of z(t) in s.
    pub fn lag_spacing_s(&self) -> f64 {
        1.0 / (self.n_fft() as f64 * self.weighting.delta_f_hz)
    }

    /// The band bins a template generator writes the template into (complex128, as for
    /// [`super::SignalFilter::template_slot`]); then call [`Self::overlap_slot`].
    pub fn template_slot(&mut self) -> &mut [Complex64] {
        &mut self.template
    }

    /// The approximate overlap (parabolic peak, within [`SCREEN_OVERLAP_TOLERANCE`] of the f64
    /// filter's [`super::PeakRefinement::Quadratic`] value) of the template in
    /// [`Self::template_slot`], for ranking: the fused f64 × f32 → f32 product with the template's
    /// σ² in f64, the f32 inverse FFT, the f32 peak search, the parabola in f64. `sigma_sq_template`
    /// is the f64 path's value (same bits). Errors as the f64 path: [`FilterError::ZeroNorm`],
    /// [`FilterError::NonFinite`] with the bin of the first non-finite template value (or, for a
    /// template outside f32's range, `which` = "correlation (single precision)" and the lag).
    pub fn overlap_slot(&mut self) -> Result<Overlap, FilterError> {
        let w = &*self.weighting;
        let band = w.band;
        let zero = Complex32::new(0.0, 0.0);
        self.input[..band.k_lower].fill(zero);
        self.input[band.k_upper..].fill(zero);
        let mut norm = kernels::product_f32(
            &mut self.input[band.range()],
            &self.template,
            &self.signal_weighted,
            &w.inv_psd,
            self.scale,
        );
        let sigma_sq = 4.0 * w.delta_f_hz * norm;
        if sigma_sq > 0.0 && sigma_sq.is_finite() {
            // |z| ≤ σ_a: keep σ_a · scale within 2^±20 (redo the pass, the template is intact)
            let e = (0.5 * sigma_sq.log2()).round();
            if (e + self.scale.log2()).abs() > 20.0 {
                self.scale = (-e).exp2();
                norm = kernels::product_f32(
                    &mut self.input[band.range()],
                    &self.template,
                    &self.signal_weighted,
                    &w.inv_psd,
                    self.scale,
                );
            }
        }
        debug_assert_eq!((4.0 * w.delta_f_hz * norm).to_bits(), sigma_sq.to_bits());
        if !(sigma_sq > 0.0 && sigma_sq.is_finite()) {
            if let Some(index) = self.template.iter().position(|c| !(c.re.is_finite() && c.im.is_finite())) {
                return Err(FilterError::NonFinite { which: "template", index: index + band.k_lower });
            }
            return Err(FilterError::ZeroNorm {
                which: "template",
                f_lower_hz: w.f_lower_hz,
                f_upper_hz: w.f_upper_hz,
            });
        }
        self.ifft.process_outofplace_with_scratch(&mut self.input, &mut self.lags, &mut self.scratch);
        let (j, peak) = kernels::peak_f32(&self.lags);
        let n = self.lags.len();
        let unscale = 1.0 / self.scale; // a power of two: exact
        let widen = |z: Complex32| Complex64::new(f64::from(z.re) * unscale, f64::from(z.im) * unscale);
        let samples = [widen(self.lags[(j + n - 1) % n]), widen(self.lags[j]), widen(self.lags[(j + 1) % n])];
        let result = parabolic_peak(samples, j, n, self.lag_spacing_s(), sigma_sq);
        // A product or |z|² beyond f32's range: an infinite input bin makes every lag non-finite.
        if !(peak.is_finite() && result.overlap.is_finite()) {
            let index = self.lags.iter().position(|c| !c.norm_sqr().is_finite()).unwrap_or(j);
            return Err(FilterError::NonFinite { which: "correlation (single precision)", index });
        }
        Ok(result)
    }

    /// [`Self::overlap_slot`] of a template given on the band bins (copied into the slot).
    pub fn overlap_band(&mut self, template_band: &[Complex64]) -> Result<Overlap, FilterError> {
        self.weighting.check_band(template_band)?;
        self.template.copy_from_slice(template_band);
        self.overlap_slot()
    }

    /// [`Self::overlap_slot`] of a full one-sided template.
    pub fn overlap(&mut self, template: &[Complex64]) -> Result<Overlap, FilterError> {
        let band_view = self.weighting.band_view(template)?;
        self.overlap_band(band_view)
    }
}
