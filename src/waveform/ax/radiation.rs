//! Radiation reaction of the ax model: the orbit-averaged M ẋ(x, e) and M ė(x, e).
//!
//! - M ẋ = ẋ_0PN x⁵ + ẋ_1PN x⁶ + ẋ_2PN x⁷ + ẋ_3PN x⁸ + ẋ_HT: Huerta et al. 2017 Eqs. `radiative`, `rad_terms`,
//!   `x_0` … `x_3`, `her`; docs/equations.md §8.2 (eq:X0–X3), docs/equations.md §8.2 (eq:xdotHT), docs/equations.md §8.2 (eq:DX3);
//! - plus the quasi-circular add-ons with no e-dependence: the 3.5PN term of Huerta et al. 2017 Eq. `def_35pn`
//!   (with the η² coefficient 91495/1512, not the paper's 91945/1512, docs/equations.md §8.5/docs/equations.md §8; taken from
//!   [`TaylorT4Coefficients`] so that it lives in one place) and the 4–6PN terms a₄ … a₆ of Huerta et al. 2017
//!   Eq. `dxdtT4_byho` / App. C (docs/equations.md §8.5);
//! - M ė = ė_0PN x⁴ + ė_1PN x⁵ + ė_2PN x⁶ + ė_3PN x⁷ + ė_HT: Huerta et al. 2017 Eqs. `ecc_ev`, `ecc_ev_ht`;
//!   docs/equations.md §8.4 (eq:E0, eq:E1, eq:B2P, eq:dB2, eq:B3P, eq:dB3), docs/equations.md §8.4 (eq:edotHT).
//!
//! # The two variants (docs/equations.md §8.2, docs/equations.md §8.4)
//! [`EdotVariant::Published`] (Variant P) is the ax lineage that produced the paper's figures: the
//! paper's ẋ_3PN and the ė_2PN, ė_3PN of the ax/ESIGMA code (a naive ADM → MH conversion).
//! [`EdotVariant::Corrected`] (Variant C, the default) uses ė_2PN, ė_3PN with B₂ + δB₂, B₃ + δB₃
//! (the full gauge transformation, which reproduces the harmonic-gauge ė of Damour–Gopakumar–Iyer
//! and LAL's TaylorF2Ecc) and the paper's ẋ_3PN minus Δ₃, the propagation of the same error into ẋ.
//! Both enter only at O(e²); the e → 0 limit (TaylorT4) is common to both.
//!
//! # x₀
//! The 3PN logarithms contain an arbitrary constant x₀ (not the initial x; docs/equations.md §8, docs/equations.md §8.4)
//! that cancels between the instantaneous and the hereditary logarithms. It is a parameter here so
//! that tests can show the cancellation; use 1.

use std::f64::consts::{LN_2, PI};

use super::enhancement::{EDotEnhancement, XDotEnhancement};
use crate::constants::EULER_GAMMA;
use crate::waveform::taylort4::{PnOrder, TaylorT4Coefficients};

/// ζ(3) (docs/equations.md §8).
const ZETA3: f64 = 1.2020569031595942;
/// Self-force binding-energy fit constants α₀ … α₃ of the 4–6PN terms (Barausse et al. 2012 as
/// quoted by the paper, App. C; docs/equations.md §8.5).
const ALPHA: [f64; 4] = [153.8803, -55.13, 588.0, -1144.0];

/// Which ė_2PN, ė_3PN (and the matching ẋ_3PN) to use (docs/equations.md §8.2, docs/equations.md §8.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize)]
pub enum EdotVariant {
    /// Variant C: B₂ᴾ + δB₂, B₃ᴾ + δB₃ and ẋ_3PN = printed − Δ₃ (eq:dB2, eq:dB3, eq:DX3).
    /// Gauge-consistent; reproduces TaylorF2Ecc's e → 0 coefficients. The default.
    #[default]
    Corrected,
    /// Variant P: B₂ᴾ, B₃ᴾ and the paper's ẋ_3PN, the ax lineage that produced the paper's figures.
    Published,
}

/// Which quasi-circular add-ons are appended to the eccentric 3PN M ẋ (Huerta et al. 2017 Eq. `pre_hyb`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize)]
pub enum QuasiCircularCorrections {
    /// Huerta et al. 2017 Eq. `def_35pn` only: the 3.5PN term (with 91495/1512). Used for the paper's TaylorT4
    /// comparison (its Fig. `overlap_with_t4`).
    ThreePointFivePn,
    /// Huerta et al. 2017 Eq. `dxdtT4_byho`: `def_35pn` + a₄x⁴ + a_{9/2}x^{9/2} + a₅x⁵ + a_{11/2}x^{11/2} + a₆x⁶.
    /// The paper's IMR model. The default.
    #[default]
    SixPn,
    /// `def_35pn` + the complete comparable-mass 4PN and 4.5PN TaylorT4 terms
    /// ([`a_coefficients_4_4p5pn_complete`]), nothing beyond. Not the paper's model: a diagnostic of
    /// its 4–4.5PN terms, whose η-dependence predates the 4PN flux.
    CompleteFourPointFivePn,
    /// The paper's a₅, a_{11/2}, a₆ with the complete a₄, a_{9/2} in place of the paper's. Not the
    /// paper's model (see [`Self::CompleteFourPointFivePn`]).
    SixPnWithComplete4p5Pn,
}

// ---------------------------------------------------------------------------------------------
// M ẋ: instantaneous coefficient functions (multiply x^{5+i})
// ---------------------------------------------------------------------------------------------

/// ẋ_0PN (multiplies x⁵): Huerta et al. 2017 Eq. `x_0`; eq:X0 (Peters–Mathews).
pub fn x_dot_0pn(e: f64, eta: f64) -> f64 {
    let e2 = e * e;
    let s = (1.0 - e2).sqrt();
    eta * (74.0 * e2 * e2 + 584.0 * e2 + 192.0) / (15.0 * s.powi(7))
}

/// ẋ_1PN (multiplies x⁶): Huerta et al. 2017 Eq. `x_1`; eq:X1.
pub fn x_dot_1pn(e: f64, eta: f64) -> f64 {
    let e2 = e * e;
    let (e4, e6) = (e2 * e2, e2 * e2 * e2);
    let s = (1.0 - e2).sqrt();
    eta * (11717.0 * e6 + 171038.0 * e4 + 87720.0 * e2
        - eta * (8288.0 * e6 + 141708.0 * e4 + 159600.0 * e2 + 14784.0)
        - 11888.0)
        / (420.0 * s.powi(9))
}

/// ẋ_2PN (multiplies x⁷): Huerta et al. 2017 Eq. `x_2`; eq:X2 (its machine-readable form).
pub fn x_dot_2pn(e: f64, eta: f64) -> f64 {
    let e2 = e * e;
    let (e4, e6, e8) = (e2 * e2, e2 * e2 * e2, e2 * e2 * e2 * e2);
    let s = (1.0 - e2).sqrt();
    let bracket = -1451520.0 * s - 3.0 * e8 * (4.0 * eta * (163688.0 * eta - 271665.0) + 1174371.0)
        + 6.0 * e6 * (-441000.0 * s + 7.0 * eta * (25200.0 * s - 1543544.0 * eta + 2931153.0) - 13904067.0)
        + 12.0 * e4 * (-5526360.0 * s + eta * (2210544.0 * s - 13875505.0 * eta + 17267022.0) - 65314.0)
        + 16.0 * e2 * (-4033260.0 * s - 21.0 * eta * (-76824.0 * s + 182387.0 * eta + 46026.0) + 5802910.0)
        - 288.0 * eta * (-2016.0 * s + 6608.0 * eta + 15677.0)
        + 360224.0;
    -eta * bracket / (45360.0 * s.powi(11))
}

