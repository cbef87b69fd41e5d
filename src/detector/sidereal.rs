//! Greenwich mean sidereal time of a GPS time, as LAL's `XLALGreenwichMeanSiderealTime`
//! (lal/lib/date/XLALSiderealTime.c) computes it.
//!
//! GPS → UTC with LAL's leap-second table (lal/lib/date/XLALLeapSeconds.h, through the
//! 2017-Jan-01 leap second), UTC → Julian day with the short Fliegel–Van Flandern formula of
//! `XLALConvertCivilTimeToJD` (valid after 1900 March), then the IAU 1982 GMST polynomial
//! (Aoki et al. 1982, A&A 105, 359; as in NOVAS-C `sidereal_time`):
//!
//! GMST [s] = 67310.54841 + (876600 h + 8640184.812866 s) T + 0.093104 T² − 6.2·10⁻⁶ T³,
//!
//! T the Julian centuries of UT since J2000.0 (JD 2451545.0), split as LAL splits it into the
//! integer-second part and the nanoseconds. Radians: GMST · π/43200. UTC stands in for UT1
//! (LAL's approximation, good to 0.9 s), and the result is not reduced modulo 2π.

use crate::error::DetectorError;

use super::gps::GpsTime;

/// LAL's leap-second table: (GPS second at which TAI − UTC takes the value, TAI − UTC in s).
/// The first row is the 1980-Jan-01 entry of XLALLeapSeconds.h.
const LEAPS: [(i64, i64); 19] = [
    (-43200, 19),     // 1980-Jan-01
    (46828800, 20),   // 1981-Jul-01
    (78364801, 21),   // 1982-Jul-01
    (109900802, 22),  // 1983-Jul-01
    (173059203, 23),  // 1985-Jul-01
    (252028804, 24),  // 1988-Jan-01
    (315187205, 25),  // 1990-Jan-01
    (346723206, 26),  // 1991-Jan-01
    (393984007, 27),  // 1992-Jul-01
    (425520008, 28),  // 1993-Jul-01
    (457056009, 29),  // 1994-Jul-01
    (504489610, 30),  // 1996-Jan-01
    (551750411, 31),  // 1997-Jul-01
    (599184012, 32),  // 1999-Jan-01
    (820108813, 33),  // 2006-Jan-01
    (914803214, 34),  // 2009-Jan-01
    (1025136015, 35), // 2012-Jul-01
    (1119744016, 36), // 2015-Jul-01
    (1167264017, 37), // 2017-Jan-01
];

/// TAI − UTC at the GPS epoch (LAL's `XLAL_EPOCH_GPS_TAI_UTC`).
const EPOCH_GPS_TAI_UTC: i64 = 19;
/// Unix time of the GPS epoch (LAL's `XLAL_EPOCH_UNIX_GPS`).
const EPOCH_UNIX_GPS: i64 = 315964800;
/// Julian day of J2000.0 (LAL's `XLAL_EPOCH_J2000_0_JD`).
const EPOCH_J2000_0_JD: f64 = 2451545.0;

/// `XLALLeapSeconds`: TAI − UTC in seconds at GPS second `gps_s`.
pub fn leap_seconds_tai_utc(gps_s: i64) -> Result<i64, DetectorError> {
    if gps_s < LEAPS[0].0 {
        return Err(DetectorError::BeforeLeapSecondTable { gps_s: gps_s as f64, first_gps_s: LEAPS[0].0 });
    }
    let k = LEAPS.iter().position(|&(g, _)| gps_s < g).unwrap_or(LEAPS.len());
    Ok(LEAPS[k - 1].1)
}

/// Broken-down UTC (year, month 1–12, day 1–31, seconds since midnight; 86400 during a leap second).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CivilTime {
    pub year: i64,
    pub month: i64,
    pub day: i64,
    pub second_of_day: i64,
}

