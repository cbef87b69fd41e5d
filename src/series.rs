//! Uniformly sampled time and frequency series, with their units, and the conversion between them.
//!
//! Fourier convention (LAL's and PyCBC's): h̃(f_k) = Δt Σ_j h(t_j) e^{−2πi f_k (t_j − t_0)},
//! with f_k = k Δf, Δf = 1/(N Δt), t_j = t_0 + jΔt. The epoch t_0 is carried in the series, as
//! PyCBC carries `epoch`, not folded into the phase of h̃; the matched filter maximises over the
//! time of coalescence, so it never needs it.

use std::sync::Arc;

use num_complex::Complex64;
use realfft::{RealFftPlanner, RealToComplex};

use crate::error::FilterError;

/// A real, uniformly sampled time series.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeSeries {
    /// Samples (strain, dimensionless).
    pub data: Vec<f64>,
    /// Sample spacing in seconds.
    pub delta_t_s: f64,
    /// Time of the first sample in seconds (relative to an arbitrary origin, e.g. t_c = 0).
    pub epoch_s: f64,
}

/// A complex, uniformly sampled one-sided frequency series starting at f = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencySeries {
    /// h̃(k Δf) in strain/Hz, k = 0 … len − 1.
    pub data: Vec<Complex64>,
    /// Bin spacing in Hz.
    pub delta_f_hz: f64,
    /// Epoch in seconds of the time series this came from (kept, not applied).
    pub epoch_s: f64,
}

impl TimeSeries {
    pub fn new(data: Vec<f64>, delta_t_s: f64, epoch_s: f64) -> Result<Self, FilterError> {
        if !(delta_t_s.is_finite() && delta_t_s > 0.0) {
            return Err(FilterError::BadDeltaT { delta_t_s });
        }
        if data.is_empty() {
            return Err(FilterError::EmptySeries);
        }
        if let Some(index) = data.iter().position(|x| !x.is_finite()) {
            return Err(FilterError::NonFinite { which: "time series", index });
        }
        Ok(Self { data, delta_t_s, epoch_s })
    }

    /// Sample rate in Hz.
    pub fn sample_rate_hz(&self) -> f64 {
        1.0 / self.delta_t_s
    }

    /// Duration N Δt in seconds.
    pub fn duration_s(&self) -> f64 {
        self.data.len() as f64 * self.delta_t_s
    }

    /// Time of sample `j` in seconds.
    pub fn time_s(&self, j: usize) -> f64 {
        self.epoch_s + j as f64 * self.delta_t_s
    }

    /// Fourier transform after zero-padding to `n_fft` samples (even): a series of n_fft/2 + 1 bins
    /// with Δf = 1/(n_fft Δt). Plans a transform each call; use [`ForwardFft`] in loops.
    pub fn to_frequency_series(&self, n_fft: usize) -> Result<FrequencySeries, FilterError> {
        let mut fft = ForwardFft::new(n_fft, self.delta_t_s)?;
        fft.transform(self)
    }
}

impl FrequencySeries {
    /// Frequency of bin `k` in Hz.
    pub fn frequency_hz(&self, k: usize) -> f64 {
        k as f64 * self.delta_f_hz
    }

    /// Highest frequency held, in Hz.
    pub fn f_max_hz(&self) -> f64 {
        self.frequency_hz(self.data.len().saturating_sub(1))
    }
}

/// Smallest length ≥ `n` whose only prime factors are 2, 3 and 5 (fast for rustfft).
pub fn fast_fft_length(n: usize) -> usize {
    let mut m = n.max(1);
    loop {
        let mut r = m;
        for p in [2, 3, 5] {
            while r % p == 0 {
                r /= p;
            }
        }
        if r == 1 {
            return m;
        }
        m += 1;
    }
}

/// A planned real-to-complex transform of fixed length with its scratch buffers, so that repeated
/// transforms allocate nothing but their output.
pub struct ForwardFft {
    n_fft: usize,
    delta_t_s: f64,
    plan: Arc<dyn RealToComplex<f64>>,
    input: Vec<f64>,
    scratch: Vec<Complex64>,
}

