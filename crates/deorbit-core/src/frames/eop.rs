//! Earth-orientation parameters from a shipped IERS `finals2000A` snapshot (compiled in from
//! `data/eop/finals2000A.all`). Never downloaded.
//!
//! * Values used: UT1−UTC (s) and polar motion x_p, y_p (arcsec, stored in rad). By default the
//!   final Bulletin B columns (cols 135–165) where the row has them (the past, up to a month or
//!   two before the file was made), else the Bulletin A columns (rapid-service values, flag `I`,
//!   then predictions, flag `P`). That is the choice of astropy's IERS-A reader and of Vallado's
//!   worked examples; A and B differ by up to 6 ms in UT1−UTC (0.8 ms rms over 1973–2026).
//!   [`EarthOrientation::from_finals2000a_bulletin_a`] reads the Bulletin A columns only.
//!   Rows with neither (the blank padding after the predictions) are skipped. Celestial-pole
//!   offsets dX, dY are not used (they are < 1 mas, ≈ 3 cm at LEO).
//! * Interpolation: linear in UTC MJD between daily rows. UT1−UTC jumps by 1 s at a leap second,
//!   so the table is interpolated as UT1−TAI (continuous) and TAI−UTC of the requested day is added
//!   back, which keeps days containing a leap second right.
//! * Outside the table (before its first or after its last usable row) every value is held at the
//!   nearest end row (UT1−UTC is kept within its ±0.9 s bound that way; polar motion stays near its
//!   mean rather than jumping to zero). A non-finite date gives all zeros.

use crate::constants::DAY_S;
use crate::error::{DeorbitError, Result};
use crate::time::tai_minus_utc_s;
use std::sync::OnceLock;

const ARCSEC_TO_RAD: f64 = std::f64::consts::PI / (180.0 * 3600.0);

/// EOP at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EopValues {
    pub ut1_minus_utc_s: f64,
    pub xp_rad: f64,
    pub yp_rad: f64,
}

/// One daily row, with UT1−TAI precomputed so interpolation is continuous across leap seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Row {
    mjd_utc: f64,
    /// TAI seconds since J2000 (2000-01-01 12:00 TAI) of this row's UTC midnight.
    t_tai_s: f64,
    ut1_minus_utc_s: f64,
    ut1_minus_tai_s: f64,
    xp_rad: f64,
    yp_rad: f64,
}

/// An EOP table (daily values, linearly interpolated).
#[derive(Clone, Debug)]
pub struct EarthOrientation {
    rows: Vec<Row>,
}

fn field(line: &str, lo: usize, hi: usize) -> &str {
    // 1-based inclusive Fortran columns [lo, hi]; short lines give "".
    let hi = hi.min(line.len());
    if lo > hi {
        return "";
    }
    line.get(lo - 1..hi).unwrap_or("").trim()
}

fn parse_num(text: &str, what: &str, lineno: usize) -> Result<f64> {
    text.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| {
            DeorbitError::Data(format!("finals2000A line {lineno}: bad {what} '{text}'"))
        })
}

impl EarthOrientation {
    /// Parses finals2000A text (IERS fixed-column format), Bulletin B values where present.
    pub fn from_finals2000a(text: &str) -> Result<EarthOrientation> {
        Self::parse(text, true)
    }

    /// Parses finals2000A text using the Bulletin A (rapid + prediction) columns only.
    pub fn from_finals2000a_bulletin_a(text: &str) -> Result<EarthOrientation> {
        Self::parse(text, false)
    }

