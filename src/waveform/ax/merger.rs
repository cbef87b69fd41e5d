//! The gIRS ("generic implicit rotating source") merger–ringdown of the ax model.
//!
//! Source: Huerta et al. 2017 (arXiv:1609.05933, PRD 95, 024038), Sec. II E "Merger and
//! ringdown evolution", Eqs. `ome`, `omqnm`, `amp`, `fhat`, `fdot`, `fin_s`, `for_b`, `for_c`,
//! `for_kappa`, `alpha`, `q_eche`, `m_model`, `int_phase` (the LaTeX labels of the arXiv source),
//! with the IRS model of Baker et al. 2008 (arXiv:0805.1428) behind them. The attachment to the
//! inspiral lives in [`super::attach`].
//!
//! # Units and conventions (decided here, read before use)
//!
//! * Geometric units with the binary's total mass M = 1: t in M, ω in 1/M, b in M.
//! * **ω(t) is the gravitational-wave angular frequency** of the face-on strain h = h₊ − i h×
//!   (the (2,2) mode), ω = −d arg h/dt, i.e. *twice* the orbital frequency. The paper calls ω(t)
//!   "the orbital frequency evolution" (and labels Fig. `irs_generic` "MΩ(t)"), but (i) ω → ω_QNM
//!   as t → ∞ and Eq. `omqnm` is Echeverria's fit of the ℓ = m = 2 quasinormal *wave* frequency
//!   (1 − 0.63 = 0.37 ≈ 0.3737, Schwarzschild's Mω₂₂₀), and (ii) Eqs. `m_model`/`int_phase` put
//!   Φ = ∫ω dt into h = A e^{−iΦ} with no factor 2, while the inspiral strain (Eq. `strain_ins`)
//!   goes as e^{−2iφ} in the orbital phase φ. Both only make sense if ω is the GW frequency (the
//!   implicit source rotates at ω/2). The attachment therefore matches ω to the *GW* frequency of
//!   the inspiral, −d arg h/dt = 2φ̇ for a circular orbit.
//! * **Sign**: h = A e^{−iΦ} with A > 0, ω > 0, so arg h decreases in time, as for the inspiral
//!   h₊ − i h× ∝ e^{−2iφ}.
//! * **ω_QNM is used in units of 1/M** (total mass). Echeverria's fit is M_f ω in units of the
//!   remnant mass M_f, but the paper gives no final-mass fit and works in units of M throughout
//!   (b, c, κ, α were fitted in that setting), so the model as published rings down at
//!   Mω_QNM = fit value. Against Kerr this is low by the factor M_f/M (≈ 0.95 at q = 1); that is
//!   part of the model, not corrected here. (A test of Kerr remnant fits instead: `results/README.md`.)
//! * ω(t → −∞) is **not** 0: f̂ → C = (c/2)(1 + 1/κ)^{1+κ} < 1, so ω ranges over
//!   (ω_QNM(1 − C), ω_QNM) — about (0.170, 0.529) at η = 1/4, (0.158, 0.424) at q = 10. The
//!   attachment is only possible inside that interval ([`GirsParameters::omega_min`]); in the PN
//!   relation r ≈ (2/ω)^{2/3} the lower end lies at r ≈ 5.2 M, inside the Schwarzschild ISCO.
//! * Time origin: t = 0 is where |ḟ̂| (hence ω̇) peaks, |ḟ̂(0)| = c/b (a property of Eq. `fhat`:
//!   the factor (1 + 1/κ)^{1+κ} is that normalisation). The fiducial t₀ of Eq. `int_phase` is
//!   taken as 0, so Φ_gIRS(0) = 0; any other t₀ is absorbed in the phase offset Φ₀.
//!
//! # Known problem of the paper's remnant-spin fit (Eq. `fin_s`)
//!
//! As printed, ŝ_fin(1/4) = 0.621 598…, while NR gives ≈ 0.686 for equal masses (and the fit
//! gives 0.576 vs NR ≈ 0.623 at q = 2, 0.451 vs ≈ 0.472 at q = 4, 0.256 vs ≈ 0.260 at q = 10);
//! the paper's claim "better than 0.02%" cannot hold for the printed coefficients. Dropping the η⁴ term would give 0.687 at
//! η = 1/4, so that term is the likely culprit, but the intended coefficients cannot be recovered.
//! [`GirsParameters::new`] implements the printed formula (the published model, and what other
//! implementations of the paper reproduce); [`GirsParameters::with_final_spin`] takes a remnant
//! spin from elsewhere.
//!
//! # Validity
//!
//! The fits Eqs. `for_b`–`alpha` were calibrated on NR for q ∈ [2.5, 10] plus one SEOBNRv2
//! waveform at q = 1000; the paper validates the IMR model against SEOBNRv2 up to q = 15 (and
//! eccentric NR at q ≤ 2). Here η ∈ [η(q = 15), 1/4] = [15/256, 1/4] is accepted; smaller η is an
//! [`WaveformError::OutOfRange`].

