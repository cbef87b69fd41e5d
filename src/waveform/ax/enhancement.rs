//! Eccentricity enhancement functions of the hereditary (tail, tail-of-tail, tail²) fluxes of the ax
//! model: φ(e), φ̃(e), ψ(e), ζ(e), κ(e), ψ̃(e), ζ̃(e), κ̃(e), the closed forms F(e), F_e(e) and the
//! combinations ψ_n, ζ_n, φ_e, ψ_e, ζ_e, κ_e that enter M ẋ_HT and M ė_HT.
//!
//! Sources: the paper's closed-form fits, Eqs. `ke_an`, `kj_an`, `psi_e`, `zed_e`, `k_e`, `psi_t`,
//! `zed_t`, `kappa_t` (docs/equations.md §8.3, eq:fit_*), the closed forms and combinations of
//! docs/equations.md §8.3 (eq:fn_*), and, as an independent check of φ and φ̃, their
//! Bessel-series definitions (Huerta et al. 2017 Eqs. `ke`, `kj`; [`phi_bessel`], [`phi_tilde_bessel`]).
//!
//! The fits are the production path: φ, φ̃ agree with the Bessel sums to ~1e-12 relative up to
//! e ≈ 0.5 and to ~1e-8 at e = 0.7 (the spot-value table transcribed here; the paper's "twelfth significant figure" holds
//! only up to ≈ 0.5); ψ … κ̃ are 0.1%-level fits (docs/equations.md §8 item 7). Do not use beyond e = 0.7.
//!
//! # Removing the 0/0 at e → 0
//! φ_e, ψ_e, ζ_e, κ_e are written in the reference as (small difference)/e². Evaluated literally they
//! lose ~ε/e² relative accuracy (1e-10 at e = 1e-3). Here every such difference is formed on the
//! numerator polynomials of the fits, where the e⁰ terms cancel *exactly* (all fits start with 1),
//! so the division by e² = y is a coefficient shift: e.g. with φ = N_φ(y)/(1−y)⁵ and
//! φ̃ = N_φ̃(y)/(1−y)^{7/2},
//! (Sφ − φ̃)/e² = [N_φ(y) − (1−y)N_φ̃(y)]/y / (1−y)^{9/2}. The one half-integer power (κ_e:
//! (1−y)^{3/2} = (1−y)S) is handled with 1 − S = y/(1+S). This is algebra on the reference's own
//! expressions (no new approximation); tests compare it with the literal formulas at e ≥ 0.05.

use std::f64::consts::LN_2;

// ---------------------------------------------------------------------------------------------
// Polynomial helpers
// ---------------------------------------------------------------------------------------------

/// Σ c_k y^k by Horner's rule.
#[inline]
fn horner(c: &[f64], y: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &ck| acc * y + ck)
}

/// Coefficients of [a(y) − (1 − y)·b(y)]/y when a(0) = b(0) (the e⁰ terms cancel exactly).
/// Returns the coefficient array (length max(len a, len b + 1) − 1, padded into `N`).
const fn diff_over_y<const N: usize>(a: &[f64], b: &[f64]) -> [f64; N] {
    // (1 − y) b(y) = Σ (b_k − b_{k−1}) y^k; a − (1−y)b = Σ d_k y^k with d_0 = a_0 − b_0 = 0.
    let mut out = [0.0; N];
    let mut k = 1;
    while k <= N {
        let ak = if k < a.len() { a[k] } else { 0.0 };
        let bk = if k < b.len() { b[k] } else { 0.0 };
        let bkm1 = if k - 1 < b.len() { b[k - 1] } else { 0.0 };
        out[k - 1] = ak - (bk - bkm1);
        k += 1;
    }
    out
}

// ---------------------------------------------------------------------------------------------
// The paper fits (numerator polynomials in y = e²)
// ---------------------------------------------------------------------------------------------

