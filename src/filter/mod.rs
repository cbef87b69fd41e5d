//! The noise-weighted matched filter: inner products, σ², SNR, and the overlap maximised over the
//! time and phase of coalescence (Huerta et al. 2017 §"Data analysis toolkit", Eqs. inn_pro, snr, nor_ov, over).
//!
//! Conventions (PyCBC's):
//! - (a|b) = 4 Re Σ_k ã*(f_k) b̃(f_k)/S_n(f_k) Δf over the band bins [k_lower, k_upper),
//!   k_lower = ⌊f_lower/Δf⌋, k_upper = ⌊f_upper/Δf⌋ (PyCBC's `get_cutoff_indices`), which is Huerta et al. 2017
//!   Eq. inn_pro, 2∫(ã*b̃ + ãb̃*)/S_n df, as a Riemann sum.
//! - The complex correlation z(t) = 4 Δf Σ_k ã*_k b̃_k e^{2πi f_k t}/S_k. The template `a` moved to
//!   ã(f) e^{−2πi f t_c + iφ_c} has (a_{t_c,φ_c}|b) = Re[e^{−iφ_c} z(t_c)], so the overlap maximised
//!   over φ_c is |z(t_c)|/(σ_a σ_b), reached at φ_c = arg z(t_c) (Huerta et al. 2017 Eq. over).
//!
//! [`SignalFilter`] holds one signal, whitened and normalised once, with its FFT plan and scratch, so
//! each template costs one pointwise product and one inverse FFT and allocates nothing. The inverse
//! FFT runs over bins 0 … k_upper only (length ≥ k_upper, the band actually used), not over the full
//! sample rate: z(t) is the same band-limited function, sampled at lags 1/(n_fft Δf) apart, and the
//! peak is refined between lags.
//!
//! [`ScreenFilter`] (in `screen.rs`) is the same filter in single precision (complex64 data, as
//! PyCBC filters): an approximate overlap for ranking templates only.

mod screen;

use std::sync::{Arc, OnceLock};

use num_complex::Complex64;
use rustfft::{Fft, FftPlanner};

pub use screen::{ScreenFilter, SCREEN_OVERLAP_TOLERANCE};

use crate::error::FilterError;
use crate::psd::{psd_on_bins, PsdModel};
pub use crate::series::Band;
use crate::series::{fast_fft_length, FdGrid};

pub mod relative_binning;

/// PyCBC's `get_cutoff_indices`: k_lower = ⌊f_lower/Δf⌋, k_upper = ⌊f_upper/Δf⌋ (exclusive), for a
/// one-sided series of `n_bins` bins (time length 2(n_bins − 1)). `f_upper = None` means "up to,
/// but excluding, the Nyquist bin". An f_upper above the last bin is an error, not a clamp.
pub fn cutoff_bins(
    f_lower_hz: f64,
    f_upper_hz: Option<f64>,
    delta_f_hz: f64,
    n_bins: usize,
) -> Result<Band, FilterError> {
    if !(delta_f_hz.is_finite() && delta_f_hz > 0.0) {
        return Err(FilterError::BadDeltaF { delta_f_hz });
    }
    if !(f_lower_hz >= 0.0) {
        return Err(FilterError::NegativeFrequency { f_lower_hz });
    }
    let nyquist_bin = n_bins.saturating_sub(1);
    let f_max_hz = nyquist_bin as f64 * delta_f_hz;
    let k_upper = match f_upper_hz {
        None => nyquist_bin,
        Some(f_up) => {
            if f_up <= f_lower_hz {
                return Err(FilterError::EmptyBand { f_lower_hz, f_upper_hz: f_up });
            }
            if f_up > f_max_hz * (1.0 + 1e-12) {
                return Err(FilterError::BandAboveNyquist { f_upper_hz: f_up, f_max_hz });
            }
            ((f_up / delta_f_hz) as usize).min(nyquist_bin)
        }
    };
    let k_lower = (f_lower_hz / delta_f_hz) as usize;
    if k_upper <= k_lower {
        return Err(FilterError::EmptyBand { f_lower_hz, f_upper_hz: f_upper_hz.unwrap_or(f_max_hz) });
    }
    Ok(Band { k_lower, k_upper })
}

/// The noise weighting 1/S_n(f) on the band bins of a frequency grid: everything an inner product
/// needs. Cheap to share (`Arc`).
#[derive(Debug, Clone)]
pub struct NoiseWeighting {
    delta_f_hz: f64,
    n_bins: usize,
    band: Band,
    f_lower_hz: f64,
    f_upper_hz: f64,
    /// 1/S_n(f_k) for k in the band.
    inv_psd: Vec<f64>,
    psd_name: String,
}

impl NoiseWeighting {
    /// Weighting for one-sided series of `n_bins` bins spaced `delta_f_hz`, band [f_lower, f_upper).
    pub fn new(
        psd: &dyn PsdModel,
        delta_f_hz: f64,
        n_bins: usize,
        f_lower_hz: f64,
        f_upper_hz: Option<f64>,
    ) -> Result<Self, FilterError> {
        let band = cutoff_bins(f_lower_hz, f_upper_hz, delta_f_hz, n_bins)?;
        let inv_psd = psd_on_bins(psd, delta_f_hz, band.range())?.into_iter().map(|s| 1.0 / s).collect();
        Ok(Self {
            delta_f_hz,
            n_bins,
            band,
            f_lower_hz,
            f_upper_hz: f_upper_hz.unwrap_or(band.k_upper as f64 * delta_f_hz),
            inv_psd,
            psd_name: psd.name(),
        })
    }

    pub fn delta_f_hz(&self) -> f64 {
        self.delta_f_hz
    }
    pub fn n_bins(&self) -> usize {
        self.n_bins
    }
    pub fn band(&self) -> Band {
        self.band
    }
    /// The grid and band this weighting (hence a [`MatchedFilter`]) integrates over: the grid
    /// templates are generated on.
    pub fn fd_grid(&self) -> FdGrid {
        FdGrid { delta_f_hz: self.delta_f_hz, n_bins: self.n_bins, band: self.band }
    }
    pub fn f_lower_hz(&self) -> f64 {
        self.f_lower_hz
    }
    pub fn f_upper_hz(&self) -> f64 {
        self.f_upper_hz
    }
    pub fn psd_name(&self) -> &str {
        &self.psd_name
    }
    /// 1/S_n on the band bins.
    pub fn inverse_psd(&self) -> &[f64] {
        &self.inv_psd
    }

