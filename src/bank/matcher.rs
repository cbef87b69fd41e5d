//! The match between two quasi-circular templates, and the neighbour index that limits which
//! templates a proposal is compared with.
//!
//! **Analysis grid.** One grid for a whole bank, so that the match of a pair never depends on which
//! other templates are around (the bank is then a deterministic function of the proposals): Δf and
//! the one-sided length come from [`analysis_grid`] for the longest Newtonian chirp time τ₀ of the
//! region at f_lower (its lightest chirp mass; `analysis_grid` adds 25 % and 2 s for the merger,
//! ringdown and post-Newtonian lengthening), at the bank's sample rate. The band is [f_lower,
//! f_upper) with f_upper = min(Nyquist, the approximant's own end frequency at the region's smallest
//! total mass) unless the settings give one. At the default 4096 Hz (f_upper ≤ 2048 Hz) the content
//! that BBH and NSBH templates above ~5 M☉ have above 2048 Hz changes their matches by < 1e-4.
//!
//! **Match.** The proposal (or the point being checked) is the signal of a [`SignalFilter`]
//! (whitened and normalised once); each candidate template's h̃₊ on the band is filtered against it,
//! maximising over t_c and φ_c. The screen uses [`PeakRefinement::Quadratic`], which reads at most
//! ~1e-3 low on the critically sampled lag grid; when the screen value lies within
//! [`EXACT_MARGIN`] of the threshold the decision is taken on [`PeakRefinement::Exact`].
//!
//! **Cost and cache.** Generating a template costs about as much as two matches (`cargo bench
//! --bench templates` and `--bench filter` measure both), so regenerating a template for every
//! match would triple the cost of a match, so kept templates are cached in memory (single
//! precision, 1 MB each at these settings) up to a budget (`--cache-mb`, default 2 GiB) and
//! regenerated beyond it; cached or not, a template enters a match through the same rounding, so the
//! budget never changes a bank.
//!
//! **Neighbours.** Templates are indexed by their chirp times (τ₀, τ₃) at f_lower, which are close to
//! flat coordinates of the match metric. A proposal is compared only with templates in a window
//! |Δτ₀| ≤ w₀ (and |Δτ₃| ≤ w₃ when set), nearest first (in (Δτ₀/w₀)² + (Δτ₃/s₃)²), stopping at the
//! first template that covers it — sbank's τ₀ neighbourhood. Matches above 0.97 in the
//! [5, 10] M☉, |χ| ≤ 0.5 region at 15 Hz were measured to reach |Δτ₀| ≈ 0.10 s and |Δτ₃| ≈ 0.018 s,
//! so the defaults ([`DEFAULT_TAU0_WINDOW_S`], [`DEFAULT_TAU3_WINDOW_S`]) leave a factor ≥ 5.

use std::sync::Arc;

use num_complex::{Complex32, Complex64};

use super::{BankError, MatchSettings, Region, Template};
use crate::filter::{MatchSetup, MatchedFilter, PeakRefinement, SignalFilter};
use crate::waveform::quasicircular::{model_end_frequency_hz, validate, FdGrid, QuasiCircularGenerator};
use crate::waveform::BinaryParams;

/// Screen values within this distance of the minimal match are recomputed with the exact peak.
pub const EXACT_MARGIN: f64 = 1e-3;
/// Default half-width of the τ₀ neighbourhood, s.
pub const DEFAULT_TAU0_WINDOW_S: f64 = 0.5;
/// Default half-width of the τ₃ neighbourhood, s.
pub const DEFAULT_TAU3_WINDOW_S: f64 = 0.1;

/// The neighbourhood a proposal is compared in.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Window {
    /// Half-width in τ₀, s (`f64::INFINITY`: no limit).
    pub tau0_s: f64,
    /// Half-width in τ₃, s (`None`: no limit).
    pub tau3_s: Option<f64>,
}

impl Default for Window {
    fn default() -> Self {
        Self { tau0_s: DEFAULT_TAU0_WINDOW_S, tau3_s: Some(DEFAULT_TAU3_WINDOW_S) }
    }
}

impl Window {
    /// Every template (exhaustive comparison).
    pub const EVERYTHING: Window = Window { tau0_s: f64::INFINITY, tau3_s: None };

    /// Both half-widths multiplied by `factor`.
    pub fn scaled(&self, factor: f64) -> Self {
        Self { tau0_s: self.tau0_s * factor, tau3_s: self.tau3_s.map(|w| w * factor) }
    }

