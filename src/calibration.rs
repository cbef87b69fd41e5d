//! The ax model against quasi-circular references, by overlap (so this sits after the filter in
//! the data flow, not inside the model): the attachment-point optimisation of Huerta et al. 2017
//! reproduced offline (their §II.E): for each (M, q), the
//! zero-eccentricity ax IMR waveform is attached at a range of radii r* and the r* with the best
//! overlap against a quasi-circular IMR reference is kept — the t*_opt map. The paper used
//! SEOBNRv2 and r* ∈ [5M, 8M] with 200 samples; the reference here is IMRPhenomD (ZDHP, 15 Hz),
//! and only the radii where the attachment is feasible are scanned (see [`crate::waveform::ax::imr`]).
//!
//! The same machinery gives the zero-eccentricity validation grids of both eccentric families (ax
//! IMR and axPhenomD vs IMRPhenomD over m₁, m₂ ∈ [5, 75] M☉, Huerta et al. 2017 Fig. nice_fig).

use num_complex::Complex64;

use crate::detector::AntennaPattern;
use crate::error::WaveformError;
use crate::filter::{MatchSetup, MatchedFilter, PeakRefinement};
use crate::psd::PsdModel;
use crate::waveform::ax::imr::{attach_merger, ax_waveform, AxImrOptions, DEFAULT_RINGDOWN_M, MAX_HDOT_JUMP};
use crate::waveform::ax::inspiral::{ax_inspiral, AxParams};
use crate::waveform::ax::merger::GirsAmplitude;
use crate::waveform::ax::radiation::QuasiCircularCorrections;
use crate::waveform::axphenomd::axphenomd_waveform;
use crate::waveform::conditioning::{strain_band, time_domain_to_band};
use crate::waveform::quasicircular::FdGrid;
use crate::waveform::{Approximant, BinaryParams};

/// Settings of the overlap against the reference.
#[derive(Debug, Clone)]
pub struct ReferenceSettings {
    pub f_lower_hz: f64,
    pub sample_rate_hz: f64,
    pub reference: Approximant,
    /// Quasi-circular add-ons of the ax inspiral (the paper's 6PN model by default).
    pub qc_corrections: QuasiCircularCorrections,
    /// Form of the gIRS amplitude.
    pub amplitude_form: GirsAmplitude,
}

impl Default for ReferenceSettings {
    fn default() -> Self {
        Self {
            f_lower_hz: 15.0,
            sample_rate_hz: 8192.0,
            reference: Approximant::IMRPhenomD,
            qc_corrections: QuasiCircularCorrections::default(),
            amplitude_form: GirsAmplitude::default(),
        }
    }
}

/// One point of the t*_opt map.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct MapPoint {
    pub total_mass_msun: f64,
    pub mass_ratio: f64,
    /// The best attachment radius r*/M.
    pub r_attach_m: f64,
    /// Overlap of the ax IMR waveform (e₀ = 0) attached there with the reference.
    pub overlap: f64,
    /// Number of radii at which an attachment was possible.
    pub n_feasible: usize,
}

fn masses(total_mass_msun: f64, q: f64) -> (f64, f64) {
    (total_mass_msun * q / (1.0 + q), total_mass_msun / (1.0 + q))
}

/// Filter and reference for one binary on a grid long enough for `duration_s`.
fn reference_filter(
    psd: &dyn PsdModel,
    m1: f64,
    m2: f64,
    duration_s: f64,
    s: &ReferenceSettings,
) -> Result<(MatchedFilter, FdGrid, Vec<Complex64>), WaveformError> {
    let MatchSetup { filter, grid } = MatchSetup::for_duration(psd, duration_s, s.sample_rate_hz, s.f_lower_hz, None)?;
    let mut p = BinaryParams::new(m1, m2);
    p.f_lower = s.f_lower_hz;
    let reference = strain_band(s.reference, &p, &grid, AntennaPattern::OPTIMAL)?;
    Ok((filter, grid, reference))
}