/// Numerator of φ(e) = N(e²)/(1−e²)⁵: Huerta et al. 2017 Eq. `ke_an`; eq:fit_phi.
const N_PHI: [f64; 7] = [
    1.0,
    18970894028.0 / 2649026657.0,
    157473274.0 / 30734301.0,
    48176523.0 / 177473701.0,
    9293260.0 / 3542508891.0,
    -5034498.0 / 7491716851.0,
    428340.0 / 9958749469.0,
];
/// Numerator of φ̃(e) = N(e²)/(1−e²)^{7/2}: Huerta et al. 2017 Eq. `kj_an`; eq:fit_phit.
const N_PHIT: [f64; 6] = [
    1.0,
    413137256.0 / 136292703.0,
    37570495.0 / 98143337.0,
    -2640201.0 / 993226448.0,
    -4679700.0 / 6316712563.0,
    -328675.0 / 8674876481.0,
];
/// Numerator of ψ(e) = N(e²)/(1−e²)⁶: Huerta et al. 2017 Eq. `psi_e`; eq:fit_psi.
const N_PSI: [f64; 4] = [1.0, -185.0 / 21.0, -3733.0 / 99.0, -1423.0 / 104.0];
/// Numerator of ζ(e) = N(e²)/(1−e²)⁶: Huerta et al. 2017 Eq. `zed_e`; eq:fit_zeta.
const N_ZETA: [f64; 4] = [1.0, 2095.0 / 143.0, 1590.0 / 59.0, 977.0 / 113.0];
/// Numerator of κ(e) = N(e²)/(1−e²)⁷: Huerta et al. 2017 Eq. `k_e`; eq:fit_kappa.
const N_KAPPA: [f64; 6] = [1.0, 1497.0 / 79.0, 7021.0 / 143.0, 997.0 / 98.0, 463.0 / 51.0, -3829.0 / 120.0];
/// Numerator of ψ̃(e) = N(e²)/(1−e²)^{9/2}: Huerta et al. 2017 Eq. `psi_t`; eq:fit_psit.
const N_PSIT: [f64; 6] = [1.0, -2022.0 / 305.0, -249.0 / 26.0, -193.0 / 239.0, 23.0 / 43.0, -102.0 / 463.0];
/// Numerator of ζ̃(e) = N(e²)/(1−e²)^{9/2}: Huerta et al. 2017 Eq. `zed_t`; eq:fit_zetat.
const N_ZETAT: [f64; 5] = [1.0, 1563.0 / 194.0, 1142.0 / 193.0, 123.0 / 281.0, -27.0 / 328.0];
/// Numerator of κ̃(e) = N(e²)/(1−e²)⁵: Huerta et al. 2017 Eq. `kappa_t`; eq:fit_kappat.
const N_KAPPAT: [f64; 6] = [1.0, 1789.0 / 167.0, 5391.0 / 340.0, 2150.0 / 219.0, -1007.0 / 320.0, 2588.0 / 189.0];
/// Numerator of F(e) = N(e²)/(1−e²)^{13/2}: eq:fn_F.
const N_F: [f64; 5] = [1.0, 85.0 / 6.0, 5171.0 / 192.0, 1751.0 / 192.0, 297.0 / 1024.0];
/// Numerator of F_e(e) = N(e²)/(1−e²)^{11/2}: eq:fn_Fe.
const N_FE: [f64; 4] = [1.0, 2782.0 / 769.0, 10721.0 / 6152.0, 1719.0 / 24608.0];

/// [N_φ − (1−y)N_φ̃]/y: (Sφ − φ̃)/e² = this/(1−y)^{9/2}.
const D_PHI: [f64; 6] = diff_over_y::<6>(&N_PHI, &N_PHIT);
/// [N_ψ − (1−y)N_ψ̃]/y: (Sψ − ψ̃)/e² = this/(1−y)^{11/2}.
const D_PSI: [f64; 6] = diff_over_y::<6>(&N_PSI, &N_PSIT);
/// [N_ζ − (1−y)N_ζ̃]/y: (Sζ − ζ̃)/e² = this/(1−y)^{11/2}.
const D_ZETA: [f64; 5] = diff_over_y::<5>(&N_ZETA, &N_ZETAT);
/// [N_κ − (1−y)N_κ̃]/y (the polynomial part of (Sκ − κ̃)/e², see [`kappa_e_fit`]).
const D_KAPPA: [f64; 6] = diff_over_y::<6>(&N_KAPPA, &N_KAPPAT);

/// φ(e), paper's fit Eq. `ke_an` (eq:fit_phi). Valid for e ∈ [0, 0.7].
pub fn phi_fit(e: f64) -> f64 {
    let y = e * e;
    horner(&N_PHI, y) / (1.0 - y).powi(5)
}

/// φ̃(e), paper's fit Eq. `kj_an` (eq:fit_phit).
pub fn phi_tilde_fit(e: f64) -> f64 {
    let y = e * e;
    horner(&N_PHIT, y) / ((1.0 - y).powi(3) * (1.0 - y).sqrt())
}

/// ψ(e), paper's fit Eq. `psi_e` (eq:fit_psi).
pub fn psi_fit(e: f64) -> f64 {
    let y = e * e;
    horner(&N_PSI, y) / (1.0 - y).powi(6)
}

