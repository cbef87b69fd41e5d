//! axPhenomD: the eccentric inspiral of the ax model joined to IMRPhenomD's merger-ringdown, an
//! eccentric IMR family whose e₀ → 0 limit is the quasi-circular IMRPhenomD signal.
//!
//! **Inspiral.** The ax model's 3PN eccentric dynamics with hereditary terms (Huerta et al. 2017,
//! arXiv:1609.05933, §II.A–D; [`crate::waveform::ax`]), with the quasi-circular add-ons of
//! Eq. `dxdtT4_byho` completed: the 3.5PN term, the complete comparable-mass 4PN and 4.5PN TaylorT4
//! coefficients, and the paper's 5–6PN terms ([`QuasiCircularCorrections::SixPnWithComplete4p5Pn`]).
//!
//! **Merger-ringdown.** IMRPhenomD (Husa et al. 2016, arXiv:1508.07250; Khan et al. 2016,
//! arXiv:1508.07253) brought to the time domain as LALSimulation brings its frequency-domain models
//! there ([`crate::waveform::td_from_fd`]), from a frequency well below the join.
//!
//! **The join.** A hybrid in the usual sense (e.g. Santamaría et al. 2010, arXiv:1005.3306, §IV;
//! MacDonald et al. 2011, arXiv:1102.5128): over a window of [`BLEND_GW_CYCLES`] GW cycles of the
//! inspiral's secular phase 2λ ending at the join time t_j, the (2,2) merger h_D is shifted in time
//! and rotated in phase so that it matches the inspiral's face-on strain h_I best (the τ that
//! maximises |Σ h_I conj h_D(t + τ)| / (Σ |h_D(t + τ)|²)^{1/2} over the window, and the phase of that
//! sum), and the two are blended with w(t) = sin²(π(t − t_a)/(2(t_j − t_a))): h = (1 − w)h_I + w h_D.
//! h, its frequency and phase are then continuous; h_D keeps its own amplitude (the merger's loudness
//! is IMRPhenomD's, not rescaled to the inspiral).
//!
//! The join time t_j is the first time at which both hold:
//! - the orbit-averaged frequency has reached x = [`JOIN_X`] (x = (Mω)^{2/3}, r ≈ 10M), or the
//!   inspiral holds a full window before it (signals from f_lower above that frequency);
//! - the residual eccentricity e_t is ≤ 0.05 (the seed's condition for a quasi-circular merger,
//!   Huerta et al. 2017 §II.E).
//!
//! If e_t is still above 0.05 at x = [`LATEST_JOIN_X`] the waveform is refused with a typed error
//! naming that limit. A signal whose inspiral starts at or after x = 0.1 (high masses, or a high
//! f_lower) is blended over its first window, wherever that ends; one that holds fewer than
//! [`BLEND_GW_CYCLES`] + ¼ cycles before the inspiral ends (r = 3.5M) over all but its last quarter
//! cycle, at least [`MIN_BLEND_GW_CYCLES`]. At e₀ = 0 the join is at x = 0.1 and the blend window lies between x ≈ 0.09
//! and 0.1, so as e₀ → 0 the signal tends continuously to the quasi-circular hybrid.

use std::f64::consts::PI;

use num_complex::Complex64;

use super::ax::inspiral::{ax_inspiral, frequency_of_x, AxInspiral, AxParams};
use super::ax::QuasiCircularCorrections;
use super::params::{Approximant, BinaryParams};
use super::td_from_fd::{face_on_time_domain, FaceOnSeries};
use crate::error::{Bound, WaveformError};
use crate::numerics::optimise::{bisect_root, brent_minimize};
use crate::series::TimeSeries;

/// Model name in errors.
const MODEL: &str = "axPhenomD";

/// Orbit-averaged frequency x = (Mω)^{2/3} at which the merger is joined when the eccentricity
/// allows (r ≈ 10M, GW frequency f = x^{3/2}/(πM)).
pub const JOIN_X: f64 = 0.1;

/// The latest join, x = (Mω)^{2/3} (r ≈ 5M): beyond it the PN inspiral is not trusted to carry the
/// signal, and a residual eccentricity above 0.05 there is refused.
pub const LATEST_JOIN_X: f64 = 0.18;