    /// The band part of a full one-sided series (checks its length).
    pub fn band_view<'a>(&self, full: &'a [Complex64]) -> Result<&'a [Complex64], FilterError> {
        if full.len() != self.n_bins {
            return Err(FilterError::LengthMismatch { a: full.len(), b: self.n_bins });
        }
        Ok(&full[self.band.range()])
    }

    fn check_band(&self, band_data: &[Complex64]) -> Result<(), FilterError> {
        if band_data.len() != self.band.len() {
            return Err(FilterError::LengthMismatch { a: band_data.len(), b: self.band.len() });
        }
        Ok(())
    }

    /// 4 Δf Σ ã* b̃ / S_n over band-only slices (the complex inner product; its real part is (a|b)).
    pub fn complex_inner_product_band(&self, a: &[Complex64], b: &[Complex64]) -> Result<Complex64, FilterError> {
        self.check_band(a)?;
        self.check_band(b)?;
        let mut acc = Complex64::new(0.0, 0.0);
        for ((x, y), w) in a.iter().zip(b).zip(&self.inv_psd) {
            acc += x.conj() * y * *w;
        }
        Ok(acc * (4.0 * self.delta_f_hz))
    }

    /// (a|b), Huerta et al. 2017 Eq. inn_pro, for full one-sided series.
    pub fn inner_product(&self, a: &[Complex64], b: &[Complex64]) -> Result<f64, FilterError> {
        Ok(self.complex_inner_product_band(self.band_view(a)?, self.band_view(b)?)?.re)
    }

    /// σ² = (a|a) over a band-only slice.
    pub fn sigma_sq_band(&self, a: &[Complex64]) -> Result<f64, FilterError> {
        self.check_band(a)?;
        let s: f64 = a.iter().zip(&self.inv_psd).map(|(x, w)| x.norm_sqr() * w).sum();
        Ok(4.0 * self.delta_f_hz * s)
    }

    /// σ² = (a|a) for a full one-sided series.
    pub fn sigma_sq(&self, a: &[Complex64]) -> Result<f64, FilterError> {
        self.sigma_sq_band(self.band_view(a)?)
    }

    /// σ = √(a|a), the template's sensitivity (distance-normalised SNR).
    pub fn sigma(&self, a: &[Complex64]) -> Result<f64, FilterError> {
        Ok(self.sigma_sq(a)?.sqrt())
    }

    /// Matched-filter SNR of data `s` with template `h` at zero lag and phase, Huerta et al. 2017 Eq. snr:
    /// ρ = (s|h)/√(h|h).
    pub fn snr(&self, data: &[Complex64], template: &[Complex64]) -> Result<f64, FilterError> {
        let sigma_sq = self.nonzero_sigma_sq(self.band_view(template)?, "template")?;
        Ok(self.inner_product(data, template)? / sigma_sq.sqrt())
    }

    fn nonzero_sigma_sq(&self, band_data: &[Complex64], which: &'static str) -> Result<f64, FilterError> {
        let s = self.sigma_sq_band(band_data)?;
        if let Some(index) = band_data.iter().position(|c| !(c.re.is_finite() && c.im.is_finite())) {
            return Err(FilterError::NonFinite { which, index: index + self.band.k_lower });
        }
        if s <= 0.0 || !s.is_finite() {
            return Err(FilterError::ZeroNorm { which, f_lower_hz: self.f_lower_hz, f_upper_hz: self.f_upper_hz });
        }
        Ok(s)
    }
}

/// The sums Σ_k a*_k b_k (iω_k)^p e^{iω_k t}, p = 0, 1, 2, with ω_k = 2π (k_lower + k) Δf: the
/// correlation z(t) and its first two time derivatives. Four interleaved phasor recurrences (for
/// instruction-level parallelism), re-seeded exactly every 64 bins so the rounding stays at the
/// 1e-15 level for any band length.
fn phase_weighted_moments(
    a: &[Complex64],
    b: &[Complex64],
    k_lower: usize,
    delta_f_hz: f64,
    t_s: f64,
) -> [Complex64; 3] {
    const LANES: usize = 4;
    const BLOCK: usize = 64;
    let two_pi = 2.0 * std::f64::consts::PI;
    let step = Complex64::from_polar(1.0, two_pi * delta_f_hz * t_s * LANES as f64);
    let zero = Complex64::new(0.0, 0.0);
    let mut acc = [[zero; LANES]; 3];
    let seed = |k: usize| Complex64::from_polar(1.0, two_pi * (k as f64 * delta_f_hz * t_s).rem_euclid(1.0));
    let d_omega = two_pi * delta_f_hz;
    for (blk, (ab, bb)) in a.chunks(BLOCK).zip(b.chunks(BLOCK)).enumerate() {
        let k0 = k_lower + blk * BLOCK;
        let mut phasor = [seed(k0), seed(k0 + 1), seed(k0 + 2), seed(k0 + 3)];
        let main = ab.len() / LANES * LANES;
        for (q, (a4, b4)) in ab[..main].chunks_exact(LANES).zip(bb[..main].chunks_exact(LANES)).enumerate() {
            for l in 0..LANES {
                let omega = d_omega * (k0 + q * LANES + l) as f64;
                let p0 = a4[l].conj() * b4[l] * phasor[l];
                let p1 = Complex64::new(-p0.im * omega, p0.re * omega);
                acc[0][l] += p0;
                acc[1][l] += p1;
                acc[2][l] += Complex64::new(-p1.im * omega, p1.re * omega);
                phasor[l] *= step;
            }
        }
        for m in main..ab.len() {
            let k = k0 + m;
            let omega = d_omega * k as f64;
            let p0 = ab[m].conj() * bb[m] * seed(k);
            let p1 = Complex64::new(-p0.im * omega, p0.re * omega);
            acc[0][0] += p0;
            acc[1][0] += p1;
            acc[2][0] += Complex64::new(-p1.im * omega, p1.re * omega);
        }
    }
    let sum = |v: [Complex64; LANES]| (v[0] + v[1]) + (v[2] + v[3]);
    [sum(acc[0]), sum(acc[1]), sum(acc[2])]
}

