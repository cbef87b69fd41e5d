//! fitfactor: fitting factors of eccentric compact-binary signals (the ax model of Huerta et al.
//! 2017) against quasi-circular, aligned-spin template banks.
//!
//! Data flows one way: parameters → [`waveform`] → [`filter`] (with a [`psd`]) → campaign → report.

pub mod constants;
pub mod detector;
pub mod error;
pub mod filter;
pub mod psd;
pub mod series;
pub mod waveform;

pub use error::{Bound, FilterError, PsdError, WaveformError};