impl ForwardFft {
    /// `n_fft` must be even; `delta_t_s` is the sample spacing of the series it will transform.
    pub fn new(n_fft: usize, delta_t_s: f64) -> Result<Self, FilterError> {
        if !(delta_t_s.is_finite() && delta_t_s > 0.0) {
            return Err(FilterError::BadDeltaT { delta_t_s });
        }
        let n_fft = n_fft.max(2) + n_fft % 2;
        let plan = RealFftPlanner::<f64>::new().plan_fft_forward(n_fft);
        let scratch = plan.make_scratch_vec();
        Ok(Self { n_fft, delta_t_s, plan, input: vec![0.0; n_fft], scratch })
    }

    pub fn n_fft(&self) -> usize {
        self.n_fft
    }

    /// Number of frequency bins produced, n_fft/2 + 1.
    pub fn n_bins(&self) -> usize {
        self.n_fft / 2 + 1
    }

    /// Bin spacing in Hz, 1/(n_fft Δt).
    pub fn delta_f_hz(&self) -> f64 {
        1.0 / (self.n_fft as f64 * self.delta_t_s)
    }

    /// Transform into a caller-owned buffer of [`Self::n_bins`] bins.
    pub fn transform_into(&mut self, ts: &TimeSeries, out: &mut [Complex64]) -> Result<(), FilterError> {
        if ts.data.len() > self.n_fft {
            return Err(FilterError::FftTooShort { n_fft: self.n_fft, n_samples: ts.data.len() });
        }
        if (ts.delta_t_s - self.delta_t_s).abs() > 1e-12 * self.delta_t_s {
            return Err(FilterError::DeltaTMismatch { a_s: ts.delta_t_s, b_s: self.delta_t_s });
        }
        if out.len() != self.n_bins() {
            return Err(FilterError::LengthMismatch { a: out.len(), b: self.n_bins() });
        }
        self.input[..ts.data.len()].copy_from_slice(&ts.data);
        self.input[ts.data.len()..].fill(0.0);
        self.plan
            .process_with_scratch(&mut self.input, out, &mut self.scratch)
            .expect("buffer lengths fixed at planning");
        let dt = self.delta_t_s;
        out.iter_mut().for_each(|c| *c *= dt);
        Ok(())
    }

    /// Transform into a new [`FrequencySeries`].
    pub fn transform(&mut self, ts: &TimeSeries) -> Result<FrequencySeries, FilterError> {
        let mut data = vec![Complex64::new(0.0, 0.0); self.n_bins()];
        self.transform_into(ts, &mut data)?;
        Ok(FrequencySeries { data, delta_f_hz: self.delta_f_hz(), epoch_s: ts.epoch_s })
    }
}

/// Shape of a taper applied to the abrupt start (or end) of a time-domain signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Taper {
    /// Half a Hann window, 0.5(1 − cos πj/n): the Tukey-window edge.
    Tukey,
    /// Planck-taper edge (McKechan, Robinson & Sathyaprakash 2010, Eq. 7): smooth to all orders.
    Planck,
}

/// Window value for sample `j` of an `n`-sample rising edge (0 at j = 0, → 1 at j = n).
/// Tukey: ½(1 − cos(πj/n)). Planck: 1/(exp(z) + 1), z = n/j − n/(n − j).
pub fn taper_weight(taper: Taper, j: usize, n: usize) -> f64 {
    if j == 0 {
        return 0.0;
    }
    if j >= n {
        return 1.0;
    }
    let x = j as f64 / n as f64;
    match taper {
        Taper::Tukey => 0.5 * (1.0 - (std::f64::consts::PI * x).cos()),
        Taper::Planck => {
            let z = 1.0 / x - 1.0 / (1.0 - x);
            if z > 700.0 {
                0.0
            } else {
                1.0 / (z.exp() + 1.0)
            }
        }
    }
}

/// Taper the first `n` samples in place.
pub fn taper_start(data: &mut [f64], n: usize, taper: Taper) {
    let n = n.min(data.len());
    for (j, x) in data.iter_mut().take(n).enumerate() {
        *x *= taper_weight(taper, j, n);
    }
}