/// Largest residual eccentricity e_t at the join (Huerta et al. 2017 §II.E: a quasi-circular merger
/// is attached only if e ≤ 0.05).
pub const MAX_JOIN_ECCENTRICITY: f64 = 0.05;

/// Length of the blend window in GW cycles of the secular phase 2λ (two orbits: the oscillation of a
/// residual eccentricity averages out over it).
pub const BLEND_GW_CYCLES: f64 = 4.0;

/// The error parameter of an inspiral too short for a blend window.
const SHORT_CYCLES: &str = "GW cycles of the inspiral from f_lower to its end (the blend window needs 1.25)";

/// Below this match of inspiral and merger over the blend window a waveform carries a warning (a
/// residual eccentricity of 0.05 alone gives about 0.9).
pub const MIN_WINDOW_MATCH: f64 = 0.85;

/// The shortest blend window, GW cycles, for signals that hold fewer than [`BLEND_GW_CYCLES`]
/// before the inspiral ends.
pub const MIN_BLEND_GW_CYCLES: f64 = 1.0;

/// The IMRPhenomD segment starts at this fraction of the GW frequency at the start of the blend
/// window, so that LAL's low-frequency taper lies well before the window.
pub const MERGER_F_MIN_FRACTION: f64 = 0.6;

/// End radii r/M of the inspiral evolution, tried in turn: 6M holds the usual join (x = 0.1, r ≈
/// 10M) and most eccentric ones at a fraction of the cost of a deeper evolution (the last orbits
/// take the smallest steps); 4.5M reaches x = [`LATEST_JOIN_X`]; 3.5M gives a full blend window to
/// signals that start close to merger (high masses from a high f_lower).
const INSPIRAL_R_END_M: [f64; 3] = [6.0, 4.5, 3.5];

/// Where and how the merger was joined.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct JoinInfo {
    /// Start of the blend window t_a, s (t = 0 at f_lower).
    pub t_blend_start_s: f64,
    /// Join time t_j (end of the blend window), s.
    pub t_join_s: f64,
    /// Orbit-averaged x = (Mω)^{2/3} at t_j.
    pub x_join: f64,
    /// Secular GW frequency x^{3/2}/(πM) at t_j, Hz.
    pub f_gw_join_hz: f64,
    /// Residual eccentricity e_t at t_j.
    pub eccentricity: f64,
    /// IMRPhenomD's time at the inspiral's t = 0 (τ: the merger is h_D(t + τ)), s.
    pub time_shift_s: f64,
    /// Phase rotation of h_D, rad.
    pub phase_shift_rad: f64,
    /// |h_I| / |h_D| over the window (least squares): the inspiral's loudness relative to
    /// IMRPhenomD's where they meet.
    pub amplitude_ratio: f64,
    /// Normalised overlap |Σ h_I conj h_D| / (Σ|h_I|² Σ|h_D|²)^{1/2} of the two over the window.
    pub window_match: f64,
}

/// An axPhenomD waveform.
#[derive(Debug, Clone)]
pub struct AxPhenomDWaveform {
    pub hplus: TimeSeries,
    pub hcross: TimeSeries,
    pub join: JoinInfo,
    /// Non-fatal notes of the inspiral (q > 10, e₀ > 0.4, …).
    pub warnings: Vec<String>,
}

/// The inspiral parameters of axPhenomD for `p`: the completed quasi-circular add-ons and the
/// deepest end radius it uses.
pub fn inspiral_params(p: &AxParams) -> AxParams {
    let mut pi = p.clone();
    pi.qc_corrections = QuasiCircularCorrections::SixPnWithComplete4p5Pn;
    pi.r_end_m = INSPIRAL_R_END_M[INSPIRAL_R_END_M.len() - 1];
    pi
}

/// The blend window of a join.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Window {
    /// Start t_a, s.
    t_a: f64,
    /// Join t_j, s.
    t_j: f64,
    /// e_t at t_j.
    e_join: f64,
    /// Length in GW cycles (below [`BLEND_GW_CYCLES`] only for signals that hold fewer).
    cycles: f64,
}