/// `XLALGPSToUTC` for integer GPS seconds: remove the leap seconds, convert as `gmtime_r`, and
/// during an inserted leap second count second 60 of the last minute.
pub fn gps_to_utc(gps_s: i64) -> Result<CivilTime, DetectorError> {
    let leap = leap_seconds_tai_utc(gps_s)?;
    let unix = gps_s - leap + EPOCH_GPS_TAI_UTC + EPOCH_UNIX_GPS;
    let days = unix.div_euclid(86400);
    let mut second_of_day = unix.rem_euclid(86400);
    let (year, month, day) = civil_from_days(days);
    // delta_tai_utc: the leap second itself is 23:59:60 of the same day
    if let Some(k) = LEAPS.iter().skip(1).position(|&(g, _)| g == gps_s) {
        if LEAPS[k + 1].1 - LEAPS[k].1 > 0 {
            second_of_day += 1;
        }
    }
    Ok(CivilTime { year, month, day, second_of_day })
}

/// Proleptic Gregorian (year, month, day) of `days` since 1970-01-01 (the calendar of `gmtime`).
/// Eras of 400 years of 146097 days, years counted from March so the leap day comes last (the
/// `civil_from_days` algorithm of H. Hinnant, "chrono-Compatible Low-Level Date Algorithms", 2013).
fn civil_from_days(days: i64) -> (i64, i64, i64) {
    let z = days + 719468; // days since 0000-03-01
    let era = z.div_euclid(146097);
    let doe = z - era * 146097; // [0, 146096]
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365; // [0, 399]
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100); // [0, 365], from March 1
    let mp = (5 * doy + 2) / 153; // month from March, [0, 11]
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    (year, month, day)
}

/// `XLALConvertCivilTimeToJD`: jd = 367y − 7(y + (m+9)/12)/4 + 275m/9 + d + 1721014 (integer
/// divisions), plus the fraction of the day, minus ½ (Julian days start at noon).
pub fn civil_to_julian_day(c: &CivilTime) -> f64 {
    let (y, m, d) = (c.year, c.month, c.day);
    let jd = 367 * y - 7 * (y + (m + 9) / 12) / 4 + 275 * m / 9 + d + 1721014;
    jd as f64 + (c.second_of_day as f64 / 86400.0 - 0.5)
}

/// Greenwich mean sidereal time in radians (not reduced modulo 2π), as
/// `XLALGreenwichMeanSiderealTime` (the equation of the equinoxes set to 0).
///
/// # Errors
/// `BeforeLeapSecondTable` for a time before GPS −43200 s.
pub fn greenwich_mean_sidereal_time_rad(t: GpsTime) -> Result<f64, DetectorError> {
    let utc = gps_to_utc(t.gps_seconds())?;
    let julian_day = civil_to_julian_day(&utc);
    let t_hi = (julian_day - EPOCH_J2000_0_JD) / 36525.0;
    let t_lo = t.gps_nanoseconds() as f64 / (1e9 * 36525.0 * 86400.0);
    let tt = t_hi + t_lo;
    // the order of LAL's sums, to keep its rounding
    let mut st = (-6.2e-6 * tt + 0.093104) * tt * tt + 67310.54841;
    st += 8640184.812866 * t_lo;
    st += 3155760000.0 * t_lo;
    st += 8640184.812866 * t_hi;
    st += 3155760000.0 * t_hi;
    Ok(st * std::f64::consts::PI / 43200.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utc_of_known_gps_times() {
        // GPS 0 = 1980-01-06 00:00:00 UTC; GW150914 at 1126259462 = 2015-09-14 09:50:45 UTC
        assert_eq!(gps_to_utc(0).unwrap(), CivilTime { year: 1980, month: 1, day: 6, second_of_day: 0 });
        let c = gps_to_utc(1126259462).unwrap();
        assert_eq!((c.year, c.month, c.day, c.second_of_day), (2015, 9, 14, 9 * 3600 + 50 * 60 + 45));
        // the 2016-12-31 leap second is 23:59:60
        let c = gps_to_utc(1167264017).unwrap();
        assert_eq!((c.year, c.month, c.day, c.second_of_day), (2016, 12, 31, 86400));
        assert_eq!(gps_to_utc(1167264018).unwrap().second_of_day, 0);
        assert!(gps_to_utc(-43201).is_err());
    }

    #[test]
    fn julian_day_of_j2000() {
        let c = CivilTime { year: 2000, month: 1, day: 1, second_of_day: 43200 };
        assert_eq!(civil_to_julian_day(&c), 2451545.0);
    }
}