/// The 3PN logarithm log[x(1+S)/(2x₀(1−e²))] of ẋ_3PN and ė_3PN (eq:X3, eq:B3P).
#[inline]
fn log_3pn(x: f64, e: f64, x0: f64) -> f64 {
    let om = 1.0 - e * e;
    (x * (1.0 + om.sqrt()) / (x0 * 2.0 * om)).ln()
}

/// ẋ_3PN as printed in the paper (Variant P; multiplies x⁸): Huerta et al. 2017 Eq. `x_3`; eq:X3.
pub fn x_dot_3pn_seed(x: f64, e: f64, eta: f64, x0: f64) -> f64 {
    let e2 = e * e;
    let (e4, e6, e8, e10) = (e2 * e2, e2 * e2 * e2, e2 * e2 * e2 * e2, e2 * e2 * e2 * e2 * e2);
    let s = (1.0 - e2).sqrt();
    let pi2 = PI * PI;
    let eta2 = eta * eta;
    let bracket = -505725986304.0 * s
        + 25.0 * e10 * (-176.0 * eta * (4.0 * eta * (2320640.0 * eta - 2962791.0) + 16870887.0) + 2699947161.0)
        + e8 * (201020292000.0 * s
            - 1100.0
                * eta
                * (184780656.0 * s
                    + 16.0 * eta * (-3582684.0 * s + 137570300.0 * eta - 286933509.0)
                    + 6904359.0 * pi2
                    + 4689795240.0)
            + 3191097751254.0)
        + 12.0
            * e6
            * (742016570592.0 * s
                + 55.0
                    * eta
                    * (-16393005600.0 * s - 17925404000.0 * eta2
                        + eta * (4680688320.0 * s + 28065692250.0)
                        + 12915.0 * pi2 * (14.0 * s - 19113.0)
                        + 2301500418.0)
                + 6005081022.0)
        + 8.0
            * e4
            * (1997351019576.0 * s
                + 55.0
                    * eta
                    * (-74508169680.0 * s - 23638717900.0 * eta2
                        + eta * (19188671040.0 * s + 1763895150.0)
                        + 116235.0 * pi2 * (1510.0 * s - 4807.0)
                        + 88628306866.0)
                + 51928139238.0)
        + 32.0
            * e2
            * (31050413856.0 * s
                + 55.0
                    * eta
                    * (-8125851600.0 * s - 901169500.0 * eta2
                        + eta * (1894203360.0 * s - 2607579270.0)
                        + 38745.0 * pi2 * (1121.0 * s + 1185.0)
                        + 5387647438.0)
                + 358275866598.0)
        - 35200.0
            * eta
            * (-1066392.0 * s
                + 470820.0 * eta2
                + eta * (1301913.0 - 1433376.0 * s)
                + 46494.0 * pi2 * (s - 45.0)
                + 57265081.0)
        + (36243313920.0 * e8 + 1139610193920.0 * e6 + 3365462200320.0 * e4 + 1770268262400.0 * e2 + 124960112640.0)
            * log_3pn(x, e, x0)
        + 1651478220672.0;
    eta * bracket / (598752000.0 * s.powi(13))
}

/// Δ₃ = ẋ_3PN^printed − ẋ_3PN^corrected = η(1+17η)e²(80 + 743e² + 27e⁴)/(15(1−e²)^{13/2})
/// (eq:DX3).
pub fn delta_x_dot_3pn(e: f64, eta: f64) -> f64 {
    let e2 = e * e;
    let om = 1.0 - e2;
    e2 * eta * (17.0 * eta + 1.0) * (27.0 * e2 * e2 + 743.0 * e2 + 80.0) / (15.0 * om.powi(6) * om.sqrt())
}

/// ẋ_3PN of the chosen variant (multiplies x⁸): as printed (P) or printed − Δ₃ (C).
pub fn x_dot_3pn(x: f64, e: f64, eta: f64, variant: EdotVariant, x0: f64) -> f64 {
    let seed = x_dot_3pn_seed(x, e, eta, x0);
    match variant {
        EdotVariant::Published => seed,
        EdotVariant::Corrected => seed - delta_x_dot_3pn(e, eta),
    }
}

/// The three hereditary contributions to M ẋ, Huerta et al. 2017 Eq. `her` (eq:xdotHT): the x^{13/2}
/// (1.5PN tail), x^{15/2} (2.5PN) and x⁸ (3PN) terms, each including its power of x.
pub fn x_dot_hereditary_terms(x: f64, e: f64, eta: f64, enh: &XDotEnhancement, x0: f64) -> [f64; 3] {
    let om = 1.0 - e * e;
    let x13_2 = x.powi(6) * x.sqrt();
    let t15 = 256.0 * PI / 5.0 * enh.phi;
    let t25 = 256.0 * PI / om * enh.phi
        + 2.0 / 3.0
            * (-17599.0 * PI / 35.0 * enh.psi_n
                - 2268.0 * eta * PI / 5.0 * enh.zeta_n
                - 788.0 * PI / (om * om) * enh.e2_varphi_e);
    let log4 = (4.0 * x * x.sqrt() / x0).ln();
    let t3 = 64.0 / 18375.0
        * (-116761.0 * enh.kappa + (19600.0 * PI * PI - 59920.0 * EULER_GAMMA - 59920.0 * log4) * enh.big_f);
    [eta * x13_2 * t15, eta * x13_2 * x * t25, eta * x13_2 * x * x.sqrt() * t3]
}

// ---------------------------------------------------------------------------------------------
// Quasi-circular add-ons
// ---------------------------------------------------------------------------------------------

/// The 3.5PN quasi-circular term of Huerta et al. 2017 Eq. `def_35pn`, (64/5)η x⁵ · a₇ x^{7/2}, with a₇ =
/// π(−4415/4032 + 358675/6048 η + 91495/1512 η²) from [`TaylorT4Coefficients`] (LAL's value; the
/// paper prints 91945/1512).
pub fn x_dot_35pn(x: f64, eta: f64) -> f64 {
    let a7 = TaylorT4Coefficients::new(eta, PnOrder::ThreePointFivePn).a7;
    64.0 / 5.0 * eta * x.powi(8) * x.sqrt() * a7
}

/// The complete 4PN and 4.5PN coefficients a₄, a_{9/2} of the TaylorT4 M ẋ = (64/5)η x⁵[… + a₄x⁴ +
/// a_{9/2}x^{9/2}] at (η, ln x): the re-expansion of −F/(dE/dx) with the 4.5PN flux of Blanchet,
/// Faye, Henry, Larrouturou & Trestini (2023, arXiv:2304.11186, Eq. 6.11; ancillary file) and the
/// 4PN energy (Blanchet, Living Rev. Rel. 17, 2 (2014), Eq. 233). Derived (and checked against
/// the paper's a₄, a_{9/2}: their η⁰ parts agree exactly, and the paper's η-dependent parts are what
/// the same re-expansion gives with the test-particle 4PN/4.5PN flux and the self-force energy of
/// its α₀ with the 4PN log 448/15) by `benches/studies/ax_6pn_coefficients.py`.
pub fn a_coefficients_4_4p5pn_complete(eta: f64, lx: f64) -> [f64; 2] {
    use std::f64::consts::{LN_2, PI};
    let (g, ln3, pi2) = (EULER_GAMMA, 3f64.ln(), PI * PI);
    let a4_0 = 124741.0 * lx / 8820.0 - 47385.0 * ln3 / 1568.0 - 361.0 * pi2 / 126.0
        + 124741.0 * g / 4410.0
        + 127751.0 * LN_2 / 1470.0
        + 3959271176713.0 / 25427001600.0;
    let a4_1 = -29125.0 * lx / 441.0
        - 1472377.0 * pi2 / 16128.0
        - 317589100793.0 / 391184640.0
        - 850042.0 * LN_2 / 2205.0
        - 58250.0 * g / 441.0
        + 47385.0 * ln3 / 392.0;
    let a4_2 = 504221849.0 / 326592.0 - 22099.0 * pi2 / 384.0;
    let a4 = a4_0 + eta * (a4_1 + eta * (a4_2 + eta * (-1909807.0 / 62208.0 + eta * 917.0 / 1152.0)));
    let a92_0 =
        PI * (-3424.0 * lx / 105.0 - 13696.0 * LN_2 / 105.0 - 6848.0 * g / 105.0 + 343801320119.0 / 745113600.0);
    let a92 = a92_0
        + eta
            * PI
            * ((-516333533.0 / 532224.0 + 451.0 * pi2 / 12.0)
                + eta * (-6821669.0 / 41472.0 + eta * (-24107249.0 / 266112.0)));
    [a4, a92]
}