/// [`PeakRefinement::Exact`] also refines local maxima of the sampled |ẑ| down to this fraction
/// of the largest sample: sinc(½) = 2/π ≈ 0.64 is the lowest a band-limited peak can read at its
/// nearest lag on the critically sampled grid, so no peak that could be the highest is skipped.
pub const SECONDARY_PEAK_FRACTION: f64 = 0.6;

/// At most this many peaks are refined exactly per overlap.
pub const MAX_EXACT_PEAKS: usize = 8;

/// How the maximum over t_c is located between lag samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum PeakRefinement {
    /// Parabola through ln|z| at the best lag and its two neighbours: cheap, the hot-loop screen.
    /// On the band-limited lag grid (spacing 1/(n_fft Δf) ≈ 1/f_upper) it can read up to ~1e-3
    /// low and place t_c to a few hundredths of a lag; use `Exact` for reported values.
    #[default]
    Quadratic,
    /// The parabola's estimate, then Newton steps (Brent's method as the fallback) on the exact
    /// continuous |z(t)| (direct sums), so the maximum is that of the band-limited correlation to
    /// ~1e-12, independent of lag spacing; every sampled local maximum that could hide the
    /// highest peak ([`SECONDARY_PEAK_FRACTION`]) is refined, and the highest kept.
    Exact,
}

/// The result of maximising the normalised overlap over t_c and φ_c (Huerta et al. 2017 Eq. over).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Overlap {
    /// max over t_c, φ_c of (â_{t_c,φ_c}|b̂), in [0, 1].
    pub overlap: f64,
    /// Time shift of the template, in s (in [−T/2, T/2), T = 1/Δf).
    pub t_c_s: f64,
    /// Phase rotation of the template, in rad, in (−π, π].
    pub phi_c_rad: f64,
    /// σ² of the template, (a|a).
    pub sigma_sq_template: f64,
}

/// A filter for one signal: whitened, normalised once; templates are filtered against it.
///
/// Clone it per thread (rayon `map_init`): clones share the signal and the FFT plan and own their
/// scratch buffers.
pub struct SignalFilter {
    weighting: Arc<NoiseWeighting>,
    ifft: Arc<dyn Fft<f64>>,
    /// The matched filter's single-precision plan, for [`Self::screen`].
    ifft_f32: Arc<OnceLock<Arc<dyn Fft<f32>>>>,
    /// 4 Δf s̃_k / (S_k σ_s) on the band bins.
    signal_weighted: Arc<Vec<Complex64>>,
    sigma_sq_signal: f64,
    /// The inverse FFT's input: the template, then the product, on the band bins; zero outside.
    /// The out-of-place transform uses it as workspace.
    buffer: Vec<Complex64>,
    /// The inverse FFT's output: the unnormalised z(t_j) at every lag.
    lags: Vec<Complex64>,
    scratch: Vec<Complex64>,
}

impl Clone for SignalFilter {
    fn clone(&self) -> Self {
        Self {
            weighting: self.weighting.clone(),
            ifft: self.ifft.clone(),
            ifft_f32: self.ifft_f32.clone(),
            signal_weighted: self.signal_weighted.clone(),
            sigma_sq_signal: self.sigma_sq_signal,
            buffer: vec![Complex64::new(0.0, 0.0); self.buffer.len()],
            lags: vec![Complex64::new(0.0, 0.0); self.lags.len()],
            scratch: vec![Complex64::new(0.0, 0.0); self.scratch.len()],
        }
    }
}

/// The one way to set up a match (scan, bank placement, the ax calibration and `fitfactor match`
/// all use it): the analysis grid for signals lasting up to `duration_s`
/// ([`crate::waveform::conditioning::analysis_grid`]), the noise weighting over
/// [f_lower, f_upper) of PyCBC's cut-off rule ([`cutoff_bins`]), the grid templates are generated
/// on, and the matched filter.
#[derive(Clone)]
pub struct MatchSetup {
    pub filter: MatchedFilter,
    pub grid: FdGrid,
}

impl MatchSetup {
    /// `f_upper_hz = None`: up to (not including) Nyquist.
    pub fn for_duration(
        psd: &dyn PsdModel,
        duration_s: f64,
        sample_rate_hz: f64,
        f_lower_hz: f64,
        f_upper_hz: Option<f64>,
    ) -> Result<Self, crate::WaveformError> {
        let (delta_f, n_bins) = crate::waveform::conditioning::analysis_grid(duration_s, sample_rate_hz)?;
        Self::on_grid(psd, delta_f, n_bins, f_lower_hz, f_upper_hz)
    }

    /// On the analysis grid of spacing `delta_f_hz` (one a scan recorded: `Recovery::delta_f_hz`).
    pub fn for_delta_f(
        psd: &dyn PsdModel,
        delta_f_hz: f64,
        sample_rate_hz: f64,
        f_lower_hz: f64,
        f_upper_hz: Option<f64>,
    ) -> Result<Self, crate::WaveformError> {
        let (delta_f, n_bins) = crate::waveform::conditioning::analysis_grid_of_spacing(delta_f_hz, sample_rate_hz)?;
        Self::on_grid(psd, delta_f, n_bins, f_lower_hz, f_upper_hz)
    }

    fn on_grid(
        psd: &dyn PsdModel,
        delta_f_hz: f64,
        n_bins: usize,
        f_lower_hz: f64,
        f_upper_hz: Option<f64>,
    ) -> Result<Self, crate::WaveformError> {
        let weighting = NoiseWeighting::new(psd, delta_f_hz, n_bins, f_lower_hz, f_upper_hz)?;
        let grid = weighting.fd_grid();
        Ok(Self { filter: MatchedFilter::new(weighting), grid })
    }
}

/// Plans the inverse FFT once for a noise weighting; hands out [`SignalFilter`]s.
#[derive(Clone)]
pub struct MatchedFilter {
    weighting: Arc<NoiseWeighting>,
    ifft: Arc<dyn Fft<f64>>,
    /// The single-precision inverse FFT of the same length for [`ScreenFilter`]s: planned on first
    /// use, shared by every clone and every signal filter handed out.
    ifft_f32: Arc<OnceLock<Arc<dyn Fft<f32>>>>,
}

