//! Relative binning (heterodyning) of the overlap: Zackay, Dai & Venumadhav 2018 (arXiv:1806.08792,
//! §II; "ZDV18" below), after Cornish 2010 (arXiv:1007.4820) and Cornish 2021 (arXiv:2109.02728).
//!
//! For templates a close to a reference h₀, the ratio r(f) = ã(f)/h̃₀(f) is smooth in frequency,
//! so it is taken as linear inside each of a few hundred frequency bins (ZDV18 Eq. 4). The
//! correlation of the overlap's definition (the one [`super::SignalFilter`] uses),
//!
//!   z(t) = Σ_k ã*_k ŝ_k e^{iω_k t},  ŝ_k = 4Δf s̃_k/(S_k σ_s),  ω_k = 2π kΔf,
//!
//! with t = t₀ + τ (t₀: the reference's peak) becomes z(t₀ + τ) = Σ_k c_k q_k(τ), c_k = h̃₀*_k ŝ_k
//! e^{iω_k t₀}, q_k(τ) = r*_k e^{iω_k τ}. With q linear between the bin edges e_b (y = (k − e_b)/(e_{b+1}
//! − e_b) inside bin b), Σ_k c_k q_k = Σ_e W_e q_e with per-edge summary data (ZDV18 Eqs. 5–7,
//! written on the edges instead of the bin centres):
//!
//!   W_e = Σ_{k ∈ bin e−1} c_k y_k + Σ_{k ∈ bin e} c_k (1 − y_k),
//!
//! and σ_a² = 4Δf Σ_k |h̃₀|²|r|²/S_k is exact for a linear r with three sums per bin, of g_k =
//! 4Δf |h̃₀,k|²/S_k times (1 − y)², y², y(1 − y). So a template is needed only at the edges
//! ([`crate::waveform::quasicircular::QuasiCircularGenerator::plus_at_bins`]), and one evaluation
//! of the overlap at fixed τ costs O(edges), not O(bins). The time of coalescence is a search
//! parameter (τ is maximised by Newton steps on the same sums, within a window around t₀), the
//! phase is maximised analytically (|z|).
//!
//! **Bins** (ZDV18 Eqs. 10–11): the largest phase change a template close to the reference can
//! have relative to it is bounded by δψ(f) = 2πχ Σ_i sgn(α_i)(f/f_{*,i})^{α_i} with α_i ∈ {−5/3,
//! −2/3, 1, 5/3, 7/3} (the post-Newtonian powers of the phase), f_* = f_min for α < 0 and f_max for
//! α > 0; edges are placed where δψ has grown by ε since the previous one. δψ grows monotonically,
//! so the bins are found by bisection. [`BinningRule::default`] is χ = 1, ε = 0.05 (a few hundred
//! bins over 15 Hz – 2 kHz).
//!
//! **Accuracy.** The interpolation error of a bin is second order in the phase change of r across
//! it, so the surrogate is accurate near the reference (exact at it: r = 1 is linear) and degrades
//! away from it. It is an approximation to search with, never a reported value: the refinement
//! that uses it ([`crate::campaign::refine`]) evaluates its optimum exactly, moves the reference
//! there and searches again until the surrogate and the exact overlap agree.

use num_complex::Complex64;

use super::{maximise_correlation, SignalFilter};
use crate::error::FilterError;

/// The bin rule of ZDV18 Eqs. 10–11: δψ bounded by 2πχ Σ_i (f/f_*)^{α_i}; an edge every ε of δψ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BinningRule {
    /// χ: the size of the phase differences the bins must resolve, in units of the PN powers'
    /// span (ZDV18 use χ = 1).
    pub chi: f64,
    /// ε: the largest phase change of the bound across one bin, in rad.
    pub epsilon_rad: f64,
}

impl Default for BinningRule {
    fn default() -> Self {
        Self { chi: 1.0, epsilon_rad: 0.05 }
    }
}

