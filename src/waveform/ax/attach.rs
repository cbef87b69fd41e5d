//! Attachment of the gIRS merger–ringdown ([`super::merger`]) to the eccentric inspiral.
//!
//! Source: Huerta et al. 2017 (arXiv:1609.05933), the bullet list after Eq.
//! `int_phase` and Eq. `full_waveform`: the merger is evaluated at t → t + Δt with
//! Φ_gIRS → Φ_gIRS + Φ₀; "we construct a polynomial using the last three data samples of the
//! inspiral waveform prior to the merger attachment, and require that at the attachment time t*:
//! h^inspiral(t*) = h^merger(t*), ḣ^inspiral(t*) = ḣ^merger(t*)"; and a quasi-circular merger is
//! attached only if the eccentricity there is ≤ 0.05 ([`check_attachment_eccentricity`]).
//!
//! # What is matched, and what cannot be
//!
//! Write both sides as h = A e^{−iΦ} (A > 0; Φ increasing, the convention of Eq. `m_model` and of
//! the inspiral h₊ − i h× ∝ e^{−2iφ}), so ḣ/h = Ȧ/A − iω with ω = Φ̇ the GW angular frequency.
//! On the inspiral side A, Φ and their first derivatives at t* come from quadratics through the
//! last three samples (j* − 2, j* − 1, j*), fitted to the amplitude |h| and to the unwrapped phase
//! −arg h separately (a quadratic through the complex samples would be off by O((ω dt)²)).
//! The merger has three free real parameters (Δt, Φ₀ and the amplitude scale A₀ of Eq. `amp`)
//! against four real conditions (h and ḣ complex), so:
//!
//! * Δt from the frequency: ω_gIRS(t* + Δt) = ω_inspiral(t*) (closed-form inverse of Eq. `ome`);
//! * A₀ from |h| continuity, Φ₀ from arg h continuity — h is then continuous exactly;
//! * ḣ is continuous in its imaginary part (frequency) but not in Ȧ/A, which the model fixes once
//!   Δt is: the residual |ḣ_m − ḣ_ins|/|ḣ_ins| = |ΔȦ/A|/|Ȧ/A − iω| is reported in
//!   [`Attachment::hdot_jump_rel`] (several tens of per cent for a PN inspiral at q = 1, whose
//!   Ȧ/A ≈ 0.005/M is much smaller than the gIRS value ≈ 2κ/b ≈ 0.09/M on its early side).
//!
//! Frequency matching needs ω_min < ω_inspiral(t*) < ω_QNM with ω_min = ω_QNM(1 − C)
//! ([`GirsParameters::omega_min`], ≈ 0.170/M at q = 1): a GW frequency at or below it — which
//! includes every circular orbit outside r ≈ 5.2 M, so the paper's window r* ∈ [5M, 8M] mostly —
//! is refused with [`WaveformError::OutOfRange`]. The caller chooses j* (e.g. the first sample
//! whose GW frequency exceeds `omega_min` by a margin).
//!
//! Times: the inspiral sample j is at t = j dt (the paper's t = 0 at the start of the inspiral,
//! "at 15 Hz"), so t* = j* dt; the merger samples of [`stitch`] are at t* + k dt, k ≥ 1.

use num_complex::Complex64;

use super::merger::{girs_waveform, wrap_angle, GirsParameters};
use crate::error::WaveformError;

/// Model name carried by every error of this module.
const MODEL: &str = "ax IMR attachment";

/// Largest eccentricity at the attachment point for which the quasi-circular gIRS merger is
/// attached (Huerta et al. 2017 §II.E: "if and only if ... e_transition ≤ 0.05").
pub const MAX_ATTACHMENT_ECCENTRICITY: f64 = 0.05;

