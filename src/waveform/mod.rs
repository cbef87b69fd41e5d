//! Waveform models: parameters → polarisations.
//!
//! - [`taylort4`]: TaylorT4 3.5PN, non-spinning, time domain (in-house; the ax model's e → 0 reference).
pub mod taylort4;
