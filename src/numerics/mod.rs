//! The numerical methods the models and the filter use, each in one place with tests against
//! textbook problems: ODE integration ([`ode`]: DOPRI5 with dense output, RK4), quadrature
//! ([`quadrature`]), optimisation ([`optimise`]: Brent, Nelder–Mead), sin/cos of many angles
//! ([`trig`]), arithmetic on one f64 or four lanes ([`lanes`]) and the run-time AVX2 dispatch of
//! vectorised kernels ([`simd`]), the sine integral ([`special`]) and cached-kernel interpolation
//! ([`interp`]). Physics lives in [`crate::waveform`]; nothing here knows about it.

pub mod interp;
pub mod lanes;
pub mod ode;
pub mod optimise;
pub mod quadrature;
pub mod simd;
pub mod special;
pub mod trig;