/// a₄, a_{9/2}, a₅, a_{11/2}, a₆ of Huerta et al. 2017 Eq. `dxdtT4_byho` / App. C at (η, ln x), transcribed from
/// the machine form of docs/equations.md §8.5 (log = natural log, γ = γ_E).
pub fn a_coefficients_4_to_6pn(eta: f64, lx: f64) -> [f64; 5] {
    let (a0, a1, a2, a3) = (ALPHA[0], ALPHA[1], ALPHA[2], ALPHA[3]);
    let g = EULER_GAMMA;
    let (pi, pi2) = (PI, PI * PI);
    let (pi3, pi4) = (pi2 * PI, pi2 * pi2);
    let (l2, l3, l5) = (LN_2, 3.0_f64.ln(), 5.0_f64.ln());
    let (e1, e2, e3, e4, e5, e6) = (eta, eta * eta, eta * eta * eta, eta.powi(4), eta.powi(5), eta.powi(6));
    let a4 = -5.0 * a0 * e1 - 97.0 * e4 / 3888.0 - 18929389.0 * e3 / 435456.0 - 3157.0 * pi2 * e2 / 144.0
        + 54732199.0 * e2 / 93312.0
        - 47468.0 * e1 * lx / 315.0
        - 31495.0 * pi2 * e1 / 8064.0
        - 1712.0 * e1 * l2 / 315.0
        - 856.0 * g * e1 / 315.0
        + 59292668653.0 * e1 / 838252800.0
        + 124741.0 * lx / 8820.0
        - 47385.0 * l3 / 1568.0
        - 361.0 * pi2 / 126.0
        + 124741.0 * g / 4410.0
        + 127751.0 * l2 / 1470.0
        + 3959271176713.0 / 25427001600.0;
    let a9_2 = 9731.0 * pi * e3 / 1344.0 + 42680611.0 * pi * e2 / 145152.0 - 51438847.0 * pi * e1 / 48384.0
        + 205.0 * pi3 * e1 / 6.0
        - 3424.0 * pi * lx / 105.0
        - 13696.0 * pi * l2 / 105.0
        - 6848.0 * g * pi / 105.0
        + 343801320119.0 * pi / 745113600.0;
    let a5 = 155.0 * a0 * e2 / 12.0 + 1195.0 * a0 * e1 / 336.0 - 6.0 * a1 * e1 - 11567.0 * e5 / 62208.0
        + 51474823.0 * e4 / 1741824.0
        - 9007776763.0 * e3 / 11757312.0
        + 9799.0 * pi2 * e3 / 384.0
        + 216619.0 * e2 * lx / 189.0
        - 126809.0 * pi2 * e2 / 3024.0
        - 4708.0 * e2 * l2 / 945.0
        - 2354.0 * g * e2 / 945.0
        + 1362630004933.0 * e2 / 914457600.0
        + 53963197.0 * e1 * lx / 52920.0
        - 847101477593593.0 * e1 / 228843014400.0
        - 15795.0 * e1 * l3 / 3136.0
        + 3090781.0 * g * e1 / 26460.0
        + 2105111.0 * e1 * l2 / 8820.0
        + 14555455.0 * pi2 * e1 / 217728.0
        - 5910592.0 * lx / 1964655.0
        - 107638990.0 * l2 / 392931.0
        - 21512.0 * pi2 / 1701.0
        - 11821184.0 * g / 1964655.0
        + 616005.0 * l3 / 3136.0
        + 29619150939541789.0 / 36248733480960.0;
    let a11_2 =
        -20.0 * pi * a0 * e1 + 49187.0 * pi * e4 / 6048.0 - 7030123.0 * pi * e3 / 13608.0 - 112955.0 * pi3 * e2 / 576.0
            + 1760705531.0 * pi * e2 / 290304.0
            - 189872.0 * pi * e1 * lx / 315.0
            - 2437749208561.0 * pi * e1 / 4470681600.0
            - 26035.0 * pi3 * e1 / 16128.0
            - 6848.0 * pi * e1 * l2 / 315.0
            - 3424.0 * g * pi * e1 / 315.0
            + 311233.0 * pi * lx / 11760.0
            - 142155.0 * pi * l3 / 784.0
            + 311233.0 * g * pi / 5880.0
            + 5069891.0 * pi * l2 / 17640.0
            + 91347297344213.0 * pi / 81366405120.0;
    let a6 = -535.0 * a0 * e3 / 36.0 + 7295.0 * a0 * e2 / 336.0 - 248065.0 * a0 * e1 / 4536.0
        + 31.0 * a1 * e2 / 2.0
        + 239.0 * a1 * e1 / 56.0
        - 7.0 * a2 * e1
        - 7.0 * a3 * e1 * lx
        - a3 * e1
        - 155377.0 * e6 / 1679616.0
        - 152154269.0 * e5 / 10450944.0
        - 1039145.0 * pi2 * e4 / 62208.0
        + 76527233921.0 * e4 / 94058496.0
        - 41026693.0 * e3 * lx / 17010.0
        - 56909847373567.0 * e3 / 7242504192.0
        - 4066.0 * e3 * l2 / 1701.0
        - 2033.0 * g * e3 / 1701.0
        + 55082725.0 * pi2 * e3 / 217728.0
        - 271237829.0 * e2 * lx / 127008.0
        - 4061971769.0 * pi2 * e2 / 870912.0
        - 2724535.0 * e2 * l2 / 21168.0
        - 21169753.0 * g * e2 / 317520.0
        - 57915.0 * e2 * l3 / 12544.0
        + 92455.0 * pi4 * e2 / 1152.0
        + 3840832667727673.0 * e2 / 55477094400.0
        - 4387.0 * pi2 * e1 * lx / 63.0
        - 12030840839.0 * e1 * lx / 37721376.0
        - 12413297162366594971.0 * e1 / 271865501107200.0
        - 17548.0 * pi2 * e1 * l2 / 63.0
        - 8774.0 * g * pi2 * e1 / 63.0
        + 3016845.0 * e1 * l3 / 12544.0
        + 206470485307.0 * pi2 * e1 / 1005903360.0
        + 362623282541.0 * g * e1 / 94303440.0
        + 410.0 * pi4 * e1 / 9.0
        + 701463800861.0 * e1 * l2 / 94303440.0
        + 366368.0 * lx * lx / 11025.0
        - 155359670313691.0 * lx / 157329572400.0
        - 13696.0 * pi2 * lx / 315.0
        + 1465472.0 * g * lx / 11025.0
        + 2930944.0 * l2 * lx / 11025.0
        - 206962178724547.0 * l2 / 78664786200.0
        - 54784.0 * pi2 * l2 / 315.0
        - 155359670313691.0 * g / 78664786200.0
        - 63722699919.0 * l3 / 112752640.0
        - 256.0 * pi4 / 45.0
        - 27392.0 * g * pi2 / 315.0
        - 27392.0 * ZETA3 / 105.0
        - 37744140625.0 * l5 / 260941824.0
        + 1465472.0 * g * g / 11025.0
        + 5861888.0 * g * l2 / 11025.0
        + 5861888.0 * l2 * l2 / 11025.0
        + 1414520047.0 * pi2 / 2619540.0
        + 1867705968412371074441833.0 / 154211174411374080000.0;
    [a4, a9_2, a5, a11_2, a6]
}