/// The PN powers of the phase bound (ZDV18 Eq. 10).
const ALPHAS: [f64; 5] = [-5.0 / 3.0, -2.0 / 3.0, 1.0, 5.0 / 3.0, 7.0 / 3.0];

impl BinningRule {
    /// δψ(f) of ZDV18 Eq. 10 over [f_min, f_max] (monotonically increasing in f).
    fn phase_bound(&self, f: f64, f_min: f64, f_max: f64) -> f64 {
        let sum: f64 = ALPHAS.iter().map(|&a| if a < 0.0 { -(f / f_min).powf(a) } else { (f / f_max).powf(a) }).sum();
        2.0 * std::f64::consts::PI * self.chi * sum
    }

    /// Edges (absolute bins) over the bins [k_start, k_end) of a grid of spacing `delta_f_hz`: the
    /// first is k_start, the last k_end − 1, and δψ grows by at most ε between neighbours (one bin
    /// apart at least).
    pub fn edges(&self, delta_f_hz: f64, k_start: usize, k_end: usize) -> Result<Vec<usize>, FilterError> {
        if !(self.chi > 0.0 && self.chi.is_finite() && self.epsilon_rad > 0.0 && self.epsilon_rad.is_finite()) {
            return Err(FilterError::RelativeBinning(format!(
                "χ = {}, ε = {} rad must be positive and finite",
                self.chi, self.epsilon_rad
            )));
        }
        if k_start == 0 || k_end < k_start + 2 {
            return Err(FilterError::RelativeBinning(format!("band of bins [{k_start}, {k_end}) is too short")));
        }
        let last = k_end - 1;
        let (f_min, f_max) = (k_start as f64 * delta_f_hz, last as f64 * delta_f_hz);
        let psi = |k: usize| self.phase_bound(k as f64 * delta_f_hz, f_min, f_max);
        let mut edges = vec![k_start];
        let mut k = k_start;
        while k < last {
            let target = psi(k) + self.epsilon_rad;
            // the first bin beyond k whose bound exceeds the target, minus one (at least k + 1)
            let (mut lo, mut hi) = (k + 1, last);
            if psi(hi) <= target {
                edges.push(last);
                break;
            }
            while lo < hi {
                let mid = lo + (hi - lo) / 2;
                if psi(mid) > target {
                    hi = mid;
                } else {
                    lo = mid + 1;
                }
            }
            k = (lo - 1).max(k + 1);
            edges.push(k);
        }
        Ok(edges)
    }
}

/// Summary data of one signal against one reference template, on the edges of a bin set.
#[derive(Debug, Clone)]
pub struct RelativeBinning {
    /// The edges (absolute bins).
    edges: Vec<usize>,
    /// ω_e = 2π e Δf of each edge, rad/s.
    omega: Vec<f64>,
    /// 1/h̃₀ at each edge.
    inv_reference: Vec<Complex64>,
    /// W_e (module documentation), normalised by σ_s (the signal filter's ŝ).
    weights: Vec<Complex64>,
    /// Per bin b (edges b, b+1): Σ g(1 − y)², Σ g y², Σ g y(1 − y).
    norm_sums: Vec<[f64; 3]>,
    /// The reference's peak time t₀, s.
    t0_s: f64,
}