use std::f64::consts::PI;

use num_complex::Complex64;

use crate::error::WaveformError;

/// Model name carried by every error of this module.
const MODEL: &str = "ax gIRS merger";

/// Largest mass ratio q = m1/m2 accepted (the paper's validation range against SEOBNRv2).
pub const MASS_RATIO_MAX: f64 = 15.0;

/// Smallest symmetric mass ratio accepted, η(q = 15) = 15/256.
pub const ETA_MIN: f64 = MASS_RATIO_MAX / ((1.0 + MASS_RATIO_MAX) * (1.0 + MASS_RATIO_MAX));

/// Largest symmetric mass ratio, 1/4 (equal masses). Values up to 1e-12 above it (round-off of
/// m1 m2/M²) are clamped to it.
pub const ETA_MAX: f64 = 0.25;

/// Remnant spin, Huerta et al. 2017 Eq. `fin_s`: ŝ_fin = 2√3 η − (390/79)η² + (2379/287)η³ − (4621/276)η⁴.
/// See the module documentation for its disagreement with NR at comparable masses.
pub fn final_spin(eta: f64) -> f64 {
    let e2 = eta * eta;
    2.0 * 3.0_f64.sqrt() * eta - 390.0 / 79.0 * e2 + 2379.0 / 287.0 * e2 * eta - 4621.0 / 276.0 * e2 * e2
}

/// Quasinormal-mode GW angular frequency, Huerta et al. 2017 Eq. `omqnm`: ω_QNM = 1 − 0.63(1 − ŝ_fin)^{0.3}
/// (Echeverria 1989; in units of 1/M here, see the module documentation).
pub fn omega_qnm(s_fin: f64) -> f64 {
    1.0 - 0.63 * (1.0 - s_fin).powf(0.3)
}

/// Quality factor, Huerta et al. 2017 Eq. `q_eche`: Q = 2/(1 − ŝ_fin)^{0.45} (Echeverria 1989).
pub fn quality_factor(s_fin: f64) -> f64 {
    2.0 / (1.0 - s_fin).powf(0.45)
}

/// Huerta et al. 2017 Eq. `for_b`: b(η) = 16014/979 − (29132/1343)η², in M.
pub fn b_of_eta(eta: f64) -> f64 {
    16014.0 / 979.0 - 29132.0 / 1343.0 * eta * eta
}

/// Huerta et al. 2017 Eq. `for_c`: c(η) = 206/903 + (180/1141)√η + (424/1205)η²/ln η.
pub fn c_of_eta(eta: f64) -> f64 {
    206.0 / 903.0 + 180.0 / 1141.0 * eta.sqrt() + 424.0 / 1205.0 * eta * eta / eta.ln()
}

/// Huerta et al. 2017 Eq. `for_kappa`: κ(η) = 713/1056 − (23/193)η.
pub fn kappa_of_eta(eta: f64) -> f64 {
    713.0 / 1056.0 - 23.0 / 193.0 * eta
}

/// Huerta et al. 2017 Eq. `alpha`: α = (16313/562 + (21345/124)η)/Q².
pub fn alpha_of(eta: f64, q_factor: f64) -> f64 {
    (16313.0 / 562.0 + 21345.0 / 124.0 * eta) / (q_factor * q_factor)
}

/// The gIRS parameters of one mass ratio (Huerta et al. 2017 Eqs. `fin_s`, `omqnm`, `for_b`, `for_c`,
/// `for_kappa`, `alpha`, `q_eche`), plus the derived constant `fhat_max`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GirsParameters {
    /// Symmetric mass ratio η = m1 m2/M².
    pub eta: f64,
    /// Dimensionless remnant spin ŝ_fin (Eq. `fin_s` unless overridden).
    pub s_fin: f64,
    /// QNM GW angular frequency Mω_QNM (Eq. `omqnm`), the t → ∞ limit of ω(t).
    pub omega_qnm: f64,
    /// Time scale b of Eq. `fhat`, in M (Eq. `for_b`).
    pub b: f64,
    /// c of Eq. `fhat` (Eq. `for_c`); |ḟ̂| peaks at t = 0 with the value c/b.
    pub c: f64,
    /// κ of Eq. `fhat` (Eq. `for_kappa`).
    pub kappa: f64,
    /// α of the amplitude, Eq. `amp` (Eq. `alpha`).
    pub alpha: f64,
    /// Quality factor Q(ŝ_fin), Eq. `q_eche`.
    pub q_factor: f64,
    /// C = (c/2)(1 + 1/κ)^{1+κ} = f̂(t → −∞), so ω(t → −∞) = ω_QNM(1 − C).
    pub fhat_max: f64,
    /// Which form of the amplitude, Eq. `amp`, is used (see [`GirsAmplitude`]).
    pub amplitude_form: GirsAmplitude,
}