    pub fn validate(&self) -> Result<(), BankError> {
        if !(self.tau0_s > 0.0) || self.tau3_s.is_some_and(|w| !(w > 0.0)) {
            return Err(BankError::Settings(format!("neighbourhood half-widths must be positive: {self:?}")));
        }
        Ok(())
    }
}

/// The analysis grid and waveform generator of a bank, and the matched filter on it.
pub struct MatchEngine {
    settings: MatchSettings,
    grid: FdGrid,
    generator: QuasiCircularGenerator,
    filter: MatchedFilter,
    f_upper_hz: f64,
    longest_s: f64,
}

impl MatchEngine {
    /// The engine for `settings` over `region` (see the module documentation for the grid).
    pub fn new(settings: &MatchSettings, region: &Region) -> Result<Self, BankError> {
        settings.validate()?;
        check_region_for_approximant(settings, region)?;
        let f_lower = settings.f_lower_hz;
        let longest_s = region.longest_chirp_time_s(f_lower);
        let nyquist = settings.sample_rate_hz / 2.0;
        let f_upper = match settings.f_upper_hz {
            Some(f) => f.min(nyquist),
            None => {
                let m = region.min_total_mass();
                let p = BinaryParams::new(m / 2.0, m / 2.0).with_spins(region.spin1z.max, region.spin2z.max);
                model_end_frequency_hz(settings.approximant, &p).min(nyquist)
            }
        };
        let f_upper_arg = (f_upper < nyquist).then_some(f_upper);
        let psd = settings.psd.load()?;
        let MatchSetup { filter, grid } =
            MatchSetup::for_duration(psd.as_ref(), longest_s, settings.sample_rate_hz, f_lower, f_upper_arg)?;
        let generator = QuasiCircularGenerator::new(settings.approximant, &grid)?;
        Ok(Self { settings: settings.clone(), grid, generator, filter, f_upper_hz: f_upper, longest_s })
    }

    pub fn settings(&self) -> &MatchSettings {
        &self.settings
    }
    pub fn grid(&self) -> &FdGrid {
        &self.grid
    }
    pub fn delta_f_hz(&self) -> f64 {
        self.grid.delta_f_hz
    }
    /// Upper cutoff actually used, Hz.
    pub fn f_upper_hz(&self) -> f64 {
        self.f_upper_hz
    }
    /// The longest chirp time the grid was sized for, s.
    pub fn longest_chirp_time_s(&self) -> f64 {
        self.longest_s
    }
    /// Number of band bins of a template.
    pub fn band_len(&self) -> usize {
        self.grid.band.len()
    }
    /// Inverse-FFT length of a match.
    pub fn n_fft(&self) -> usize {
        self.filter.n_fft()
    }
    /// h̃₊ of the template (face-on, 1 Mpc) on the band bins.
    pub fn generate_into(&self, t: &Template, out: &mut [Complex64]) -> Result<(), BankError> {
        self.generator.plus_band(&t.params(self.settings.f_lower_hz), out)?;
        Ok(())
    }

    /// h̃₊ of the template on the band bins, in a new vector.
    pub fn generate(&self, t: &Template) -> Result<Vec<Complex64>, BankError> {
        let mut out = vec![Complex64::new(0.0, 0.0); self.band_len()];
        self.generate_into(t, &mut out)?;
        Ok(out)
    }

    /// A filter with `band` (a template's h̃ on the band bins) as its signal.
    pub fn signal(&self, band: &[Complex64]) -> Result<SignalFilter, BankError> {
        Ok(self.filter.with_signal_band(band)?)
    }
}

/// Refuse regions the approximant cannot generate (e.g. IMRPhenomD beyond q = 18 or |χ| > 0.99),
/// before any work is done: the extreme mass ratio and spins of the region are validated.
fn check_region_for_approximant(settings: &MatchSettings, region: &Region) -> Result<(), BankError> {
    let pts = region.boundary_samples(400);
    let q_max = pts.iter().map(|&(a, b)| (a, b)).max_by(|x, y| (x.0 / x.1).total_cmp(&(y.0 / y.1)));
    let Some((m1, m2)) = q_max else {
        return Err(BankError::Region("no mass pair satisfies all the mass constraints".into()));
    };
    let mut spins = vec![region.spin1z, region.spin2z];
    if let Some(ns) = region.ns_spins {
        spins.push(ns.spin);
    }
    for iv in spins {
        for s in [iv.min, iv.max] {
            let p = BinaryParams::new(m1, m2).with_spins(s, s).with_f_lower(settings.f_lower_hz);
            validate(settings.approximant, &p).map_err(|e| {
                BankError::Region(format!("{} cannot cover the region: {e}", settings.approximant.name()))
            })?;
        }
    }
    Ok(())
}