/// ζ(e), paper's fit Eq. `zed_e` (eq:fit_zeta).
pub fn zeta_fit(e: f64) -> f64 {
    let y = e * e;
    horner(&N_ZETA, y) / (1.0 - y).powi(6)
}

/// κ(e), paper's fit Eq. `k_e` (eq:fit_kappa).
pub fn kappa_fit(e: f64) -> f64 {
    let y = e * e;
    horner(&N_KAPPA, y) / (1.0 - y).powi(7)
}

/// ψ̃(e), paper's fit Eq. `psi_t` (eq:fit_psit).
pub fn psi_tilde_fit(e: f64) -> f64 {
    let y = e * e;
    horner(&N_PSIT, y) / ((1.0 - y).powi(4) * (1.0 - y).sqrt())
}

/// ζ̃(e), paper's fit Eq. `zed_t` (eq:fit_zetat).
pub fn zeta_tilde_fit(e: f64) -> f64 {
    let y = e * e;
    horner(&N_ZETAT, y) / ((1.0 - y).powi(4) * (1.0 - y).sqrt())
}

/// κ̃(e), paper's fit Eq. `kappa_t` (eq:fit_kappat).
pub fn kappa_tilde_fit(e: f64) -> f64 {
    let y = e * e;
    horner(&N_KAPPAT, y) / (1.0 - y).powi(5)
}

/// F(e) (closed form; eq:fn_F): the 3PN tail-of-tail enhancement of ẋ.
pub fn big_f(e: f64) -> f64 {
    let y = e * e;
    horner(&N_F, y) / ((1.0 - y).powi(6) * (1.0 - y).sqrt())
}

/// F_e(e) (closed form; eq:fn_Fe): the 3PN tail-of-tail enhancement of ė.
pub fn big_f_e(e: f64) -> f64 {
    let y = e * e;
    horner(&N_FE, y) / ((1.0 - y).powi(5) * (1.0 - y).sqrt())
}

/// ψ_n = 1344(7 − 5e²)/(17599(1 − e²)) φ + (8191/17599) ψ (eq:fn_psin), from the fits.
pub fn psi_n_fit(e: f64) -> f64 {
    let y = e * e;
    1344.0 * (7.0 - 5.0 * y) / (17599.0 * (1.0 - y)) * phi_fit(e) + 8191.0 / 17599.0 * psi_fit(e)
}

/// ζ_n = (583/567) ζ − (16/567) φ (eq:fn_zetan), from the fits.
pub fn zeta_n_fit(e: f64) -> f64 {
    583.0 / 567.0 * zeta_fit(e) - 16.0 / 567.0 * phi_fit(e)
}

/// e² φ_e = (192/985) S (Sφ − φ̃) (eq:fn_varphie times e², the regular form docs/equations.md §8.2
/// note recommends for ẋ_HT), from the fits, cancellation-free.
pub fn e2_varphi_e_fit(e: f64) -> f64 {
    e * e * varphi_e_fit(e)
}

/// φ_e = (192/985)(S/e²)(Sφ − φ̃) (Huerta et al. 2017 Eq. `another_phi`; eq:fn_varphie), from the fits, without
/// the 0/0 at e → 0 (module docs); φ_e(0) = 192/985 · D(0) = 1.0000000000 with the fits.
pub fn varphi_e_fit(e: f64) -> f64 {
    let y = e * e;
    let om = 1.0 - y;
    // S · [D(y)/(1−y)^{9/2}] = D(y)/(1−y)⁴.
    192.0 / 985.0 * horner(&D_PHI, y) / (om * om * om * om)
}

/// ψ_e (eq:fn_psie), from the fits, cancellation-free:
/// ψ_e = 18816/(55691 e² S)[S(1 − 11e²/7)φ − (1 − 3e²/7)φ̃] + 16382 S/(55691 e²)(Sψ − ψ̃).
pub fn psi_e_fit(e: f64) -> f64 {
    let y = e * e;
    let om = 1.0 - y;
    let s = om.sqrt();
    // S(1 − 11y/7)φ − (1 − 3y/7)φ̃ = [N_φ(1 − 11y/7) − (1 − 3y/7)(1 − y)N_φ̃]/(1−y)^{9/2}; its
    // numerator has a vanishing e⁰ term: divide the coefficients by y exactly.
    let a = poly_mul_linear(&N_PHI, -11.0 / 7.0);
    let b = poly_mul_linear(&poly_mul_linear(&N_PHIT, -3.0 / 7.0), -1.0);
    let first_num = horner(&shift_down(&a, &b), y); // /(1−y)^{9/2}
    let first = 18816.0 / 55691.0 * first_num / (s * om.powi(4) * s);
    // S(Sψ − ψ̃)/e² = D_ψ(y)/(1−y)^5.
    let second = 16382.0 / 55691.0 * horner(&D_PSI, y) / om.powi(5);
    first + second
}