/// The two forms of the gIRS strain amplitude.
///
/// The IRS amplitude follows from energy balance (Baker et al. 2008, PRD 78, 044046, §V; Kelly et
/// al. 2011, PRD 84, 084009; East et al. 2013, PRD 87, 043004, App. A): the implicit source loses
/// rotational energy at the rate −dE/dt = (dE/dω)|ω̇| with dE/dω ∝ 1/[1 + α(f̂² − f̂⁴)], and the
/// radiated flux is (r²/16π)|ḣ|² ≈ (r²/16π)ω²|h|², so |h| = (A₀/ω)·sqrt(|ḟ̂|/[1 + α(f̂² − f̂⁴)]).
/// The paper's Eq. `amp` prints the bracket without the square root. That cannot be right
/// dimensionally for a flux balance, and it makes the merger amplitude grow by a factor 10–15
/// from the earliest feasible attachment point to the peak (NR: ≈ 1.3–1.5), giving ax IMR
/// waveforms with up to 4× the SNR of IMRPhenomD at M = 60 M☉. The square-root form is also what
/// Buskirk & Babiuc-Hamilton (2019, Eur. J. Phys. 40, 025201, Eq. 16), who implement this same
/// gIRS calibration, use.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum GirsAmplitude {
    /// A = (A₀/ω)·sqrt(|ḟ̂|/[1 + α(f̂² − f̂⁴)]) (energy balance). The default.
    #[default]
    EnergyBalance,
    /// A = (A₀/ω)·|ḟ̂|/[1 + α(f̂² − f̂⁴)], Huerta et al. 2017 Eq. `amp` as printed (kept for comparison).
    PaperPrinted,
}

impl GirsParameters {
    /// Parameters from the paper's fits for a symmetric mass ratio η ∈ [15/256, 1/4].
    pub fn new(eta: f64) -> Result<Self, WaveformError> {
        let eta = check_eta(eta)?;
        Self::with_final_spin(eta, final_spin(eta))
    }

    /// As [`GirsParameters::new`], but with the remnant spin ŝ_fin ∈ [0, 1) given (e.g. from an
    /// NR fit, see the module documentation) instead of Eq. `fin_s`.
    pub fn with_final_spin(eta: f64, s_fin: f64) -> Result<Self, WaveformError> {
        let eta = check_eta(eta)?;
        WaveformError::check_min(MODEL, "remnant spin s_fin", s_fin, 0.0, false)?;
        WaveformError::check_max(MODEL, "remnant spin s_fin", s_fin, 1.0, true)?;
        let omega_qnm = omega_qnm(s_fin);
        let q_factor = quality_factor(s_fin);
        let b = b_of_eta(eta);
        let c = c_of_eta(eta);
        let kappa = kappa_of_eta(eta);
        let alpha = alpha_of(eta, q_factor);
        let fhat_max = 0.5 * c * (1.0 + 1.0 / kappa).powf(1.0 + kappa);
        let p = GirsParameters {
            eta,
            s_fin,
            omega_qnm,
            b,
            c,
            kappa,
            alpha,
            q_factor,
            fhat_max,
            amplitude_form: GirsAmplitude::default(),
        };
        // The fits are smooth on the accepted range; these guard the invariants the formulas
        // below rely on (ω > 0 everywhere needs C < 1).
        let ok = p.b > 0.0 && p.c > 0.0 && p.kappa > 0.0 && p.omega_qnm > 0.0 && p.fhat_max < 1.0 && p.alpha >= 0.0;
        if !ok || ![p.omega_qnm, p.b, p.c, p.kappa, p.alpha, p.q_factor, p.fhat_max].iter().all(|v| v.is_finite()) {
            return Err(WaveformError::Numerical {
                model: MODEL,
                message: format!("inconsistent gIRS parameters {p:?}"),
            });
        }
        Ok(p)
    }

    /// ω(t → −∞) = ω_QNM(1 − C): the lowest GW frequency the gIRS model reaches.
    pub fn omega_min(&self) -> f64 {
        self.omega_qnm * (1.0 - self.fhat_max)
    }

    /// ω(t → +∞) = ω_QNM: the highest GW frequency of the gIRS model (never reached).
    pub fn omega_max(&self) -> f64 {
        self.omega_qnm
    }

    /// The variables of Eq. `fhat` at time t: with y = e^{−2t/b}/κ, returns (w, z) =
    /// (y/(1 + y), 1/(1 + y)) and ln(1 + y), computed without overflow for any finite t.
    fn state(&self, t: f64) -> State {
        let ln_y = -2.0 * t / self.b - self.kappa.ln();
        if ln_y > 0.0 {
            // y > 1: ln(1 + y) = ln y + ln(1 + 1/y); z = 1/(1 + y) from e^{−ln(1+y)}.
            let inv_y = (-ln_y).exp();
            let ln_1py = ln_y + inv_y.ln_1p();
            let z = (-ln_1py).exp();
            State { w: 1.0 / (1.0 + inv_y), z, ln_1py }
        } else {
            let y = ln_y.exp();
            State { w: y / (1.0 + y), z: 1.0 / (1.0 + y), ln_1py: y.ln_1p() }
        }
    }