/// Counters of the work done by a match loop.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct MatchCounters {
    /// Matches screened (quadratic peak).
    pub matches: u64,
    /// Matches recomputed with the exact peak.
    pub exact: u64,
    /// Template waveforms generated because they were not cached.
    pub regenerated: u64,
}

impl MatchCounters {
    pub fn add(&mut self, o: &MatchCounters) {
        self.matches += o.matches;
        self.exact += o.exact;
        self.regenerated += o.regenerated;
    }
}

/// Whether `template_band` covers the filter's signal at `min_match`: the quadratic screen,
/// refined exactly within [`EXACT_MARGIN`] of the threshold. Returns (covered, best estimate of the
/// match).
pub fn covers(
    sf: &mut SignalFilter,
    template_band: &[Complex64],
    min_match: f64,
    counters: &mut MatchCounters,
) -> Result<(bool, f64), BankError> {
    counters.matches += 1;
    let q = sf.overlap_band(template_band, PeakRefinement::Quadratic)?.overlap;
    if (q - min_match).abs() < EXACT_MARGIN {
        counters.exact += 1;
        let e = sf.overlap_band(template_band, PeakRefinement::Exact)?.overlap;
        return Ok((e >= min_match, e));
    }
    Ok((q >= min_match, q))
}

#[derive(Debug, Clone, Copy)]
struct Entry {
    tau0: f64,
    tau3: f64,
    /// τ₃ with the 1.5PN spin–orbit term ([`spin_corrected_tau3`]), for the ordering only.
    tau3_spin: f64,
    index: usize,
}

/// The 1.5PN spin–orbit coefficient β = (1/12) Σᵢ χᵢ (113 mᵢ²/M² + 75η) (Poisson & Will 1995,
/// Eq. 2.4b; it enters the 1.5PN phase and chirp time as 4π → 4π − β).
pub fn spin_orbit_beta(t: &Template) -> f64 {
    let m = t.mass1 + t.mass2;
    let eta = t.mass1 * t.mass2 / (m * m);
    let term = |mi: f64, chi: f64| chi * (113.0 * (mi / m) * (mi / m) + 75.0 * eta);
    (term(t.mass1, t.spin1z) + term(t.mass2, t.spin2z)) / 12.0
}

/// τ₃ scaled by (4π − β)/(4π): the chirp time the aligned spins mimic. Templates close in (τ₀, this)
/// match well even when their non-spinning τ₃ differ (the mass–spin degeneracy), so candidates are
/// tried in this order; the window itself stays in the non-spinning τ₃.
pub fn spin_corrected_tau3(t: &Template, tau3: f64) -> f64 {
    tau3 * (1.0 - spin_orbit_beta(t) / (4.0 * std::f64::consts::PI))
}

/// Templates sorted by τ₀ (then by index), for window queries.
#[derive(Debug, Clone, Default)]
pub struct NeighbourIndex {
    entries: Vec<Entry>,
}

impl NeighbourIndex {
    pub fn len(&self) -> usize {
        self.entries.len()
    }
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Add template `index` with chirp times (τ₀, τ₃) and the spin-corrected τ₃ it is ordered by.
    pub fn insert(&mut self, tau0: f64, tau3: f64, tau3_spin: f64, index: usize) {
        let at = self.entries.partition_point(|e| e.tau0 < tau0 || (e.tau0 == tau0 && e.index < index));
        self.entries.insert(at, Entry { tau0, tau3, tau3_spin, index });
    }