impl MatchedFilter {
    /// Inverse-FFT length: the smallest 2·3·5-smooth length ≥ k_upper (the band's top bin).
    pub fn new(weighting: NoiseWeighting) -> Self {
        let n_fft = fast_fft_length(weighting.band.k_upper);
        Self::with_fft_length(weighting, n_fft).expect("n_fft ≥ k_upper by construction")
    }

    /// Choose the inverse-FFT length (≥ k_upper); a longer one only samples z(t) more finely.
    pub fn with_fft_length(weighting: NoiseWeighting, n_fft: usize) -> Result<Self, FilterError> {
        if n_fft < weighting.band.k_upper {
            return Err(FilterError::FftTooShort { n_fft, n_samples: weighting.band.k_upper });
        }
        let ifft = FftPlanner::<f64>::new().plan_fft_inverse(n_fft);
        Ok(Self { weighting: Arc::new(weighting), ifft, ifft_f32: Arc::new(OnceLock::new()) })
    }

    pub fn weighting(&self) -> &NoiseWeighting {
        &self.weighting
    }

    /// Inverse-FFT length, i.e. the number of lags of z(t) per period 1/Δf.
    pub fn n_fft(&self) -> usize {
        self.ifft.len()
    }

    /// Lag spacing of z(t) in s, 1/(n_fft Δf).
    pub fn lag_spacing_s(&self) -> f64 {
        1.0 / (self.n_fft() as f64 * self.weighting.delta_f_hz)
    }

    /// Prepare a signal given as a full one-sided series.
    pub fn with_signal(&self, signal: &[Complex64]) -> Result<SignalFilter, FilterError> {
        self.with_signal_band(self.weighting.band_view(signal)?)
    }

    /// Prepare a signal given on the band bins only.
    pub fn with_signal_band(&self, signal_band: &[Complex64]) -> Result<SignalFilter, FilterError> {
        let (signal_weighted, sigma_sq) = self.weighted_signal(signal_band)?;
        let n_fft = self.ifft.len();
        Ok(SignalFilter {
            weighting: self.weighting.clone(),
            ifft: self.ifft.clone(),
            ifft_f32: self.ifft_f32.clone(),
            signal_weighted: Arc::new(signal_weighted),
            sigma_sq_signal: sigma_sq,
            buffer: vec![Complex64::new(0.0, 0.0); n_fft],
            lags: vec![Complex64::new(0.0, 0.0); n_fft],
            scratch: vec![Complex64::new(0.0, 0.0); self.ifft.get_outofplace_scratch_len()],
        })
    }

    /// The single-precision screen ([`ScreenFilter`]) of a signal given as a full one-sided series.
    pub fn screen_with_signal(&self, signal: &[Complex64]) -> Result<ScreenFilter, FilterError> {
        self.screen_with_signal_band(self.weighting.band_view(signal)?)
    }

    /// The single-precision screen ([`ScreenFilter`]) of a signal given on the band bins only:
    /// the same whitened, normalised signal as [`Self::with_signal_band`], rounded to complex64.
    pub fn screen_with_signal_band(&self, signal_band: &[Complex64]) -> Result<ScreenFilter, FilterError> {
        let (signal_weighted, sigma_sq) = self.weighted_signal(signal_band)?;
        ScreenFilter::new(self.weighting.clone(), plan_f32(&self.ifft_f32, self.ifft.len()), &signal_weighted, sigma_sq)
    }

    /// 4 Δf s̃_k/(S_k σ_s) on the band bins and σ_s².
    fn weighted_signal(&self, signal_band: &[Complex64]) -> Result<(Vec<Complex64>, f64), FilterError> {
        let w = &self.weighting;
        let sigma_sq = w.nonzero_sigma_sq(signal_band, "signal")?;
        let scale = 4.0 * w.delta_f_hz / sigma_sq.sqrt();
        Ok((signal_band.iter().zip(&w.inv_psd).map(|(s, iw)| s * (iw * scale)).collect(), sigma_sq))
    }
}

/// The single-precision inverse FFT of length `n` held in `cell`, planned there on first use.
fn plan_f32(cell: &OnceLock<Arc<dyn Fft<f32>>>, n: usize) -> Arc<dyn Fft<f32>> {
    cell.get_or_init(|| FftPlanner::<f32>::new().plan_fft_inverse(n)).clone()
}

impl SignalFilter {
    pub fn weighting(&self) -> &NoiseWeighting {
        &self.weighting
    }

    /// σ² of the signal, (s|s).
    pub fn sigma_sq_signal(&self) -> f64 {
        self.sigma_sq_signal
    }

    pub fn n_fft(&self) -> usize {
        self.buffer.len()
    }

    /// Lag spacing of z(t) in s.
    pub fn lag_spacing_s(&self) -> f64 {
        1.0 / (self.n_fft() as f64 * self.weighting.delta_f_hz)
    }

    /// The single-precision screen of this filter's signal (the whitened signal rounded to
    /// complex64, the matched filter's f32 plan, planned once and shared): a cheap way for a scan
    /// holding a `SignalFilter` to rank templates in complex64 ([`ScreenFilter`]).
    pub fn screen(&self) -> Result<ScreenFilter, FilterError> {
        ScreenFilter::new(
            self.weighting.clone(),
            plan_f32(&self.ifft_f32, self.n_fft()),
            &self.signal_weighted,
            self.sigma_sq_signal,
        )
    }

    /// Fill the buffer with the normalised correlation ẑ_j = z(t_j)/(σ_a σ_s) at lags
    /// t_j = j/(n_fft Δf); returns σ_a².
    fn correlate(&mut self, template_band: &[Complex64]) -> Result<f64, FilterError> {
        self.weighting.check_band(template_band)?;
        self.template_slot().copy_from_slice(template_band);
        self.correlate_slot()
    }

    /// The band bins of the internal FFT buffer: a template generator can write a template here
    /// directly (then call [`Self::overlap_slot`]), which saves a pass over memory per template.
    pub fn template_slot(&mut self) -> &mut [Complex64] {
        let band = self.weighting.band;
        &mut self.buffer[band.range()]
    }

