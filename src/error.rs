//! Library error types. Every fault a user can trigger is a typed variant that says which limit was
//! crossed and by how much; the CLI wraps them with `anyhow` context.

use thiserror::Error;

/// Faults of frequency- and time-series handling and of the matched filter.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum FilterError {
    #[error("frequency spacings differ: {a_hz} Hz vs {b_hz} Hz")]
    DeltaFMismatch { a_hz: f64, b_hz: f64 },
    #[error("series lengths differ: {a} vs {b} frequency bins")]
    LengthMismatch { a: usize, b: usize },
    #[error("f_lower = {f_lower_hz} Hz must be below f_upper = {f_upper_hz} Hz")]
    EmptyBand { f_lower_hz: f64, f_upper_hz: f64 },
    #[error("f_upper = {f_upper_hz} Hz lies above the last frequency bin {f_max_hz} Hz of the series")]
    BandAboveNyquist { f_upper_hz: f64, f_max_hz: f64 },
    #[error("f_lower = {f_lower_hz} Hz is negative")]
    NegativeFrequency { f_lower_hz: f64 },
    #[error("delta_f = {delta_f_hz} Hz must be positive and finite")]
    BadDeltaF { delta_f_hz: f64 },
    #[error("{which} has zero norm in the band [{f_lower_hz}, {f_upper_hz}) Hz")]
    ZeroNorm { which: &'static str, f_lower_hz: f64, f_upper_hz: f64 },
    #[error("{which} contains a non-finite value at index {index}")]
    NonFinite { which: &'static str, index: usize },
    #[error("delta_t = {delta_t_s} s must be positive and finite")]
    BadDeltaT { delta_t_s: f64 },
    #[error("sample spacings differ: {a_s} s vs {b_s} s")]
    DeltaTMismatch { a_s: f64, b_s: f64 },
    #[error("time series is empty")]
    EmptySeries,
    #[error("FFT length {n_fft} is shorter than the time series ({n_samples} samples)")]
    FftTooShort { n_fft: usize, n_samples: usize },
    #[error("PSD: {0}")]
    Psd(#[from] PsdError),
    #[error("relative binning: {0}")]
    RelativeBinning(String),
}

/// Faults of PSD models and PSD/ASD files.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum PsdError {
    #[error("{source_name}, line {line}: {message}")]
    Malformed { source_name: String, line: usize, message: String },
    #[error("{source_name}: no data rows")]
    Empty { source_name: String },
    #[error("{source_name} covers [{f_min_hz}, {f_max_hz}] Hz, which does not contain the requested [{f_lower_hz}, {f_upper_hz}] Hz")]
    RangeNotCovered { source_name: String, f_min_hz: f64, f_max_hz: f64, f_lower_hz: f64, f_upper_hz: f64 },
    #[error("{model} is defined only for f > {f_min_hz} Hz, asked at {f_hz} Hz")]
    BelowModelRange { model: String, f_min_hz: f64, f_hz: f64 },
    /// A model name fitfactor does not know; the second field says where the known names are.
    #[error("unknown PSD model '{0}' ({1})")]
    UnknownModel(String, String),
    /// A model whose value is not a positive finite number at a frequency inside its range (e.g.
    /// an analytic formula that underflows far from the band it describes).
    #[error("{source_name} gives S_n = {value:e} 1/Hz at {f_hz} Hz, not a positive finite number")]
    NotPositive { source_name: String, f_hz: f64, value: f64 },
    #[error("cannot read {path}: {message}")]
    Io { path: String, message: String },
}

/// Which side of a validity limit a parameter fell on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Bound {
    Below,
    Above,
}

impl std::fmt::Display for Bound {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Bound::Below => "below the minimum",
            Bound::Above => "above the maximum",
        })
    }
}