/// a₄ … a₆ split as c₀ + c₁ ln x + c₂ ln²x (they are at most quadratic in ln x), evaluated once
/// per η from [`a_coefficients_4_to_6pn`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SixPnCoefficients {
    /// [c₀, c₁, c₂] for a₄, a_{9/2}, a₅, a_{11/2}, a₆.
    pub c: [[f64; 3]; 5],
}

impl SixPnCoefficients {
    /// Split the a_k at symmetric mass ratio `eta`.
    pub fn new(eta: f64) -> Self {
        Self::split(|lx| a_coefficients_4_to_6pn(eta, lx))
    }

    /// The 4–6PN terms of `corrections` at `eta` (all zero for [`QuasiCircularCorrections::ThreePointFivePn`]).
    pub fn for_corrections(eta: f64, corrections: QuasiCircularCorrections) -> Self {
        let complete = |lx: f64| a_coefficients_4_4p5pn_complete(eta, lx);
        Self::split(|lx| {
            let seed = a_coefficients_4_to_6pn(eta, lx);
            let [a4, a92] = complete(lx);
            match corrections {
                QuasiCircularCorrections::ThreePointFivePn => [0.0; 5],
                QuasiCircularCorrections::SixPn => seed,
                QuasiCircularCorrections::CompleteFourPointFivePn => [a4, a92, 0.0, 0.0, 0.0],
                QuasiCircularCorrections::SixPnWithComplete4p5Pn => [a4, a92, seed[2], seed[3], seed[4]],
            }
        })
    }

    /// [c₀, c₁, c₂] of a_k = c₀ + c₁ ln x + c₂ ln²x from three evaluations (exact: the a_k are
    /// quadratic in ln x).
    fn split(a: impl Fn(f64) -> [f64; 5]) -> Self {
        let (m, z, p) = (a(-1.0), a(0.0), a(1.0));
        let mut c = [[0.0; 3]; 5];
        for k in 0..5 {
            c[k] = [z[k], 0.5 * (p[k] - m[k]), 0.5 * (p[k] + m[k]) - z[k]];
        }
        Self { c }
    }

    /// (64/5)η x⁵ [a₄x⁴ + a_{9/2}x^{9/2} + a₅x⁵ + a_{11/2}x^{11/2} + a₆x⁶] (Huerta et al. 2017 Eq. `dxdtT4_byho`).
    pub fn x_dot(&self, x: f64, eta: f64) -> f64 {
        let lx = x.ln();
        let a = |k: usize| self.c[k][0] + lx * (self.c[k][1] + lx * self.c[k][2]);
        let sx = x.sqrt();
        let x4 = x * x * x * x;
        let bracket = x4 * (a(0) + sx * (a(1) + sx * (a(2) + sx * (a(3) + sx * a(4)))));
        64.0 / 5.0 * eta * x4 * x * bracket
    }
}

/// The 4–6PN quasi-circular term of Huerta et al. 2017 Eq. `dxdtT4_byho` alone.
pub fn x_dot_4to6pn(x: f64, eta: f64) -> f64 {
    SixPnCoefficients::new(eta).x_dot(x, eta)
}

// ---------------------------------------------------------------------------------------------
// M ė
// ---------------------------------------------------------------------------------------------

/// ė_0PN (multiplies x⁴): eq:E0 (Peters).
pub fn e_dot_0pn(e: f64, eta: f64) -> f64 {
    let e2 = e * e;
    let om = 1.0 - e2;
    -e * eta * (121.0 * e2 + 304.0) / (15.0 * om * om * om.sqrt())
}

/// ė_1PN (multiplies x⁵): eq:E1.
pub fn e_dot_1pn(e: f64, eta: f64) -> f64 {
    let e2 = e * e;
    let om = 1.0 - e2;
    e * eta * (e2 * e2 * (93184.0 * eta - 125361.0) + e2 * (651252.0 * eta - 718008.0) + 228704.0 * eta + 67608.0)
        / (2520.0 * om.powi(3) * om.sqrt())
}

/// B₂ᴾ of eq:B2P (ė_2PN = −eηB₂/(1−e²)^{9/2}).
fn b2_published(e: f64, eta: f64) -> f64 {
    let e2 = e * e;
    let (e4, e6) = (e2 * e2, e2 * e2 * e2);
    let s = (1.0 - e2).sqrt();
    let eta2 = eta * eta;
    -113.0 * s * e4 * eta / 3.0 + 565.0 * s * e4 / 6.0 - 2321.0 * s * e2 * eta / 5.0 + 2321.0 * s * e2 / 2.0
        - 2672.0 * s * eta / 15.0
        + 1336.0 * s / 3.0
        + 821.0 * e6 * eta2 / 9.0
        - 362071.0 * e6 * eta / 2520.0
        + 420727.0 * e6 / 3360.0
        + 127411.0 * e4 * eta2 / 90.0
        - 13057267.0 * e4 * eta / 5040.0
        + 4656611.0 * e4 / 3024.0
        + 64433.0 * e2 * eta2 / 40.0
        - 388419.0 * e2 * eta / 280.0
        - 3113989.0 * e2 / 2520.0
        + 752.0 * eta2 / 5.0
        + 5937.0 * eta / 14.0
        - 952397.0 / 1890.0
}

/// δB₂ = (1+17η)(80 + 743e² + 27e⁴)/60 (eq:dB2).
fn delta_b2(e: f64, eta: f64) -> f64 {
    let e2 = e * e;
    (1.0 + 17.0 * eta) * (80.0 + 743.0 * e2 + 27.0 * e2 * e2) / 60.0
}