    /// f̂(t), Huerta et al. 2017 Eq. `fhat`: f̂ = (c/2)(1 + 1/κ)^{1+κ}[1 − (1 + e^{−2t/b}/κ)^{−κ}]
    /// = C(1 − z^κ).
    pub fn fhat(&self, t: f64) -> f64 {
        let s = self.state(t);
        -self.fhat_max * (-self.kappa * s.ln_1py).exp_m1()
    }

    /// ḟ̂ = df̂/dt, Huerta et al. 2017 Eq. `fdot`, evaluated analytically from Eq. `fhat`:
    /// ḟ̂ = −(c/b)(1 + 1/κ)^{1+κ} e^{−2t/b}(1 + e^{−2t/b}/κ)^{−(1+κ)} = −(2Cκ/b) w z^κ (< 0).
    pub fn fhat_dot(&self, t: f64) -> f64 {
        let s = self.state(t);
        -2.0 * self.fhat_max * self.kappa / self.b * s.w * (-self.kappa * s.ln_1py).exp()
    }

    /// d²f̂/dt² = (4Cκ/b²) w z^κ (z − κ w); zero at t = 0, where |ḟ̂| peaks.
    pub fn fhat_ddot(&self, t: f64) -> f64 {
        let s = self.state(t);
        4.0 * self.fhat_max * self.kappa / (self.b * self.b)
            * s.w
            * (-self.kappa * s.ln_1py).exp()
            * (s.z - self.kappa * s.w)
    }

    /// GW angular frequency, Huerta et al. 2017 Eq. `ome`: ω(t) = ω_QNM(1 − f̂(t)), in 1/M.
    pub fn omega(&self, t: f64) -> f64 {
        self.omega_qnm * (1.0 - self.fhat(t))
    }

    /// dω/dt = −ω_QNM ḟ̂ (> 0: ω increases monotonically), in 1/M².
    pub fn omega_dot(&self, t: f64) -> f64 {
        -self.omega_qnm * self.fhat_dot(t)
    }

    /// The gIRS time t at which ω(t) = `omega` (inverse of Eq. `ome`), for ω_min < ω < ω_QNM.
    /// Outside that interval: [`WaveformError::OutOfRange`] with the limit crossed.
    pub fn time_of_omega(&self, omega: f64) -> Result<f64, WaveformError> {
        const P: &str = "GW angular frequency M*omega to match";
        WaveformError::check_min(MODEL, P, omega, self.omega_min(), true)?;
        WaveformError::check_max(MODEL, P, omega, self.omega_max(), true)?;
        // f̂ = 1 − ω/ω_QNM = C(1 − z^κ)  ⇒  ln(1 + y) = −ln(1 − f̂/C)/κ.
        let q = (1.0 - omega / self.omega_qnm) / self.fhat_max;
        let ln_1py = -(-q).ln_1p() / self.kappa;
        if !(ln_1py > 0.0 && ln_1py.is_finite()) {
            return Err(WaveformError::Numerical {
                model: MODEL,
                message: format!("cannot invert omega(t) = {omega} (ln(1+y) = {ln_1py})"),
            });
        }
        // ln y = ln(1 + y) + ln(1 − e^{−ln(1+y)}); t = −(b/2)(ln y + ln κ).
        let ln_y = ln_1py + (-(-ln_1py).exp_m1()).ln();
        Ok(-0.5 * self.b * (ln_y + self.kappa.ln()))
    }

    /// The same parameters with another amplitude form.
    pub fn with_amplitude_form(mut self, form: GirsAmplitude) -> Self {
        self.amplitude_form = form;
        self
    }

    /// Amplitude, Huerta et al. 2017 Eq. `amp` in the form [`GirsParameters::amplitude_form`]:
    /// A(t) = (A₀/ω)·B^p with B = |ḟ̂|/[1 + α(f̂² − f̂⁴)], p = 1/2 (energy balance) or 1 (as printed).
    pub fn amplitude(&self, t: f64, a0: f64) -> f64 {
        let f = self.fhat(t);
        let f2 = f * f;
        let bracket = self.fhat_dot(t).abs() / (1.0 + self.alpha * (f2 - f2 * f2));
        let shaped = match self.amplitude_form {
            GirsAmplitude::EnergyBalance => bracket.sqrt(),
            GirsAmplitude::PaperPrinted => bracket,
        };
        a0 * shaped / (self.omega_qnm * (1.0 - f))
    }