/// ζ_e (eq:fn_zetae), from the fits, cancellation-free:
/// ζ_e = 924/(19067 e² S)[−S³φ + (1 − 5e²/11)φ̃] + 12243 S/(76268 e²)(Sζ − ζ̃).
pub fn zeta_e_fit(e: f64) -> f64 {
    let y = e * e;
    let om = 1.0 - y;
    let s = om.sqrt();
    // −S³φ + (1 − 5y/11)φ̃ = [(1 − 5y/11)N_φ̃ − N_φ]/(1−y)^{7/2}.
    let a = poly_mul_linear(&N_PHIT, -5.0 / 11.0);
    let first_num = horner(&shift_down(&a, &N_PHI), y);
    let first = 924.0 / 19067.0 * first_num / (s * om.powi(3) * s);
    let second = 12243.0 / 76268.0 * horner(&D_ZETA, y) / om.powi(5);
    first + second
}

/// Denominator constant of κ_e: 769/96 − (3059665/700566) ln 2 + (8190315/1868176) ln 3 (eq:fn_kappae).
fn kappa_e_denominator() -> f64 {
    769.0 / 96.0 - 3059665.0 / 700566.0 * LN_2 + 8190315.0 / 1868176.0 * 3.0_f64.ln()
}

/// κ_e = (S/e²)(Sκ − κ̃)/[769/96 − (3059665/700566) ln 2 + (8190315/1868176) ln 3] (eq:fn_kappae),
/// from the fits, cancellation-free: Sκ − κ̃ = [N_κ − (1−y)^{3/2}N_κ̃]/(1−y)^{13/2} with
/// (1−y)^{3/2} = (1−y) − (1−y)·y/(1+S).
pub fn kappa_e_fit(e: f64) -> f64 {
    let y = e * e;
    let om = 1.0 - y;
    let s = om.sqrt();
    // [N_κ − (1−y)S N_κ̃]/y = D_κ(y) + (1−y) N_κ̃(y)/(1+S).
    let num_over_y = horner(&D_KAPPA, y) + om * horner(&N_KAPPAT, y) / (1.0 + s);
    // S · num/(1−y)^{13/2} = num/(1−y)^6.
    num_over_y / om.powi(6) / kappa_e_denominator()
}

/// Coefficients of (1 + a y)·p(y) (length + 1, stored in a fixed 8-array).
fn poly_mul_linear(p: &[f64], a: f64) -> Vec<f64> {
    let mut out = vec![0.0; p.len() + 1];
    for (k, &pk) in p.iter().enumerate() {
        out[k] += pk;
        out[k + 1] += a * pk;
    }
    out
}

/// Coefficients of [a(y) − b(y)]/y when a(0) = b(0).
fn shift_down(a: &[f64], b: &[f64]) -> Vec<f64> {
    let n = a.len().max(b.len());
    (1..n).map(|k| a.get(k).copied().unwrap_or(0.0) - b.get(k).copied().unwrap_or(0.0)).collect()
}

// ---------------------------------------------------------------------------------------------
// Literal (cancellation-prone) forms, for tests
// ---------------------------------------------------------------------------------------------

/// The literal formulas of eq:fn_varphie, eq:fn_psie, eq:fn_zetae, eq:fn_kappae from the fits,
/// (φ_e, ψ_e, ζ_e, κ_e): only for e ≳ 0.01 (0/0 at e = 0). Used to test the cancellation-free forms.
pub fn hereditary_e_functions_literal(e: f64) -> [f64; 4] {
    let y = e * e;
    let s = (1.0 - y).sqrt();
    let (phi, phit) = (phi_fit(e), phi_tilde_fit(e));
    let varphi_e = 192.0 / 985.0 * s / y * (s * phi - phit);
    let psi_e = 18816.0 / (55691.0 * y * s) * (s * (1.0 - 11.0 / 7.0 * y) * phi - (1.0 - 3.0 / 7.0 * y) * phit)
        + 16382.0 * s / (55691.0 * y) * (s * psi_fit(e) - psi_tilde_fit(e));
    let zeta_e = 924.0 / (19067.0 * y * s) * (-s * s * s * phi + (1.0 - 5.0 / 11.0 * y) * phit)
        + 12243.0 * s / (76268.0 * y) * (s * zeta_fit(e) - zeta_tilde_fit(e));
    let kappa_e = s / y * (s * kappa_fit(e) - kappa_tilde_fit(e)) / kappa_e_denominator();
    [varphi_e, psi_e, zeta_e, kappa_e]
}