impl RelativeBinning {
    /// Summary data for the signal of `sf` against the reference h̃₀ (`reference_band`: the band
    /// bins, as a generator writes them) whose overlap peaks at `t0_s`, on `edges` (increasing
    /// absolute bins inside the band, where the reference is non-zero).
    pub fn new(
        sf: &SignalFilter,
        reference_band: &[Complex64],
        t0_s: f64,
        edges: Vec<usize>,
    ) -> Result<Self, FilterError> {
        let w = sf.weighting();
        w.check_band(reference_band)?;
        let band = w.band();
        if edges.len() < 2 || edges[0] < band.k_lower || *edges.last().expect("two edges") >= band.k_upper {
            return Err(FilterError::RelativeBinning(format!(
                "{} edges inside the band [{}, {}) needed",
                edges.len().max(2),
                band.k_lower,
                band.k_upper
            )));
        }
        if edges.windows(2).any(|w| w[1] <= w[0]) {
            return Err(FilterError::RelativeBinning("the edges must increase".into()));
        }
        let at = |k: usize| reference_band[k - band.k_lower];
        if let Some(&e) = edges.iter().find(|&&e| !(at(e).norm_sqr() > 0.0 && at(e).norm_sqr().is_finite())) {
            return Err(FilterError::RelativeBinning(format!("the reference is zero or not finite at edge bin {e}")));
        }
        let df = w.delta_f_hz();
        let two_pi = 2.0 * std::f64::consts::PI;
        let signal = &sf.signal_weighted;
        let inv_psd = w.inverse_psd();
        let n_bins = edges.len() - 1;
        let mut weights = vec![Complex64::new(0.0, 0.0); edges.len()];
        let mut norm_sums = vec![[0.0f64; 3]; n_bins];
        for b in 0..n_bins {
            let (e0, e1) = (edges[b], edges[b + 1]);
            let width = (e1 - e0) as f64;
            // the last bin holds its upper edge too
            let k_end = if b + 1 == n_bins { e1 + 1 } else { e1 };
            let (mut w0, mut w1) = (Complex64::new(0.0, 0.0), Complex64::new(0.0, 0.0));
            let mut sums = [0.0f64; 3];
            // e^{iω_k t₀} by a recurrence from the bin's first bin (bins hold ≤ a few thousand)
            let step = Complex64::from_polar(1.0, two_pi * df * t0_s);
            let mut phasor = Complex64::new(1.0, 0.0); // seeded exactly at k = e0 and every 64 bins
            for k in e0..k_end {
                if (k - e0) % 64 == 0 {
                    phasor = Complex64::from_polar(1.0, two_pi * (k as f64 * df * t0_s).rem_euclid(1.0));
                }
                let i = k - band.k_lower;
                let y = (k - e0) as f64 / width;
                let c = reference_band[i].conj() * signal[i] * phasor;
                w0 += c * (1.0 - y);
                w1 += c * y;
                let g = 4.0 * df * reference_band[i].norm_sqr() * inv_psd[i];
                sums[0] += g * (1.0 - y) * (1.0 - y);
                sums[1] += g * y * y;
                sums[2] += g * y * (1.0 - y);
                phasor *= step;
            }
            weights[b] += w0;
            weights[b + 1] += w1;
            norm_sums[b] = sums;
        }
        Ok(Self {
            omega: edges.iter().map(|&e| two_pi * e as f64 * df).collect(),
            inv_reference: edges.iter().map(|&e| 1.0 / at(e)).collect(),
            edges,
            weights,
            norm_sums,
            t0_s,
        })
    }

    /// The edges (absolute bins) a template must be evaluated at.
    pub fn edges(&self) -> &[usize] {
        &self.edges
    }

    /// The reference's peak time t₀, s.
    pub fn reference_time_s(&self) -> f64 {
        self.t0_s
    }