/// Faults of waveform generation: a parameter outside a model's validity range, or a numerical
/// failure. `OutOfRange` says which limit and by how much, so a campaign can record
/// "skipped: eccentricity 0.07 at attachment, 0.02 above the maximum 0.05".
#[derive(Debug, Error, Clone, PartialEq)]
pub enum WaveformError {
    #[error("{}", out_of_range_message(.model, .parameter, *.value, *.limit, *.bound))]
    OutOfRange { model: &'static str, parameter: &'static str, value: f64, limit: f64, bound: Bound },
    #[error("{model}: {message}")]
    Invalid { model: &'static str, message: String },
    #[error("{model}: numerical failure: {message}")]
    Numerical { model: &'static str, message: String },
    #[error("{model}: the dependency waveformrs failed: {message}")]
    Backend { model: &'static str, message: String },
    #[error(transparent)]
    Filter(#[from] FilterError),
    #[error(transparent)]
    Input(#[from] crate::input::InputError),
}

/// "{model}: {parameter} = {value} is {bound} {limit} (by {excess})": the message of a parameter
/// outside a model's validity range (also of a scan's skip reason that records one).
pub fn out_of_range_message(model: &str, parameter: &str, value: f64, limit: f64, bound: Bound) -> String {
    format!("{model}: {parameter} = {value} is {bound} {limit} (by {})", (value - limit).abs())
}

impl WaveformError {
    /// Check `value >= limit` (or `value > limit` when `strict`), else `OutOfRange { bound: Below }`.
    pub fn check_min(
        model: &'static str,
        parameter: &'static str,
        value: f64,
        limit: f64,
        strict: bool,
    ) -> Result<(), Self> {
        let ok = if strict { value > limit } else { value >= limit };
        if ok && value.is_finite() {
            Ok(())
        } else {
            Err(WaveformError::OutOfRange { model, parameter, value, limit, bound: Bound::Below })
        }
    }

    /// Check `value <= limit` (or `value < limit` when `strict`), else `OutOfRange { bound: Above }`.
    pub fn check_max(
        model: &'static str,
        parameter: &'static str,
        value: f64,
        limit: f64,
        strict: bool,
    ) -> Result<(), Self> {
        let ok = if strict { value < limit } else { value <= limit };
        if ok && value.is_finite() {
            Ok(())
        } else {
            Err(WaveformError::OutOfRange { model, parameter, value, limit, bound: Bound::Above })
        }
    }
}

/// Faults of the file formats (text tables, native bincode files).
#[derive(Debug, Error)]
pub enum FormatError {
    #[error("{path}: {source}")]
    Io { path: String, source: std::io::Error },
    #[error("{path}, line {line}: {message}")]
    Malformed { path: String, line: usize, message: String },
    #[error("{path}: {message}")]
    Invalid { path: String, message: String },
}

/// Faults of the detector model: sky projection, sidereal time, detector names.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum DetectorError {
    #[error("unknown detector '{name}' (accepted: {accepted})")]
    UnknownDetector { name: String, accepted: &'static str },
    #[error("GPS time {gps_s} s lies before the start of LAL's leap-second table (GPS {first_gps_s} s, 1980-Jan-01)")]
    BeforeLeapSecondTable { gps_s: f64, first_gps_s: i64 },
    #[error("GPS time {gps_s} s is outside the range of a LIGOTimeGPS (32-bit signed seconds)")]
    GpsOutOfRange { gps_s: f64 },
    #[error("h+ has {n_plus} samples but hx has {n_cross}")]
    PolarizationLengthMismatch { n_plus: usize, n_cross: usize },
    #[error("{which} is empty")]
    EmptySeries { which: &'static str },
    #[error("{which} contains a non-finite value at index {index}")]
    NonFinite { which: &'static str, index: usize },
    #[error("delta_t = {delta_t_s} s must be positive and finite")]
    BadDeltaT { delta_t_s: f64 },
    #[error("sample spacings differ: the signal's {signal_s} s vs the target's {target_s} s (resampling is not implemented)")]
    DeltaTMismatch { signal_s: f64, target_s: f64 },
    #[error("{which} = {value} rad is not finite")]
    NonFiniteAngle { which: &'static str, value: f64 },
    #[error("series of {n_samples} samples is too long for the projection (limit {limit})")]
    SeriesTooLong { n_samples: usize, limit: usize },
}