/// The inspiral and its blend window: the inspiral evolved to the first end radius of
/// [`INSPIRAL_R_END_M`] that holds a full window (a deeper one only where needed).
fn inspiral_and_window(p: &AxParams) -> Result<(AxInspiral, Window), WaveformError> {
    let mut pi = inspiral_params(p);
    let last = INSPIRAL_R_END_M.len() - 1;
    for (i, &r_end) in INSPIRAL_R_END_M.iter().enumerate() {
        pi.r_end_m = r_end;
        let insp = match ax_inspiral(&pi) {
            Ok(insp) => insp,
            // a signal whose periastron at f_lower lies inside this end radius: evolve deeper
            Err(WaveformError::OutOfRange { parameter, .. }) if i < last && parameter.starts_with("periastron") => {
                continue
            }
            Err(e) => return Err(e),
        };
        let reached_latest =
            insp.state_at_time_s(insp.time_s(insp.len().saturating_sub(1))).is_some_and(|s| s.x >= LATEST_JOIN_X);
        match join_window(&insp, JOIN_X) {
            Ok(w) if w.cycles >= BLEND_GW_CYCLES || i == last => return Ok((insp, w)),
            Err(e) if i == last || (reached_latest && !is_short_inspiral(&e)) => return Err(e),
            _ => continue,
        }
    }
    unreachable!("the last end radius returns")
}

/// Whether `e` says the inspiral ended too early for the window or the join (a deeper evolution may
/// hold it).
fn is_short_inspiral(e: &WaveformError) -> bool {
    matches!(e, WaveformError::OutOfRange { parameter, bound: Bound::Below, .. }
        if *parameter == SHORT_CYCLES || parameter.starts_with("orbit-averaged x"))
}

/// The merger's limits: IMRPhenomD's mass-ratio range (q ≤ 18) and a positive distance, checked on
/// `p` (its eccentricity and f_lower are the inspiral's and not the merger's).
pub fn check_merger_params(p: &BinaryParams) -> Result<(), WaveformError> {
    let mut q = BinaryParams::new(p.mass1, p.mass2);
    q.distance = p.distance;
    super::quasicircular::validate(Approximant::IMRPhenomD, &q)
}

/// Monotone root of `g(t) = 0` on [a, b] (g(a) < 0 ≤ g(b)) to 1e-9 s.
fn bisect(g: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    bisect_root(g, a, b, 1e-9)
}