    /// Indices of the templates in `window` around (τ₀, τ₃) with index ≥ `min_index`, nearest in
    /// (τ₀, spin-corrected τ₃) first (ties by index), written into `out`. The order only decides how
    /// soon a covering template is found, never whether one is.
    pub fn candidates(
        &self,
        (tau0, tau3, tau3_spin): (f64, f64, f64),
        window: &Window,
        min_index: usize,
        out: &mut Vec<(f64, usize)>,
    ) {
        out.clear();
        let lo = self.entries.partition_point(|e| e.tau0 < tau0 - window.tau0_s);
        let hi = self.entries.partition_point(|e| e.tau0 <= tau0 + window.tau0_s);
        let s0 = if window.tau0_s.is_finite() { window.tau0_s } else { DEFAULT_TAU0_WINDOW_S };
        let s3 = window.tau3_s.unwrap_or(s0 * DEFAULT_TAU3_WINDOW_S / DEFAULT_TAU0_WINDOW_S);
        for e in &self.entries[lo..hi] {
            if e.index < min_index {
                continue;
            }
            let d3 = e.tau3 - tau3;
            if window.tau3_s.is_some_and(|w| d3.abs() > w) {
                continue;
            }
            let d0 = (e.tau0 - tau0) / s0;
            let ds = (e.tau3_spin - tau3_spin) / s3;
            out.push((d0 * d0 + ds * ds, e.index));
        }
        out.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    }
}

/// Template waveforms are held in single precision, scaled by 2⁷⁰ (exact) so that h̃ at 1 Mpc
/// (~1e-21 … 1e-27) sits far from the float32 range limits. Every template waveform a match uses —
/// cached or generated on demand — goes through this rounding, so a match never depends on whether
/// the template was cached (the bank never depends on the memory budget). The rounding changes
/// matches by ~1e-7.
const STORE_SCALE: f64 = 1_180_591_620_717_411_303_424.0; // 2^70

fn to_store(x: &Complex64) -> Complex32 {
    Complex32::new((x.re * STORE_SCALE) as f32, (x.im * STORE_SCALE) as f32)
}

fn from_store(x: &Complex32) -> Complex64 {
    Complex64::new(x.re as f64 / STORE_SCALE, x.im as f64 / STORE_SCALE)
}

/// Round a waveform in place exactly as storing and loading it would.
pub fn round_like_store(w: &mut [Complex64]) {
    for x in w {
        *x = from_store(&to_store(x));
    }
}

/// Templates with their chirp times, neighbour index and (within a memory budget) cached waveforms.
pub struct TemplateStore {
    f_lower_hz: f64,
    templates: Vec<Template>,
    waveforms: Vec<Option<Arc<Vec<Complex32>>>>,
    index: NeighbourIndex,
    cached_bytes: usize,
    budget_bytes: usize,
}

impl TemplateStore {
    pub fn new(f_lower_hz: f64, budget_bytes: usize) -> Self {
        Self {
            f_lower_hz,
            templates: Vec::new(),
            waveforms: Vec::new(),
            index: NeighbourIndex::default(),
            cached_bytes: 0,
            budget_bytes,
        }
    }

    pub fn len(&self) -> usize {
        self.templates.len()
    }
    pub fn is_empty(&self) -> bool {
        self.templates.is_empty()
    }
    pub fn templates(&self) -> &[Template] {
        &self.templates
    }
    pub fn into_templates(self) -> Vec<Template> {
        self.templates
    }
    /// Bytes of waveforms held in memory.
    pub fn cached_bytes(&self) -> usize {
        self.cached_bytes
    }
    /// Number of templates whose waveform is cached.
    pub fn cached_count(&self) -> usize {
        self.waveforms.iter().filter(|w| w.is_some()).count()
    }
    /// Bytes one cached waveform of `band_len` bins takes.
    pub fn bytes_per_waveform(band_len: usize) -> usize {
        band_len * std::mem::size_of::<Complex32>()
    }

    /// Add a template; its waveform (f64, on the band) is cached when given and within the budget.
    pub fn push(&mut self, t: Template, waveform: Option<&[Complex64]>) {
        let index = self.templates.len();
        let (tau0, tau3) = t.chirp_times(self.f_lower_hz);
        self.templates.push(t);
        self.index.insert(tau0, tau3, spin_corrected_tau3(&t, tau3), index);
        let keep = waveform.filter(|w| self.cached_bytes + Self::bytes_per_waveform(w.len()) <= self.budget_bytes);
        let stored = keep.map(|w| {
            self.cached_bytes += Self::bytes_per_waveform(w.len());
            Arc::new(w.iter().map(to_store).collect::<Vec<Complex32>>())
        });
        self.waveforms.push(stored);
    }

