//! The full IMR ax waveform (Huerta et al. 2017 Eq. `full_waveform`): the eccentric inspiral up to the
//! attachment time t*, then the quasi-circular gIRS merger-ringdown, attached only if the residual
//! eccentricity there is ≤ 0.05 (Huerta et al. 2017 §II.E).
//!
//! **Attachment point.** The paper picks t*_opt per (M, q) by maximising the overlap with SEOBNRv2
//! over r* ∈ [5M, 8M], with h and ḣ continuous at t*. Here the map is rebuilt against IMRPhenomD
//! (calibrated to SEOBNRv2–NR hybrids; spot checks against LAL's SEOBNRv2 give the same picture,
//! `benches/studies/ax_vs_seobnrv2.py`) by `fitfactor ax-attach-map`, committed as
//! `data/ax_attachment_map.csv`, and interpolated bilinearly in (M, q) at run time. Only radii
//! where ḣ is continuous to [`MAX_HDOT_JUMP`] compete (the paper's second condition); outside the
//! map the most nearly continuous point is used ([`continuous_attachment_radius`]).
//!
//! **Findings, not bugs.** (i) The gIRS frequency ω(t) = ω_QNM(1 − f̂) never falls below
//! ω_QNM(1 − C), C = (c/2)(1 + 1/κ)^{1+κ} ≈ 0.68 (≈ 0.17/M for q = 1), so with h and ḣ
//! continuous (which fixes ω(t* + Δt) = ω_inspiral(t*)) the merger can only be attached where the
//! inspiral's GW frequency exceeds that, i.e. inside r ≈ 4.2–4.5 M: the paper's window is
//! infeasible as its equations are printed. (ii) The amplitude is the energy-balance form with the
//! square root ([`super::merger::GirsAmplitude`]); the printed Eq. `amp` overshoots the SNR.
//! What these choices give against quasi-circular references (measured overlaps) is in
//! `results/README.md`, next to the CSVs and the commands that regenerate them.
//!
//! **Inclination.** The gIRS merger is a (2,2) mode: after t* the polarisations are
//! h₊ = ½(1 + cos²ι) Re h, h× = −cos ι Im h of the face-on h = h₊ − i h×. Before t* the inspiral's
//! own polarisations (with their sin²ι term) are used.

use num_complex::Complex64;

use super::attach::{attach, attach_samples, check_attachment_eccentricity, merger_ringdown_after};
use super::inspiral::{ax_inspiral, ax_inspiral_reserving, AxInspiral, AxParams};
use super::merger::{GirsAmplitude, GirsParameters};
use crate::error::WaveformError;
use crate::series::TimeSeries;

/// Model name in errors.
const MODEL: &str = "ax IMR";

/// Merger-ringdown length kept after t*, in M (the gIRS amplitude has decayed by e^{-15} by then
/// for every η the model accepts).
pub const DEFAULT_RINGDOWN_M: f64 = 400.0;

/// The committed t*_opt map: rows `total_mass_msun,mass_ratio,r_attach_m,overlap`.
const ATTACHMENT_MAP: &str = include_str!("../../../data/ax_attachment_map.csv");

/// Inspiral end radius r/M used when searching for the earliest feasible attachment.
pub const SEARCH_R_END_M: f64 = 3.05;

/// Largest relative jump of ḣ accepted at an attachment point (the paper requires ḣ continuous;
/// with the frequency matched exactly the residual is the amplitude-rate mismatch,
/// [`AttachmentInfo::hdot_jump_rel`]). Points above it are left out of the t*_opt search: they
/// attach on the gIRS model's early tail, where the merger amplitude then grows far more than
/// in NR (up to 2.3× the SNR of IMRPhenomD at M = 60 M☉).
pub const MAX_HDOT_JUMP: f64 = 0.1;

/// Options of the IMR assembly.
#[derive(Debug, Clone, PartialEq)]
pub struct AxImrOptions {
    /// Attachment radius r*/M; `None`: from the committed t*_opt map.
    pub r_attach_m: Option<f64>,
    /// Merger-ringdown duration after t*, in M.
    pub ringdown_m: f64,
    /// Return the inspiral alone (no attachment, no eccentricity condition).
    pub inspiral_only: bool,
    /// Form of the gIRS amplitude (energy balance by default; the paper's printed Eq. `amp` for
    /// comparison).
    pub amplitude_form: GirsAmplitude,
}