    /// Turn the template in the slot into z(t_j) in `lags` (product with the whitened signal in
    /// place, zero outside the band, out-of-place inverse FFT, which skips the copy back an
    /// in-place transform makes and gives the same bits); returns σ_a².
    fn correlate_slot(&mut self) -> Result<f64, FilterError> {
        let w = &*self.weighting;
        let band = w.band;
        let n = self.buffer.len();
        self.buffer[..band.k_lower].fill(Complex64::new(0.0, 0.0));
        self.buffer[band.k_upper..n].fill(Complex64::new(0.0, 0.0));
        let norm = kernels::product_in_place(&mut self.buffer[band.range()], &self.signal_weighted, &w.inv_psd);
        let sigma_sq = 4.0 * w.delta_f_hz * norm;
        if !(sigma_sq > 0.0 && sigma_sq.is_finite()) {
            if let Some(index) = self.buffer[band.range()].iter().position(|c| !(c.re.is_finite() && c.im.is_finite()))
            {
                return Err(FilterError::NonFinite { which: "template", index: index + band.k_lower });
            }
            return Err(FilterError::ZeroNorm {
                which: "template",
                f_lower_hz: w.f_lower_hz,
                f_upper_hz: w.f_upper_hz,
            });
        }
        self.ifft.process_outofplace_with_scratch(&mut self.buffer, &mut self.lags, &mut self.scratch);
        Ok(sigma_sq)
    }

    /// Index and |z|² of the largest lag sample.
    fn peak_index(&self) -> (usize, f64) {
        kernels::peak(&self.lags)
    }

    /// The exact normalised correlation ẑ(t) = z(t)/(σ_a σ_s) and its first two time derivatives,
    /// by direct summation over the band.
    fn correlation_at(&self, template_band: &[Complex64], sigma_sq_template: f64, t_s: f64) -> [Complex64; 3] {
        let w = &*self.weighting;
        let m = phase_weighted_moments(template_band, &self.signal_weighted, w.band.k_lower, w.delta_f_hz, t_s);
        let inv = 1.0 / sigma_sq_template.sqrt();
        [m[0] * inv, m[1] * inv, m[2] * inv]
    }

    /// Maximise |ẑ(t)|² continuously within one lag of the parabolic estimate
    /// ([`maximise_correlation`] on the exact direct sums).
    fn refine_exact(&self, template_band: &[Complex64], sigma_sq_template: f64, result: &mut Overlap) {
        let (t, z) = maximise_correlation(
            |t| self.correlation_at(template_band, sigma_sq_template, t),
            result.t_c_s,
            self.lag_spacing_s(),
        );
        result.overlap = z.norm();
        result.t_c_s = t;
        result.phi_c_rad = z.arg();
    }

    /// Overlap maximised over t_c and φ_c against a template on the band bins.
    pub fn overlap_band(
        &mut self,
        template_band: &[Complex64],
        refinement: PeakRefinement,
    ) -> Result<Overlap, FilterError> {
        let sigma_sq_template = self.correlate(template_band)?;
        if refinement == PeakRefinement::Quadratic {
            return Ok(self.peak_of_correlation(sigma_sq_template));
        }
        // On the critically sampled lag grid a narrow peak can read as low as sinc(½) ≈ 0.64 of
        // its height at the nearest lag, so a lower sample may hide the highest peak: refine
        // every local maximum within that factor of the largest sample and keep the best.
        let mut best: Option<Overlap> = None;
        for j in self.candidate_peaks() {
            let mut result = self.peak_at(j, sigma_sq_template);
            self.refine_exact(template_band, sigma_sq_template, &mut result);
            if best.is_none_or(|b| result.overlap > b.overlap) {
                best = Some(result);
            }
        }
        Ok(best.unwrap_or_else(|| self.peak_of_correlation(sigma_sq_template)))
    }

    /// Lags of the local maxima of |ẑ|² in the buffer that reach [`SECONDARY_PEAK_FRACTION`]²
    /// of the largest, highest first, at most [`MAX_EXACT_PEAKS`] (the largest sample always
    /// first).
    fn candidate_peaks(&self) -> Vec<usize> {
        let (j_max, max) = self.peak_index();
        let floor = SECONDARY_PEAK_FRACTION * SECONDARY_PEAK_FRACTION * max;
        let b = &self.lags;
        let n = b.len();
        let mut peaks: Vec<(usize, f64)> = (0..n)
            .filter_map(|j| {
                let v = b[j].norm_sqr();
                (j != j_max && v >= floor && v >= b[(j + n - 1) % n].norm_sqr() && v > b[(j + 1) % n].norm_sqr())
                    .then_some((j, v))
            })
            .collect();
        peaks.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        std::iter::once(j_max).chain(peaks.into_iter().map(|p| p.0)).take(MAX_EXACT_PEAKS).collect()
    }

    /// Overlap (parabolic peak, [`PeakRefinement::Quadratic`]) of the template a generator wrote
    /// into [`Self::template_slot`]; the slot's content is consumed. For the exact refinement,
    /// keep a copy of the template and use [`Self::overlap_band`].
    pub fn overlap_slot(&mut self) -> Result<Overlap, FilterError> {
        let sigma_sq_template = self.correlate_slot()?;
        Ok(self.peak_of_correlation(sigma_sq_template))
    }

    /// Locate the peak of |ẑ| in the buffer and refine it with a parabola.
    fn peak_of_correlation(&self, sigma_sq_template: f64) -> Overlap {
        self.peak_at(self.peak_index().0, sigma_sq_template)
    }

    /// The parabola's estimate of the peak of |ẑ| at lag sample `j`.
    fn peak_at(&self, j: usize, sigma_sq_template: f64) -> Overlap {
        let n = self.lags.len();
        let samples = [self.lags[(j + n - 1) % n], self.lags[j], self.lags[(j + 1) % n]];
        parabolic_peak(samples, j, n, self.lag_spacing_s(), sigma_sq_template)
    }

    /// Overlap maximised over t_c and φ_c against a full one-sided template.
    pub fn overlap(&mut self, template: &[Complex64], refinement: PeakRefinement) -> Result<Overlap, FilterError> {
        let band = self.weighting.band;
        if template.len() != self.weighting.n_bins {
            return Err(FilterError::LengthMismatch { a: template.len(), b: self.weighting.n_bins });
        }
        self.overlap_band(&template[band.range()], refinement)
    }

