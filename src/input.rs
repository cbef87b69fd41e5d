//! The one validation layer for what users hand fitfactor: option values, file fields and sizes.
//! Every check returns an [`InputError`] that names the quantity, its value and the limit, so a run
//! is refused before any work starts instead of hanging, aborting on memory, or writing nonsense.
//!
//! - [`finite`], [`positive`], [`at_least`], [`at_most`], [`below`], [`ordered`]: ranges of values.
//! - [`check_memory`]: a count times a size against the memory the machine has, said up front.
//! - [`check_threads`]: a worker-thread count against the machine's cores.

use crate::error::Bound;

/// A refused input: which quantity, its value, and the limit it crossed.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum InputError {
    #[error("{name} = {value} is not a finite number")]
    NonFinite { name: String, value: f64 },
    #[error("{name} = {} is {bound} {}", number(*value), number(*limit))]
    OutOfRange { name: String, value: f64, limit: f64, bound: Bound },
    #[error("{min_name} = {} is above {max_name} = {}: the range is empty", number(*min), number(*max))]
    EmptyRange { min_name: String, min: f64, max_name: String, max: f64 },
    #[error(
        "{what} would need {need_gib:.1} GiB ({count} × {bytes_each} bytes), more than the {available_gib:.1} GiB \
         of memory this machine has{hint}"
    )]
    TooLarge { what: String, count: u128, bytes_each: u64, need_gib: f64, available_gib: f64, hint: String },
    #[error("{name} = {value}: {message}")]
    Invalid { name: String, value: String, message: String },
    /// Where the refused value stands (an injection's index, a file and line).
    #[error("{place}: {inner}")]
    At { place: String, inner: Box<InputError> },
}

impl InputError {
    /// A refusal with a free-form reason (`value` is shown as given).
    pub fn invalid(name: impl Into<String>, value: impl std::fmt::Display, message: impl Into<String>) -> Self {
        Self::Invalid { name: name.into(), value: value.to_string(), message: message.into() }
    }

    /// The same refusal, located (`place`: e.g. "injection 3").
    pub fn at(self, place: impl Into<String>) -> Self {
        Self::At { place: place.into(), inner: Box::new(self) }
    }
}

/// `value` is finite.
pub fn finite(name: &str, value: f64) -> Result<f64, InputError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(InputError::NonFinite { name: name.into(), value })
    }
}

/// `value` is finite and > 0.
pub fn positive(name: &str, value: f64) -> Result<f64, InputError> {
    finite(name, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(InputError::Invalid { name: name.into(), value: number(value), message: "must be positive".into() })
    }
}