/// B₃ᴾ of eq:B3P (ė_3PN = −eηB₃/(1−e²)^{11/2}), with the 3PN logarithm Lt.
fn b3_published(x: f64, e: f64, eta: f64, x0: f64) -> f64 {
    let e2 = e * e;
    let (e4, e6, e8) = (e2 * e2, e2 * e2 * e2, e2 * e2 * e2 * e2);
    let s = (1.0 - e2).sqrt();
    let (eta2, eta3) = (eta * eta, eta * eta * eta);
    let pi2 = PI * PI;
    let lt = log_3pn(x, e, x0);
    let log_part = lt * (20437.0 * e6 / 350.0 + 2294294.0 * e4 / 1575.0 + 4762784.0 * e2 / 1575.0 + 1316528.0 / 1575.0);
    let s_part = s
        * (3197.0 * e6 * eta2 / 18.0 - 289691.0 * e6 * eta / 504.0
            + 186961.0 * e6 / 336.0
            + 225106.0 * e4 * eta2 / 45.0
            - 26478311.0 * e4 * eta / 1512.0
            + 2501.0 * pi2 * e4 * eta / 2880.0
            + 5321445613.0 * e4 / 378000.0
            + 681989.0 * e2 * eta2 / 90.0
            - 38295557.0 * e2 * eta / 1260.0
            + 94177.0 * pi2 * e2 * eta / 960.0
            + 89395687.0 * e2 / 7875.0
            + 54332.0 * eta2 / 45.0
            - 5526991.0 * eta / 945.0
            + 8323.0 * pi2 * eta / 180.0
            - 22713049.0 / 15750.0);
    log_part + s_part - 193396.0 * e8 * eta3 / 1215.0 + 41179.0 * e8 * eta2 / 216.0 - 1921387.0 * e8 * eta / 10080.0
        + 302322169.0 * e8 / 1774080.0
        - 11792069.0 * e6 * eta3 / 2430.0
        + 2495471.0 * e6 * eta2 / 252.0
        - 91818931.0 * e6 * eta / 10080.0
        - 6519.0 * pi2 * e6 * eta / 640.0
        + 17657772379.0 * e6 / 3696000.0
        - 2223241.0 * e4 * eta3 / 180.0
        + 351962207.0 * e4 * eta2 / 20160.0
        - 295559.0 * pi2 * e4 * eta / 1920.0
        + 8799500893.0 * e4 * eta / 907200.0
        - 17072216761.0 * e4 / 2376000.0
        - 86910509.0 * e2 * eta3 / 19440.0
        - 80915371.0 * e2 * eta2 / 15120.0
        - 15727.0 * pi2 * e2 * eta / 192.0
        + 770214901.0 * e2 * eta / 25200.0
        + 6556829759.0 * e2 / 891000.0
        - 61001.0 * eta3 / 486.0
        - 4148897.0 * eta2 / 2520.0
        + 43386337.0 * eta / 113400.0
        + 1017.0 * pi2 * eta / 10.0
        + 7742634967.0 / 891000.0
        + 730168.0 / (23625.0 * (1.0 + s))
}

/// δB₃ of eq:dB3.
fn delta_b3(e: f64, eta: f64) -> f64 {
    let e2 = e * e;
    let (e4, e6) = (e2 * e2, e2 * e2 * e2);
    let eta2 = eta * eta;
    let pi2 = PI * PI;
    -9383.0 * e6 * eta2 / 120.0 + 1309117.0 * e6 * eta / 10080.0 + 16393.0 * e6 / 3360.0 - 276749.0 * e4 * eta2 / 120.0
        + 987.0 * pi2 * e4 * eta / 80.0
        + 150006347.0 * e4 * eta / 50400.0
        + 508757.0 * e4 / 3360.0
        - 101207.0 * e2 * eta2 / 60.0
        - 5033.0 * pi2 * e2 * eta / 80.0
        + 1973079.0 * e2 * eta / 2800.0
        + 3687.0 * e2 / 70.0
        + 119.0 * eta2 / 5.0
        - 119.0 * pi2 * eta / 5.0
        + 124309.0 * eta / 2100.0
        + 227.0 / 140.0
}

/// ė_2PN (multiplies x⁶) of the chosen variant: −eηB₂/(1−e²)^{9/2} (docs/equations.md §8.4).
pub fn e_dot_2pn(e: f64, eta: f64, variant: EdotVariant) -> f64 {
    let b2 = match variant {
        EdotVariant::Published => b2_published(e, eta),
        EdotVariant::Corrected => b2_published(e, eta) + delta_b2(e, eta),
    };
    let om = 1.0 - e * e;
    -e * eta * b2 / (om.powi(4) * om.sqrt())
}

/// ė_3PN (multiplies x⁷) of the chosen variant: −eηB₃/(1−e²)^{11/2} (docs/equations.md §8.4).
pub fn e_dot_3pn(x: f64, e: f64, eta: f64, variant: EdotVariant, x0: f64) -> f64 {
    let b3 = match variant {
        EdotVariant::Published => b3_published(x, e, eta, x0),
        EdotVariant::Corrected => b3_published(x, e, eta, x0) + delta_b3(e, eta),
    };
    let om = 1.0 - e * e;
    -e * eta * b3 / (om.powi(5) * om.sqrt())
}

/// The three hereditary contributions to M ė, Huerta et al. 2017 Eq. `ecc_ev_ht` (eq:edotHT): the
/// x^{11/2}, x^{13/2} and x⁷ terms, each including its power of x.
pub fn e_dot_hereditary_terms(x: f64, e: f64, eta: f64, enh: &EDotEnhancement, x0: f64) -> [f64; 3] {
    let pref = 32.0 / 5.0 * e * eta * x.powi(4);
    let sx = x.sqrt();
    let x32 = x * sx;
    let t15 = -985.0 / 48.0 * PI * x32 * enh.varphi_e;
    let t25 = PI * x * x32 * (55691.0 / 1344.0 * enh.psi_e + 19067.0 / 126.0 * eta * enh.zeta_e);
    let kappa_coef = 89789209.0 / 352800.0 - 87419.0 / 630.0 * LN_2 + 78003.0 / 560.0 * 3.0_f64.ln();
    let log4 = (4.0 * x32 / x0).ln();
    let t3 = x
        * x
        * x
        * (kappa_coef * enh.kappa_e
            - 769.0 / 96.0
                * (16.0 / 3.0 * PI * PI - 1712.0 / 105.0 * EULER_GAMMA - 1712.0 / 105.0 * log4)
                * enh.big_f_e);
    [pref * t15, pref * t25, pref * t3]
}

// ---------------------------------------------------------------------------------------------
// Totals
// ---------------------------------------------------------------------------------------------

/// The radiation-reaction right-hand sides of one binary, with the η-only constants evaluated once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RadiationReaction {
    /// Symmetric mass ratio η.
    pub eta: f64,
    /// ė/ẋ variant.
    pub variant: EdotVariant,
    /// Quasi-circular add-ons.
    pub corrections: QuasiCircularCorrections,
    /// The 3PN log constant x₀ (cancels; 1 by convention).
    pub x0: f64,
    a7: f64,
    six: SixPnCoefficients,
}

impl RadiationReaction {
    /// The right-hand sides for symmetric mass ratio `eta`.
    pub fn new(eta: f64, variant: EdotVariant, corrections: QuasiCircularCorrections, x0: f64) -> Self {
        Self {
            eta,
            variant,
            corrections,
            x0,
            a7: TaylorT4Coefficients::new(eta, PnOrder::ThreePointFivePn).a7,
            six: SixPnCoefficients::for_corrections(eta, corrections),
        }
    }

    /// The eccentric 3PN M ẋ (instantaneous + hereditary), without the quasi-circular add-ons.
    pub fn x_dot_eccentric(&self, x: f64, e: f64) -> f64 {
        let (eta, x0) = (self.eta, self.x0);
        let x5 = x.powi(5);
        let inst = x5
            * (x_dot_0pn(e, eta)
                + x * (x_dot_1pn(e, eta) + x * (x_dot_2pn(e, eta) + x * x_dot_3pn(x, e, eta, self.variant, x0))));
        let ht = x_dot_hereditary_terms(x, e, eta, &XDotEnhancement::from_fits(e), x0);
        inst + ht[0] + ht[1] + ht[2]
    }

    /// The quasi-circular add-ons (Huerta et al. 2017 Eqs. `def_35pn`, `dxdtT4_byho`).
    pub fn x_dot_quasi_circular(&self, x: f64) -> f64 {
        let t35 = 64.0 / 5.0 * self.eta * x.powi(8) * x.sqrt() * self.a7;
        match self.corrections {
            QuasiCircularCorrections::ThreePointFivePn => t35,
            _ => t35 + self.six.x_dot(x, self.eta),
        }
    }

    /// Total M ẋ.
    pub fn x_dot(&self, x: f64, e: f64) -> f64 {
        self.x_dot_eccentric(x, e) + self.x_dot_quasi_circular(x)
    }

