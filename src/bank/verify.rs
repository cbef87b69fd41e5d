//! Bank verification: fitting factors of random quasi-circular points in the bank's region.
//!
//! N points are drawn from a seeded [`Xoshiro256StarStar`] (by default with the stochastic
//! builder's proposal distribution, uniform in (τ₀, τ₃); or uniform in the component masses). The
//! fitting factor of a point is its best match over the bank's templates, computed on the bank's own
//! analysis grid ([`MatchEngine`]): every template in a τ₀/τ₃ window around the point (or every
//! template, `exhaustive`) is screened with the quadratic peak, and those within 2 × 1e-3 of the best
//! screen value are recomputed with the exact peak; the fitting factor is the largest exact value.
//! A window that misses the best template can only lower a fitting factor, never raise it.
//!
//! The report gives the fraction of points at or above the minimal match and the distribution of
//! fitting factors: minimum, 1 % and 5 % quantiles and median (linear interpolation between order
//! statistics, numpy's default).

use std::time::Instant;

use num_complex::Complex64;
use rayon::prelude::*;

use super::matcher::{MatchCounters, MatchEngine, TemplateStore, Window, EXACT_MARGIN};
use super::{Bank, BankError, Template, DEFAULT_MIN_MATCH};
use crate::filter::PeakRefinement;
use crate::progress::{Observer, VerifyProgress};
use crate::rng::Xoshiro256StarStar;

/// How the check points are distributed over the region.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum PointDistribution {
    /// The stochastic builder's proposal distribution (uniform in τ₀, τ₃; sbank's spin draw).
    #[default]
    ChirpTimes,
    /// Uniform in (m₁, m₂) over the region, spins uniform in each component's range.
    ComponentMasses,
}

/// Settings of a verification.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct VerifyConfig {
    pub n_points: usize,
    pub seed: u64,
    /// Threshold of the reported fraction (default: the bank's minimal match, else 0.97).
    pub min_match: Option<f64>,
    /// Neighbourhood of the pre-filter (`None`: compare with every template).
    pub window: Option<Window>,
    pub distribution: PointDistribution,
    /// Memory for cached template waveforms, bytes.
    pub cache_budget_bytes: usize,
}

impl Default for VerifyConfig {
    fn default() -> Self {
        Self {
            n_points: 1000,
            seed: 1,
            min_match: None,
            window: Some(Window::default().scaled(2.0)),
            distribution: PointDistribution::ChirpTimes,
            cache_budget_bytes: 2 << 30,
        }
    }
}

/// One checked point.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PointResult {
    pub point: Template,
    /// Best match over the compared templates (0 when none was compared).
    pub fitting_factor: f64,
    /// Index of the best template in the bank.
    pub best_template: Option<usize>,
    /// Templates compared.
    pub compared: usize,
}

/// The verification report.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct VerifyReport {
    pub n_points: usize,
    pub seed: u64,
    pub min_match: f64,
    pub exhaustive: bool,
    pub window: Option<Window>,
    pub bank_size: usize,
    /// Fraction of points with fitting factor ≥ min_match.
    pub fraction_above: f64,
    pub ff_min: f64,
    pub ff_p01: f64,
    pub ff_p05: f64,
    pub ff_median: f64,
    pub ff_mean: f64,
    pub counters: MatchCounters,
    pub wall_s: f64,
    pub points: Vec<PointResult>,
}

/// The q-quantile of sorted values, linear between order statistics (numpy's default).
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (pos - lo as f64) * (sorted[hi] - sorted[lo])
}

/// Draw the check points (deterministic for the RNG seed).
pub fn draw_points(bank: &Bank, config: &VerifyConfig) -> Vec<Template> {
    let mut rng = Xoshiro256StarStar::seed_from_u64(config.seed);
    let f_lower = bank.settings.f_lower_hz;
    let tau_box = bank.region.chirp_time_box(f_lower);
    (0..config.n_points)
        .map(|_| match config.distribution {
            PointDistribution::ChirpTimes => bank.region.propose(&mut rng, f_lower, &tau_box),
            PointDistribution::ComponentMasses => bank.region.draw_uniform_masses(&mut rng),
        })
        .collect()
}