/// The merger's free parameters fixed by the attachment, and the matching diagnostics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attachment {
    /// Δt in M: the merger is h_gIRS(t + Δt) (Huerta et al. 2017: t → t + Δt).
    pub time_shift_m: f64,
    /// Φ₀ in rad, wrapped to (−π, π]: Φ_gIRS → Φ_gIRS + Φ₀.
    pub phase0_rad: f64,
    /// A₀ of Eq. `amp`, in the units of the inspiral strain.
    pub amplitude0: f64,
    /// Attachment time t* = j* dt in M (t = 0 at inspiral sample 0).
    pub t_attach_m: f64,
    /// Inspiral GW angular frequency Mω at t* (= ω_gIRS(t* + Δt)).
    pub omega_attach: f64,
    /// Index j* of the last inspiral sample kept.
    pub j_attach: usize,
    /// (dA/dt)/A of the inspiral at t* from the three-sample quadratic, in 1/M.
    pub amp_rate_inspiral: f64,
    /// (dA/dt)/A of the attached merger at t*, in 1/M.
    pub amp_rate_merger: f64,
    /// |h_merger(t*) − h_inspiral(t*)|/|h_inspiral(t*)|, evaluated through [`girs_waveform`]
    /// (round-off by construction).
    pub h_jump_rel: f64,
    /// |ḣ_merger(t*) − ḣ_inspiral(t*)|/|ḣ_inspiral(t*)|: the part of the paper's ḣ condition the
    /// model cannot meet (amplitude rate), see the module documentation.
    pub hdot_jump_rel: f64,
}

/// Refuses to attach the quasi-circular merger when the eccentricity at the attachment point
/// exceeds 0.05 (Huerta et al. 2017: "e_transition ≤ 0.05"). The error says by how much; negative or NaN
/// eccentricities are refused too.
pub fn check_attachment_eccentricity(e_at_attach: f64) -> Result<(), WaveformError> {
    const P: &str = "eccentricity at attachment";
    WaveformError::check_min(MODEL, P, e_at_attach, 0.0, false)?;
    WaveformError::check_max(MODEL, P, e_at_attach, MAX_ATTACHMENT_ECCENTRICITY, false)
}

fn invalid(message: String) -> WaveformError {
    WaveformError::Invalid { model: MODEL, message }
}

/// Fixes Δt, Φ₀ and A₀ of the gIRS merger so that h and its frequency are continuous at the
/// inspiral sample `j_attach` (module documentation). `h_ins[j] = h₊ − i h×` at t = j `dt_m`
/// (face-on strain, any overall scale); only samples j_attach − 2 … j_attach are used.
pub fn attach(
    h_ins: &[Complex64],
    dt_m: f64,
    j_attach: usize,
    girs: &GirsParameters,
) -> Result<Attachment, WaveformError> {
    WaveformError::check_min(MODEL, "sample spacing dt (M)", dt_m, 0.0, true)?;
    if j_attach < 2 || j_attach >= h_ins.len() {
        return Err(invalid(format!(
            "attachment index {j_attach} needs two earlier samples inside the inspiral of {} samples",
            h_ins.len()
        )));
    }
    attach_samples([h_ins[j_attach - 2], h_ins[j_attach - 1], h_ins[j_attach]], dt_m, j_attach, girs)
}