    /// The normalised complex correlation ẑ(t_j) at every lag t_j = j/(n_fft Δf), j < n_fft
    /// (|ẑ| is the overlap maximised over phase at that lag). Written into `out`.
    pub fn correlation_series(&mut self, template: &[Complex64], out: &mut Vec<Complex64>) -> Result<(), FilterError> {
        let band_view = self.weighting.band_view(template)?;
        let sigma_sq = self.correlate(band_view)?;
        let inv = 1.0 / sigma_sq.sqrt();
        out.clear();
        out.extend(self.lags.iter().map(|z| z * inv));
        Ok(())
    }

    /// The normalised overlap (â_{t_c,φ_c}|ŝ) = Re[e^{−iφ_c} ẑ(t_c)] at a fixed t_c (s), φ_c (rad).
    pub fn overlap_at(&self, template: &[Complex64], t_c_s: f64, phi_c_rad: f64) -> Result<f64, FilterError> {
        let band_view = self.weighting.band_view(template)?;
        let sigma_sq = self.weighting.nonzero_sigma_sq(band_view, "template")?;
        let z = self.correlation_at(band_view, sigma_sq, t_c_s)[0];
        Ok((z * Complex64::from_polar(1.0, -phi_c_rad)).re)
    }
}

/// The maximum of |ẑ(t)|² within `half_window_s` of `t_guess_s`, for a correlation given with its
/// first two time derivatives (`moments(t)` = [ẑ, ẑ′, ẑ″]): Newton steps on g′ = 2 Re(ẑ*ẑ′),
/// g″ = 2(|ẑ′|² + Re(ẑ*ẑ″)), Brent's method on the window if Newton leaves it or the curvature has
/// the wrong sign. Returns (t, ẑ(t)).
pub(crate) fn maximise_correlation(
    mut moments: impl FnMut(f64) -> [Complex64; 3],
    t_guess_s: f64,
    half_window_s: f64,
) -> (f64, Complex64) {
    let mut t = t_guess_s;
    let mut converged = false;
    for _ in 0..12 {
        let [z, z1, z2] = moments(t);
        let g1 = 2.0 * (z.conj() * z1).re;
        let g2 = 2.0 * (z1.norm_sqr() + (z.conj() * z2).re);
        if !(g2 < 0.0) {
            break;
        }
        let step = -g1 / g2;
        t += step;
        if (t - t_guess_s).abs() > half_window_s {
            break;
        }
        if step.abs() < 1e-9 * half_window_s {
            converged = true;
            break;
        }
    }
    if !converged {
        let (t_best, _) = crate::numerics::optimise::brent_minimize(
            |t| -moments(t)[0].norm_sqr(),
            t_guess_s - half_window_s,
            t_guess_s + half_window_s,
            t_guess_s,
            1e-7 * half_window_s,
        );
        t = t_best;
    }
    (t, moments(t)[0])
}

/// The parabola's estimate of the peak of |ẑ| from the unnormalised samples z at lags j − 1, j,
/// j + 1 of an n-lag series spaced `lag_spacing_s` (the maximum over t_c and φ_c of
/// Huerta et al. 2017 Eq. over, between lags).
fn parabolic_peak(samples: [Complex64; 3], j: usize, n: usize, lag_spacing_s: f64, sigma_sq_template: f64) -> Overlap {
    let inv_sigma = 1.0 / sigma_sq_template.sqrt();
    let [zm, z0, zp] = samples.map(|z| z * inv_sigma);
    // Parabola through ln|ẑ| at lags −1, 0, +1 (exact for a Gaussian-shaped peak; on a
    // critically sampled band-limited lag grid it reads ~1e-3 low at worst — the Exact mode
    // removes that).
    let (y0, ym, yp) = (z0.norm().ln(), zm.norm().ln(), zp.norm().ln());
    let denom = ym - 2.0 * y0 + yp;
    let (delta, peak) = if denom < 0.0 {
        let d = (0.5 * (ym - yp) / denom).clamp(-0.5, 0.5);
        (d, y0 - 0.25 * (ym - yp) * d)
    } else {
        (0.0, y0)
    };
    // phase: parabola through the unwrapped arguments
    let a0 = z0.arg();
    let unwrap = |a: f64| {
        let mut d = a - a0;
        d -= (d / (2.0 * std::f64::consts::PI)).round() * 2.0 * std::f64::consts::PI;
        d
    };
    let (am, ap) = (unwrap(zm.arg()), unwrap(zp.arg()));
    let phase = a0 + 0.5 * (ap - am) * delta + 0.5 * (ap + am) * delta * delta;
    let peak = peak.exp();
    Overlap {
        overlap: peak,
        t_c_s: lag_to_time(j as f64 + delta, n, lag_spacing_s),
        phi_c_rad: wrap_phase(phase),
        sigma_sq_template,
    }
}

/// Lag (in samples, fractional) to time shift in s, wrapped into [−T/2, T/2).
fn lag_to_time(lag: f64, n: usize, lag_spacing_s: f64) -> f64 {
    let n = n as f64;
    let wrapped = if lag >= n / 2.0 { lag - n } else { lag };
    wrapped * lag_spacing_s
}

/// Wrap an angle into (−π, π].
fn wrap_phase(a: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut x = a.rem_euclid(two_pi);
    if x > std::f64::consts::PI {
        x -= two_pi;
    }
    x
}

/// The per-template loops of the filter (and of the single-precision screen), compiled twice — for the baseline target and with
/// AVX2 — and chosen at run time. The summation order is fixed by the code (four partial sums), not
/// by the vector width, so both versions give bit-identical results.
mod kernels {
    use num_complex::{Complex, Complex32, Complex64};