    /// Generate (in parallel) and cache the waveforms of the templates not cached, in index order,
    /// until the budget is reached.
    pub fn fill_cache(&mut self, engine: &MatchEngine) -> Result<(), BankError> {
        use rayon::prelude::*;
        let per = Self::bytes_per_waveform(engine.band_len());
        let room = self.budget_bytes.saturating_sub(self.cached_bytes) / per.max(1);
        let todo: Vec<usize> = (0..self.len()).filter(|&i| self.waveforms[i].is_none()).take(room).collect();
        let generated: Vec<Result<Vec<Complex32>, BankError>> =
            todo.par_iter().map(|&i| Ok(engine.generate(&self.templates[i])?.iter().map(to_store).collect())).collect();
        for (i, w) in todo.into_iter().zip(generated) {
            self.waveforms[i] = Some(Arc::new(w?));
            self.cached_bytes += per;
        }
        Ok(())
    }

    /// Candidate templates around `t` (see [`NeighbourIndex::candidates`]).
    pub fn candidates(&self, t: &Template, window: &Window, min_index: usize, out: &mut Vec<(f64, usize)>) {
        let (tau0, tau3) = t.chirp_times(self.f_lower_hz);
        self.index.candidates((tau0, tau3, spin_corrected_tau3(t, tau3)), window, min_index, out);
    }

    /// The waveform of template `i` in `scratch`: the cached one, or generated (and rounded the same
    /// way).
    pub fn waveform<'a>(
        &self,
        i: usize,
        engine: &MatchEngine,
        scratch: &'a mut Vec<Complex64>,
        counters: &mut MatchCounters,
    ) -> Result<&'a [Complex64], BankError> {
        scratch.resize(engine.band_len(), Complex64::new(0.0, 0.0));
        match &self.waveforms[i] {
            Some(w) => {
                for (o, x) in scratch.iter_mut().zip(w.iter()) {
                    *o = from_store(x);
                }
            }
            None => {
                counters.regenerated += 1;
                engine.generate_into(&self.templates[i], scratch)?;
                round_like_store(scratch);
            }
        }
        Ok(scratch)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_queries_are_sorted_and_bounded() {
        let mut ix = NeighbourIndex::default();
        for (i, (t0, t3)) in [(10.0, 1.0), (10.2, 1.05), (9.7, 0.98), (12.0, 1.2), (10.1, 2.0)].into_iter().enumerate()
        {
            ix.insert(t0, t3, t3, i);
        }
        let mut out = Vec::new();
        ix.candidates((10.05, 1.01, 1.01), &Window { tau0_s: 0.5, tau3_s: Some(0.1) }, 0, &mut out);
        let idx: Vec<usize> = out.iter().map(|c| c.1).collect();
        assert_eq!(idx, vec![0, 1, 2]);
        ix.candidates((10.05, 1.01, 1.01), &Window { tau0_s: 0.5, tau3_s: None }, 1, &mut out);
        let idx: Vec<usize> = out.iter().map(|c| c.1).collect();
        assert_eq!(idx, vec![1, 2, 4]);
        ix.candidates((10.05, 1.01, 1.01), &Window::EVERYTHING, 0, &mut out);
        assert_eq!(out.len(), 5);
        // the order follows the spin-corrected τ₃, the window the plain one
        let mut ix = NeighbourIndex::default();
        ix.insert(10.0, 1.0, 1.09, 0);
        ix.insert(10.1, 1.05, 1.0, 1);
        ix.insert(10.0, 1.2, 1.0, 2);
        ix.candidates((10.0, 1.0, 1.0), &Window { tau0_s: 0.5, tau3_s: Some(0.1) }, 0, &mut out);
        assert_eq!(out.iter().map(|c| c.1).collect::<Vec<_>>(), vec![1, 0]);
    }

    #[test]
    fn spin_orbit_beta_and_chirp_time() {
        // equal masses, equal spins: β = χ(113 − 76η)/12
        let t = Template::new(10.0, 10.0, 0.5, 0.5);
        assert!((spin_orbit_beta(&t) - 0.5 * (113.0 - 19.0) / 12.0).abs() < 1e-14);
        assert_eq!(spin_corrected_tau3(&Template::new(10.0, 5.0, 0.0, 0.0), 2.0), 2.0);
        // aligned spins lengthen the signal: a smaller effective τ₃ (less 1.5PN shortening)
        assert!(spin_corrected_tau3(&t, 1.0) < 1.0);
    }
}
