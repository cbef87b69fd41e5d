//! GPS times held as LAL holds them (`LIGOTimeGPS`: integer seconds and nanoseconds), with LAL's
//! arithmetic, so that every rounding to the nanosecond happens where LAL's does.
//!
//! The semantics are those of LAL's `XLALTime.c`: `XLALGPSSetREAL8` (floor the seconds, round the
//! remainder to the nearest nanosecond, ties to even), `XLALGPSGetREAL8`, `XLALGPSAdd` (the
//! offset is itself converted with `XLALGPSSetREAL8` before an exact integer sum),
//! `XLALGPSDiff` and `XLALGPSModf`. The seconds/nanoseconds split is `XLALINT8NSToGPS`'s: both
//! parts carry the sign of the time (−0.25 s is 0 s and −250000000 ns).

use crate::error::DetectorError;

const BILLION: i64 = 1_000_000_000;

/// A GPS time to the nanosecond (LAL's `LIGOTimeGPS`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize)]
pub struct GpsTime {
    /// Nanoseconds since the GPS epoch (1980-01-06 00:00:00 UTC).
    ns: i64,
}

impl GpsTime {
    /// Integer GPS seconds and nanoseconds (normalised as `XLALGPSSet`).
    pub fn new(gps_seconds: i32, gps_nanoseconds: i64) -> Result<Self, DetectorError> {
        Self::from_ns(BILLION * gps_seconds as i64 + gps_nanoseconds)
    }

    /// Nanoseconds since the GPS epoch; an error outside the 32-bit seconds range of LAL.
    pub fn from_ns(ns: i64) -> Result<Self, DetectorError> {
        let s = ns / BILLION;
        if s < i32::MIN as i64 || s > i32::MAX as i64 {
            return Err(DetectorError::GpsOutOfRange { gps_s: ns as f64 / 1e9 });
        }
        Ok(Self { ns })
    }

    /// `XLALGPSSetREAL8`: seconds = ⌊t⌋, nanoseconds = nearbyint((t − ⌊t⌋)·10⁹).
    pub fn from_seconds(t_s: f64) -> Result<Self, DetectorError> {
        if !t_s.is_finite() || t_s.abs() > i32::MAX as f64 {
            return Err(DetectorError::GpsOutOfRange { gps_s: t_s });
        }
        let sec = t_s.floor();
        let nan = ((t_s - sec) * 1e9).round_ties_even();
        Self::from_ns(BILLION * sec as i64 + nan as i64)
    }

    /// Integer seconds of LAL's split (truncated toward zero).
    pub fn gps_seconds(self) -> i64 {
        self.ns / BILLION
    }

    /// Nanoseconds of LAL's split (same sign as the time).
    pub fn gps_nanoseconds(self) -> i64 {
        self.ns % BILLION
    }

    /// Nanoseconds since the GPS epoch.
    pub fn as_ns(self) -> i64 {
        self.ns
    }

    /// `XLALGPSGetREAL8`: seconds + nanoseconds/10⁹ as one f64.
    pub fn to_seconds(self) -> f64 {
        self.gps_seconds() as f64 + self.gps_nanoseconds() as f64 / 1e9
    }

    /// `XLALGPSAdd`: this time plus `dt_s`, the offset rounded to the nanosecond first.
    pub fn add_seconds(self, dt_s: f64) -> Result<Self, DetectorError> {
        let dt = Self::from_seconds(dt_s)?;
        Self::from_ns(self.ns + dt.ns)
    }

    /// `XLALGPSDiff`: self − other in seconds, (seconds difference) + (nanoseconds difference)/10⁹.
    pub fn diff_s(self, other: Self) -> f64 {
        let hi = (self.gps_seconds() - other.gps_seconds()) as f64;
        let lo = (self.gps_nanoseconds() - other.gps_nanoseconds()) as f64;
        hi + lo / 1e9
    }

    /// `XLALGPSModf`: (integral seconds, fractional seconds), both with the sign of the time.
    pub fn modf(self) -> (f64, f64) {
        let ns = self.ns;
        let ipart = if ns < 0 { -((-ns) as f64 / 1e9).floor() } else { (ns as f64 / 1e9).floor() };
        let rem = ns - (ipart as i64) * BILLION;
        (ipart, rem as f64 / 1e9)
    }

    /// The round trip through one f64 that PyCBC 2.11 makes whenever it stores an epoch
    /// (`TimeSeries._epoch` is a float64; `TimeSeries.lal()` converts back with
    /// `LIGOTimeGPS(float)`): `XLALGPSSetREAL8(XLALGPSGetREAL8(t))`. At GPS ~10⁹ s this rounds
    /// to ~10⁻⁷ s.
    pub fn through_f64(self) -> Result<Self, DetectorError> {
        Self::from_seconds(self.to_seconds())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lal_split_and_rounding() {
        let t = GpsTime::from_seconds(-0.98681640625).unwrap();
        // 0.25 ns ties: nearbyint rounds the remainder (0.01318359375 s · 1e9 = 13183593.75) up
        assert_eq!((t.gps_seconds(), t.gps_nanoseconds()), (0, -986816406));
        assert_eq!(t.to_seconds(), -0.986816406);
        let u = GpsTime::new(1187008874, 146389).unwrap();
        assert_eq!(u.add_seconds(0.5).unwrap().as_ns(), 1_187_008_874_500_146_389);
        assert_eq!(u.diff_s(GpsTime::new(1187008874, 0).unwrap()), 146389e-9);
        let (i, f) = GpsTime::new(-3, -900_000_000).unwrap().modf();
        assert_eq!((i, f), (-3.0, -0.9));
        assert!(GpsTime::from_seconds(f64::NAN).is_err());
        assert!(GpsTime::from_seconds(3e9).is_err());
    }
}