fn fitting_factor(
    store: &TemplateStore,
    engine: &MatchEngine,
    window: &Window,
    point: &Template,
    scratch: &mut (Vec<Complex64>, Vec<(f64, usize)>),
    counters: &mut MatchCounters,
) -> Result<PointResult, BankError> {
    let (wave, cands) = scratch;
    store.candidates(point, window, 0, cands);
    if cands.is_empty() {
        return Ok(PointResult { point: *point, fitting_factor: 0.0, best_template: None, compared: 0 });
    }
    let band = engine.generate(point)?;
    let mut sf = engine.signal(&band)?;
    let mut screened = Vec::with_capacity(cands.len());
    for &(_, i) in cands.iter() {
        let t = store.waveform(i, engine, wave, counters)?;
        counters.matches += 1;
        screened.push((sf.overlap_band(t, PeakRefinement::Quadratic)?.overlap, i));
    }
    let best_q = screened.iter().map(|s| s.0).fold(f64::NEG_INFINITY, f64::max);
    let mut best = (f64::NEG_INFINITY, usize::MAX);
    for &(q, i) in &screened {
        if q >= best_q - 2.0 * EXACT_MARGIN {
            let t = store.waveform(i, engine, wave, counters)?;
            counters.exact += 1;
            let e = sf.overlap_band(t, PeakRefinement::Exact)?.overlap.max(q);
            if e > best.0 || (e == best.0 && i < best.1) {
                best = (e, i);
            }
        }
    }
    Ok(PointResult { point: *point, fitting_factor: best.0, best_template: Some(best.1), compared: cands.len() })
}

/// Verify a bank (runs on the current rayon pool; `progress` is told after each point).
pub fn verify(
    bank: &Bank,
    config: &VerifyConfig,
    progress: Option<&dyn Observer<VerifyProgress>>,
) -> Result<VerifyReport, BankError> {
    let started = Instant::now();
    if bank.is_empty() {
        return Err(BankError::Settings("the bank is empty".into()));
    }
    if let Some(w) = &config.window {
        w.validate()?;
    }
    bank.region.check_sampleable(bank.settings.f_lower_hz)?;
    let min_match = config.min_match.or(bank.min_match).unwrap_or(DEFAULT_MIN_MATCH);
    let engine = MatchEngine::new(&bank.settings, &bank.region)?;
    let mut store = TemplateStore::new(bank.settings.f_lower_hz, config.cache_budget_bytes);
    for t in &bank.templates {
        store.push(*t, None);
    }
    store.fill_cache(&engine)?;
    let points = draw_points(bank, config);
    let window = config.window.unwrap_or(Window::EVERYTHING);
    let done = std::sync::atomic::AtomicUsize::new(0);
    let results: Vec<(Result<PointResult, BankError>, MatchCounters)> = points
        .par_iter()
        .map_init(
            || (Vec::new(), Vec::new()),
            |scratch, p| {
                let mut c = MatchCounters::default();
                let r = fitting_factor(&store, &engine, &window, p, scratch, &mut c);
                let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                if let Some(observer) = progress {
                    observer.update(&VerifyProgress { done: n, total: points.len() });
                }
                (r, c)
            },
        )
        .collect();
    let mut counters = MatchCounters::default();
    let mut out = Vec::with_capacity(results.len());
    for (r, c) in results {
        counters.add(&c);
        out.push(r?);
    }
    let mut ff: Vec<f64> = out.iter().map(|p| p.fitting_factor).collect();
    ff.sort_by(f64::total_cmp);
    let above = ff.iter().filter(|&&x| x >= min_match).count();
    let n = ff.len().max(1) as f64;
    Ok(VerifyReport {
        n_points: out.len(),
        seed: config.seed,
        min_match,
        exhaustive: config.window.is_none(),
        window: config.window,
        bank_size: bank.len(),
        fraction_above: above as f64 / n,
        ff_min: ff.first().copied().unwrap_or(f64::NAN),
        ff_p01: quantile(&ff, 0.01),
        ff_p05: quantile(&ff, 0.05),
        ff_median: quantile(&ff, 0.5),
        ff_mean: ff.iter().sum::<f64>() / n,
        counters,
        wall_s: started.elapsed().as_secs_f64(),
        points: out,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_follow_numpy() {
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile(&x, 0.5), 3.0);
        assert_eq!(quantile(&x, 0.0), 1.0);
        assert_eq!(quantile(&x, 0.1), 1.4);
        assert_eq!(quantile(&x, 1.0), 5.0);
        assert!(quantile(&[], 0.5).is_nan());
    }
}