/// [`attach`] from the three samples j_attach − 2, j_attach − 1, j_attach alone (`s`), so a caller
/// need not build the whole face-on series.
pub fn attach_samples(
    s: [Complex64; 3],
    dt_m: f64,
    j_attach: usize,
    girs: &GirsParameters,
) -> Result<Attachment, WaveformError> {
    WaveformError::check_min(MODEL, "sample spacing dt (M)", dt_m, 0.0, true)?;
    if j_attach < 2 {
        return Err(invalid(format!("attachment index {j_attach} needs two earlier samples")));
    }
    if s.iter().any(|h| !(h.norm() > 0.0 && h.norm().is_finite())) {
        return Err(invalid(format!("inspiral samples {}..={j_attach} are zero or not finite: {s:?}", j_attach - 2)));
    }
    // Unwrapped phase Φ = −arg h: increments between neighbours, each in (−π, π].
    let d1 = -(s[1] / s[0]).arg();
    let d2 = -(s[2] / s[1]).arg();
    if !(d1 > 0.0 && d2 > 0.0) {
        return Err(invalid(format!(
            "inspiral phase -arg h does not increase over samples {}..={j_attach} (increments {d1}, {d2} rad): \
             expected h = h+ - i hx ~ exp(-i Phi) sampled at more than two samples per cycle",
            j_attach - 2
        )));
    }
    // Quadratic through (t* − 2dt, t* − dt, t*), differentiated at t*: f' = (3f₂ − 4f₁ + f₀)/(2dt).
    let omega = (3.0 * d2 - d1) / (2.0 * dt_m);
    let a = [s[0].norm(), s[1].norm(), s[2].norm()];
    let amp_rate_inspiral = (3.0 * a[2] - 4.0 * a[1] + a[0]) / (2.0 * dt_m * a[2]);

    let t_attach = j_attach as f64 * dt_m;
    let tau = girs.time_of_omega(omega).map_err(|e| match e {
        WaveformError::OutOfRange { value, limit, bound, .. } => WaveformError::OutOfRange {
            model: MODEL,
            parameter: "inspiral GW angular frequency M*omega at attachment (gIRS range)",
            value,
            limit,
            bound,
        },
        other => other,
    })?;
    let time_shift = tau - t_attach;
    let a_unit = girs.amplitude(tau, 1.0);
    let amplitude0 = a[2] / a_unit;
    if !(amplitude0 > 0.0 && amplitude0.is_finite()) {
        return Err(WaveformError::Numerical {
            model: MODEL,
            message: format!("gIRS amplitude {a_unit:e} at its time {tau} M cannot be scaled to {:e}", a[2]),
        });
    }
    let phase0 = wrap_angle(-s[2].arg() - girs.phase(tau));

    // Diagnostics: h through the same code path as the stitched series, and ḣ/h on both sides.
    let h_m = girs_waveform(girs, t_attach, dt_m, 1, amplitude0, phase0, time_shift)[0];
    let h_jump_rel = (h_m - s[2]).norm() / a[2];
    let amp_rate_merger = girs.amplitude_log_derivative(tau);
    let rate_ins = Complex64::new(amp_rate_inspiral, -omega);
    let rate_m = Complex64::new(amp_rate_merger, -girs.omega(tau));
    let hdot_jump_rel = (h_m * rate_m - s[2] * rate_ins).norm() / (s[2] * rate_ins).norm();

    Ok(Attachment {
        time_shift_m: time_shift,
        phase0_rad: phase0,
        amplitude0,
        t_attach_m: t_attach,
        omega_attach: omega,
        j_attach,
        amp_rate_inspiral,
        amp_rate_merger,
        h_jump_rel,
        hdot_jump_rel,
    })
}

/// The attached merger–ringdown at t* + k `dt_m`, k = 1 … `n_samples` (Eq. `full_waveform`,
/// t > t*).
pub fn merger_ringdown_after(att: &Attachment, girs: &GirsParameters, dt_m: f64, n_samples: usize) -> Vec<Complex64> {
    girs_waveform(girs, att.t_attach_m + dt_m, dt_m, n_samples, att.amplitude0, att.phase0_rad, att.time_shift_m)
}

