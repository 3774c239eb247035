//! Epochs and time scales.
//!
//! An [`Epoch`] is stored as a TAI modified Julian day number plus TAI seconds of that day, so it
//! keeps sub-microsecond resolution over centuries. UTC conversions use the IERS leap-second table
//! (`data/eop/Leap_Second.dat`, compiled in). Before 1972 (no integral leap seconds) TAI−UTC is
//! taken as 10 s; that is far below any model's sensitivity (IGRF coefficients are per year).

use crate::constants::{DAY_S, HOUR_S};
use crate::error::{invalid, DeorbitError, Result};
use std::fmt;
use std::sync::OnceLock;

/// TT − TAI, seconds.
pub const TT_MINUS_TAI_S: f64 = 32.184;
/// Modified Julian date of the J2000 epoch (2000-01-01 12:00 TT), as a day plus fraction.
pub const MJD_J2000: f64 = 51_544.5;

/// A time scale an epoch can be read in or written out.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TimeScale {
    Utc,
    Tai,
    Tt,
}

/// An instant, stored in TAI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Epoch {
    mjd_tai: i64,
    sec_tai: f64,
}

static LEAP_TABLE: OnceLock<Vec<(i64, f64)>> = OnceLock::new();

fn leap_table() -> &'static [(i64, f64)] {
    LEAP_TABLE.get_or_init(|| {
        let text = include_str!("../../../data/eop/Leap_Second.dat");
        let mut out = Vec::new();
        for line in text.lines() {
            let t = line.trim();
            if t.is_empty() || t.starts_with('#') {
                continue;
            }
            let cols: Vec<&str> = t.split_whitespace().collect();
            if cols.len() >= 5 {
                if let (Ok(mjd), Ok(dat)) = (cols[0].parse::<f64>(), cols[4].parse::<f64>()) {
                    out.push((mjd as i64, dat));
                }
            }
        }
        out
    })
}

/// TAI − UTC (s) in force on the UTC day `mjd_utc`.
pub fn tai_minus_utc_s(mjd_utc: i64) -> f64 {
    // The table is in date order and most epochs are recent: search from the end.
    leap_table()
        .iter()
        .rev()
        .find(|&&(mjd, _)| mjd_utc >= mjd)
        .map_or(10.0, |&(_, dat)| dat)
}

fn is_leap_year(y: i64) -> bool {
    (y % 4 == 0 && y % 100 != 0) || y % 400 == 0
}

fn days_in_month(y: i64, m: u32) -> u32 {
    match m {
        1 | 3 | 5 | 7 | 8 | 10 | 12 => 31,
        4 | 6 | 9 | 11 => 30,
        _ => {
            if is_leap_year(y) {
                29
            } else {
                28
            }
        }
    }
}

/// Modified Julian day number of a Gregorian calendar date (proleptic).
pub fn mjd_from_calendar(year: i64, month: u32, day: u32) -> i64 {
    let a = (14 - month as i64) / 12;
    let y = year + 4800 - a;
    let m = month as i64 + 12 * a - 3;
    let jdn = day as i64 + (153 * m + 2) / 5 + 365 * y + y / 4 - y / 100 + y / 400 - 32045;
    jdn - 2_400_001
}

/// Gregorian calendar date of a modified Julian day number.
pub fn calendar_from_mjd(mjd: i64) -> (i64, u32, u32) {
    let jdn = mjd + 2_400_001;
    let a = jdn + 32044;
    let b = (4 * a + 3) / 146_097;
    let c = a - 146_097 * b / 4;
    let d = (4 * c + 3) / 1461;
    let e = c - 1461 * d / 4;
    let m = (5 * e + 2) / 153;
    let day = e - (153 * m + 2) / 5 + 1;
    let month = m + 3 - 12 * (m / 10);
    let year = 100 * b + d - 4800 + m / 10;
    (year, month as u32, day as u32)
}

impl Epoch {
    fn normalised(mut mjd: i64, mut sec: f64) -> Epoch {
        if !sec.is_finite() {
            return Epoch {
                mjd_tai: mjd,
                sec_tai: sec,
            };
        }
        let shift = (sec / DAY_S).floor();
        mjd += shift as i64;
        sec -= shift * DAY_S;
        if sec >= DAY_S {
            mjd += 1;
            sec -= DAY_S;
        }
        Epoch {
            mjd_tai: mjd,
            sec_tai: sec,
        }
    }