    /// (dA/dt)/A = p[f̂''/ḟ̂ − α(2f̂ − 4f̂³)ḟ̂/(1 + α(f̂² − f̂⁴))] − ω̇/ω, from Eq. `amp` (p as in
    /// [`GirsParameters::amplitude`]), in 1/M.
    pub fn amplitude_log_derivative(&self, t: f64) -> f64 {
        let s = self.state(t);
        let f = self.fhat(t);
        let fd = self.fhat_dot(t);
        let f2 = f * f;
        // f̂''/ḟ̂ = −(2/b)(z − κ w), exact from the closed forms above.
        let fdd_over_fd = -2.0 / self.b * (s.z - self.kappa * s.w);
        let omega_rate = self.omega_dot(t) / self.omega(t);
        let d = 1.0 + self.alpha * (f2 - f2 * f2);
        let bracket_rate = fdd_over_fd - self.alpha * (2.0 * f - 4.0 * f2 * f) * fd / d;
        let power = match self.amplitude_form {
            GirsAmplitude::EnergyBalance => 0.5,
            GirsAmplitude::PaperPrinted => 1.0,
        };
        power * bracket_rate - omega_rate
    }

    /// dA/dt of Eq. `amp`.
    pub fn amplitude_dot(&self, t: f64, a0: f64) -> f64 {
        self.amplitude(t, a0) * self.amplitude_log_derivative(t)
    }

    /// GW phase, Huerta et al. 2017 Eq. `int_phase`, Φ_gIRS(t) = ∫₀^t ω dt', in closed form (fiducial t₀ = 0).
    ///
    /// With y = e^{−2t/b}/κ and G(y) = ∫₀^y [1 − (1 + u)^{−κ}]/u du,
    /// ∫ f̂ dt = −C(b/2) G(y) + const, so Φ(t) = ω_QNM t + ω_QNM C (b/2)[G(y(t)) − G(1/κ)].
    /// G is evaluated through w = y/(1 + y) (see `g_of_state`) to full double precision.
    pub fn phase(&self, t: f64) -> f64 {
        let g0 = self.g_of_state(&self.state(0.0));
        self.phase_with_g0(t, g0)
    }

    fn phase_with_g0(&self, t: f64, g0: f64) -> f64 {
        let g = self.g_of_state(&self.state(t));
        self.omega_qnm * (t + 0.5 * self.b * self.fhat_max * (g - g0))
    }

    /// G(y) = F₁(w) + ln(1 + y) − (1 − z^κ)/κ with F₁(w) = ∫₀^w [1 − (1 − s)^κ]/s ds, from
    /// splitting 1/(w(1 − w)) = 1/w + 1/(1 − w) after the substitution u = w/(1 − w).
    /// F₁ is summed as a power series in w for w ≤ 1/2 and, for w > 1/2, through
    /// F₁(w) = F₁(½) + R(½) − R(1 − w), R(z) = ∫₀^z (1 − r^κ)/(1 − r) dr, a series in z ≤ ½.
    fn g_of_state(&self, s: &State) -> f64 {
        let k = self.kappa;
        let f1 = if s.w <= 0.5 { f1_series(s.w, k) } else { f1_series(0.5, k) + r_series(0.5, k) - r_series(s.z, k) };
        let one_minus_zk = -(-k * s.ln_1py).exp_m1();
        f1 + s.ln_1py - one_minus_zk / k
    }
}

/// (w, z, ln(1 + y)) of [`GirsParameters::state`].
struct State {
    w: f64,
    z: f64,
    ln_1py: f64,
}

/// F₁(w) = Σ_{n≥1} c_n wⁿ/n with c₁ = κ, c_{n+1} = c_n (n − κ)/(n + 1) (binomial series of
/// (1 − s)^κ), for 0 ≤ w ≤ 1/2.
fn f1_series(w: f64, kappa: f64) -> f64 {
    let mut c = kappa;
    let mut wn = w;
    let mut sum = 0.0;
    for n in 1..400 {
        let nf = n as f64;
        let term = c * wn / nf;
        sum += term;
        if term.abs() <= 1e-17 * sum.abs() {
            break;
        }
        c *= (nf - kappa) / (nf + 1.0);
        wn *= w;
    }
    sum
}

/// R(z) = ∫₀^z (1 − r^κ)/(1 − r) dr = Σ_{n≥0} z^{n+1}[1/(n + 1) − z^κ/(n + 1 + κ)], 0 ≤ z ≤ 1/2.
fn r_series(z: f64, kappa: f64) -> f64 {
    if z <= 0.0 {
        return 0.0;
    }
    let zk = z.powf(kappa);
    let mut zn = z;
    let mut sum = 0.0;
    for n in 0..400 {
        let nf = n as f64;
        let term = zn * (1.0 / (nf + 1.0) - zk / (nf + 1.0 + kappa));
        sum += term;
        if term.abs() <= 1e-17 * sum.abs() {
            break;
        }
        zn *= z;
    }
    sum
}