    /// Total M ė (instantaneous + hereditary); exactly 0 at e = 0.
    pub fn e_dot(&self, x: f64, e: f64) -> f64 {
        if e == 0.0 {
            return 0.0;
        }
        let (eta, x0) = (self.eta, self.x0);
        let x4 = x.powi(4);
        let inst = x4
            * (e_dot_0pn(e, eta)
                + x * (e_dot_1pn(e, eta)
                    + x * (e_dot_2pn(e, eta, self.variant) + x * e_dot_3pn(x, e, eta, self.variant, x0))));
        let ht = e_dot_hereditary_terms(x, e, eta, &EDotEnhancement::from_fits(e), x0);
        inst + ht[0] + ht[1] + ht[2]
    }
}

/// Total M ẋ(x, e): eccentric 3PN + hereditary + quasi-circular add-ons (module docs).
pub fn x_dot(x: f64, e: f64, eta: f64, variant: EdotVariant, corrections: QuasiCircularCorrections, x0: f64) -> f64 {
    RadiationReaction::new(eta, variant, corrections, x0).x_dot(x, e)
}

/// Total M ė(x, e): 3PN instantaneous + hereditary (module docs).
pub fn e_dot(x: f64, e: f64, eta: f64, variant: EdotVariant, x0: f64) -> f64 {
    RadiationReaction::new(eta, variant, QuasiCircularCorrections::SixPn, x0).e_dot(x, e)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The complete 4–4.5PN coefficients: spot values from the sympy re-expansion in
    /// `benches/studies/ax_6pn_coefficients.py` (η = 1/4, x = 0.15: a₄ = −245.08, a_{9/2} = 734.24), and
    /// the test-particle limit, where they must equal the paper's (whose η⁰ parts are verified).
    #[test]
    fn complete_four_point_five_pn_coefficients() {
        let [a4, a92] = a_coefficients_4_4p5pn_complete(0.25, 0.15f64.ln());
        assert!((a4 + 245.08).abs() < 0.01 && (a92 - 734.24).abs() < 0.01, "{a4} {a92}");
        for lx in [-3.0, -1.5, 0.0] {
            let seed = a_coefficients_4_to_6pn(0.0, lx);
            let c = a_coefficients_4_4p5pn_complete(0.0, lx);
            assert!((c[0] - seed[0]).abs() < 1e-10 * seed[0].abs() && (c[1] - seed[1]).abs() < 1e-10 * seed[1].abs());
        }
        // the variants assemble what they say
        let x = 0.12;
        let rr = |c| RadiationReaction::new(0.2, EdotVariant::Corrected, c, 1.0).x_dot_quasi_circular(x);
        let t35 = rr(QuasiCircularCorrections::ThreePointFivePn);
        let [a4, a92] = a_coefficients_4_4p5pn_complete(0.2, x.ln());
        let pre = 64.0 / 5.0 * 0.2 * x.powi(5);
        let want = t35 + pre * (a4 * x.powi(4) + a92 * x.powi(4) * x.sqrt());
        assert!((rr(QuasiCircularCorrections::CompleteFourPointFivePn) - want).abs() < 1e-12 * want.abs());
        let seed = a_coefficients_4_to_6pn(0.2, x.ln());
        let hybrid = want + pre * (seed[2] * x.powi(5) + seed[3] * x.powi(5) * x.sqrt() + seed[4] * x.powi(6));
        assert!((rr(QuasiCircularCorrections::SixPnWithComplete4p5Pn) - hybrid).abs() < 1e-12 * hybrid.abs());
    }
    use crate::waveform::ax::enhancement::{EDotEnhancement, XDotEnhancement};

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    const C: EdotVariant = EdotVariant::Corrected;
    const P: EdotVariant = EdotVariant::Published;

    /// Spot values computed independently from the published formulas, radiation rows, at (x, e, η) = (0.1, 0.3, 0.25) and (0.05, 0.5, 0.1).
    struct Spot {
        x: f64,
        e: f64,
        eta: f64,
        xdot: [f64; 4], // ẋ_0PN … ẋ_3PN (seed = P)
        delta3: f64,
        xdot_inst_sum: f64,
        xdot_ht: [f64; 3],
        xdot_total_p: f64,
        xdot_total_c: f64,
        x_dot_35: f64,
        edot01: [f64; 2],
        edot2: [f64; 2], // P, C
        edot3: [f64; 2], // P, C
        edot_ht: [f64; 3],
        edot_total: [f64; 2], // P, C
    }

    const SPOTS: [Spot; 2] = [
        Spot {
            x: 0.1,
            e: 0.3,
            eta: 0.25,
            xdot: [5.6839784970459, -9.2582074198756, -3.4081854098861, 1040.3502223095],
            delta3: 2.1382615272935,
            xdot_inst_sum: 5.764426123269e-5,
            xdot_ht: [3.4361334146822e-5, -3.6025107259269e-6, 5.2407429560006e-6],
            xdot_total_p: 9.3643827609586e-5,
            xdot_total_c: 9.3622444994313e-5,
            x_dot_35: 5.567574545572082e-7,
            edot01: [-1.9930830348712, 3.0632839387672],
            edot2: [4.7217456349914, 3.2461669926983],
            edot3: [-703.42533610556, -698.72295297976],
            edot_ht: [-0.00016230355579728, 3.8937481739454e-5, -2.8135647236648e-5],
            edot_total: [-0.00038579797336949, -0.0003868033136992],
        },
        Spot {
            x: 0.05,
            e: 0.5,
            eta: 0.1,
            xdot: [6.2519193594025, 12.640846890622, -47.949312646913, 3237.961060856],
            delta3: 7.8079424848985,
            xdot_inst_sum: 2.2402604859135e-6,
            xdot_ht: [7.376583105011e-7, 1.683193579661e-7, 8.7227669342854e-8],
            xdot_total_p: 3.2334658237236e-6,
            xdot_total_c: 3.2331608259703e-6,
            x_dot_35: 1.910963324751563e-10,
            edot01: [-2.2871623997231, -4.3442787191712],
            edot2: [18.349281718182, 16.153297894305],
            edot3: [-1752.6432395447, -1758.2355990333],
            edot_ht: [-6.3180396153465e-6, -9.4199663682262e-7, -8.0118249706372e-7],
            edot_total: [-2.4796115851291e-5, -2.4834797129389e-5],
        },
    ];

    /// Brief item 1: every radiation row of the spot-value table transcribed here, both variants. The table prints 11–14
    /// significant digits; 1e-11 relative is the printing precision.
    #[test]
    fn spot_values_72_radiation() {
        let tol = 1e-11;
        for sp in &SPOTS {
            let (x, e, eta) = (sp.x, sp.e, sp.eta);
            let check = |name: &str, got: f64, want: f64| {
                let r = rel(got, want);
                eprintln!("spot value {name} at x={x}, e={e}: {got:.15e} vs {want:.15e} (rel {r:.1e})");
                assert!(r < tol, "{name} at x={x}, e={e}: {got} vs {want}");
            };
            let xd = [x_dot_0pn(e, eta), x_dot_1pn(e, eta), x_dot_2pn(e, eta), x_dot_3pn_seed(x, e, eta, 1.0)];
            for (k, (&got, &want)) in xd.iter().zip(&sp.xdot).enumerate() {
                check(&format!("ẋ_{k}PN"), got, want);
            }
            check("Δ₃", delta_x_dot_3pn(e, eta), sp.delta3);
            check("ẋ_3PN(P)", x_dot_3pn(x, e, eta, P, 1.0), sp.xdot[3]);
            check("ẋ_3PN(C)", x_dot_3pn(x, e, eta, C, 1.0), sp.xdot[3] - sp.delta3);
            let inst: f64 = (0..4).map(|k| xd[k] * x.powi(5 + k as i32)).sum();
            check("Σ ẋ_iPN x^{5+i}", inst, sp.xdot_inst_sum);
            let ht = x_dot_hereditary_terms(x, e, eta, &XDotEnhancement::from_fits(e), 1.0);
            for (k, (&got, &want)) in ht.iter().zip(&sp.xdot_ht).enumerate() {
                check(&format!("ẋ_HT[{k}]"), got, want);
            }
            let rr_p = RadiationReaction::new(eta, P, QuasiCircularCorrections::ThreePointFivePn, 1.0);
            let rr_c = RadiationReaction::new(eta, C, QuasiCircularCorrections::ThreePointFivePn, 1.0);
            check("M ẋ eccentric (P)", rr_p.x_dot_eccentric(x, e), sp.xdot_total_p);
            check("M ẋ eccentric (C)", rr_c.x_dot_eccentric(x, e), sp.xdot_total_c);
            check("3.5PN add-on", x_dot_35pn(x, eta), sp.x_dot_35);
            check("3.5PN add-on (struct)", rr_c.x_dot_quasi_circular(x), sp.x_dot_35);
            check("ė_0PN", e_dot_0pn(e, eta), sp.edot01[0]);
            check("ė_1PN", e_dot_1pn(e, eta), sp.edot01[1]);
            check("ė_2PN(P)", e_dot_2pn(e, eta, P), sp.edot2[0]);
            check("ė_2PN(C)", e_dot_2pn(e, eta, C), sp.edot2[1]);
            check("ė_3PN(P)", e_dot_3pn(x, e, eta, P, 1.0), sp.edot3[0]);
            check("ė_3PN(C)", e_dot_3pn(x, e, eta, C, 1.0), sp.edot3[1]);
            let eht = e_dot_hereditary_terms(x, e, eta, &EDotEnhancement::from_fits(e), 1.0);
            for (k, (&got, &want)) in eht.iter().zip(&sp.edot_ht).enumerate() {
                check(&format!("ė_HT[{k}]"), got, want);
            }
            check("M ė (P)", e_dot(x, e, eta, P, 1.0), sp.edot_total[0]);
            check("M ė (C)", e_dot(x, e, eta, C, 1.0), sp.edot_total[1]);
        }
    }

    /// Transcription check beyond the two spot points: machine-readable blocks
    /// (X0–X3, DX3, E0–E3, a₄ … a₆) evaluated with SymPy at 25 digits, at points of our choosing.
    #[test]
    fn sympy_evaluations_of_reference_blocks() {
        // (x, e, η): [X0, X1, X2, X3, DX3, E0, E1, E2_P, E2_C, E3_P, E3_C]
        let cases: [(f64, f64, f64, [f64; 11]); 2] = [
            (
                0.13,
                0.45,
                0.2,
                [
                    9.222189337529649,
                    3.1501516418356745,
                    -57.51728526366714,
                    4241.378942154987,
                    11.973999661353012,
                    -3.4702694744954257,
                    -0.7922908261263405,
                    24.733207058634253,
                    20.502352268568476,
                    -2436.8783863211324,
                    -2435.595165887517,
                ],
            ),
            (
                0.07,
                0.15,
                0.0826,
                [
                    1.223516305527318,
                    -2.473149759948128,
                    1.6012272286791398,
                    142.260397828974,
                    0.03340791368387275,
                    -0.26818455789578166,
                    0.38065807825041864,
                    0.6390891441960893,
                    0.585886693655421,
                    -69.97184971762539,
                    -69.81108371370838,
                ],
            ),
        ];
        for (x, e, eta, want) in cases {
            let got = [
                x_dot_0pn(e, eta),
                x_dot_1pn(e, eta),
                x_dot_2pn(e, eta),
                x_dot_3pn_seed(x, e, eta, 1.0),
                delta_x_dot_3pn(e, eta),
                e_dot_0pn(e, eta),
                e_dot_1pn(e, eta),
                e_dot_2pn(e, eta, P),
                e_dot_2pn(e, eta, C),
                e_dot_3pn(x, e, eta, P, 1.0),
                e_dot_3pn(x, e, eta, C, 1.0),
            ];
            for k in 0..11 {
                assert!(rel(got[k], want[k]) < 1e-12, "item {k} at ({x}, {e}, {eta}): {} vs {}", got[k], want[k]);
            }
        }
        // (x, η): [a₄, a_{9/2}, a₅, a_{11/2}, a₆]
        let a_cases: [(f64, f64, [f64; 5]); 3] = [
            (
                0.1,
                0.25,
                [61.79811688145826, 771.0883333165945, -331.1261873366736, 2432.5253336470614, 1282.8600196239524],
            ),
            (
                0.05,
                0.1,
                [102.9772957665929, 1135.3531007927743, 220.36743369247952, 2919.4475286053375, 9055.15485850601],
            ),
            (
                0.17,
                0.0826,
                [108.96087194232031, 1046.7192882648696, 417.5928921390441, 2890.635598931506, 9172.385852397918],
            ),
        ];
        for (x, eta, want) in a_cases {
            let got = a_coefficients_4_to_6pn(eta, x.ln());
            let split = SixPnCoefficients::new(eta);
            let lx = x.ln();
            for k in 0..5 {
                assert!(rel(got[k], want[k]) < 1e-12, "a[{k}] at ({x}, {eta}): {} vs {}", got[k], want[k]);
                let v = split.c[k][0] + lx * (split.c[k][1] + lx * split.c[k][2]);
                assert!(rel(v, want[k]) < 1e-12, "split a[{k}]: {v} vs {}", want[k]);
            }
            let direct =
                64.0 / 5.0 * eta * x.powi(5) * (0..5).map(|k| want[k] * x.powf(4.0 + 0.5 * k as f64)).sum::<f64>();
            assert!(rel(x_dot_4to6pn(x, eta), direct) < 1e-12);
        }
    }

    /// Brief item 1 / docs/equations.md §8 item 1: at e → 0, M ẋ (instantaneous + hereditary) is Huerta et al. 2017 Eq.
    /// `dxdtT4` (TaylorT4 3PN), plus def_35pn with 91495/1512, plus a₄ … a₆ for SixPn.
    #[test]
    fn x_dot_reduces_to_taylort4() {
        for &eta in &[0.25, 0.2, 0.0826, 0.01] {
            let t4_3 = TaylorT4Coefficients::new(eta, PnOrder::ThreePn);
            let t4_35 = TaylorT4Coefficients::new(eta, PnOrder::ThreePointFivePn);
            for &x in &[0.01, 0.05, 0.1, 0.17] {
                for &e in &[1e-6, 1e-9, 0.0] {
                    for variant in [C, P] {
                        // O(e²) corrections ≲ 30 e² relative.
                        let tol = 1e-13 + 50.0 * e * e;
                        let rr = RadiationReaction::new(eta, variant, QuasiCircularCorrections::ThreePointFivePn, 1.0);
                        let ecc = rr.x_dot_eccentric(x, e);
                        assert!(
                            rel(ecc, t4_3.dx_dt_geometric(x)) < tol,
                            "3PN η={eta} x={x} e={e}: {ecc} vs {}",
                            t4_3.dx_dt_geometric(x)
                        );
                        let t35 = rr.x_dot(x, e);
                        assert!(rel(t35, t4_35.dx_dt_geometric(x)) < tol, "3.5PN η={eta} x={x} e={e}");
                        let rr6 = RadiationReaction::new(eta, variant, QuasiCircularCorrections::SixPn, 1.0);
                        let want6 = t4_35.dx_dt_geometric(x) + x_dot_4to6pn(x, eta);
                        assert!(rel(rr6.x_dot(x, e), want6) < tol, "6PN η={eta} x={x} e={e}");
                    }
                }
            }
        }
        // A check value of the published formulas: x = 0.1, η = 0.25, e = 1e-5 → 3.65089842615e-5.
        let v =
            RadiationReaction::new(0.25, C, QuasiCircularCorrections::ThreePointFivePn, 1.0).x_dot_eccentric(0.1, 1e-5);
        assert!(rel(v, 3.65089842615e-5) < 1e-11, "{v}");
        let t4 = TaylorT4Coefficients::new(0.25, PnOrder::ThreePn).dx_dt_geometric(0.1);
        assert!(rel(t4, 3.65089842214e-5) < 1e-11, "{t4}");
    }

    /// A limit of the model: ė → 0 at e = 0, M ė/e → −(304/15)η x⁴; Peters–Mathews leading
    /// terms written independently (Peters 1964: ⟨ȧ⟩, ⟨ė⟩ with x = M/a at Newtonian order).
    #[test]
    fn e_dot_limits_and_peters_mathews() {
        for &eta in &[0.25, 0.1] {
            for variant in [C, P] {
                assert_eq!(e_dot(0.1, 0.0, eta, variant, 1.0), 0.0);
                let e = 1e-8;
                let r = e_dot_0pn(e, eta) / e;
                assert!(rel(r, -304.0 / 15.0 * eta) < 1e-14);
                // Full ė/e at small x is dominated by the 0PN term.
                let x = 1e-6;
                assert!(rel(e_dot(x, e, eta, variant, 1.0) / (e * x.powi(4)), -304.0 / 15.0 * eta) < 1e-4);
            }
            for &e in &[0.1, 0.4, 0.6] {
                let om: f64 = 1.0 - e * e;
                let peters_x = 64.0 / 5.0 * eta * (1.0 + 73.0 / 24.0 * e * e + 37.0 / 96.0 * e.powi(4)) / om.powf(3.5);
                let peters_e = -304.0 / 15.0 * eta * e * (1.0 + 121.0 / 304.0 * e * e) / om.powf(2.5);
                assert!(rel(x_dot_0pn(e, eta), peters_x) < 1e-14);
                assert!(rel(e_dot_0pn(e, eta), peters_e) < 1e-14);
            }
        }
    }

    /// A limit of the model: total M ẋ, M ė unchanged when x₀ changes (both variants).
    #[test]
    fn x0_cancels_in_the_rates() {
        for variant in [C, P] {
            for &(x, e, eta) in &[(0.1, 0.3, 0.25), (0.05, 0.5, 0.1), (0.15, 0.02, 0.2)] {
                let a = RadiationReaction::new(eta, variant, QuasiCircularCorrections::SixPn, 1.0);
                let b = RadiationReaction::new(eta, variant, QuasiCircularCorrections::SixPn, 7.3);
                assert!(rel(a.x_dot(x, e), b.x_dot(x, e)) < 1e-14, "ẋ {} {}", a.x_dot(x, e), b.x_dot(x, e));
                assert!(rel(a.e_dot(x, e), b.e_dot(x, e)) < 1e-14, "ė {} {}", a.e_dot(x, e), b.e_dot(x, e));
                // ... while the individual pieces do change.
                assert!(rel(x_dot_3pn(x, e, eta, variant, 1.0), x_dot_3pn(x, e, eta, variant, 7.3)) > 1e-3);
            }
        }
    }

    /// A limit of the model: d ln e/d ln x at e → 0 with the exact (circular) enhancement values,
    /// = −(19/12)[1 + f₁x + f_{3/2}x^{3/2} + f₂x² + f_{5/2}x^{5/2} + f₃x³], by power-series division
    /// of (ė/(e x⁴)) by (ẋ/x⁵) in √x, both variants, at η = 1/4, x = 0.1.
    #[test]
    fn d_ln_e_d_ln_x_coefficients() {
        let (eta, x) = (0.25_f64, 0.1_f64);
        let e = 1e-7;
        let pi = PI;
        let f = |variant: EdotVariant| -> [f64; 7] {
            let ex = EDotEnhancement::circular();
            let xx = XDotEnhancement::circular();
            let eht = e_dot_hereditary_terms(x, e, eta, &ex, 1.0);
            let xht = x_dot_hereditary_terms(x, e, eta, &xx, 1.0);
            let a = [
                e_dot_0pn(e, eta) / e,
                0.0,
                e_dot_1pn(e, eta) / e,
                eht[0] / (e * x.powf(5.5)),
                e_dot_2pn(e, eta, variant) / e,
                eht[1] / (e * x.powf(6.5)),
                e_dot_3pn(x, e, eta, variant, 1.0) / e + eht[2] / (e * x.powi(7)),
            ];
            let b = [
                x_dot_0pn(e, eta),
                0.0,
                x_dot_1pn(e, eta),
                xht[0] / x.powf(6.5),
                x_dot_2pn(e, eta),
                xht[1] / x.powf(7.5),
                x_dot_3pn(x, e, eta, variant, 1.0) + xht[2] / x.powi(8),
            ];
            let mut c = [0.0; 7];
            for k in 0..7 {
                let mut s = a[k];
                for j in 1..=k {
                    s -= b[j] * c[k - j];
                }
                c[k] = s / b[0];
            }
            let mut out = [0.0; 7];
            for k in 0..7 {
                out[k] = c[k] / c[0];
            }
            out[0] = c[0];
            out
        };
        let fc = f(C);
        let fp = f(P);
        assert!(rel(fc[0], -19.0 / 12.0) < 1e-13);
        let f1 = 2833.0 / 3192.0 - 197.0 / 114.0 * eta;
        let f32 = 377.0 * pi / 152.0;
        let f52 = -253409.0 * pi / 51072.0 - 133157.0 / 12768.0 * pi * eta;
        let f3c = 27226918334431.0 / 178380195840.0 - 3317.0 / 133.0 * EULER_GAMMA - 67.0 / 38.0 * pi * pi
            + 4601.0 / 105.0 * LN_2
            - 234009.0 / 5320.0 * 3.0_f64.ln()
            - 3317.0 / 266.0 * (16.0 * x).ln()
            - 26105879.0 / 3386880.0 * eta
            - 3977.0 / 1216.0 * pi * pi * eta
            + 58057.0 / 153216.0 * eta * eta
            - 25.0 / 608.0 * eta * eta * eta;
        for (name, got, want) in [
            ("f1 C", fc[2], f1),
            ("f1 P", fp[2], f1),
            ("f3/2 C", fc[3], f32),
            ("f3/2 P", fp[3], f32),
            ("f2 C", fc[4], -1.50555538980),
            ("f2 P", fp[4], -1.85095012664),
            ("f2 C closed", fc[4], -1392851.0 / 508032.0 + 32537.0 / 6384.0 * eta - 833.0 / 1368.0 * eta * eta),
            ("f2 P closed", fp[4], -27099209.0 / 9652608.0 + 25397.0 / 6384.0 * eta - 833.0 / 1368.0 * eta * eta),
            ("f5/2 C", fc[5], f52),
            ("f5/2 P", fp[5], f52),
            ("f3 C", fc[6], 87.0509899280),
            ("f3 C closed", fc[6], f3c),
            ("f3 P", fp[6], 88.0637297539),
        ] {
            let r = rel(got, want);
            eprintln!("§6.3 {name}: {got:.12} vs {want:.12} (rel {r:.1e})");
            assert!(r < 2e-11, "{name}: {got} vs {want}");
        }
        assert_eq!(fc[1], 0.0);
    }
}