// ---------------------------------------------------------------------------------------------
// Bundles used by the fluxes
// ---------------------------------------------------------------------------------------------

/// The enhancement values M ẋ_HT needs (Huerta et al. 2017 Eq. `her`; docs/equations.md §8.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct XDotEnhancement {
    /// φ(e) (1.5PN tail).
    pub phi: f64,
    /// ψ_n(e) (2.5PN).
    pub psi_n: f64,
    /// ζ_n(e) (2.5PN).
    pub zeta_n: f64,
    /// e² φ_e(e) (2.5PN; regular at e = 0).
    pub e2_varphi_e: f64,
    /// κ(e) (3PN tail²/tail-of-tail).
    pub kappa: f64,
    /// F(e) (3PN, multiplies the logarithm).
    pub big_f: f64,
}

impl XDotEnhancement {
    /// From the paper fits (production).
    pub fn from_fits(e: f64) -> Self {
        let y = e * e;
        let (phi, psi, zeta) = (phi_fit(e), psi_fit(e), zeta_fit(e));
        Self {
            phi,
            psi_n: 1344.0 * (7.0 - 5.0 * y) / (17599.0 * (1.0 - y)) * phi + 8191.0 / 17599.0 * psi,
            zeta_n: 583.0 / 567.0 * zeta - 16.0 / 567.0 * phi,
            e2_varphi_e: e2_varphi_e_fit(e),
            kappa: kappa_fit(e),
            big_f: big_f(e),
        }
    }

    /// The exact circular values (all 1, e²φ_e = 0): the e → 0 limit of the exact functions.
    pub fn circular() -> Self {
        Self { phi: 1.0, psi_n: 1.0, zeta_n: 1.0, e2_varphi_e: 0.0, kappa: 1.0, big_f: 1.0 }
    }
}

/// The enhancement values M ė_HT needs (Huerta et al. 2017 Eq. `ecc_ev_ht`; docs/equations.md §8.4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EDotEnhancement {
    /// φ_e(e) (1.5PN).
    pub varphi_e: f64,
    /// ψ_e(e) (2.5PN).
    pub psi_e: f64,
    /// ζ_e(e) (2.5PN).
    pub zeta_e: f64,
    /// κ_e(e) (3PN).
    pub kappa_e: f64,
    /// F_e(e) (3PN, multiplies the logarithm).
    pub big_f_e: f64,
}

impl EDotEnhancement {
    /// From the paper fits (production). Note the fits give ψ_e(0) = 1.0000715, ζ_e(0) = 0.99680,
    /// κ_e(0) = 0.99359 instead of 1 (docs/equations.md §8.3); this is the published model.
    pub fn from_fits(e: f64) -> Self {
        Self {
            varphi_e: varphi_e_fit(e),
            psi_e: psi_e_fit(e),
            zeta_e: zeta_e_fit(e),
            kappa_e: kappa_e_fit(e),
            big_f_e: big_f_e(e),
        }
    }

    /// The exact circular values (all 1): used by the d ln e/d ln x test (docs/equations.md §8 item 3).
    pub fn circular() -> Self {
        Self { varphi_e: 1.0, psi_e: 1.0, zeta_e: 1.0, kappa_e: 1.0, big_f_e: 1.0 }
    }
}

// ---------------------------------------------------------------------------------------------
// Bessel-series definitions (independent check)
// ---------------------------------------------------------------------------------------------

/// J_n(z) for n = 0 … n_max + 1 (z ≥ 0) by Miller's backward recurrence
/// J_{k−1} = (2k/z)J_k − J_{k+1}, normalised with J_0 + 2Σ_{k≥1} J_{2k} = 1. Writes into `out`
/// (resized). Accurate to a few ulp relative for the orders here (z = pe < p).
fn bessel_j_sequence(n_max: usize, z: f64, out: &mut Vec<f64>) {
    out.clear();
    out.resize(n_max + 2, 0.0);
    if z == 0.0 {
        out[0] = 1.0;
        return;
    }
    // Start well above max(n_max, z).
    let top = n_max.max(z.ceil() as usize) + 30 + (20.0 * (n_max as f64).sqrt()) as usize;
    let top = top + (top & 1); // even
    let (mut jp1, mut j) = (0.0_f64, 1e-300_f64);
    let mut norm = 0.0;
    for k in (1..=top).rev() {
        // j holds J_k, jp1 holds J_{k+1}; compute J_{k−1}.
        let jm1 = 2.0 * k as f64 / z * j - jp1;
        if k <= n_max + 1 {
            out[k] = j;
        }
        if k % 2 == 0 {
            norm += 2.0 * j;
        }
        jp1 = j;
        j = jm1;
        if j.abs() > 1e250 {
            // Rescale everything held so far.
            let scale = 1e-250;
            j *= scale;
            jp1 *= scale;
            norm *= scale;
            for v in out.iter_mut() {
                *v *= scale;
            }
        }
    }
    out[0] = j;
    norm += j;
    for v in out.iter_mut() {
        *v /= norm;
    }
}

