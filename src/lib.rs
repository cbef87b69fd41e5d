// `!(x > 0.0)` is deliberate throughout: unlike `x <= 0.0` it also rejects NaN ("never NaN").
#![allow(clippy::neg_cmp_op_on_partial_ord)]

//! fitfactor: fitting factors of eccentric compact-binary signals (the ax model of Huerta et al.
//! 2017) against quasi-circular, aligned-spin template banks.
//!
//! Data flows one way: parameters → [`waveform`] → [`filter`] (with a [`psd`]) → campaign → report.

pub mod bank;
pub mod calibration;
pub mod campaign;
pub mod constants;
pub mod detector;
pub mod error;
pub mod filter;
pub mod injection;
pub mod input;
pub mod io;
pub mod numerics;
pub mod platform;
pub mod progress;
pub mod psd;
pub mod report;
pub mod rng;
pub mod series;
pub mod waveform;

pub use error::{Bound, DetectorError, FilterError, FormatError, PsdError, WaveformError};
pub use input::InputError;