    fn parse(text: &str, prefer_final: bool) -> Result<EarthOrientation> {
        let mut rows: Vec<Row> = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let lineno = i + 1;
            if line.trim().is_empty() {
                continue;
            }
            if !line.is_ascii() || line.len() < 15 {
                return Err(DeorbitError::Data(format!(
                    "finals2000A line {lineno}: not a fixed-column row"
                )));
            }
            let mjd = parse_num(field(line, 8, 15), "MJD", lineno)?;
            let final_b = (
                field(line, 135, 144),
                field(line, 145, 154),
                field(line, 155, 165),
            );
            let rapid_a = (
                field(line, 19, 27),
                field(line, 38, 46),
                field(line, 59, 68),
            );
            let has_b = !(final_b.0.is_empty() || final_b.1.is_empty() || final_b.2.is_empty());
            let (xp, yp, dut1) = if prefer_final && has_b {
                final_b
            } else {
                rapid_a
            };
            if xp.is_empty() || yp.is_empty() || dut1.is_empty() {
                continue; // padding rows past the end of the predictions
            }
            let xp = parse_num(xp, "PM-x", lineno)?;
            let yp = parse_num(yp, "PM-y", lineno)?;
            let dut1 = parse_num(dut1, "UT1-UTC", lineno)?;
            if dut1.abs() > 1.0 || xp.abs() > 2.0 || yp.abs() > 2.0 {
                return Err(DeorbitError::Data(format!(
                    "finals2000A line {lineno}: value out of physical range"
                )));
            }
            if let Some(prev) = rows.last() {
                if mjd <= prev.mjd_utc {
                    return Err(DeorbitError::Data(format!(
                        "finals2000A line {lineno}: MJD {mjd} not increasing"
                    )));
                }
            }
            let day = mjd.floor() as i64;
            let dat = tai_minus_utc_s(day);
            rows.push(Row {
                mjd_utc: mjd,
                t_tai_s: (mjd - 51_544.5) * DAY_S + dat,
                ut1_minus_utc_s: dut1,
                ut1_minus_tai_s: dut1 - dat,
                xp_rad: xp * ARCSEC_TO_RAD,
                yp_rad: yp * ARCSEC_TO_RAD,
            });
        }
        if rows.len() < 2 {
            return Err(DeorbitError::Data(
                "finals2000A: fewer than two usable rows".into(),
            ));
        }
        Ok(EarthOrientation { rows })
    }

    /// The shipped snapshot (parsed once).
    pub fn shipped() -> &'static EarthOrientation {
        static SHIPPED: OnceLock<EarthOrientation> = OnceLock::new();
        SHIPPED.get_or_init(|| {
            let text = include_str!("../../../../data/eop/finals2000A.all");
            EarthOrientation::from_finals2000a(text).expect("shipped finals2000A.all parses")
        })
    }

    /// First and last UTC MJD with data (outside them values are held).
    pub fn mjd_utc_range(&self) -> (f64, f64) {
        (self.rows[0].mjd_utc, self.rows[self.rows.len() - 1].mjd_utc)
    }

    /// Values at a UTC modified Julian date.
    pub fn at_mjd_utc(&self, mjd_utc: f64) -> EopValues {
        if !mjd_utc.is_finite() {
            return EopValues::default();
        }
        let first = &self.rows[0];
        let last = &self.rows[self.rows.len() - 1];
        let held = |r: &Row| EopValues {
            ut1_minus_utc_s: r.ut1_minus_utc_s,
            xp_rad: r.xp_rad,
            yp_rad: r.yp_rad,
        };
        if mjd_utc <= first.mjd_utc {
            return held(first);
        }
        if mjd_utc >= last.mjd_utc {
            return held(last);
        }
        // rows[i].mjd <= mjd < rows[i+1].mjd
        let i = self.rows.partition_point(|r| r.mjd_utc <= mjd_utc) - 1;
        let (a, b) = (&self.rows[i], &self.rows[i + 1]);
        let f = (mjd_utc - a.mjd_utc) / (b.mjd_utc - a.mjd_utc);
        let lerp = |x: f64, y: f64| x + f * (y - x);
        let ut1_minus_tai = lerp(a.ut1_minus_tai_s, b.ut1_minus_tai_s);
        EopValues {
            ut1_minus_utc_s: ut1_minus_tai + tai_minus_utc_s(mjd_utc.floor() as i64),
            xp_rad: lerp(a.xp_rad, b.xp_rad),
            yp_rad: lerp(a.yp_rad, b.yp_rad),
        }
    }

    /// UT1−TAI (s) at `t_tai_s` TAI seconds since J2000, by linear interpolation in TAI, or `None`
    /// outside the table. `hint` caches the last row index so that consecutive calls are O(1).
    /// Agrees with [`EarthOrientation::at_mjd_utc`] to well below a microsecond inside the table.
    pub(crate) fn ut1_minus_tai_at_tai(&self, t_tai_s: f64, hint: &mut usize) -> Option<f64> {
        let n = self.rows.len();
        if !(t_tai_s >= self.rows[0].t_tai_s && t_tai_s < self.rows[n - 1].t_tai_s) {
            return None;
        }
        let mut i = (*hint).min(n - 2);
        if !(self.rows[i].t_tai_s <= t_tai_s && t_tai_s < self.rows[i + 1].t_tai_s) {
            i = self.rows.partition_point(|r| r.t_tai_s <= t_tai_s) - 1;
            *hint = i;
        }
        let (a, b) = (&self.rows[i], &self.rows[i + 1]);
        let f = (t_tai_s - a.t_tai_s) / (b.t_tai_s - a.t_tai_s);
        Some(a.ut1_minus_tai_s + f * (b.ut1_minus_tai_s - a.ut1_minus_tai_s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // The shipped file's 2018-01-01 row.
    const ROW_A: &str = "18 1 1 58119.00 I  0.059257 0.000018  0.247609 0.000029  I 0.2163577 0.0000067  0.8199 0.0063  I     0.166    0.140    -0.157    0.143  0.059221  0.247659  0.2163700     0.094    -0.027  ";

    #[test]
    fn shipped_table_parses_and_matches_known_rows() {
        let eop = EarthOrientation::shipped();
        let (lo, hi) = eop.mjd_utc_range();
        assert_eq!(lo, 41_684.0);
        assert!(hi > 61_000.0);
        // 2004-04-06 (MJD 53101) row of the shipped file, read off the text.
        let text = include_str!("../../../../data/eop/finals2000A.all");
        let line = text
            .lines()
            .find(|l| l.get(7..15) == Some("53101.00"))
            .unwrap();
        let col = |lo, hi| field(line, lo, hi).parse::<f64>().unwrap();
        // Bulletin B: -0.4399620 s (Vallado's example 3-14 uses -0.4399619 s), x_p -0.140720".
        let v = eop.at_mjd_utc(53_101.0);
        assert!((v.ut1_minus_utc_s - col(155, 165)).abs() < 1e-12);
        assert!((v.ut1_minus_utc_s + 0.439_962).abs() < 1e-12);
        assert!((v.xp_rad / ARCSEC_TO_RAD - col(135, 144)).abs() < 1e-12);
        assert!((v.yp_rad / ARCSEC_TO_RAD - col(145, 154)).abs() < 1e-12);
        // Bulletin A only: the rapid-service columns.
        let a = EarthOrientation::from_finals2000a_bulletin_a(text)
            .unwrap()
            .at_mjd_utc(53_101.0);
        assert!((a.ut1_minus_utc_s - col(59, 68)).abs() < 1e-12);
        assert!((a.xp_rad / ARCSEC_TO_RAD - col(19, 27)).abs() < 1e-12);
        assert!((a.yp_rad / ARCSEC_TO_RAD - col(38, 46)).abs() < 1e-12);
        // After the last Bulletin B row the A values (then predictions) take over.
        let late = eop.at_mjd_utc(61_500.0);
        assert!(late.ut1_minus_utc_s.abs() < 0.9 && late.xp_rad != 0.0);
    }

    #[test]
    fn interpolates_linearly_and_holds_ends() {
        let second = ROW_A
            .replacen("18 1 1 58119.00", "18 1 2 58120.00", 1)
            .replacen("0.2163577", "0.2153577", 1);
        let eop =
            EarthOrientation::from_finals2000a_bulletin_a(&format!("{ROW_A}\n{second}\n")).unwrap();
        let mid = eop.at_mjd_utc(58_119.25);
        assert!((mid.ut1_minus_utc_s - (0.2163577 - 0.25e-3)).abs() < 1e-12);
        assert!((mid.xp_rad - 0.059257 * ARCSEC_TO_RAD).abs() < 1e-15);
        assert_eq!(eop.at_mjd_utc(50_000.0).ut1_minus_utc_s, 0.2163577);
        assert_eq!(eop.at_mjd_utc(70_000.0).ut1_minus_utc_s, 0.2153577);
        assert_eq!(eop.at_mjd_utc(f64::NAN), EopValues::default());
    }

    #[test]
    fn leap_second_day_is_continuous() {
        // 2016-12-31 (MJD 57753) -> 2017-01-01 (57754): UT1-UTC jumps by +1 s.
        let eop = EarthOrientation::shipped();
        let before = eop.at_mjd_utc(57_753.999_99).ut1_minus_utc_s;
        let noon = eop.at_mjd_utc(57_753.5).ut1_minus_utc_s;
        let after = eop.at_mjd_utc(57_754.000_01).ut1_minus_utc_s;
        assert!(before < -0.4 && noon < -0.4, "{before} {noon}");
        assert!((after - before - 1.0).abs() < 1e-3, "{before} {after}");
    }

    #[test]
    fn malformed_text_is_an_error() {
        assert!(EarthOrientation::from_finals2000a("").is_err());
        assert!(EarthOrientation::from_finals2000a("garbage").is_err());
        let bad = ROW_A.replacen("0.2163577", "0.21x3577", 1);
        assert!(EarthOrientation::from_finals2000a_bulletin_a(&format!("{bad}\n{ROW_A}")).is_err());
        // non-increasing dates
        assert!(EarthOrientation::from_finals2000a(&format!("{ROW_A}\n{ROW_A}")).is_err());
    }

    #[test]
    fn tai_interpolation_agrees_with_utc_interpolation() {
        let eop = EarthOrientation::shipped();
        let mut hint = 0;
        for k in 0..200 {
            let mjd_utc = 58_000.0 + k as f64 * 0.37;
            let dat = tai_minus_utc_s(mjd_utc.floor() as i64);
            let t = (mjd_utc - 51_544.5) * DAY_S + dat;
            let a = eop.ut1_minus_tai_at_tai(t, &mut hint).unwrap() + dat;
            let b = eop.at_mjd_utc(mjd_utc).ut1_minus_utc_s;
            assert!((a - b).abs() < 1e-9, "{mjd_utc}: {a} {b}");
        }
        assert!(eop.ut1_minus_tai_at_tai(-1e12, &mut hint).is_none());
    }
}