    /// buf_k ← conj(buf_k) s_k in place (in place: no write-allocate traffic for a second
    /// buffer); returns Σ |buf_k|² w_k of the template it held.
    #[inline(always)]
    fn product_body(buf: &mut [Complex64], signal: &[Complex64], inv_psd: &[f64]) -> f64 {
        let mut norm = [0.0f64; 4];
        let n_main = buf.len() / 4 * 4;
        for ((b4, s4), w4) in buf[..n_main]
            .chunks_exact_mut(4)
            .zip(signal[..n_main].chunks_exact(4))
            .zip(inv_psd[..n_main].chunks_exact(4))
        {
            for l in 0..4 {
                let (t, s) = (b4[l], s4[l]);
                norm[l] += (t.re * t.re + t.im * t.im) * w4[l];
                b4[l] = Complex64::new(t.re * s.re + t.im * s.im, t.re * s.im - t.im * s.re);
            }
        }
        for k in n_main..buf.len() {
            let (t, s) = (buf[k], signal[k]);
            norm[0] += (t.re * t.re + t.im * t.im) * inv_psd[k];
            buf[k] = Complex64::new(t.re * s.re + t.im * s.im, t.re * s.im - t.im * s.re);
        }
        (norm[0] + norm[1]) + (norm[2] + norm[3])
    }

    /// The index and value of the largest |z|², in one pass: a branch-free lane-wise maximum
    /// (eight lanes, which vectorises) per block of [`PEAK_BLOCK`] samples, the block that holds
    /// the largest kept, and the index looked up only in that block at the end. Ties go to the
    /// first index; NaN samples are skipped (a comparison with NaN is false).
    #[inline(always)]
    pub(super) fn peak_body<T: PeakSample>(buffer: &[Complex<T>]) -> (usize, T) {
        const LANES: usize = 8;
        let norm = |z: &Complex<T>| z.re * z.re + z.im * z.im;
        let (mut best, mut best_block) = (T::ZERO, 0usize);
        for (c, block) in buffer.chunks(PEAK_BLOCK).enumerate() {
            let mut lanes = [T::ZERO; LANES];
            let main = block.len() / LANES * LANES;
            for z8 in block[..main].chunks_exact(LANES) {
                for l in 0..LANES {
                    let v = norm(&z8[l]);
                    lanes[l] = if v > lanes[l] { v } else { lanes[l] };
                }
            }
            let mut m = T::ZERO;
            for v in lanes.into_iter().chain(block[main..].iter().map(norm)) {
                m = if v > m { v } else { m };
            }
            if m > best {
                (best, best_block) = (m, c);
            }
        }
        let start = best_block * PEAK_BLOCK;
        let i = buffer[start..].iter().take(PEAK_BLOCK).position(|z| norm(z) == best).unwrap_or(0);
        (start + i, best)
    }

    /// Samples per block of the peak search (a block's maximum is compared once).
    const PEAK_BLOCK: usize = 512;

    /// f64 or f32: what [`peak_body`] needs of a sample type.
    pub(super) trait PeakSample:
        Copy + PartialOrd + std::ops::Add<Output = Self> + std::ops::Mul<Output = Self>
    {
        const ZERO: Self;
    }
    impl PeakSample for f64 {
        const ZERO: Self = 0.0;
    }
    impl PeakSample for f32 {
        const ZERO: Self = 0.0;
    }

    /// The screen's fused convert-and-multiply: out_k ← f32(conj(t_k) s_k · scale), the product formed in
    /// f64 from the f64 template and the f32 signal (so no template value is rounded to f32 before
    /// the product) and rounded once; returns Σ|t_k|² w_k in f64, with the four partial sums of
    /// [`product_body`], so the same bits as the f64 path.
    #[inline(always)]
    pub(super) fn product_f32_body(
        out: &mut [Complex32],
        template: &[Complex64],
        signal: &[Complex32],
        inv_psd: &[f64],
        scale: f64,
    ) -> f64 {
        assert!(template.len() == out.len() && signal.len() == out.len() && inv_psd.len() == out.len());
        let mut norm = [0.0f64; 4];
        let n_main = out.len() / 4 * 4;
        let mul = |t: Complex64, s: Complex32| {
            let (sr, si) = (f64::from(s.re), f64::from(s.im));
            Complex32::new(((t.re * sr + t.im * si) * scale) as f32, ((t.re * si - t.im * sr) * scale) as f32)
        };
        for (((o4, t4), s4), w4) in out[..n_main]
            .chunks_exact_mut(4)
            .zip(template[..n_main].chunks_exact(4))
            .zip(signal[..n_main].chunks_exact(4))
            .zip(inv_psd[..n_main].chunks_exact(4))
        {
            for l in 0..4 {
                let t = t4[l];
                norm[l] += (t.re * t.re + t.im * t.im) * w4[l];
                o4[l] = mul(t, s4[l]);
            }
        }
        for k in n_main..out.len() {
            let t = template[k];
            norm[0] += (t.re * t.re + t.im * t.im) * inv_psd[k];
            out[k] = mul(t, signal[k]);
        }
        (norm[0] + norm[1]) + (norm[2] + norm[3])
    }

    crate::numerics::simd::dispatch_avx2! {
        /// (s · t*) w into `buf` (the template's place) and the template's Σ|t|² w.
        fn product_kernel(buf: &mut [Complex64], signal: &[Complex64], inv_psd: &[f64]) -> f64 => product_body
    }

    pub(super) fn product_in_place(buf: &mut [Complex64], signal: &[Complex64], inv_psd: &[f64]) -> f64 {
        assert!(signal.len() == buf.len() && inv_psd.len() == buf.len());
        product_kernel(buf, signal, inv_psd)
    }

    crate::numerics::simd::dispatch_avx2! {
        /// The index and value of the largest |z|².
        pub(super) fn peak(buffer: &[Complex64]) -> (usize, f64) => peak_body
    }

    crate::numerics::simd::dispatch_avx2! {
        /// The index and value of the largest |z|² of a single-precision series.
        pub(super) fn peak_f32(buffer: &[Complex32]) -> (usize, f32) => peak_body
    }