impl Default for AxImrOptions {
    fn default() -> Self {
        Self {
            r_attach_m: None,
            ringdown_m: DEFAULT_RINGDOWN_M,
            inspiral_only: false,
            amplitude_form: GirsAmplitude::default(),
        }
    }
}

/// Where and how the merger was attached.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct AttachmentInfo {
    /// Time of attachment t* in s (t = 0 at f_lower).
    pub t_s: f64,
    /// r*/M.
    pub r_over_m: f64,
    /// Eccentricity e_t at t*.
    pub eccentricity: f64,
    /// GW angular frequency Mω at t*.
    pub omega: f64,
    /// Residual relative jump of ḣ at t* (the amplitude-rate part the gIRS ansatz cannot match).
    pub hdot_jump_rel: f64,
}

/// An ax waveform.
#[derive(Debug, Clone)]
pub struct AxWaveform {
    pub hplus: TimeSeries,
    pub hcross: TimeSeries,
    /// `None` for `inspiral_only`.
    pub attachment: Option<AttachmentInfo>,
    /// Non-fatal notes of the model (q > 10, e₀ > 0.4, …).
    pub warnings: Vec<String>,
}

/// Bilinear interpolation of the committed map at (M, q); `None` outside it.
pub fn mapped_attachment_radius(total_mass_msun: f64, mass_ratio: f64) -> Option<f64> {
    let rows: Vec<[f64; 3]> = ATTACHMENT_MAP
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty() && !l.starts_with("total_mass"))
        .filter_map(|l| {
            let v: Vec<f64> = l.split(',').filter_map(|x| x.trim().parse().ok()).collect();
            (v.len() >= 3).then(|| [v[0], v[1], v[2]])
        })
        .collect();
    let mut ms: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    let mut qs: Vec<f64> = rows.iter().map(|r| r[1]).collect();
    for v in [&mut ms, &mut qs] {
        v.sort_by(f64::total_cmp);
        v.dedup();
    }
    let bracket = |axis: &[f64], x: f64| -> Option<(usize, usize, f64)> {
        if axis.is_empty() || x < axis[0] || x > *axis.last()? {
            return None;
        }
        if axis.len() == 1 {
            return Some((0, 0, 0.0));
        }
        let i = axis.partition_point(|&a| a <= x).clamp(1, axis.len() - 1);
        Some((i - 1, i, (x - axis[i - 1]) / (axis[i] - axis[i - 1])))
    };
    let (i0, i1, tm) = bracket(&ms, total_mass_msun)?;
    let (j0, j1, tq) = bracket(&qs, mass_ratio)?;
    let at = |m: f64, q: f64| rows.iter().find(|r| r[0] == m && r[1] == q).map(|r| r[2]);
    let (a, b, c, d) = (at(ms[i0], qs[j0])?, at(ms[i1], qs[j0])?, at(ms[i0], qs[j1])?, at(ms[i1], qs[j1])?);
    Some((1.0 - tm) * ((1.0 - tq) * a + tq * c) + tm * ((1.0 - tq) * b + tq * d))
}

/// Attach the gIRS merger-ringdown to a computed inspiral at r*/M. Returns (h₊, h×, info). The
/// inspiral is kept (the polarisations are copied); [`ax_waveform`] uses [`attach_merger_owned`].
pub fn attach_merger(
    insp: &AxInspiral,
    p: &AxParams,
    r_attach_m: f64,
    ringdown_m: f64,
    amplitude_form: GirsAmplitude,
) -> Result<(TimeSeries, TimeSeries, AttachmentInfo), WaveformError> {
    let (j, merger, info) = merger_at(insp, r_attach_m, ringdown_m, amplitude_form)?;
    let series = |h: &TimeSeries| TimeSeries {
        data: Vec::with_capacity(j + 1 + merger.len()),
        delta_t_s: h.delta_t_s,
        epoch_s: h.epoch_s,
    };
    let (mut hp, mut hc) = (series(&insp.hplus), series(&insp.hcross));
    hp.data.extend_from_slice(&insp.hplus.data[..=j]);
    hc.data.extend_from_slice(&insp.hcross.data[..=j]);
    append_merger(&mut hp, &mut hc, &merger, p.inclination_rad);
    Ok((hp, hc, info))
}