/// Best attachment radius for (M, q) among `radii` (zero eccentricity, face-on).
pub fn optimise_attachment(
    psd: &dyn PsdModel,
    total_mass_msun: f64,
    q: f64,
    radii: &[f64],
    s: &ReferenceSettings,
) -> Result<MapPoint, WaveformError> {
    let (m1, m2) = masses(total_mass_msun, q);
    let mut p = AxParams::new(m1, m2, 0.0);
    p.f_lower_hz = s.f_lower_hz;
    p.f_ecc_hz = s.f_lower_hz;
    p.sample_rate_hz = s.sample_rate_hz;
    p.qc_corrections = s.qc_corrections;
    p.r_end_m = radii.iter().copied().fold(f64::INFINITY, f64::min).min(p.r_end_m);
    let insp = ax_inspiral(&p)?;
    let duration = insp.hplus.duration_s() + DEFAULT_RINGDOWN_M * insp.total_mass_s();
    let (mf, grid, reference) = reference_filter(psd, m1, m2, duration, s)?;
    let mut sf = mf.with_signal_band(&reference)?;
    // (r, overlap, ḣ jump): the paper's t*_opt is the best overlap among attachments with h and ḣ
    // continuous; where no radius keeps the ḣ jump under MAX_HDOT_JUMP the most continuous wins.
    let mut candidates: Vec<(f64, f64, f64)> = Vec::new();
    for &r in radii {
        let Ok((hp, hc, info)) = attach_merger(&insp, &p, r, DEFAULT_RINGDOWN_M, s.amplitude_form) else { continue };
        let band = time_domain_to_band(&hp, &hc, AntennaPattern::OPTIMAL, &grid)?;
        let o = sf.overlap_band(&band, PeakRefinement::Exact)?.overlap;
        candidates.push((r, o, info.hdot_jump_rel));
    }
    let n_feasible = candidates.len();
    let continuous = candidates.iter().filter(|c| c.2 <= MAX_HDOT_JUMP).max_by(|a, b| a.1.total_cmp(&b.1));
    let best = continuous.or_else(|| candidates.iter().min_by(|a, b| a.2.total_cmp(&b.2))).map(|c| (c.0, c.1));
    let (r_attach_m, overlap) = best.ok_or_else(|| WaveformError::Numerical {
        model: "ax attachment map",
        message: format!("no feasible attachment radius among {radii:?} for M = {total_mass_msun}, q = {q}"),
    })?;
    Ok(MapPoint { total_mass_msun, mass_ratio: q, r_attach_m, overlap, n_feasible })
}

/// An eccentric family's signal against the quasi-circular reference.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ReferenceComparison {
    /// Overlap, maximised over t_c and φ_c.
    pub overlap: f64,
    /// σ of the family's signal over σ of the reference (same distance, face-on).
    pub sigma_ratio: f64,
}

/// The family's signal (ax with the committed map and `s`'s variants, or axPhenomD) for (m₁, m₂)
/// at eccentricity `e0` (at f_ecc = f_lower) against the reference: overlap and loudness ratio.
pub fn compare_with_reference(
    psd: &dyn PsdModel,
    family: Approximant,
    m1: f64,
    m2: f64,
    e0: f64,
    s: &ReferenceSettings,
) -> Result<ReferenceComparison, WaveformError> {
    let mut p = AxParams::new(m1, m2, e0);
    p.f_lower_hz = s.f_lower_hz;
    p.f_ecc_hz = s.f_lower_hz;
    p.sample_rate_hz = s.sample_rate_hz;
    p.qc_corrections = s.qc_corrections;
    let (hp, hc) = match family {
        Approximant::Ax => {
            let opts = AxImrOptions { amplitude_form: s.amplitude_form, ..AxImrOptions::default() };
            let w = ax_waveform(&p, &opts)?;
            (w.hplus, w.hcross)
        }
        Approximant::AxPhenomD => {
            let w = axphenomd_waveform(&p)?;
            (w.hplus, w.hcross)
        }
        other => {
            return Err(WaveformError::Invalid {
                model: "calibration",
                message: format!("{other} is not an eccentric family (ax or axPhenomD)"),
            })
        }
    };
    let (mf, grid, reference) = reference_filter(psd, m1, m2, hp.duration_s(), s)?;
    let band = time_domain_to_band(&hp, &hc, AntennaPattern::OPTIMAL, &grid)?;
    let mut sf = mf.with_signal_band(&reference)?;
    let o = sf.overlap_band(&band, PeakRefinement::Exact)?;
    Ok(ReferenceComparison { overlap: o.overlap, sigma_ratio: (o.sigma_sq_template / sf.sigma_sq_signal()).sqrt() })
}

/// Overlap of the ax IMR waveform (with the committed map) and the reference, for (m₁, m₂) at
/// eccentricity `e0` (at f_ecc = f_lower).
pub fn overlap_with_reference(
    psd: &dyn PsdModel,
    m1: f64,
    m2: f64,
    e0: f64,
    s: &ReferenceSettings,
) -> Result<f64, WaveformError> {
    compare_with_reference(psd, Approximant::Ax, m1, m2, e0, s).map(|c| c.overlap)
}
