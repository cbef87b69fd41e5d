//! The eccentric IMR "ax" model of Huerta et al. 2017 (arXiv:1609.05933, PRD 95, 024038), with
//! the equations the paper only cites taken from their published sources ("the reference" in these
//! docs): the 3PN quasi-Keplerian orbit of Memmesheimer, Gopakumar & Schäfer 2004
//! (gr-qc/0407049) and Königsdörffer & Gopakumar 2006 (gr-qc/0603056); ẋ and ė with hereditary
//! terms at 3PN of Arun, Blanchet, Iyer & Sinha 2009 (PRD 80, 124018, arXiv:0908.3854) and Hinder
//! et al. 2010 (PRD 82, 024033, arXiv:0806.1037); the e → 0 checks against TaylorF2Ecc (Moore, Favata, Arun & Mishra 2016,
//! arXiv:1605.00304). Where the paper's printed equations disagree with those sources (typos), the
//! sources win, and the code says so at the formula.
//!
//! Inspiral (this module's files):
//! - [`orbit`]: the conservative 3PN quasi-Keplerian orbit in MH coordinates — Mn(x, e), the 3PN
//!   Kepler equation and its solver, r(u), M φ̇(u), dr/dt, e_φ and the true anomaly;
//! - [`kepler`]: the solvers of the 3PN Kepler equation (one sample, and four at a time);
//! - [`radiation`]: M ẋ (0–3PN instantaneous + hereditary, the quasi-circular 3.5PN term and the
//!   4–6PN terms) and M ė (0–3PN + hereditary), with the two ė variants of docs/equations.md §8.2–3.5;
//! - [`enhancement`]: the eccentricity enhancement functions of the hereditary terms (paper's fits and
//!   the Bessel-series definitions of φ, φ̃);
//! - [`inspiral`]: the parameters, their validity limits and the evolution of (x, e, l, λ) from
//!   f_ecc to f_lower and on to the end (t = 0 at f_lower, the paper's convention);
//! - `sampling`: the samples of that evolution, each with its Kepler solve, and the polarisations
//!   h₊, h×.
//!
//! Formulas the paper does not print carry labels `eq:…` in these files; docs/equations.md §11
//! lists each with its published source.
//!
//! Units: geometric (G = c = M = 1) inside; M☉, Hz, s, Mpc and rad at the edges (in field names).
//!
//! Typos of the paper fixed here (docs/equations.md §8): the η in the x² e⁴ term of Eq. `xhi_of_n`; the
//! sign of the 1PN term of Eq. `ldot` (−3x); 91945 → 91495 in Eq. `def_35pn`; the paper's ẋ_3PN
//! carries the gauge inconsistency Δ₃ of docs/equations.md §8.2 (kept in [`EdotVariant::Published`],
//! removed in the default [`EdotVariant::Corrected`]).
pub mod attach;
pub mod enhancement;
pub mod imr;
pub mod inspiral;
pub mod kepler;
pub mod maps;
pub mod merger;
pub mod orbit;
pub mod radiation;
mod sampling;

pub use inspiral::{
    ax_inspiral, isco_frequency_hz, x_of_frequency, AxInspiral, AxParams, AxSample, AxStep, StopReason,
};
pub use kepler::KeplerPoint;
pub use orbit::{
    beta_phi, dl_du, dr_du, e_phi, kepler_l, kepler_u, mn, phi_dot, r_dot, separation, true_anomaly, v_minus_u,
    EtaOrbit, OrbitCoefficients,
};
pub use radiation::{e_dot, x_dot, EdotVariant, QuasiCircularCorrections, RadiationReaction};