fn check_eta(eta: f64) -> Result<f64, WaveformError> {
    const P: &str = "symmetric mass ratio eta";
    WaveformError::check_min(MODEL, P, eta, ETA_MIN, false)?;
    WaveformError::check_max(MODEL, P, eta, ETA_MAX * (1.0 + 1e-12), false)?;
    Ok(eta.min(ETA_MAX))
}

/// The merger waveform of Huerta et al. 2017 Eqs. `m_model`, `int_phase` with the attachment's free
/// parameters, on the grid t_k = t_start + k dt (k = 0 … n − 1, in M):
///
/// h(t_k) = A(t_k + Δt) e^{−i[Φ_gIRS(t_k + Δt) + Φ₀]},
///
/// with A of Eq. `amp` scaled by `a0`, Φ_gIRS of [`GirsParameters::phase`], Δt = `time_shift`
/// (the paper's t → t + Δt) and Φ₀ = `phase0` (Φ_gIRS → Φ_gIRS + Φ₀).
pub fn girs_waveform(
    params: &GirsParameters,
    t_start: f64,
    dt: f64,
    n: usize,
    a0: f64,
    phase0: f64,
    time_shift: f64,
) -> Vec<Complex64> {
    let g0 = params.g_of_state(&params.state(0.0));
    (0..n)
        .map(|k| {
            let tau = t_start + k as f64 * dt + time_shift;
            let amp = params.amplitude(tau, a0);
            let phi = params.phase_with_g0(tau, g0) + phase0;
            Complex64::from_polar(amp, -phi)
        })
        .collect()
}