/// (t_a, t_j) of the blend window, and e_t at t_j (module documentation).
fn join_window(insp: &AxInspiral, join_x: f64) -> Result<Window, WaveformError> {
    let t_end = insp.time_s(insp.len().saturating_sub(1));
    let state = |t: f64| insp.state_at_time_s(t.clamp(0.0, t_end));
    let numerical =
        |what: &str| WaveformError::Numerical { model: MODEL, message: format!("no inspiral state {what}") };
    let s0 = state(0.0).ok_or_else(|| numerical("at t = 0"))?;
    let s_end = state(t_end).ok_or_else(|| numerical("at its end"))?;
    let x = |t: f64| state(t).map_or(f64::NAN, |s| s.x);
    let time_of_x = |target: f64| {
        if s0.x >= target {
            Some(0.0)
        } else if s_end.x < target {
            None
        } else {
            Some(bisect(|t| x(t) - target, 0.0, t_end))
        }
    };
    let t_latest = time_of_x(LATEST_JOIN_X).unwrap_or(t_end);
    let e = |t: f64| state(t).map_or(f64::NAN, |s| s.e);
    let lambda = |t: f64| state(t).map_or(f64::NAN, |s| s.lambda);
    // the window, in λ (a GW cycle of 2λ is π in λ): BLEND_GW_CYCLES, or for a signal that holds
    // fewer before its end (high masses from a high f_lower) all but the last quarter cycle of it
    let cycles_held = (lambda(t_end) - s0.lambda) / PI;
    let window_cycles = BLEND_GW_CYCLES.min(cycles_held - 0.25);
    if window_cycles < MIN_BLEND_GW_CYCLES {
        return Err(WaveformError::OutOfRange {
            model: MODEL,
            parameter: SHORT_CYCLES,
            value: cycles_held,
            limit: MIN_BLEND_GW_CYCLES + 0.25,
            bound: Bound::Below,
        });
    }
    let half_window = window_cycles * PI;
    // the earliest join: a full window after t = 0
    let t_window = bisect(|t| lambda(t) - s0.lambda - half_window, 0.0, t_end);
    let t_pref = time_of_x(join_x).unwrap_or(f64::INFINITY);
    let t_ecc = if s0.e <= MAX_JOIN_ECCENTRICITY {
        0.0
    } else if s_end.e > MAX_JOIN_ECCENTRICITY {
        f64::INFINITY
    } else {
        bisect(|t| MAX_JOIN_ECCENTRICITY - e(t), 0.0, t_end)
    };
    if t_ecc > t_latest {
        let parameter = if s_end.x >= LATEST_JOIN_X {
            "eccentricity at the latest join x = 0.18 (a quasi-circular merger needs e <= 0.05)"
        } else {
            "eccentricity at the end of the inspiral, before x = 0.18 (a quasi-circular merger needs e <= 0.05)"
        };
        return Err(WaveformError::OutOfRange {
            model: MODEL,
            parameter,
            value: e(t_latest.min(t_end)),
            limit: MAX_JOIN_ECCENTRICITY,
            bound: Bound::Above,
        });
    }
    // a signal that starts at or after the preferred join (high masses) is blended over its first
    // window, even where that ends after x = 0.18: it is then merger-dominated and e is small
    let t_join = t_pref.max(t_ecc).max(t_window);
    if t_join > t_end {
        return Err(WaveformError::OutOfRange {
            model: MODEL,
            parameter: "orbit-averaged x = (M omega)^(2/3) the inspiral reaches (the join is at 0.1)",
            value: s_end.x,
            limit: join_x,
            bound: Bound::Below,
        });
    }
    let lam_j = lambda(t_join);
    let t_a = bisect(|t| lambda(t) - (lam_j - half_window), 0.0, t_join);
    Ok(Window { t_a, t_j: t_join, e_join: e(t_join), cycles: window_cycles })
}

/// Cubic (four-point Lagrange) interpolation of amplitude and unwrapped phase of a face-on series.
struct PolarInterpolant<'a> {
    series: &'a FaceOnSeries,
    amp: Vec<f64>,
    phase: Vec<f64>,
}

impl<'a> PolarInterpolant<'a> {
    fn new(series: &'a FaceOnSeries) -> Self {
        let amp: Vec<f64> = series.h.iter().map(|z| z.norm()).collect();
        let mut phase = Vec::with_capacity(series.h.len());
        let mut acc = 0.0;
        for (k, z) in series.h.iter().enumerate() {
            if k == 0 {
                acc = z.arg();
            } else {
                acc += (z / series.h[k - 1]).arg();
            }
            phase.push(acc);
        }
        Self { series, amp, phase }
    }

    /// h at time t (None outside the interior of the series).
    fn at(&self, t_s: f64) -> Option<Complex64> {
        let s = (t_s - self.series.epoch_s) / self.series.delta_t_s;
        let k = s.floor();
        if !(k >= 1.0 && (k as usize) + 2 < self.amp.len()) {
            return None;
        }
        let k = k as usize;
        let u = s - k as f64;
        // Lagrange weights at nodes −1, 0, 1, 2
        let w = [
            -u * (u - 1.0) * (u - 2.0) / 6.0,
            (u + 1.0) * (u - 1.0) * (u - 2.0) / 2.0,
            -(u + 1.0) * u * (u - 2.0) / 2.0,
            (u + 1.0) * u * (u - 1.0) / 6.0,
        ];
        let (mut a, mut p) = (0.0, 0.0);
        for (i, wi) in w.iter().enumerate() {
            a += wi * self.amp[k + i - 1];
            p += wi * self.phase[k + i - 1];
        }
        Some(Complex64::from_polar(a, p))
    }