/// The full IMR series of Eq. `full_waveform`: inspiral samples 0 … j* of `h_ins_prefix` (later
/// samples are dropped), then ⌈`ringdown_duration_m`/`dt_m`⌉ merger samples at t* + k dt.
/// `dt_m` must be the spacing given to [`attach`].
pub fn stitch(
    h_ins_prefix: &[Complex64],
    att: &Attachment,
    girs: &GirsParameters,
    dt_m: f64,
    ringdown_duration_m: f64,
) -> Result<Vec<Complex64>, WaveformError> {
    WaveformError::check_min(MODEL, "sample spacing dt (M)", dt_m, 0.0, true)?;
    WaveformError::check_min(MODEL, "ringdown duration (M)", ringdown_duration_m, 0.0, false)?;
    let j = att.j_attach;
    if h_ins_prefix.len() <= j {
        return Err(invalid(format!(
            "inspiral prefix has {} samples, the attachment is at sample {j}",
            h_ins_prefix.len()
        )));
    }
    let t_expect = j as f64 * dt_m;
    if (t_expect - att.t_attach_m).abs() > 1e-9 * att.t_attach_m.abs().max(dt_m) {
        return Err(invalid(format!(
            "dt = {dt_m} M puts sample {j} at {t_expect} M, but the attachment was computed at {} M",
            att.t_attach_m
        )));
    }
    let n_rd = (ringdown_duration_m / dt_m).ceil() as usize;
    let mut h = Vec::with_capacity(j + 1 + n_rd);
    h.extend_from_slice(&h_ins_prefix[..=j]);
    h.extend(merger_ringdown_after(att, girs, dt_m, n_rd));
    Ok(h)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Bound;

    fn eta_of_q(q: f64) -> f64 {
        q / ((1.0 + q) * (1.0 + q))
    }

    /// Newtonian (0PN) quasi-circular chirp in M = 1 units, h = A e^{−iΦ} with
    /// Θ = η(t_c − t)/5, ω = Θ^{−3/8}/4, Φ = −(2/η)Θ^{5/8}, A = ηΘ^{−1/4} (∝ x = (ω/2)^{2/3}).
    fn chirp(eta: f64, tc: f64, t: f64) -> (Complex64, f64) {
        let theta = eta * (tc - t) / 5.0;
        let omega = 0.25 * theta.powf(-0.375);
        let phi = -2.0 / eta * theta.powf(0.625);
        (Complex64::from_polar(eta * theta.powf(-0.25), -phi), omega)
    }

    /// Value and first derivative at t = x₀ of the quadratic through (x_k, f_k), k = 0, 1, 2.
    fn quad_at(x: [f64; 3], f: [f64; 3], x0: f64) -> (f64, f64) {
        let mut v = 0.0;
        let mut d = 0.0;
        for i in 0..3 {
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            let den = (x[i] - x[j]) * (x[i] - x[k]);
            v += f[i] * (x0 - x[j]) * (x0 - x[k]) / den;
            d += f[i] * ((x0 - x[j]) + (x0 - x[k])) / den;
        }
        (v, d)
    }

    /// Relative |h| jump, phase jump (rad) and relative ω jump at sample j of a stitched series:
    /// the left values are the inspiral's (sample j, and the attachment frequency), the right
    /// limits at t* come from the quadratic through samples j+1 … j+3 extrapolated to t*.
    fn jumps(st: &[Complex64], j: usize, dt: f64, omega_left: f64) -> (f64, f64, f64) {
        let ts = [dt, 2.0 * dt, 3.0 * dt];
        let amp = [st[j + 1].norm(), st[j + 2].norm(), st[j + 3].norm()];
        // Phase −arg h measured from sample j (so its left value is 0), unwrapped.
        let p1 = -(st[j + 1] / st[j]).arg();
        let p2 = p1 - (st[j + 2] / st[j + 1]).arg();
        let p3 = p2 - (st[j + 3] / st[j + 2]).arg();
        let (a_right, _) = quad_at(ts, amp, 0.0);
        let (phi_right, w_right) = quad_at(ts, [p1, p2, p3], 0.0);
        ((a_right / st[j].norm() - 1.0).abs(), phi_right.abs(), (w_right / omega_left - 1.0).abs())
    }

    #[test]
    fn recovers_a_shifted_rotated_scaled_girs_waveform() {
        for &q in &[1.0, 3.0, 10.0] {
            let girs = GirsParameters::new(eta_of_q(q)).unwrap();
            for &(phase0, a0, tau_attach) in &[(2.1, 3.0e-21, -40.0), (-0.4, 0.7, -5.0), (3.0, 1.0, 12.0)] {
                let dt = 0.002;
                let j = 20_000;
                let t_attach = j as f64 * dt;
                // Sample j sits at gIRS time tau_attach.
                let true_shift = tau_attach - t_attach;
                let h = girs_waveform(&girs, 0.0, dt, j + 1, a0, phase0, true_shift);
                let att = attach(&h, dt, j, &girs).unwrap();
                assert!((att.time_shift_m - true_shift).abs() < 1e-6, "q={q}: Δt {} vs {true_shift}", att.time_shift_m);
                assert!(wrap_angle(att.phase0_rad - phase0).abs() < 1e-6, "q={q}: Φ0 {} vs {phase0}", att.phase0_rad);
                assert!((att.amplitude0 / a0 - 1.0).abs() < 1e-6, "q={q}: A0 {} vs {a0}", att.amplitude0);
                assert!(att.h_jump_rel < 1e-12);
                assert!(att.hdot_jump_rel < 1e-5, "self-attachment ḣ jump {}", att.hdot_jump_rel);
                // And the stitched series continues the original waveform.
                let full = girs_waveform(&girs, 0.0, dt, j + 2001, a0, phase0, true_shift);
                let st = stitch(&h, &att, &girs, dt, 2000.0 * dt).unwrap();
                assert_eq!(st.len(), full.len());
                let peak = full.iter().map(|z| z.norm()).fold(0.0, f64::max);
                let err = st.iter().zip(&full).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max);
                assert!(err < 1e-5 * peak, "q={q}: stitched deviates by {err:e} (peak {peak:e})");
            }
        }
    }

    #[test]
    fn large_time_shift_recovered() {
        // The absolute time of the attachment does not matter: Δt of either sign, large.
        let girs = GirsParameters::new(0.2).unwrap();
        let dt = 0.002;
        for &t0 in &[-1.0e5, 3.0e4] {
            let j = 5000;
            let true_shift = -20.0 - (t0 + j as f64 * dt);
            let h: Vec<Complex64> = girs_waveform(&girs, t0, dt, j + 1, 1.0, 0.3, true_shift);
            // attach measures time from sample 0 (t = 0), so the recovered Δt differs by t0.
            let att = attach(&h, dt, j, &girs).unwrap();
            assert!((att.time_shift_m - (true_shift + t0)).abs() < 1e-6 * (1.0 + t0.abs() * 1e-6));
        }
    }

    #[test]
    fn pn_chirp_stitch_is_continuous() {
        let eta = 0.25;
        let girs = GirsParameters::new(eta).unwrap();
        let (dt, tc) = (0.1, 3000.0);
        let omega_target = 0.2;
        assert!(omega_target > girs.omega_min());
        let n = (tc / dt) as usize;
        let (h, w): (Vec<Complex64>, Vec<f64>) = (0..n).map(|k| chirp(eta, tc, k as f64 * dt)).unzip();
        let j = w.iter().position(|&x| x > omega_target).unwrap();
        let att = attach(&h, dt, j, &girs).unwrap();
        // ω at t* from the three-sample quadratic vs the exact chirp frequency.
        assert!((att.omega_attach / w[j] - 1.0).abs() < 1e-4, "{} vs {}", att.omega_attach, w[j]);
        let st = stitch(&h, &att, &girs, dt, 200.0).unwrap();
        assert_eq!(st.len(), j + 1 + 2000);
        assert_eq!(&st[..=j], &h[..=j]);

        let (amp_jump, phase_jump, omega_jump) = jumps(&st, j, dt, att.omega_attach);
        assert!(amp_jump < 1e-3, "|h| jump {amp_jump:e}");
        assert!(phase_jump < 1e-3, "phase jump {phase_jump:e} rad");
        assert!(omega_jump < 1e-3, "ω jump {omega_jump:e}");
        // The ḣ residual is the amplitude-rate mismatch the model cannot remove (reported).
        assert!(att.h_jump_rel < 1e-12);
        let expect = (att.amp_rate_merger - att.amp_rate_inspiral).abs()
            / Complex64::new(att.amp_rate_inspiral, att.omega_attach).norm();
        assert!((att.hdot_jump_rel - expect).abs() < 1e-9 * expect.max(1e-300));
        // Ringdown: frequency approaches ω_QNM and the amplitude decays.
        let last = st.len() - 1;
        let w_end = -(st[last] / st[last - 1]).arg() / dt;
        assert!((w_end / girs.omega_qnm - 1.0).abs() < 1e-3);
        assert!(st[last].norm() < 1e-3 * st[j].norm());
    }

    #[test]
    fn off_by_one_sample_would_be_detected() {
        // The continuity metrics of the stitch test must fail if the merger samples were placed
        // one sample early (first merger sample at t* instead of t* + dt).
        let eta = 0.25;
        let girs = GirsParameters::new(eta).unwrap();
        let (dt, tc) = (0.1, 3000.0);
        let n = (tc / dt) as usize;
        let (h, w): (Vec<Complex64>, Vec<f64>) = (0..n).map(|k| chirp(eta, tc, k as f64 * dt)).unzip();
        let j = w.iter().position(|&x| x > 0.2).unwrap();
        let att = attach(&h, dt, j, &girs).unwrap();
        let early = Attachment { t_attach_m: att.t_attach_m - dt, ..att };
        let mut st = h[..=j].to_vec();
        st.extend(merger_ringdown_after(&early, &girs, dt, 10));
        let (_, phase_jump, _) = jumps(&st, j, dt, att.omega_attach);
        assert!(phase_jump > 1e-2, "{phase_jump}");
    }

    #[test]
    fn frequency_outside_girs_range_is_refused() {
        let eta = 0.25;
        let girs = GirsParameters::new(eta).unwrap();
        let (dt, tc) = (0.5, 3000.0);
        let n = (tc / dt) as usize;
        let (h, w): (Vec<Complex64>, Vec<f64>) = (0..n).map(|k| chirp(eta, tc, k as f64 * dt)).unzip();
        // Schwarzschild ISCO GW frequency 2·6^{-3/2} ≈ 0.136 < ω_min ≈ 0.170.
        let j = w.iter().position(|&x| x > 2.0 / 6.0_f64.powf(1.5)).unwrap();
        match attach(&h, dt, j, &girs) {
            Err(WaveformError::OutOfRange { bound: Bound::Below, limit, value, .. }) => {
                assert!((limit - girs.omega_min()).abs() < 1e-15);
                assert!(value < limit);
            }
            other => panic!("{other:?}"),
        }
        // Above ω_QNM: a pure tone at 0.6 > ω_QNM ≈ 0.53.
        let tone: Vec<Complex64> = (0..10).map(|k| Complex64::from_polar(1.0, -0.6 * k as f64 * 0.1)).collect();
        match attach(&tone, 0.1, 9, &girs) {
            Err(WaveformError::OutOfRange { bound: Bound::Above, limit, .. }) => assert_eq!(limit, girs.omega_qnm),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn bad_inputs_are_typed_errors() {
        let girs = GirsParameters::new(0.25).unwrap();
        let tone: Vec<Complex64> = (0..10).map(|k| Complex64::from_polar(1.0, -0.3 * k as f64 * 0.1)).collect();
        assert!(matches!(attach(&tone, 0.1, 1, &girs), Err(WaveformError::Invalid { .. })));
        assert!(matches!(attach(&tone, 0.1, 10, &girs), Err(WaveformError::Invalid { .. })));
        assert!(matches!(attach(&tone, 0.0, 5, &girs), Err(WaveformError::OutOfRange { .. })));
        assert!(matches!(attach(&tone, f64::NAN, 5, &girs), Err(WaveformError::OutOfRange { .. })));
        // Conjugate convention (h+ + i hx): the phase runs backwards.
        let conj: Vec<Complex64> = tone.iter().map(|z| z.conj()).collect();
        assert!(matches!(attach(&conj, 0.1, 5, &girs), Err(WaveformError::Invalid { .. })));
        let mut zero = tone.clone();
        zero[4] = Complex64::new(0.0, 0.0);
        assert!(matches!(attach(&zero, 0.1, 5, &girs), Err(WaveformError::Invalid { .. })));
        // stitch: prefix too short, dt inconsistent with the attachment.
        let att = attach(&tone, 0.1, 5, &girs);
        assert!(att.is_ok());
        let att = att.unwrap();
        assert!(stitch(&tone[..5], &att, &girs, 0.1, 10.0).is_err());
        assert!(stitch(&tone, &att, &girs, 0.2, 10.0).is_err());
        assert_eq!(stitch(&tone, &att, &girs, 0.1, 0.0).unwrap().len(), 6);
    }

    #[test]
    fn eccentricity_guard() {
        assert!(check_attachment_eccentricity(0.0).is_ok());
        assert!(check_attachment_eccentricity(0.05).is_ok());
        match check_attachment_eccentricity(0.07) {
            Err(e @ WaveformError::OutOfRange { parameter, value, limit, bound: Bound::Above, .. }) => {
                assert_eq!(parameter, "eccentricity at attachment");
                assert_eq!((value, limit), (0.07, 0.05));
                let msg = e.to_string();
                assert!(msg.contains("by 0.02"), "{msg}");
            }
            other => panic!("{other:?}"),
        }
        assert!(check_attachment_eccentricity(0.0500001).is_err());
        assert!(check_attachment_eccentricity(f64::NAN).is_err());
        assert!(check_attachment_eccentricity(-0.01).is_err());
    }
}