    /// An epoch from a calendar date and time of day in the given scale.
    pub fn from_calendar(
        scale: TimeScale,
        year: i64,
        month: u32,
        day: u32,
        hour: u32,
        minute: u32,
        second: f64,
    ) -> Result<Epoch> {
        if !(1800..=2200).contains(&year) {
            return Err(invalid(
                "year",
                format!("must be between 1800 and 2200, got {year}"),
            ));
        }
        if !(1..=12).contains(&month) {
            return Err(invalid("month", format!("must be 1..12, got {month}")));
        }
        let dim = days_in_month(year, month);
        if day < 1 || day > dim {
            return Err(invalid(
                "day",
                format!("must be 1..{dim} for {year}-{month:02}, got {day}"),
            ));
        }
        if hour > 23 {
            return Err(invalid("hour", format!("must be 0..23, got {hour}")));
        }
        if minute > 59 {
            return Err(invalid("minute", format!("must be 0..59, got {minute}")));
        }
        if !(second.is_finite() && (0.0..61.0).contains(&second)) {
            return Err(invalid(
                "second",
                format!("must be in [0, 61), got {second}"),
            ));
        }
        let mjd = mjd_from_calendar(year, month, day);
        if second >= 60.0 {
            // Only the last minute of a UTC day that ends with a leap second has a 61st second.
            let leap_day = scale == TimeScale::Utc
                && hour == 23
                && minute == 59
                && tai_minus_utc_s(mjd + 1) - tai_minus_utc_s(mjd) >= 1.0;
            if !leap_day {
                return Err(invalid(
                    "second",
                    format!(
                        "must be < 60 (no leap second at {year}-{month:02}-{day:02} \
                         {hour:02}:{minute:02} {}), got {second}",
                        format!("{scale:?}").to_uppercase()
                    ),
                ));
            }
        }
        let sod = hour as f64 * HOUR_S + minute as f64 * 60.0 + second;
        let tai_sec = match scale {
            TimeScale::Utc => sod + tai_minus_utc_s(mjd),
            TimeScale::Tai => sod,
            TimeScale::Tt => sod - TT_MINUS_TAI_S,
        };
        Ok(Epoch::normalised(mjd, tai_sec))
    }

    /// Parses `YYYY-MM-DD[THH:MM[:SS[.fff]]][Z| UTC| TAI| TT]` (UTC unless a scale is given).
    pub fn from_iso(text: &str) -> Result<Epoch> {
        let bad = || {
            invalid(
                "epoch",
                format!(
                    "'{}' is not an ISO date; use YYYY-MM-DD or YYYY-MM-DDTHH:MM:SS[.fff][Z] (UTC)",
                    text.escape_debug()
                ),
            )
        };
        let mut s = text.trim();
        let mut scale = TimeScale::Utc;
        for (suffix, sc) in [
            (" UTC", TimeScale::Utc),
            (" TAI", TimeScale::Tai),
            (" TT", TimeScale::Tt),
        ] {
            if let Some(rest) = s.strip_suffix(suffix) {
                s = rest.trim_end();
                scale = sc;
            }
        }
        let s = s.strip_suffix('Z').unwrap_or(s);
        let s = s.strip_suffix("+00:00").unwrap_or(s);
        let (date, time) = match s.find(['T', ' ']) {
            Some(i) => (&s[..i], Some(&s[i + 1..])),
            None => (s, None),
        };
        let dp: Vec<&str> = date.split('-').collect();
        if dp.len() != 3 || dp[0].len() != 4 {
            return Err(bad());
        }
        let year: i64 = dp[0].parse().map_err(|_| bad())?;
        let month: u32 = dp[1].parse().map_err(|_| bad())?;
        let day: u32 = dp[2].parse().map_err(|_| bad())?;
        let (mut h, mut mi, mut sec) = (0u32, 0u32, 0.0f64);
        if let Some(t) = time {
            let tp: Vec<&str> = t.split(':').collect();
            if tp.len() < 2 || tp.len() > 3 {
                return Err(bad());
            }
            h = tp[0].parse().map_err(|_| bad())?;
            mi = tp[1].parse().map_err(|_| bad())?;
            if tp.len() == 3 {
                sec = tp[2].parse().map_err(|_| bad())?;
            }
        }
        Epoch::from_calendar(scale, year, month, day, h, mi, sec).map_err(|e| match e {
            DeorbitError::InvalidInput { field, message, .. } => invalid(
                "epoch",
                format!("'{}': {field} {message}", text.escape_debug()),
            ),
            other => other,
        })
    }

    /// The epoch `tai_s` TAI seconds after 2000-01-01 12:00:00 TAI.
    pub fn from_tai_seconds_j2000(tai_s: f64) -> Epoch {
        Epoch::normalised(51_544, 43_200.0 + tai_s)
    }

    /// TAI seconds since 2000-01-01 12:00:00 TAI.
    pub fn tai_seconds_j2000(&self) -> f64 {
        (self.mjd_tai - 51_544) as f64 * DAY_S + (self.sec_tai - 0.5 * DAY_S)
    }