    /// Time before the peak of |h| at which the GW angular frequency −d arg h/dt last lies below
    /// `omega` (rad/s): searched back from the peak, so the tapered start of the segment (where the
    /// phase of a near-zero h is noise) is never taken.
    fn time_of_angular_frequency(&self, omega: f64) -> Option<f64> {
        let dt = self.series.delta_t_s;
        let peak = (0..self.amp.len()).max_by(|&a, &b| self.amp[a].total_cmp(&self.amp[b]))?;
        (1..=peak).rev().find(|&k| -(self.phase[k] - self.phase[k - 1]) / dt < omega).map(|k| self.series.time_s(k))
    }
}

/// (normalised match, Σ h_I conj h_D, Σ |h_D|²) of the inspiral window against h_D(t + τ).
fn window_products(
    h_i: &[Complex64],
    t_i: &[f64],
    d: &PolarInterpolant<'_>,
    tau: f64,
) -> Option<(f64, Complex64, f64)> {
    let (mut c, mut nd, mut ni) = (Complex64::new(0.0, 0.0), 0.0, 0.0);
    for (h, &t) in h_i.iter().zip(t_i) {
        let v = d.at(t + tau)?;
        c += h * v.conj();
        nd += v.norm_sqr();
        ni += h.norm_sqr();
    }
    (nd > 0.0 && ni > 0.0).then(|| (c.norm() / (nd * ni).sqrt(), c, nd))
}