    crate::numerics::simd::dispatch_avx2! {
        /// f32(conj(t) s) into `out` and the template's Σ|t|² w (f64).
        pub(super) fn product_f32(out: &mut [Complex32], template: &[Complex64], signal: &[Complex32], inv_psd: &[f64], scale: f64) -> f64 => product_f32_body
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cutoffs_follow_pycbc() {
        let b = cutoff_bins(15.0, Some(4096.0), 0.0625, 65537).unwrap();
        assert_eq!(b, Band { k_lower: 240, k_upper: 65536 });
        let b = cutoff_bins(15.0, None, 0.25, 16385).unwrap();
        assert_eq!(b, Band { k_lower: 60, k_upper: 16384 });
        assert!(matches!(cutoff_bins(20.0, Some(15.0), 0.25, 100), Err(FilterError::EmptyBand { .. })));
        assert!(matches!(cutoff_bins(15.0, Some(4096.0), 0.25, 100), Err(FilterError::BandAboveNyquist { .. })));
        assert!(matches!(cutoff_bins(15.0, Some(20.0), 0.0, 100), Err(FilterError::BadDeltaF { .. })));
        assert!(matches!(cutoff_bins(-1.0, Some(20.0), 0.25, 100), Err(FilterError::NegativeFrequency { .. })));
    }

    /// The dispatched kernels give the portable bodies' bits; the peak search finds the first
    /// index of the largest |z|² (checked against a plain scan) across block boundaries.
    #[test]
    fn kernels_are_bit_identical_and_peak_is_the_argmax() {
        use num_complex::Complex32;
        let n = 5000;
        let t: Vec<Complex64> =
            (0..n).map(|k| Complex64::new((k as f64 * 0.37).sin(), (k as f64 * 0.11).cos()) * 1e-21).collect();
        let s: Vec<Complex32> =
            (0..n).map(|k| Complex32::new((k as f32 * 0.07).cos(), (k as f32 * 0.3).sin())).collect();
        let w: Vec<f64> = (0..n).map(|k| 1e42 / (1.0 + k as f64)).collect();
        let (mut a, mut b) = (vec![Complex32::new(0.0, 0.0); n], vec![Complex32::new(0.0, 0.0); n]);
        let na = kernels::product_f32(&mut a, &t, &s, &w, 0.5);
        let nb = kernels::product_f32_body(&mut b, &t, &s, &w, 0.5);
        assert_eq!(na.to_bits(), nb.to_bits());
        assert!(a.iter().zip(&b).all(|(x, y)| x.re.to_bits() == y.re.to_bits() && x.im.to_bits() == y.im.to_bits()));
        // σ² of the f32 product is the f64 path's, bit for bit
        let mut t64 = t.clone();
        let s64: Vec<Complex64> = s.iter().map(|c| Complex64::new(c.re.into(), c.im.into())).collect();
        assert_eq!(kernels::product_in_place(&mut t64, &s64, &w).to_bits(), na.to_bits());
        for j_max in [0, 1, 511, 512, 513, 4095, 4999] {
            let mut z: Vec<Complex64> = (0..n).map(|k| Complex64::new((k as f64 * 0.9).sin(), 0.5)).collect();
            z[j_max] = Complex64::new(3.0, -1.0);
            z[(j_max + 700) % n] = Complex64::new(-1.0, 3.0); // a tie later: the first index wins
            let plain = (0..n).fold(0, |b, k| if z[k].norm_sqr() > z[b].norm_sqr() { k } else { b });
            let first = plain.min(j_max);
            assert_eq!(kernels::peak(&z), (first, 10.0));
            assert_eq!(kernels::peak(&z), kernels::peak_body(&z));
            let z32: Vec<Complex32> = z.iter().map(|c| Complex32::new(c.re as f32, c.im as f32)).collect();
            assert_eq!(kernels::peak_f32(&z32), (first, 10.0));
        }
    }

    /// The out-of-place inverse FFT the filter uses gives the bits of an in-place one, on a
    /// 2·3·5-smooth length that is not a power of two.
    #[test]
    fn out_of_place_transform_gives_in_place_bits() {
        let (df, n_bins) = (0.5, 3001);
        let w = NoiseWeighting::new(&crate::psd::ZdhpPsd, df, n_bins, 15.0, Some(1400.0)).unwrap();
        let mf = MatchedFilter::new(w);
        assert_ne!(mf.n_fft().count_ones(), 1, "n_fft = {}", mf.n_fft());
        let band = mf.weighting().band();
        let sig: Vec<Complex64> =
            (0..n_bins).map(|k| Complex64::from_polar(1e-22, (k as f64).powf(1.4) * 1e-2)).collect();
        let tmpl: Vec<Complex64> =
            (0..n_bins).map(|k| Complex64::from_polar(1e-22, (k as f64).powf(1.41) * 1e-2)).collect();
        let mut sf = mf.with_signal(&sig).unwrap();
        let mut z = Vec::new();
        sf.correlation_series(&tmpl, &mut z).unwrap();
        let mut buf = vec![Complex64::new(0.0, 0.0); mf.n_fft()];
        buf[band.range()].copy_from_slice(&tmpl[band.range()]);
        let norm = kernels::product_in_place(&mut buf[band.range()], &sf.signal_weighted, &mf.weighting().inv_psd);
        let mut scratch = vec![Complex64::new(0.0, 0.0); mf.ifft.get_inplace_scratch_len()];
        mf.ifft.process_with_scratch(&mut buf, &mut scratch);
        let inv = 1.0 / (4.0 * df * norm).sqrt();
        assert!(z.iter().zip(&buf).all(|(a, b)| *a == b * inv));
    }

    #[test]
    fn phasor_sum_matches_direct() {
        let terms: Vec<Complex64> =
            (0..1000).map(|k| Complex64::new((k as f64).sin(), (k as f64 * 0.7).cos())).collect();
        let (k0, df, t) = (37, 0.125, 0.123456);
        let direct: Complex64 = terms
            .iter()
            .enumerate()
            .map(|(m, c)| c * Complex64::from_polar(1.0, 2.0 * std::f64::consts::PI * (k0 + m) as f64 * df * t))
            .sum();
        let ones = vec![Complex64::new(1.0, 0.0); terms.len()];
        let [fast, d1, _] = phase_weighted_moments(&ones, &terms, k0, df, t);
        let direct_d1: Complex64 = terms
            .iter()
            .enumerate()
            .map(|(m, c)| {
                let omega = 2.0 * std::f64::consts::PI * (k0 + m) as f64 * df;
                c * Complex64::new(0.0, omega) * Complex64::from_polar(1.0, omega * t)
            })
            .sum();
        assert!((d1 - direct_d1).norm() < 1e-11 * direct_d1.norm());
        assert!((fast - direct).norm() < 1e-11 * direct.norm().max(1.0));
    }
}