/// A number as a message shows it: plain for ordinary magnitudes, in exponent form for very large
/// or very small ones (1e300, not 301 digits).
pub fn number(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || (1e-4..1e9).contains(&a) || !x.is_finite() {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// `value` is finite and ≥ `limit`.
pub fn at_least(name: &str, value: f64, limit: f64) -> Result<f64, InputError> {
    finite(name, value)?;
    if value >= limit {
        Ok(value)
    } else {
        Err(InputError::OutOfRange { name: name.into(), value, limit, bound: Bound::Below })
    }
}

/// `value` is finite and ≤ `limit`.
pub fn at_most(name: &str, value: f64, limit: f64) -> Result<f64, InputError> {
    finite(name, value)?;
    if value <= limit {
        Ok(value)
    } else {
        Err(InputError::OutOfRange { name: name.into(), value, limit, bound: Bound::Above })
    }
}

/// `value` is finite and < `limit` (strictly); `limit_name` says what the limit is.
pub fn below(name: &str, value: f64, limit_name: &str, limit: f64) -> Result<f64, InputError> {
    finite(name, value)?;
    if value < limit {
        Ok(value)
    } else {
        Err(InputError::Invalid {
            name: name.into(),
            value: number(value),
            message: format!("must be below {limit_name} = {}", number(limit)),
        })
    }
}

/// `value` is finite and in [`min`, `max`].
pub fn in_range(name: &str, value: f64, min: f64, max: f64) -> Result<f64, InputError> {
    at_least(name, value, min)?;
    at_most(name, value, max)
}

/// A range given as two options: both finite and `min ≤ max`.
pub fn ordered(min_name: &str, min: f64, max_name: &str, max: f64) -> Result<(), InputError> {
    finite(min_name, min)?;
    finite(max_name, max)?;
    if min <= max {
        Ok(())
    } else {
        Err(InputError::EmptyRange { min_name: min_name.into(), min, max_name: max_name.into(), max })
    }
}

/// The memory a run may plan to use, in bytes: the machine's physical memory (`MemTotal`, Linux;
/// else 8 GiB). A run that would need more is refused before it allocates. Total rather than
/// currently free memory, so that the same input is refused or accepted whatever else the machine
/// is doing at that moment (a scan checks each new analysis grid).
/// Read once per process (a scan checks every new analysis grid against it).
pub fn available_memory_bytes() -> u64 {
    static BYTES: std::sync::OnceLock<u64> = std::sync::OnceLock::new();
    *BYTES.get_or_init(|| {
        std::fs::read_to_string("/proc/meminfo")
            .ok()
            .and_then(|text| {
                text.lines().find_map(|l| {
                    let rest = l.strip_prefix("MemTotal:")?;
                    rest.trim().trim_end_matches("kB").trim().parse::<u64>().ok().map(|kib| kib * 1024)
                })
            })
            .unwrap_or(8 << 30)
    })
}

/// Refuse `count` items of `bytes_each` bytes (`what`, e.g. "the injection set") when together they
/// exceed the available memory; `hint` says how to make it smaller (e.g. "; raise --delta-f").
/// `what` is formatted only when the check fails (`format_args!` costs nothing in a loop).
pub fn check_memory(what: impl std::fmt::Display, count: u128, bytes_each: u64, hint: &str) -> Result<(), InputError> {
    check_memory_against(what, count, bytes_each, hint, available_memory_bytes())
}

/// [`check_memory`] against a given budget in bytes.
pub fn check_memory_against(
    what: impl std::fmt::Display,
    count: u128,
    bytes_each: u64,
    hint: &str,
    available: u64,
) -> Result<(), InputError> {
    let need = count.saturating_mul(bytes_each as u128);
    if need <= available as u128 {
        return Ok(());
    }
    let gib = |b: u128| b as f64 / (1u64 << 30) as f64;
    Err(InputError::TooLarge {
        what: what.to_string(),
        count,
        bytes_each,
        need_gib: gib(need),
        available_gib: gib(available as u128),
        hint: hint.into(),
    })
}

/// Most worker threads a run may start: four per core (more only adds scheduling overhead; a
/// mistyped count must not start thousands of threads).
pub fn max_threads() -> usize {
    4 * std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// A `--threads` value: at least 1, at most [`max_threads`].
pub fn check_threads(threads: usize) -> Result<usize, InputError> {
    let max = max_threads();
    if threads == 0 {
        return Err(InputError::OutOfRange { name: "threads".into(), value: 0.0, limit: 1.0, bound: Bound::Below });
    }
    if threads > max {
        return Err(InputError::Invalid {
            name: "threads".into(),
            value: threads.to_string(),
            message: format!("at most {max} (four per core of this machine)"),
        });
    }
    Ok(threads)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_name_the_value_and_the_limit() {
        assert_eq!(positive("f_lower", 15.0), Ok(15.0));
        let e = positive("f_lower", -1.0).unwrap_err().to_string();
        assert!(e.contains("f_lower = -1") && e.contains("must be positive"), "{e}");
        assert!(finite("x", f64::NAN).unwrap_err().to_string().contains("not a finite"));
        assert!(at_most("e", 1.5, 1.0).unwrap_err().to_string().contains("above the maximum 1"));
        assert!(below("e", 1.0, "one", 1.0).is_err() && below("e", 0.99, "one", 1.0).is_ok());
        assert!(positive("delta_f", 0.0).unwrap_err().to_string().contains("must be positive"));
        assert_eq!(number(1e300), "1e300");
        assert_eq!(number(0.25), "0.25");
        let e = ordered("mass1_min", 10.0, "mass1_max", 5.0).unwrap_err().to_string();
        assert!(e.contains("mass1_min = 10") && e.contains("mass1_max = 5"), "{e}");
        assert!(ordered("a", 1.0, "b", f64::INFINITY).is_err());
    }

    #[test]
    fn memory_checks_say_how_much() {
        assert!(check_memory_against("x", 10, 8, "", 1000).is_ok());
        let e = check_memory_against("the set", 1 << 40, 88, "; lower --n", 1 << 30).unwrap_err().to_string();
        assert!(
            e.contains("the set would need") && e.contains("× 88 bytes") && e.contains("1.0 GiB") && e.contains("--n"),
            "{e}"
        );
        assert!(check_memory_against("x", u128::MAX, u64::MAX, "", 1).is_err(), "no overflow");
    }

    #[test]
    fn thread_counts_are_bounded() {
        assert!(check_threads(0).is_err());
        assert_eq!(check_threads(1), Ok(1));
        assert!(check_threads(max_threads() + 1).unwrap_err().to_string().contains("four per core"));
    }
}
