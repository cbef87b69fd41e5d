//! Waveform models: parameters → polarisations.
//!
//! - [`ax`]: the eccentric IMR "ax" model of Huerta et al. 2017 (3PN eccentric inspiral with
//!   hereditary terms and quasi-circular 3.5PN/6PN add-ons; time domain, in-house).
//! - [`axphenomd`]: axPhenomD, the ax inspiral (completed quasi-circular terms) joined to IMRPhenomD's
//!   merger-ringdown; its e₀ → 0 limit is IMRPhenomD.
//! - [`params`]: binary parameters in LAL/PyCBC names and units, approximant names, derived masses
//!   and spins (χ_eff, Huerta et al. 2017's reduced spin).
//! - [`quasicircular`]: IMRPhenomD, IMRPhenomXAS and TaylorF2 (frequency domain, aligned spins) from
//!   the waveformrs crate, on the matched filter's grid, with LAL's `ChooseFDWaveform` values.
//! - [`td_from_fd`]: frequency-domain models in the time domain, conditioned as LAL's `SimInspiralTDFromFD`.
//! - [`taylort4`]: TaylorT4 3.5PN, non-spinning, time domain (in-house; the ax model's e → 0 reference).
pub mod ax;
pub mod axphenomd;
pub mod conditioning;
pub mod params;
pub mod quasicircular;
pub mod taylort4;
pub mod td_from_fd;

pub use params::{chi_eff_mass_weighted, chi_pn, Approximant, BinaryParams};