/// The axPhenomD waveform for the ax parameters `p` (their quasi-circular add-ons and end radius
/// are replaced by axPhenomD's, [`inspiral_params`]).
pub fn axphenomd_waveform(p: &AxParams) -> Result<AxPhenomDWaveform, WaveformError> {
    let (mut insp, Window { t_a, t_j, e_join, .. }) = inspiral_and_window(p)?;
    let st_a = insp.state_at_time_s(t_a).ok_or_else(|| numerical("no state at the window start"))?;
    let st_j = insp.state_at_time_s(t_j).ok_or_else(|| numerical("no state at the join"))?;
    let f_gw = |x: f64| frequency_of_x(p.total_mass_msun(), x);

    // IMRPhenomD, face-on, from well below the window
    let mut bp = BinaryParams::new(p.mass1_msun, p.mass2_msun);
    bp.distance = p.distance_mpc;
    let f_min_d = MERGER_F_MIN_FRACTION * f_gw(st_a.x);
    let sr = p.sample_rate_hz;
    let dt = 1.0 / sr;
    let d0 = face_on_time_domain(Approximant::IMRPhenomD, &bp, f_min_d, sr, 0.0)?;
    let interp = PolarInterpolant::new(&d0);

    // the inspiral's face-on strain over the window
    let ja = (t_a / dt).ceil() as usize;
    let jb = ((t_j / dt).floor() as usize).min(insp.len() - 1);
    if jb < ja + 8 {
        return Err(WaveformError::OutOfRange {
            model: MODEL,
            parameter: "samples in the blend window (raise the sample rate)",
            value: jb.saturating_sub(ja) as f64,
            limit: 8.0,
            bound: Bound::Below,
        });
    }
    let h_i: Vec<Complex64> = (ja..=jb)
        .map(|j| insp.h_face_on_at(j).ok_or_else(|| numerical(&format!("no inspiral sample {j}"))))
        .collect::<Result<_, _>>()?;
    let t_i: Vec<f64> = (ja..=jb).map(|j| insp.time_s(j)).collect();

    // first guess: IMRPhenomD's frequency equals the inspiral's secular frequency mid-window
    let t_mid = 0.5 * (t_a + t_j);
    let x_mid = insp.state_at_time_s(t_mid).ok_or_else(|| numerical("no state mid-window"))?.x;
    let omega_mid = 2.0 * PI * f_gw(x_mid);
    let t_d = interp.time_of_angular_frequency(omega_mid).ok_or_else(|| {
        numerical(&format!("IMRPhenomD never reaches the join's GW frequency {} Hz", omega_mid / (2.0 * PI)))
    })?;
    let tau0 = t_d - t_mid;
    let half = 0.5 * (t_j - t_a);
    let objective = |tau: f64| window_products(&h_i, &t_i, &interp, tau).map_or(1.0, |(m, _, _)| -m);
    let (tau, _) = brent_minimize(objective, tau0 - half, tau0 + half, tau0, 1e-3 * dt);
    let (window_match, c, nd) =
        window_products(&h_i, &t_i, &interp, tau).ok_or_else(|| numerical("time shift outside IMRPhenomD"))?;
    let phase_shift = c.arg();
    let amplitude_ratio = c.norm() / nd;
    if ![tau, phase_shift, amplitude_ratio, window_match].iter().all(|v| v.is_finite()) {
        return Err(numerical(&format!(
            "the fit of IMRPhenomD to the inspiral is not finite (time shift {tau} s, phase {phase_shift}, \
             amplitude ratio {amplitude_ratio}, match {window_match})"
        )));
    }
    let mut warnings = std::mem::take(&mut insp.warnings);
    if (tau - tau0).abs() > 0.99 * half {
        warnings.push(format!(
            "axPhenomD: the time shift of the merger ({tau} s) lies at the edge of its search range \
             ({} s to {} s); the window match is {window_match:.4}",
            tau0 - half,
            tau0 + half
        ));
    } else if window_match < MIN_WINDOW_MATCH {
        warnings.push(format!(
            "axPhenomD: the inspiral and IMRPhenomD match at only {window_match:.4} over the blend window \
             (residual eccentricity {e_join:.3})"
        ));
    }

    // IMRPhenomD on the inspiral's grid, shifted exactly: sample k = j + m of `d` holds
    // h_D(epoch + kΔt + δ) = h_D(jΔt + τ), the merger at inspiral sample j
    let s = (tau - d0.epoch_s) / dt;
    let m = s.floor();
    let delta = (s - m) * dt;
    let d = face_on_time_domain(Approximant::IMRPhenomD, &bp, f_min_d, sr, delta)?;
    let m = m as i64;
    let rot = Complex64::from_polar(1.0, phase_shift);
    let d_at = |j: usize| -> Option<Complex64> {
        let k = j as i64 + m;
        (k >= 0 && (k as usize) < d.h.len()).then(|| rot * d.h[k as usize])
    };
    let j_end = (d.h.len() as i64 - m).max(0) as usize; // one past IMRPhenomD's last sample
    if j_end <= jb {
        return Err(numerical("IMRPhenomD ends inside the blend window"));
    }

    let ci = p.inclination_rad.cos();
    let (plus_factor, cross_factor) = (0.5 * (1.0 + ci * ci), -ci);
    // the inspiral's polarisations, moved (not copied): cut at the join and extended
    let (mut hp, mut hc) = (insp.hplus, insp.hcross);
    hp.data.truncate(jb + 1);
    hc.data.truncate(jb + 1);
    for j in ja..=jb {
        let z = d_at(j).ok_or_else(|| numerical("IMRPhenomD does not cover the blend window"))?;
        let u = (hp.time_s(j) - t_a) / (t_j - t_a);
        let w = (0.5 * PI * u.clamp(0.0, 1.0)).sin().powi(2);
        hp.data[j] = (1.0 - w) * hp.data[j] + w * plus_factor * z.re;
        hc.data[j] = (1.0 - w) * hc.data[j] + w * cross_factor * z.im;
    }
    hp.data.reserve(j_end - jb);
    hc.data.reserve(j_end - jb);
    for j in jb + 1..j_end {
        let z = d_at(j).unwrap_or_default();
        hp.data.push(plus_factor * z.re);
        hc.data.push(cross_factor * z.im);
    }
    let join = JoinInfo {
        t_blend_start_s: t_a,
        t_join_s: t_j,
        x_join: st_j.x,
        f_gw_join_hz: f_gw(st_j.x),
        eccentricity: e_join,
        time_shift_s: tau,
        phase_shift_rad: phase_shift,
        amplitude_ratio,
        window_match,
    };
    Ok(AxPhenomDWaveform { hplus: hp, hcross: hc, join, warnings })
}

fn numerical(message: &str) -> WaveformError {
    WaveformError::Numerical { model: MODEL, message: message.to_string() }
}