    /// The surrogate overlap of a template given at the edges (`template_edges`), maximised over
    /// the phase and over t_c = t₀ + τ: (overlap, t_c in s). The τ search starts where the
    /// previous call on the same `scratch` ended (neighbouring templates of a search peak at
    /// neighbouring times; at τ = 0 once that is `half_window_s` or more from t₀) and stays within
    /// `half_window_s` of its start. `None` when the template has no power on the edges.
    pub fn overlap(
        &self,
        template_edges: &[Complex64],
        half_window_s: f64,
        scratch: &mut SurrogateScratch,
    ) -> Option<(f64, f64)> {
        let n = self.edges.len();
        if template_edges.len() != n {
            return None;
        }
        scratch.resize(n);
        // A_e = W_e r*_e, with r_e = a_e/h̃₀,e the ratio to the reference
        let mut sigma_sq = 0.0;
        let mut previous = Complex64::new(0.0, 0.0);
        for (e, (a, inv)) in template_edges.iter().zip(&self.inv_reference).enumerate() {
            let r = (a * inv).conj();
            scratch.coefficient[e] = self.weights[e] * r;
            if e > 0 {
                let s = &self.norm_sums[e - 1];
                sigma_sq += s[0] * previous.norm_sqr() + s[1] * r.norm_sqr() + 2.0 * s[2] * (r.conj() * previous).re;
            }
            previous = r;
        }
        if !(sigma_sq > 0.0 && sigma_sq.is_finite()) {
            return None;
        }
        let inv_sigma = 1.0 / sigma_sq.sqrt();
        let SurrogateScratch { coefficient, angle, sin, cos, tau_s } = scratch;
        let moments = |tau: f64| -> [Complex64; 3] {
            angle.iter_mut().zip(&self.omega).for_each(|(a, om)| *a = om * tau);
            crate::numerics::trig::sin_cos_into(angle, sin, cos);
            let mut m = [Complex64::new(0.0, 0.0); 3];
            for (((c, &om), &sn), &cs) in coefficient.iter().zip(&self.omega).zip(sin.iter()).zip(cos.iter()) {
                let p0 = c * Complex64::new(cs, sn);
                let p1 = Complex64::new(-p0.im * om, p0.re * om);
                m[0] += p0;
                m[1] += p1;
                m[2] += Complex64::new(-p1.im * om, p1.re * om);
            }
            [m[0] * inv_sigma, m[1] * inv_sigma, m[2] * inv_sigma]
        };
        let start = if tau_s.abs() < half_window_s { *tau_s } else { 0.0 };
        let (tau, z) = maximise_correlation(moments, start, half_window_s);
        *tau_s = tau;
        z.norm().is_finite().then(|| (z.norm(), self.t0_s + tau))
    }
}

/// Scratch of [`RelativeBinning::overlap`] (one per search thread), and the τ its last call found.
#[derive(Debug, Default)]
pub struct SurrogateScratch {
    coefficient: Vec<Complex64>,
    angle: Vec<f64>,
    sin: Vec<f64>,
    cos: Vec<f64>,
    tau_s: f64,
}

impl SurrogateScratch {
    fn resize(&mut self, n: usize) {
        self.coefficient.resize(n, Complex64::new(0.0, 0.0));
        self.angle.resize(n, 0.0);
        self.sin.resize(n, 0.0);
        self.cos.resize(n, 0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edges_follow_the_phase_bound() {
        let rule = BinningRule::default();
        let df = 0.25;
        let (k0, k1) = (60, 8192);
        let e = rule.edges(df, k0, k1).unwrap();
        assert_eq!(e[0], k0);
        assert_eq!(*e.last().unwrap(), k1 - 1);
        assert!(e.windows(2).all(|w| w[1] > w[0]));
        // a few hundred bins, each within ε of the bound (one-bin steps excepted)
        assert!(e.len() > 50 && e.len() < 2000, "{} edges", e.len());
        let (f_min, f_max) = (k0 as f64 * df, (k1 - 1) as f64 * df);
        for w in e.windows(2) {
            let d = rule.phase_bound(w[1] as f64 * df, f_min, f_max) - rule.phase_bound(w[0] as f64 * df, f_min, f_max);
            assert!(d <= rule.epsilon_rad * (1.0 + 1e-12) || w[1] == w[0] + 1, "{d} rad across {w:?}");
        }
        // halving ε roughly doubles the edges
        let fine = BinningRule { epsilon_rad: rule.epsilon_rad / 2.0, ..rule }.edges(df, k0, k1).unwrap();
        assert!(fine.len() as f64 > 1.8 * e.len() as f64);
        assert!(rule.edges(df, k0, k0 + 1).is_err());
        assert!(BinningRule { chi: 0.0, ..rule }.edges(df, k0, k1).is_err());
    }
}