/// Sums the Bessel series of Huerta et al. 2017 Eq. `ke` (φ) and `kj` (φ̃) together: (φ, φ̃).
///
/// Precision: the sums cancel like 1/e⁴ at small e (relative error ~ ε/e²), so use e ≳ 0.05;
/// truncated when a term falls below 1e-18 of the sum for five successive p.
pub fn phi_and_phi_tilde_bessel(e: f64) -> (f64, f64) {
    assert!(e > 0.0 && e < 1.0, "Bessel sums need 0 < e < 1");
    let (e2, e3, e4) = (e * e, e * e * e, e * e * e * e);
    let s = (1.0 - e2).sqrt();
    let mut js = Vec::new();
    let (mut phi, mut phit) = (0.0, 0.0);
    let mut small_run = 0;
    for p in 1..100_000usize {
        let pf = p as f64;
        bessel_j_sequence(p, pf * e, &mut js);
        let jp = js[p];
        let djp = 0.5 * (js[p - 1] - js[p + 1]);
        let p2 = pf * pf;
        let t_phi = pf * p2 / 4.0
            * (((-e2 - 3.0 / e2 + 1.0 / e4 + 3.0) * p2 + 1.0 / 3.0 - 1.0 / e2 + 1.0 / e4) * jp * jp
                + (-3.0 * e - 4.0 / e3 + 7.0 / e) * pf * djp * jp
                + ((e2 + 1.0 / e2 - 2.0) * p2 + 1.0 / e2 - 1.0) * djp * djp);
        let t_phit = p2 * s / 2.0
            * ((-2.0 / e4 - 1.0 + 3.0 / e2) * pf * jp * jp
                + (2.0 * (e + 1.0 / e3 - 2.0 / e) * p2 - 1.0 / e + 2.0 / e3) * djp * jp
                + 2.0 * (1.0 - 1.0 / e2) * pf * djp * djp);
        phi += t_phi;
        phit += t_phit;
        if t_phi.abs() < 1e-18 * phi.abs() && t_phit.abs() < 1e-18 * phit.abs() {
            small_run += 1;
            if small_run >= 5 {
                break;
            }
        } else {
            small_run = 0;
        }
    }
    (phi, phit)
}

/// φ(e) from its Bessel series, Huerta et al. 2017 Eq. `ke` (docs/equations.md §8.3).
pub fn phi_bessel(e: f64) -> f64 {
    phi_and_phi_tilde_bessel(e).0
}