    /// This epoch shifted by `dt_s` seconds.
    pub fn plus_seconds(&self, dt_s: f64) -> Epoch {
        Epoch::normalised(self.mjd_tai, self.sec_tai + dt_s)
    }

    /// Seconds from `other` to `self`.
    pub fn seconds_since(&self, other: &Epoch) -> f64 {
        (self.mjd_tai - other.mjd_tai) as f64 * DAY_S + (self.sec_tai - other.sec_tai)
    }

    /// UTC day number and UTC seconds of that day.
    pub fn utc_mjd_and_seconds(&self) -> (i64, f64) {
        // TAI−UTC of the UTC day we land on; iterate because the offset depends on the day.
        let mut mjd = self.mjd_tai;
        let mut sec = self.sec_tai - tai_minus_utc_s(mjd);
        for _ in 0..2 {
            let e = Epoch::normalised(mjd, sec);
            let dat = tai_minus_utc_s(e.mjd_tai);
            mjd = self.mjd_tai;
            sec = self.sec_tai - dat;
            let e2 = Epoch::normalised(mjd, sec);
            if e2.mjd_tai == e.mjd_tai {
                return (e2.mjd_tai, e2.sec_tai);
            }
        }
        let e = Epoch::normalised(mjd, sec);
        (e.mjd_tai, e.sec_tai)
    }

    /// Two-part Julian date (day part, fraction) in the given scale.
    pub fn jd(&self, scale: TimeScale) -> (f64, f64) {
        match scale {
            TimeScale::Tai => (2_400_000.5 + self.mjd_tai as f64, self.sec_tai / DAY_S),
            TimeScale::Tt => {
                let e = self.plus_seconds(TT_MINUS_TAI_S);
                (2_400_000.5 + e.mjd_tai as f64, e.sec_tai / DAY_S)
            }
            TimeScale::Utc => {
                let (mjd, sec) = self.utc_mjd_and_seconds();
                (2_400_000.5 + mjd as f64, sec / DAY_S)
            }
        }
    }

    /// Modified Julian date in UTC (single f64; ~10 µs resolution).
    pub fn mjd_utc(&self) -> f64 {
        let (mjd, sec) = self.utc_mjd_and_seconds();
        mjd as f64 + sec / DAY_S
    }

    /// Julian centuries of TT since J2000.
    pub fn centuries_tt_j2000(&self) -> f64 {
        let (a, b) = self.jd(TimeScale::Tt);
        ((a - 2_451_545.0) + b) / 36_525.0
    }

    /// Calendar date and time of day in the given scale: (year, month, day, hour, minute, second).
    pub fn to_calendar(&self, scale: TimeScale) -> (i64, u32, u32, u32, u32, f64) {
        let (mjd, sec) = match scale {
            TimeScale::Tai => (self.mjd_tai, self.sec_tai),
            TimeScale::Tt => {
                let e = self.plus_seconds(TT_MINUS_TAI_S);
                (e.mjd_tai, e.sec_tai)
            }
            TimeScale::Utc => self.utc_mjd_and_seconds(),
        };
        let (y, m, d) = calendar_from_mjd(mjd);
        let h = (sec / HOUR_S).floor().min(23.0);
        let mi = ((sec - h * HOUR_S) / 60.0).floor().min(59.0);
        let s = sec - h * HOUR_S - mi * 60.0;
        (y, m, d, h as u32, mi as u32, s)
    }

    /// ISO 8601 UTC text with millisecond resolution, e.g. `2018-01-01T00:00:00.000Z`.
    pub fn to_iso_utc(&self) -> String {
        let (y, m, d, h, mi, s) = self.to_calendar(TimeScale::Utc);
        let ms = (s * 1000.0).round() / 1000.0;
        let (s_int, frac) = (ms.trunc() as u32, ((ms.fract()) * 1000.0).round() as u32);
        format!("{y:04}-{m:02}-{d:02}T{h:02}:{mi:02}:{s_int:02}.{frac:03}Z")
    }

    /// UTC year, day of year (1-based) and seconds of the UTC day — the NRLMSISE-00 inputs.
    pub fn utc_year_doy_seconds(&self) -> (i64, u32, f64) {
        let (mjd, sec) = self.utc_mjd_and_seconds();
        let (y, _, _) = calendar_from_mjd(mjd);
        let doy = (mjd - mjd_from_calendar(y, 1, 1) + 1) as u32;
        (y, doy, sec)
    }

    /// UTC decimal year (IGRF's time argument).
    pub fn decimal_year_utc(&self) -> f64 {
        let (y, doy, sec) = self.utc_year_doy_seconds();
        let ndays = if is_leap_year(y) { 366.0 } else { 365.0 };
        y as f64 + ((doy - 1) as f64 + sec / DAY_S) / ndays
    }