/// Wraps an angle into (−π, π].
pub(crate) fn wrap_angle(x: f64) -> f64 {
    let y = x.rem_euclid(2.0 * PI);
    if y > PI {
        y - 2.0 * PI
    } else {
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eta_of_q(q: f64) -> f64 {
        q / ((1.0 + q) * (1.0 + q))
    }

    /// Every tested mass ratio, in both amplitude forms.
    fn all_params() -> Vec<GirsParameters> {
        let base: Vec<GirsParameters> =
            [1.0, 1.5, 2.5, 4.0, 6.5, 10.0, 15.0].iter().map(|&q| GirsParameters::new(eta_of_q(q)).unwrap()).collect();
        let printed = base.iter().map(|p| p.with_amplitude_form(GirsAmplitude::PaperPrinted));
        base.iter().copied().chain(printed).collect()
    }

    #[test]
    fn energy_balance_amplitude_is_the_square_root_form() {
        let p = GirsParameters::new(0.2).unwrap();
        assert_eq!(p.amplitude_form, GirsAmplitude::EnergyBalance);
        let q = p.with_amplitude_form(GirsAmplitude::PaperPrinted);
        for &t in &[-80.0, -10.0, 0.0, 5.0, 30.0] {
            // (ω A_EB)² = ω A_printed for A₀ = 1: the flux ω²|h|² is ∝ |ḟ̂|/(1 + α(f̂² − f̂⁴)).
            let (w, a_eb, a_pr) = (p.omega(t), p.amplitude(t, 1.0), q.amplitude(t, 1.0));
            assert!(((w * a_eb).powi(2) / (w * a_pr) - 1.0).abs() < 1e-12, "t = {t}");
            // the rate of the bracket is halved by the square root
            let eb_rate = p.amplitude_log_derivative(t) + p.omega_dot(t) / w;
            let pr_rate = q.amplitude_log_derivative(t) + q.omega_dot(t) / w;
            assert!((2.0 * eb_rate - pr_rate).abs() < 1e-12 * pr_rate.abs().max(1e-3), "t = {t}");
        }
        // The amplitude grows far less between ω = 1.01 ω_min and the peak of |h| in the
        // energy-balance form: the paper-printed form is what made ax IMR signals up to 4x too loud.
        let t0 = p.time_of_omega(1.01 * p.omega_min()).unwrap();
        let peak = |g: &GirsParameters| (0..4000).map(|k| g.amplitude(t0 + 0.05 * k as f64, 1.0)).fold(0.0, f64::max);
        let (growth_eb, growth_pr) = (peak(&p) / p.amplitude(t0, 1.0), peak(&q) / q.amplitude(t0, 1.0));
        assert!(growth_eb * growth_eb < 1.01 * growth_pr && growth_eb < 0.5 * growth_pr, "{growth_eb} {growth_pr}");
    }

    /// Central difference of order h⁴.
    fn d1(f: impl Fn(f64) -> f64, t: f64, h: f64) -> f64 {
        (f(t - 2.0 * h) - 8.0 * f(t - h) + 8.0 * f(t + h) - f(t + 2.0 * h)) / (12.0 * h)
    }

    #[test]
    fn fits_at_equal_mass() {
        let p = GirsParameters::new(0.25).unwrap();
        // Eq. fin_s as printed: 0.621598…, not the NR value 0.6864 (module documentation).
        let s_expect = 3.0_f64.sqrt() / 2.0 - 390.0 / 79.0 / 16.0 + 2379.0 / 287.0 / 64.0 - 4621.0 / 276.0 / 256.0;
        assert!((p.s_fin - s_expect).abs() < 1e-15);
        assert!((p.s_fin - 0.621598).abs() < 1e-6, "s_fin = {}", p.s_fin);
        assert!((p.s_fin - 0.6864).abs() > 0.06, "printed fit unexpectedly agrees with NR");
        // Reference values from the paper's fits evaluated in 30-digit arithmetic (mpmath).
        let close = |x: f64, y: f64| (x / y - 1.0).abs() < 1e-13;
        assert!(close(p.s_fin, 0.621_598_446_869_387_1), "s_fin = {}", p.s_fin);
        assert!(close(p.omega_qnm, 0.529_319_265_462_649_8), "omega_qnm = {}", p.omega_qnm);
        assert!(close(p.b, 15.001_774_228_264_9), "b = {}", p.b);
        assert!(close(p.c, 0.291_142_978_560_984_6), "c = {}", p.c);
        assert!(close(p.kappa, 0.645_396_647_825_404_3), "kappa = {}", p.kappa);
        assert!(close(p.fhat_max, 0.678_949_949_484_812_4), "C = {}", p.fhat_max);
        assert!(close(p.omega_min(), 0.169_937_976_915_445_7), "omega_min = {}", p.omega_min());
        assert!(close(p.q_factor, 3.097_071_174_133_577), "Q = {}", p.q_factor);
        assert!(close(p.alpha, 7.512_728_582_541_52), "alpha = {}", p.alpha);
        // Test-mass limit of Eq. fin_s: 2√3 η (orbital angular momentum at the Schwarzschild ISCO).
        let e = 1e-6;
        assert!((final_spin(e) / (2.0 * 3.0_f64.sqrt() * e) - 1.0).abs() < 1e-5);
        // Schwarzschild limit of Eqs. omqnm and q_eche.
        assert!((omega_qnm(0.0) - 0.37).abs() < 1e-15);
        assert!((quality_factor(0.0) - 2.0).abs() < 1e-15);
        // An NR remnant spin may be supplied instead.
        let pn = GirsParameters::with_final_spin(0.25, 0.6864).unwrap();
        assert!((pn.omega_qnm - 0.55).abs() < 0.01);
    }

    #[test]
    fn eta_range() {
        assert!(GirsParameters::new(eta_of_q(15.0)).is_ok());
        assert!(GirsParameters::new(0.25 + 1e-14).is_ok());
        for (eta, bound) in [(eta_of_q(16.0), crate::error::Bound::Below), (0.26, crate::error::Bound::Above)] {
            match GirsParameters::new(eta) {
                Err(WaveformError::OutOfRange { bound: b, limit, .. }) => {
                    assert_eq!(b, bound);
                    assert!(limit == ETA_MIN || (limit - 0.25).abs() < 1e-12);
                }
                other => panic!("eta = {eta}: {other:?}"),
            }
        }
        assert!(GirsParameters::new(f64::NAN).is_err());
        assert!(GirsParameters::with_final_spin(0.25, 1.0).is_err());
        assert!(GirsParameters::with_final_spin(0.25, -0.1).is_err());
        assert!((ETA_MIN - 15.0 / 256.0).abs() < 1e-17);
    }

    #[test]
    fn limits() {
        for p in all_params() {
            // t → +∞: ω → ω_QNM, A → 0.
            let late = 40.0 * p.b;
            assert!((p.omega(late) / p.omega_qnm - 1.0).abs() < 1e-15, "{p:?}");
            // |ḟ̂| ~ e^{−80} there; the energy-balance form takes its square root
            let tiny = if p.amplitude_form == GirsAmplitude::PaperPrinted { 1e-30 } else { 1e-15 };
            assert!(p.amplitude(late, 1.0) < tiny);
            // t → −∞: ω → ω_QNM(1 − C) (not 0), A → 0.
            let early = -400.0 * p.b;
            assert!((p.omega(early) / p.omega_min() - 1.0).abs() < 1e-12, "{}", p.omega(early));
            assert!(p.amplitude(early, 1.0) < tiny);
            assert!(p.omega(-1e6).is_finite() && p.phase(-1e6).is_finite() && p.amplitude(-1e6, 1.0) >= 0.0);
            // |ḟ̂| peaks at t = 0 with the value c/b.
            assert!((p.fhat_dot(0.0) + p.c / p.b).abs() < 1e-15);
            assert!(p.fhat_ddot(0.0).abs() < 1e-17);
            assert!(p.fhat_dot(0.3).abs() < p.c / p.b && p.fhat_dot(-0.3).abs() < p.c / p.b);
            assert_eq!(p.phase(0.0), 0.0);
        }
    }

    #[test]
    fn omega_monotonic_and_continuous() {
        for p in all_params() {
            let mut prev = p.omega(-2000.0);
            let mut t = -2000.0;
            while t < 500.0 {
                t += 0.25;
                let w = p.omega(t);
                assert!(w > prev || (w - prev).abs() < 1e-15 * w, "t = {t}");
                // Lipschitz continuity: |Δω| ≤ max ω̇ Δt.
                assert!(w - prev <= p.omega_qnm * p.c / p.b * 0.25 * (1.0 + 1e-12));
                assert!(p.omega_dot(t) >= 0.0);
                prev = w;
            }
        }
    }

    #[test]
    fn analytic_derivatives_against_finite_differences() {
        for p in all_params() {
            for &t in &[-300.0, -60.0, -20.0, -3.0, 0.0, 2.0, 3.3, 7.0, 25.0, 80.0] {
                let h = 0.01;
                let checks = [
                    ("fhat_dot", d1(|s| p.fhat(s), t, h), p.fhat_dot(t)),
                    ("fhat_ddot", d1(|s| p.fhat_dot(s), t, h), p.fhat_ddot(t)),
                    ("omega_dot", d1(|s| p.omega(s), t, h), p.omega_dot(t)),
                    ("amplitude_dot", d1(|s| p.amplitude(s, 1.0), t, h), p.amplitude_dot(t, 1.0)),
                    ("phase_dot = omega", d1(|s| p.phase(s), t, h), p.omega(t)),
                ];
                for (name, fd, an) in checks {
                    let scale = an.abs().max(1e-300);
                    assert!((fd - an).abs() <= 1e-8 * scale + 1e-13, "{name} at t = {t}: fd {fd:e} vs analytic {an:e}");
                }
            }
        }
    }

    /// Φ against composite Simpson quadrature of ω, across the w = ½ branch switch of G
    /// (t = −(b/2) ln κ ≈ 3.3 M) and deep into both tails.
    #[test]
    fn phase_against_quadrature() {
        for p in all_params() {
            let t_switch = -0.5 * p.b * p.kappa.ln();
            for &(a, b) in &[(0.0, t_switch - 1e-9), (t_switch - 1e-9, t_switch + 1e-9), (-500.0, 300.0), (2.0, 5.0)] {
                let n = 20000;
                let h = (b - a) / n as f64;
                let mut s = p.omega(a) + p.omega(b);
                for k in 1..n {
                    s += if k % 2 == 1 { 4.0 } else { 2.0 } * p.omega(a + k as f64 * h);
                }
                let quad = s * h / 3.0;
                let an = p.phase(b) - p.phase(a);
                assert!((quad - an).abs() < 1e-10 * (1.0 + an.abs()), "[{a}, {b}]: {quad} vs {an}");
            }
        }
    }

    #[test]
    fn time_of_omega_inverts_omega() {
        for p in all_params() {
            for &t in &[-200.0, -100.0, -10.0, 0.0, 10.0, 60.0] {
                let w = p.omega(t);
                let t_back = p.time_of_omega(w).unwrap();
                // Near the ends of the range dω/dt → 0, so compare the frequencies.
                assert!((p.omega(t_back) - w).abs() < 1e-14, "t = {t}: t_back = {t_back}");
                if t.abs() <= 60.0 {
                    assert!((t_back - t).abs() < 1e-9, "t = {t}: t_back = {t_back}");
                }
            }
            for (w, bound) in
                [(0.5 * p.omega_min(), crate::error::Bound::Below), (p.omega_qnm, crate::error::Bound::Above)]
            {
                match p.time_of_omega(w) {
                    Err(WaveformError::OutOfRange { bound: b, .. }) => assert_eq!(b, bound),
                    other => panic!("{other:?}"),
                }
            }
        }
    }

    #[test]
    fn waveform_matches_its_definition() {
        let p = GirsParameters::new(eta_of_q(3.0)).unwrap();
        let (t0, dt, a0, ph0, sh) = (-50.0, 0.5, 2.5, 0.7, 12.0);
        let h = girs_waveform(&p, t0, dt, 300, a0, ph0, sh);
        assert_eq!(h.len(), 300);
        for (k, hk) in h.iter().enumerate() {
            let tau = t0 + k as f64 * dt + sh;
            let expect = Complex64::from_polar(p.amplitude(tau, a0), -(p.phase(tau) + ph0));
            assert!((hk - expect).norm() <= 1e-13 * expect.norm().max(1e-300));
            // Sign convention: arg h decreases at the rate ω.
            if k > 0 {
                let dphi = -(hk / h[k - 1]).arg();
                let mid = tau - 0.5 * dt;
                assert!((dphi / dt - p.omega(mid)).abs() < 1e-3 * p.omega(mid));
            }
        }
        assert!(girs_waveform(&p, 0.0, 1.0, 0, 1.0, 0.0, 0.0).is_empty());
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-15 && (wrap_angle(-0.5) + 0.5).abs() < 1e-15);
    }
}