/// φ̃(e) from its Bessel series, Huerta et al. 2017 Eq. `kj` (docs/equations.md §8.3).
pub fn phi_tilde_bessel(e: f64) -> f64 {
    phi_and_phi_tilde_bessel(e).1
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    /// Spot values computed independently from the published formulas, every column: (e, φ exact, φ fit, φ̃ exact, φ̃ fit, ψ, ζ, κ, ψ̃, ζ̃, κ̃).
    const TABLE_71: [[f64; 11]; 4] = [
        [
            0.1,
            1.12738006535521,
            1.12738006535522,
            1.06723957817011,
            1.06723957817142,
            0.9645666695,
            1.220638649,
            1.281469936,
            0.9758997726,
            1.131178795,
            1.165859857,
        ],
        [
            0.3,
            2.70215449135714,
            2.70215449135715,
            1.77490702672501,
            1.77490702672468,
            -0.1906408876,
            4.478359309,
            6.020112988,
            0.4971483735,
            2.710859692,
            3.364563251,
        ],
        [
            0.5,
            13.1259388813769,
            13.1259388813769,
            4.87661702537133,
            4.87661702536734,
            -21.19842907,
            36.42014571,
            67.19330305,
            -4.622645613,
            12.37341478,
            20.32666206,
        ],
        [
            0.7,
            167.274248870288,
            167.274248898235,
            27.2017454629317,
            27.2017452597227,
            -794.4794703,
            890.3217751,
            2550.952122,
            -95.59026604,
            132.7842328,
            330.8901684,
        ],
    ];

    /// Spot values of the derived functions: (e, F, F_e, ψ_n, ζ_n, φ_e, ψ_e, ζ_e, κ_e).
    const TABLE_71_DERIVED: [[f64; 9]; 4] = [
        [
            0.1,
            1.22162335442,
            1.09525029983,
            1.05334208318,
            1.22327028468,
            1.05680488034,
            0.933818300515,
            1.09675594388,
            1.10860921655,
        ],
        [
            0.3,
            4.61465779149,
            2.25060259694,
            1.39659567717,
            4.52848149054,
            1.65860103249,
            -0.123103921605,
            2.29320113335,
            2.5723417889,
        ],
        [
            0.5,
            41.3183858349,
            9.80201519727,
            -2.18118405887,
            37.0774778293,
            4.38280831288,
            -10.0211946368,
            9.71777578352,
            13.384854259,
        ],
        [
            0.7,
            1233.28347082,
            129.843256191,
            -255.802301268,
            910.725232642,
            26.2088792449,
            -196.481374386,
            112.178559662,
            221.725455793,
        ],
    ];

    #[test]
    fn spot_values_71_fits() {
        for row in TABLE_71 {
            let e = row[0];
            // φ, φ̃ fits are printed to 15 digits.
            assert!(rel(phi_fit(e), row[2]) < 2e-14, "φ fit at e={e}: {}", phi_fit(e));
            assert!(rel(phi_tilde_fit(e), row[4]) < 2e-14, "φ̃ fit at e={e}: {}", phi_tilde_fit(e));
            // ψ … κ̃ printed to 10 digits.
            let vals = [psi_fit(e), zeta_fit(e), kappa_fit(e), psi_tilde_fit(e), zeta_tilde_fit(e), kappa_tilde_fit(e)];
            for (k, v) in vals.iter().enumerate() {
                assert!(rel(*v, row[5 + k]) < 1e-9, "column {} at e={e}: {v} vs {}", 5 + k, row[5 + k]);
            }
        }
    }

    #[test]
    fn spot_values_71_derived() {
        for row in TABLE_71_DERIVED {
            let e = row[0];
            let vals = [
                big_f(e),
                big_f_e(e),
                psi_n_fit(e),
                zeta_n_fit(e),
                varphi_e_fit(e),
                psi_e_fit(e),
                zeta_e_fit(e),
                kappa_e_fit(e),
            ];
            for (k, v) in vals.iter().enumerate() {
                assert!(rel(*v, row[1 + k]) < 2e-11, "derived column {} at e={e}: {v} vs {}", 1 + k, row[1 + k]);
            }
        }
    }

    #[test]
    fn spot_values_71_bessel() {
        for row in TABLE_71 {
            let e = row[0];
            let (phi, phit) = phi_and_phi_tilde_bessel(e);
            assert!(rel(phi, row[1]) < 1e-13, "φ Bessel at e={e}: {phi} vs {}", row[1]);
            assert!(rel(phit, row[3]) < 1e-13, "φ̃ Bessel at e={e}: {phit} vs {}", row[3]);
        }
    }

    /// Brief item 2: fits vs Bessel definitions, 1e-11 relative for e ≤ 0.5 and 1e-8 up to 0.7.
    #[test]
    fn fits_match_bessel_series() {
        let mut worst_05 = 0.0_f64;
        let mut worst_07 = 0.0_f64;
        for k in 1..=70 {
            let e = 0.01 * k as f64;
            let (phi, phit) = phi_and_phi_tilde_bessel(e);
            let d = rel(phi_fit(e), phi).max(rel(phi_tilde_fit(e), phit));
            if e <= 0.5 + 1e-12 {
                worst_05 = worst_05.max(d);
            } else {
                worst_07 = worst_07.max(d);
            }
        }
        eprintln!("fit vs Bessel: worst relative {worst_05:.2e} (e ≤ 0.5), {worst_07:.2e} (0.5 < e ≤ 0.7)");
        assert!(worst_05 < 1e-11, "{worst_05}");
        assert!(worst_07 < 1e-8, "{worst_07}");
    }

    /// Small-e series of the exact sums (docs/equations.md §8.3): φ = 1 + 2335/192 e² + 42955/768 e⁴ + …,
    /// φ̃ = 1 + 209/32 e² + 2415/128 e⁴ + …
    #[test]
    fn bessel_small_e_series() {
        let e: f64 = 0.02;
        let (phi, phit) = phi_and_phi_tilde_bessel(e);
        let e2 = e * e;
        let phi_series = 1.0 + 2335.0 / 192.0 * e2 + 42955.0 / 768.0 * e2 * e2 + 6204647.0 / 36864.0 * e2 * e2 * e2;
        let phit_series = 1.0 + 209.0 / 32.0 * e2 + 2415.0 / 128.0 * e2 * e2 + 730751.0 / 18432.0 * e2 * e2 * e2;
        // The next terms are O(e⁸) = 2.6e-14 × O(400) (the e⁸ coefficient of φ is ≈ 400).
        assert!(rel(phi, phi_series) < 3e-11, "{phi} vs {phi_series}");
        assert!(rel(phit, phit_series) < 3e-11, "{phit} vs {phit_series}");
    }

    /// The cancellation-free forms equal the literal formulas where the latter are accurate.
    #[test]
    fn cancellation_free_forms_match_literal() {
        for &e in &[0.05, 0.1, 0.2, 0.3, 0.45, 0.6, 0.7] {
            let lit = hereditary_e_functions_literal(e);
            let ours = [varphi_e_fit(e), psi_e_fit(e), zeta_e_fit(e), kappa_e_fit(e)];
            for k in 0..4 {
                // literal loses ~ε/e² ≈ 1e-13 at e = 0.05.
                assert!(
                    (ours[k] - lit[k]).abs() < 1e-12 * lit[k].abs().max(1.0),
                    "k={k} e={e}: {} vs {}",
                    ours[k],
                    lit[k]
                );
            }
        }
    }

    /// e → 0 limits and small-e series of the e-dot functions built from the fits (docs/equations.md §8.3
    /// "Numerical cautions"): φ_e(0) = 1, ψ_e(0) = 1.0000715, ζ_e(0) = 0.99680, κ_e(0) = 0.99359;
    /// φ_e ≈ 1 + 5.51497462 e² + 16.1879494 e⁴ (exact-function series 1 + 21729/3940 e² + …).
    #[test]
    fn e_dot_functions_at_zero() {
        assert!((varphi_e_fit(0.0) - 1.0).abs() < 1e-10, "{}", varphi_e_fit(0.0));
        assert!((psi_e_fit(0.0) - 1.0000715).abs() < 1e-7, "{}", psi_e_fit(0.0));
        assert!((zeta_e_fit(0.0) - 0.99680).abs() < 1e-5, "{}", zeta_e_fit(0.0));
        assert!((kappa_e_fit(0.0) - 0.99359).abs() < 1e-5, "{}", kappa_e_fit(0.0));
        // Series coefficients, from finite differences in y = e².
        let y = 1e-4_f64;
        let e = y.sqrt();
        let c1 = (varphi_e_fit(e) - varphi_e_fit(0.0)) / y;
        assert!((c1 - (5.51497462 + 16.1879494 * y)).abs() < 1e-6, "{c1}");
        let series = [
            (psi_e_fit as fn(f64) -> f64, 1.00007154, -6.10668259, -50.0204688),
            (zeta_e_fit, 0.99679800, 9.57915530, 40.4700915),
            (kappa_e_fit, 0.99359026, 10.9552001, 52.8743912),
        ];
        for (f, c0, c1, c2) in series {
            assert!((f(0.0) - c0).abs() < 1e-8, "{} vs {c0}", f(0.0));
            let v = f(e);
            assert!((v - (c0 + c1 * y + c2 * y * y)).abs() < 1e-8, "{v}");
        }
        // Regular functions at e = 0 equal 1 with the fits.
        assert!((psi_n_fit(0.0) - 1.0).abs() < 1e-15 && (zeta_n_fit(0.0) - 1.0).abs() < 1e-15);
        assert_eq!(e2_varphi_e_fit(0.0), 0.0);
    }

    #[test]
    fn bessel_sequence_identities() {
        // Σ J_n² (n from −∞ to ∞) = 1 → J_0² + 2 Σ_{n≥1} J_n² = 1.
        let mut js = Vec::new();
        for &z in &[0.3, 5.0, 40.0] {
            bessel_j_sequence(200, z, &mut js);
            let s: f64 = js[0] * js[0] + 2.0 * js[1..].iter().map(|j| j * j).sum::<f64>();
            assert!((s - 1.0).abs() < 1e-13, "z={z}: {s}");
        }
        // J_1(1) = 0.44005058574493355.
        bessel_j_sequence(3, 1.0, &mut js);
        assert!(rel(js[1], 0.44005058574493355) < 1e-15, "{}", js[1]);
    }
}