/// Taper the last `n` samples in place (mirror image of [`taper_start`]).
pub fn taper_end(data: &mut [f64], n: usize, taper: Taper) {
    let len = data.len();
    let n = n.min(len);
    for j in 0..n {
        data[len - 1 - j] *= taper_weight(taper, j, n);
    }
}

/// Bin indices [k_lower, k_upper) of a frequency band on a grid with spacing Δf.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Band {
    pub k_lower: usize,
    pub k_upper: usize,
}

impl Band {
    pub fn len(&self) -> usize {
        self.k_upper - self.k_lower
    }
    pub fn is_empty(&self) -> bool {
        self.k_upper <= self.k_lower
    }
    pub fn range(&self) -> std::ops::Range<usize> {
        self.k_lower..self.k_upper
    }
}

/// The one-sided frequency grid of a matched filter: bins f_k = kΔf, k = 0 … n_bins − 1, and the band
/// of bins it integrates over.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FdGrid {
    /// Bin spacing Δf in Hz.
    pub delta_f_hz: f64,
    /// One-sided length: bins k Δf for k = 0 … n_bins − 1.
    pub n_bins: usize,
    /// The band bins [k_lower, k_upper) that templates fill.
    pub band: Band,
}

impl FdGrid {
    /// A grid, checked: Δf > 0 and finite, a non-empty band inside the series.
    pub fn new(delta_f_hz: f64, n_bins: usize, band: Band) -> Result<Self, FilterError> {
        if !(delta_f_hz.is_finite() && delta_f_hz > 0.0) {
            return Err(FilterError::BadDeltaF { delta_f_hz });
        }
        if band.is_empty() || band.k_upper > n_bins {
            return Err(FilterError::LengthMismatch { a: band.k_upper, b: n_bins });
        }
        Ok(Self { delta_f_hz, n_bins, band })
    }

    /// Frequency of bin `k` in Hz.
    pub fn frequency_hz(&self, k: usize) -> f64 {
        k as f64 * self.delta_f_hz
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fft_matches_direct_dft_with_delta_t() {
        let dt = 1.0 / 64.0;
        let data: Vec<f64> = (0..40).map(|j| ((j * 7 % 13) as f64 - 6.0) / 3.0).collect();
        let ts = TimeSeries::new(data.clone(), dt, 0.0).unwrap();
        let fs = ts.to_frequency_series(64).unwrap();
        assert_eq!(fs.data.len(), 33);
        assert!((fs.delta_f_hz - 1.0).abs() < 1e-15);
        for k in 0..33 {
            let mut acc = Complex64::new(0.0, 0.0);
            for (j, x) in data.iter().enumerate() {
                let arg = -2.0 * std::f64::consts::PI * (k * j) as f64 / 64.0;
                acc += Complex64::from_polar(*x, arg);
            }
            acc *= dt;
            assert!((acc - fs.data[k]).norm() < 1e-13, "bin {k}");
        }
    }

    #[test]
    fn tapers_are_monotone_and_bounded() {
        for taper in [Taper::Tukey, Taper::Planck] {
            let mut prev = -1.0;
            for j in 0..=100 {
                let w = taper_weight(taper, j, 100);
                assert!((0.0..=1.0).contains(&w));
                assert!(w >= prev);
                prev = w;
            }
            assert!((taper_weight(taper, 50, 100) - 0.5).abs() < 1e-12);
        }
    }

    #[test]
    fn fast_lengths() {
        assert_eq!(fast_fft_length(7), 8);
        assert_eq!(fast_fft_length(31), 32);
        assert_eq!(fast_fft_length(61), 64);
        assert_eq!(fast_fft_length(1000), 1000);
    }

    #[test]
    fn bad_series_are_refused() {
        assert_eq!(TimeSeries::new(vec![], 0.1, 0.0), Err(FilterError::EmptySeries));
        assert!(matches!(TimeSeries::new(vec![1.0], 0.0, 0.0), Err(FilterError::BadDeltaT { .. })));
        assert!(matches!(TimeSeries::new(vec![1.0, f64::NAN], 0.1, 0.0), Err(FilterError::NonFinite { index: 1, .. })));
    }
}
