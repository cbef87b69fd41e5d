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

use std::sync::Arc;

use num_complex::Complex64;
use rustfft::{Fft, FftPlanner};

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
    /// 4 Δf s̃_k / (S_k σ_s) on the band bins.
    signal_weighted: Arc<Vec<Complex64>>,
    sigma_sq_signal: f64,
    buffer: Vec<Complex64>,
    scratch: Vec<Complex64>,
}

impl Clone for SignalFilter {
    fn clone(&self) -> Self {
        Self {
            weighting: self.weighting.clone(),
            ifft: self.ifft.clone(),
            signal_weighted: self.signal_weighted.clone(),
            sigma_sq_signal: self.sigma_sq_signal,
            buffer: vec![Complex64::new(0.0, 0.0); self.buffer.len()],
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
        Ok(Self { weighting: Arc::new(weighting), ifft })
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
        let w = &self.weighting;
        let sigma_sq = w.nonzero_sigma_sq(signal_band, "signal")?;
        let scale = 4.0 * w.delta_f_hz / sigma_sq.sqrt();
        let signal_weighted = signal_band.iter().zip(&w.inv_psd).map(|(s, iw)| s * (iw * scale)).collect();
        let n_fft = self.ifft.len();
        Ok(SignalFilter {
            weighting: self.weighting.clone(),
            ifft: self.ifft.clone(),
            signal_weighted: Arc::new(signal_weighted),
            sigma_sq_signal: sigma_sq,
            buffer: vec![Complex64::new(0.0, 0.0); n_fft],
            scratch: vec![Complex64::new(0.0, 0.0); self.ifft.get_inplace_scratch_len()],
        })
    }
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

    /// Turn the template in the slot into ẑ(t_j) in place (product with the whitened signal,
    /// zero outside the band, inverse FFT); returns σ_a².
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
        self.ifft.process_with_scratch(&mut self.buffer, &mut self.scratch);
        Ok(sigma_sq)
    }

    /// Index and |ẑ|² of the largest sample of the buffer.
    fn peak_index(&self) -> (usize, f64) {
        kernels::peak(&self.buffer)
    }

    fn lag_to_time(&self, lag: f64) -> f64 {
        let n = self.buffer.len() as f64;
        let wrapped = if lag >= n / 2.0 { lag - n } else { lag };
        wrapped * self.lag_spacing_s()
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
        let b = &self.buffer;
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
        let inv_sigma = 1.0 / sigma_sq_template.sqrt();
        let n = self.buffer.len();
        let z0 = self.buffer[j] * inv_sigma;
        let zm = self.buffer[(j + n - 1) % n] * inv_sigma;
        let zp = self.buffer[(j + 1) % n] * inv_sigma;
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
            t_c_s: self.lag_to_time(j as f64 + delta),
            phi_c_rad: wrap_phase(phase),
            sigma_sq_template,
        }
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
        out.extend(self.buffer.iter().map(|z| z * inv));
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
    moments: impl Fn(f64) -> [Complex64; 3],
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

/// Wrap an angle into (−π, π].
fn wrap_phase(a: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut x = a.rem_euclid(two_pi);
    if x > std::f64::consts::PI {
        x -= two_pi;
    }
    x
}

/// The two per-template loops of the filter, compiled twice — for the baseline target and with
/// AVX2 — and chosen at run time. The summation order is fixed by the code (four partial sums), not
/// by the vector width, so both versions give bit-identical results.
mod kernels {
    use num_complex::Complex64;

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

    /// A branch-free lane-wise maximum of |z|² per chunk (vectorises); the index is looked up only
    /// in chunks that raise the maximum.
    #[inline(always)]
    fn peak_body(buffer: &[Complex64]) -> (usize, f64) {
        const CHUNK: usize = 64;
        let norm = |z: &Complex64| z.re * z.re + z.im * z.im;
        let mut best = (0usize, -1.0f64);
        for (c, chunk) in buffer.chunks(CHUNK).enumerate() {
            let mut lanes = [0.0f64; 4];
            let main = chunk.len() / 4 * 4;
            for z4 in chunk[..main].chunks_exact(4) {
                for l in 0..4 {
                    let v = norm(&z4[l]);
                    lanes[l] = if v > lanes[l] { v } else { lanes[l] };
                }
            }
            let mut m = lanes[0].max(lanes[1]).max(lanes[2].max(lanes[3]));
            for z in &chunk[main..] {
                m = m.max(norm(z));
            }
            if m > best.1 {
                let i = chunk.iter().position(|z| norm(z) == m).unwrap_or(0);
                best = (c * CHUNK + i, m);
            }
        }
        best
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