    /// TAI − UTC in force at this epoch, seconds.
    pub fn tai_minus_utc_s(&self) -> f64 {
        tai_minus_utc_s(self.utc_mjd_and_seconds().0)
    }
}

impl std::ops::Add<f64> for Epoch {
    type Output = Epoch;
    fn add(self, dt_s: f64) -> Epoch {
        self.plus_seconds(dt_s)
    }
}

impl std::ops::Sub<Epoch> for Epoch {
    type Output = f64;
    fn sub(self, other: Epoch) -> f64 {
        self.seconds_since(&other)
    }
}

impl PartialOrd for Epoch {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        self.seconds_since(other).partial_cmp(&0.0)
    }
}

impl fmt::Display for Epoch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.to_iso_utc())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn calendar_round_trip_and_known_mjd() {
        assert_eq!(mjd_from_calendar(2000, 1, 1), 51_544);
        assert_eq!(mjd_from_calendar(1858, 11, 17), 0);
        for mjd in [0i64, 40_000, 51_544, 58_119, 60_000, 70_000] {
            let (y, m, d) = calendar_from_mjd(mjd);
            assert_eq!(mjd_from_calendar(y, m, d), mjd);
        }
    }

    #[test]
    fn leap_seconds_follow_the_iers_table() {
        assert_eq!(tai_minus_utc_s(mjd_from_calendar(1972, 1, 1)), 10.0);
        assert_eq!(tai_minus_utc_s(mjd_from_calendar(2016, 12, 31)), 36.0);
        assert_eq!(tai_minus_utc_s(mjd_from_calendar(2017, 1, 1)), 37.0);
        let e = Epoch::from_iso("2018-01-01T00:00:00Z").unwrap();
        assert_eq!(e.tai_minus_utc_s(), 37.0);
        // J2000 TT = 2000-01-01T11:58:55.816 UTC
        let j2000 = Epoch::from_calendar(TimeScale::Tt, 2000, 1, 1, 12, 0, 0.0).unwrap();
        let (y, m, d, h, mi, s) = j2000.to_calendar(TimeScale::Utc);
        assert_eq!((y, m, d, h, mi), (2000, 1, 1, 11, 58));
        assert!((s - 55.816).abs() < 1e-6);
    }

    #[test]
    fn across_the_2016_leap_second() {
        let a = Epoch::from_iso("2016-12-31T23:59:59Z").unwrap();
        let b = Epoch::from_iso("2017-01-01T00:00:00Z").unwrap();
        assert!((b - a - 2.0).abs() < 1e-9);
    }

    #[test]
    fn a_61st_second_only_where_the_table_has_a_leap_second() {
        let leap = Epoch::from_iso("2016-12-31T23:59:60.5Z").unwrap();
        let next = Epoch::from_iso("2017-01-01T00:00:00Z").unwrap();
        assert!((next - leap - 0.5).abs() < 1e-9);
        for text in [
            "2018-06-30T23:59:60.5Z",  // no leap second that day
            "2016-12-31T23:58:60Z",    // not the day's last minute
            "2016-12-31T23:59:60 TAI", // TAI has no leap seconds
        ] {
            let e = Epoch::from_iso(text).unwrap_err().to_string();
            assert!(
                e.contains("epoch") && e.contains("must be < 60"),
                "{text}: {e}"
            );
        }
    }

    #[test]
    fn iso_parsing_and_errors() {
        let e = Epoch::from_iso("2018-01-01").unwrap();
        assert_eq!(e.to_iso_utc(), "2018-01-01T00:00:00.000Z");
        let e = Epoch::from_iso("2020-02-29T12:34:56.5").unwrap();
        assert_eq!(e.to_iso_utc(), "2020-02-29T12:34:56.500Z");
        for bad in [
            "2019-02-29",
            "2018-13-01",
            "yesterday",
            "2018-01-01T25:00",
            "18-01-01",
        ] {
            let err = Epoch::from_iso(bad).unwrap_err();
            assert!(err.to_string().contains("epoch"), "{err}");
        }
        let (y, doy, s) = Epoch::from_iso("2018-12-31T06:00:00Z")
            .unwrap()
            .utc_year_doy_seconds();
        assert_eq!((y, doy), (2018, 365));
        assert!((s - 21_600.0).abs() < 1e-6);
    }

    #[test]
    fn arithmetic_is_exact_enough() {
        let e = Epoch::from_iso("2018-01-01T00:00:00Z").unwrap();
        let f = e + 20.0 * DAY_S + 0.25;
        assert!((f - e - (20.0 * DAY_S + 0.25)).abs() < 1e-9);
        assert!(f > e);
        let g = Epoch::from_tai_seconds_j2000(e.tai_seconds_j2000());
        assert!((g - e).abs() < 1e-6);
        assert!((e.decimal_year_utc() - 2018.0).abs() < 1e-9);
    }
}