/// [`attach_merger`] consuming the inspiral: its polarisations are cut at the attachment sample
/// and extended in place (no copy of the inspiral, which is most of a long waveform's memory).
pub fn attach_merger_owned(
    insp: AxInspiral,
    p: &AxParams,
    r_attach_m: f64,
    ringdown_m: f64,
    amplitude_form: GirsAmplitude,
) -> Result<(TimeSeries, TimeSeries, AttachmentInfo), WaveformError> {
    let (j, merger, info) = merger_at(&insp, r_attach_m, ringdown_m, amplitude_form)?;
    let (mut hp, mut hc) = (insp.hplus, insp.hcross);
    hp.data.truncate(j + 1);
    hc.data.truncate(j + 1);
    append_merger(&mut hp, &mut hc, &merger, p.inclination_rad);
    Ok((hp, hc, info))
}

/// h₊, h× of the merger-ringdown for an observer at inclination ι: the face-on h₊ − ih× = z times
/// ((1 + cos²ι)/2, cos ι), appended after the inspiral.
fn append_merger(hp: &mut TimeSeries, hc: &mut TimeSeries, merger: &[Complex64], inclination_rad: f64) {
    let c = inclination_rad.cos();
    hp.data.reserve(merger.len());
    hc.data.reserve(merger.len());
    for z in merger {
        hp.data.push(0.5 * (1.0 + c * c) * z.re);
        hc.data.push(-c * z.im);
    }
}

/// The attachment sample j at r*/M, the face-on merger-ringdown after it and the attachment info.
fn merger_at(
    insp: &AxInspiral,
    r_attach_m: f64,
    ringdown_m: f64,
    amplitude_form: GirsAmplitude,
) -> Result<(usize, Vec<Complex64>, AttachmentInfo), WaveformError> {
    let j = insp.first_index_at_radius(r_attach_m).ok_or_else(|| WaveformError::OutOfRange {
        model: MODEL,
        parameter: "attachment radius r*/M (the inspiral ended before reaching it)",
        value: r_attach_m,
        limit: insp.separation_m().iter().copied().fold(f64::INFINITY, f64::min),
        bound: crate::error::Bound::Below,
    })?;
    let sample = insp
        .sample(j)
        .ok_or_else(|| WaveformError::Numerical { model: MODEL, message: format!("no sample {j} in the inspiral") })?;
    check_attachment_eccentricity(sample.e)?;
    let girs = GirsParameters::new(insp.eta)?.with_amplitude_form(amplitude_form);
    let dt_s = insp.hplus.delta_t_s;
    let dt_m = dt_s / insp.total_mass_s();
    let sample_h = |k: usize| {
        insp.h_face_on_at(k)
            .ok_or_else(|| WaveformError::Numerical { model: MODEL, message: format!("no sample {k} in the inspiral") })
    };
    if j < 2 {
        return Err(WaveformError::Numerical { model: MODEL, message: format!("attachment at sample {j}: too early") });
    }
    let att = attach_samples([sample_h(j - 2)?, sample_h(j - 1)?, sample_h(j)?], dt_m, j, &girs)?;
    WaveformError::check_min(MODEL, "ringdown duration (M)", ringdown_m, 0.0, false)?;
    let merger = merger_ringdown_after(&att, &girs, dt_m, (ringdown_m / dt_m).ceil() as usize);
    let info = AttachmentInfo {
        t_s: insp.time_s(j),
        r_over_m: sample.r_over_m,
        eccentricity: sample.e,
        omega: att.omega_attach,
        hdot_jump_rel: att.hdot_jump_rel,
    };
    Ok((j, merger, info))
}

/// The earliest sample at which the merger can be attached: the first where the inspiral's GW
/// angular frequency 2Mφ̇ exceeds the gIRS minimum ω_QNM(1 − C) by 1 %; its r/M.
pub fn earliest_feasible_radius(insp: &AxInspiral) -> Result<f64, WaveformError> {
    let girs = GirsParameters::new(insp.eta)?;
    let target = 1.01 * girs.omega_min();
    (0..insp.len()).filter_map(|k| insp.sample(k)).find(|s| 2.0 * s.phi_dot >= target).map(|s| s.r_over_m).ok_or_else(
        || WaveformError::OutOfRange {
            model: MODEL,
            parameter: "inspiral GW angular frequency M*omega before the PN evolution ends (gIRS minimum)",
            value: insp.sample(insp.len().saturating_sub(1)).map(|s| 2.0 * s.phi_dot).unwrap_or(0.0),
            limit: target,
            bound: crate::error::Bound::Below,
        },
    )
}

