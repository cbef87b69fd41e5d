//! Physical constants, bit-for-bit the values of the lal 8.0.1.1 build (PyPI `lalsuite` 8.0.2).
//!
//! Source: LAL's `LALConstants.h` (LALSuite; CODATA 2018 and IAU 2015 values).
//! Every constant carries its unit in its doc comment. Models work in geometric units (G = c = 1,
//! total mass M = 1); these constants convert at the edges.

/// GM☉/c³ in seconds (`LAL_MTSUN_SI`).
pub const MTSUN_SI: f64 = 4.925490947641267e-06;
/// GM☉/c² in metres (`LAL_MRSUN_SI`).
pub const MRSUN_SI: f64 = 1476.6250380501247;
/// Solar mass in kg (`LAL_MSUN_SI`).
pub const MSUN_SI: f64 = 1.9884098706980507e+30;
/// Parsec in metres (`LAL_PC_SI`).
pub const PC_SI: f64 = 3.085677581491367e+16;
/// Megaparsec in metres.
pub const MPC_SI: f64 = 1e6 * PC_SI;
/// Euler–Mascheroni constant γ (`LAL_GAMMA`).
pub const EULER_GAMMA: f64 = 0.5772156649015329;
/// Newton's constant in m³ kg⁻¹ s⁻² (`LAL_G_SI`).
pub const G_SI: f64 = 6.6743e-11;
/// Speed of light in m/s (`LAL_C_SI`).
pub const C_SI: f64 = 299792458.0;
/// Reduced Planck constant in J s (`LAL_HBAR_SI`).
pub const HBAR_SI: f64 = 1.0545718176461565e-34;
/// Boltzmann constant in J/K (`LAL_K_SI`).
pub const K_SI: f64 = 1.380649e-23;