/// Smallest r/M over the last 500 M of the inspiral (several orbits at its end radius, where the
/// separation is smallest), without re-evaluating every sample.
fn innermost_radius(insp: &AxInspiral) -> f64 {
    let dt_m = insp.hplus.delta_t_s / insp.total_mass_s();
    let tail = ((500.0 / dt_m).ceil() as usize).min(insp.len());
    (insp.len() - tail..insp.len()).filter_map(|k| insp.sample(k)).map(|s| s.r_over_m).fold(f64::INFINITY, f64::min)
}

/// The attachment point where h and ḣ are most nearly continuous (the paper's two conditions): of
/// all inspiral samples from the earliest feasible one on, the one with the smallest
/// [`AttachmentInfo::hdot_jump_rel`]; its r/M.
pub fn continuous_attachment_radius(insp: &AxInspiral, amplitude_form: GirsAmplitude) -> Result<f64, WaveformError> {
    let girs = GirsParameters::new(insp.eta)?.with_amplitude_form(amplitude_form);
    let r0 = earliest_feasible_radius(insp)?;
    let start = insp.first_index_at_radius(r0).unwrap_or(0).max(2);
    let dt_m = insp.hplus.delta_t_s / insp.total_mass_s();
    let h = insp.h_face_on();
    let mut best: Option<(f64, f64)> = None;
    for j in start..insp.len() {
        let Ok(att) = attach(&h, dt_m, j, &girs) else { continue };
        let Some(sample) = insp.sample(j) else { continue };
        if best.is_none_or(|(_, b)| att.hdot_jump_rel < b) {
            best = Some((sample.r_over_m, att.hdot_jump_rel));
        }
    }
    best.map(|(r, _)| r).ok_or_else(|| WaveformError::Numerical {
        model: MODEL,
        message: format!("no inspiral sample inside r = {r0} M admits the gIRS attachment"),
    })
}

/// The ax waveform: inspiral, and (unless `inspiral_only`) the attached merger-ringdown at r* from
/// `opts`, else the committed t*_opt map, else the most nearly continuous attachment
/// ([`continuous_attachment_radius`]).
pub fn ax_waveform(p: &AxParams, opts: &AxImrOptions) -> Result<AxWaveform, WaveformError> {
    if opts.inspiral_only {
        let insp = ax_inspiral(p)?;
        let warnings = insp.warnings.clone();
        return Ok(AxWaveform { hplus: insp.hplus, hcross: insp.hcross, attachment: None, warnings });
    }
    let q = p.mass1_msun.max(p.mass2_msun) / p.mass1_msun.min(p.mass2_msun);
    let r_star = opts.r_attach_m.or_else(|| mapped_attachment_radius(p.total_mass_msun(), q));
    let mut pi = p.clone();
    pi.r_end_m = match r_star {
        Some(r) => p.r_end_m.min((r - 0.03).max(SEARCH_R_END_M - 0.04)),
        None => p.r_end_m.min(SEARCH_R_END_M),
    };
    // room for the merger-ringdown after the inspiral's last sample
    let dt_m = 1.0 / (p.sample_rate_hz * p.total_mass_msun() * crate::constants::MTSUN_SI);
    let merger_samples = (opts.ringdown_m / dt_m).ceil().clamp(0.0, 1e7) as usize + 2;
    let insp = ax_inspiral_reserving(&pi, merger_samples)?;
    let warnings = insp.warnings.clone();
    // the map's r*, but never inside the innermost radius the PN evolution reached (where it
    // broke down first, the merger is attached at its last valid sample)
    let r_innermost = innermost_radius(&insp);
    let r_star = match r_star {
        Some(r) => r.max(r_innermost),
        None => continuous_attachment_radius(&insp, opts.amplitude_form)?,
    };
    let (hplus, hcross, info) = attach_merger_owned(insp, p, r_star, opts.ringdown_m, opts.amplitude_form)?;
    Ok(AxWaveform { hplus, hcross, attachment: Some(info), warnings })
}
