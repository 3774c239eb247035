//! Space-weather indices for NRLMSISE-00: constant, a CelesTrak CSSI-format history table
//! (shipped: `data/space_weather/SpaceWeather-All-v1.2.txt`), and continuous-time cubic
//! interpolation of the indices (P2 §3.1; docs/models.md#space-weather).
//!
//! Conventions (documented in tests/validation/PROVENANCE_msis.md):
//! * F10.7 is the *observed* flux (the value at the Earth–Sun distance, what NRLMSISE-00 was
//!   fitted to), not the 1 AU adjusted one: columns "Obs F10.7" and "Obs Ctr81".
//! * f107 = observed F10.7 of the previous UTC day; f107a = observed 81-day centred average of the
//!   day; ap_daily = the day's Ap ("Avg" column); 3-hourly Ap from the eight Ap columns.
//! * Monthly-predicted rows hold for every day of their month; a missing day (the file has one
//!   between its daily and monthly predictions) repeats the previous day.
//! * [`Interpolation::Cubic`]: each series is a monotone piecewise-cubic Hermite (Fritsch–Carlson,
//!   "PCHIP") curve through its samples placed at the middle of the interval they describe
//!   (daily values at 12:00 UTC of the day they apply to, 3-hourly Ap at the middle of each
//!   3-hour slot). The curves are C¹ in time, pass through the published values at those
//!   instants and never leave the range of neighbouring samples (so never negative).

use std::sync::{Arc, OnceLock};

use crate::constants::DAY_S;
use crate::error::{invalid, DeorbitError, Result};
use crate::time::{mjd_from_calendar, Epoch};

/// The shipped table as text (the bindings hand it to Python, so that an installed wheel carries it).
pub const SHIPPED_TEXT: &str =
    include_str!("../../../../data/space_weather/SpaceWeather-All-v1.2.txt");

/// Days of history the indices need before an epoch (Ap up to 57 h back, F10.7 of the day before).
const HISTORY_DAYS: i64 = 3;

/// The indices NRLMSISE-00 needs at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpaceWeatherAt {
    /// F10.7 of the previous day (sfu).
    pub f107: f64,
    /// 81-day centred average F10.7 (sfu).
    pub f107a: f64,
    /// Daily Ap.
    pub ap_daily: f64,
    /// Ap history for switch 9 = −1: [daily, 3h now, 3h −3h, −6h, −9h, mean 12–33 h, mean 36–57 h].
    pub ap_history: Option<[f64; 7]>,
}

impl Default for SpaceWeatherAt {
    fn default() -> Self {
        SpaceWeatherAt {
            f107: 150.0,
            f107a: 150.0,
            ap_daily: 4.0,
            ap_history: None,
        }
    }
}

/// A source of indices.
pub trait SpaceWeather: Send + Sync {
    fn at(&self, epoch: &Epoch) -> SpaceWeatherAt;
    /// The UTC MJD span a table covers; `None` for sources valid at any time.
    fn coverage_mjd(&self) -> Option<(f64, f64)> {
        None
    }
}

/// Constant indices.
#[derive(Clone, Copy, Debug)]
pub struct ConstantSpaceWeather(pub SpaceWeatherAt);

impl SpaceWeather for ConstantSpaceWeather {
    fn at(&self, _epoch: &Epoch) -> SpaceWeatherAt {
        self.0
    }
}

crate::tagged_enum! {
    /// How a table is read between samples.
    pub enum Interpolation: "interpolation" {
        /// As published: daily / 3-hourly steps (discontinuous).
        #[default]
        Step = "step",
        /// Continuous-time cubic interpolation of each index series, clipped at physical minima.
        Cubic = "cubic",
    }
}

/// One UTC day of the table.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Day {
    ap3: [f64; 8],
    ap_avg: f64,
    f107_obs: f64,
    f107a_obs: f64,
}

/// A CSSI-format table (observed + daily/monthly predicted sections).
#[derive(Clone, Debug)]
pub struct CssiTable {
    first_mjd: i64,
    /// One entry per day from `first_mjd`.
    days: Vec<Day>,
    /// Last day of the OBSERVED section (later days are predictions).
    last_observed_mjd: Option<i64>,
}

#[derive(Clone, Copy, PartialEq)]
enum Section {
    None,
    Observed,
    DailyPredicted,
    MonthlyPredicted,
    Other,
}

/// A token of plain digits with at most one point (`123`, `123.4`) as the f64 that `str::parse`
/// gives: the digits as an exact integer (< 2^53) divided by an exact power of ten, one correctly
/// rounded division. None for anything else (signs, exponents, long tokens): the general parser.
fn plain_decimal(t: &str) -> Option<f64> {
    const POW10: [f64; 7] = [1.0, 10.0, 100.0, 1e3, 1e4, 1e5, 1e6];
    let bytes = t.as_bytes();
    if bytes.is_empty() || bytes.len() > 15 {
        return None;
    }
    let mut mantissa: u64 = 0;
    let mut point = None;
    for (k, &b) in bytes.iter().enumerate() {
        match b {
            b'0'..=b'9' => mantissa = mantissa * 10 + u64::from(b - b'0'),
            b'.' if point.is_none() => point = Some(k),
            _ => return None,
        }
    }
    let decimals = point.map_or(0, |k| bytes.len() - 1 - k);
    if bytes.len() == usize::from(point.is_some()) || decimals >= POW10.len() {
        return None;
    }
    Some(mantissa as f64 / POW10[decimals])
}

fn parse_row(line: &str, line_no: usize) -> Result<(i64, Day)> {
    let bad = |m: &str| DeorbitError::Data(format!("CSSI space-weather line {line_no}: {m}"));
    // the first 33 columns, without an allocation per line (the shipped table has ≈ 25 000 rows)
    // (columns after the 33rd are not read; an ASCII line splits at ASCII blanks, which is what
    // `split_whitespace` does there, faster)
    let mut tok = [""; 33];
    let mut found = 0;
    if line.is_ascii() {
        for t in line.split_ascii_whitespace().take(tok.len()) {
            tok[found] = t;
            found += 1;
        }
    } else {
        for t in line.split_whitespace().take(tok.len()) {
            tok[found] = t;
            found += 1;
        }
    }
    if found < 33 {
        return Err(bad(&format!("expected 33 columns, found {found}")));
    }
    let int = |i: usize| {
        tok[i]
            .parse::<i64>()
            .map_err(|_| bad(&format!("column {} `{}` is not an integer", i + 1, tok[i])))
    };
    let num = |i: usize| -> Result<f64> {
        let v: f64 = match plain_decimal(tok[i]) {
            Some(v) => v,
            None => tok[i]
                .parse()
                .map_err(|_| bad(&format!("column {} `{}` is not a number", i + 1, tok[i])))?,
        };
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(bad(&format!(
                "column {} must be finite and >= 0, got {v}",
                i + 1
            )))
        }
    };
    let (y, m, d) = (int(0)?, int(1)?, int(2)?);
    if !(1..=12).contains(&m) || !(1..=31).contains(&d) {
        return Err(bad(&format!("bad date {y}-{m}-{d}")));
    }
    let mut ap3 = [0.0; 8];
    for (k, v) in ap3.iter_mut().enumerate() {
        *v = num(14 + k)?;
    }
    let day = Day {
        ap3,
        ap_avg: num(22)?,
        f107_obs: num(30)?,
        f107a_obs: num(31)?,
    };
    Ok((mjd_from_calendar(y, m as u32, d as u32), day))
}

/// Monotone cubic Hermite value between samples `y[1]` and `y[2]` of four equally spaced
/// samples, at fraction `s` in [0, 1] (Fritsch–Carlson slopes: harmonic mean, 0 at extrema).
fn pchip4(y: [f64; 4], s: f64) -> f64 {
    let slope = |a: f64, b: f64| {
        if a * b <= 0.0 {
            0.0
        } else {
            2.0 * a * b / (a + b)
        }
    };
    let (d0, d1, d2) = (y[1] - y[0], y[2] - y[1], y[3] - y[2]);
    let (m1, m2) = (slope(d0, d1), slope(d1, d2));
    let (s2, s3) = (s * s, s * s * s);
    (2.0 * s3 - 3.0 * s2 + 1.0) * y[1]
        + (s3 - 2.0 * s2 + s) * m1
        + (-2.0 * s3 + 3.0 * s2) * y[2]
        + (s3 - s2) * m2
}

impl CssiTable {
    pub fn parse(text: &str) -> Result<CssiTable> {
        let mut section = Section::None;
        let mut daily: Vec<(i64, Day)> = Vec::new();
        let mut monthly: Vec<(i64, Day)> = Vec::new();
        let mut last_observed = None;
        for (i, raw) in text.lines().enumerate() {
            let line = raw.trim();
            if let Some(name) = line.strip_prefix("BEGIN ") {
                section = match name.trim() {
                    "OBSERVED" => Section::Observed,
                    "DAILY_PREDICTED" => Section::DailyPredicted,
                    "MONTHLY_PREDICTED" => Section::MonthlyPredicted,
                    _ => Section::Other,
                };
                continue;
            }
            if line.starts_with("END ") {
                section = Section::None;
                continue;
            }
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            match section {
                Section::Observed | Section::DailyPredicted => {
                    let (mjd, day) = parse_row(line, i + 1)?;
                    if section == Section::Observed {
                        last_observed = Some(last_observed.map_or(mjd, |m: i64| m.max(mjd)));
                    }
                    daily.push((mjd, day));
                }
                Section::MonthlyPredicted => monthly.push(parse_row(line, i + 1)?),
                Section::None | Section::Other => {}
            }
        }
        if daily.is_empty() && monthly.is_empty() {
            return Err(DeorbitError::Data(
                "CSSI space-weather table: no OBSERVED or PREDICTED rows".into(),
            ));
        }
        daily.sort_by_key(|r| r.0);
        monthly.sort_by_key(|r| r.0);
        let first = daily
            .first()
            .map_or(i64::MAX, |r| r.0)
            .min(monthly.first().map_or(i64::MAX, |r| r.0));
        let mut last = daily.last().map_or(i64::MIN, |r| r.0);
        if let Some(&(m, _)) = monthly.last() {
            // The last monthly row covers its whole month.
            let (y, mo, _) = crate::time::calendar_from_mjd(m);
            let (ny, nm) = if mo == 12 { (y + 1, 1) } else { (y, mo + 1) };
            last = last.max(mjd_from_calendar(ny, nm, 1) - 1);
        }
        let n = (last - first + 1) as usize;
        let mut slots: Vec<Option<Day>> = vec![None; n];
        for (k, &(m, day)) in monthly.iter().enumerate() {
            let end = monthly.get(k + 1).map_or(last + 1, |r| r.0);
            for d in m..end.min(m + 31) {
                slots[(d - first) as usize] = Some(day);
            }
        }
        for &(m, day) in &daily {
            slots[(m - first) as usize] = Some(day);
        }
        let mut days = Vec::with_capacity(n);
        let mut gap = 0;
        for (k, slot) in slots.into_iter().enumerate() {
            match slot {
                Some(d) => {
                    gap = 0;
                    days.push(d);
                }
                None => {
                    gap += 1;
                    if gap > 31 {
                        return Err(DeorbitError::Data(format!(
                            "CSSI space-weather table: more than 31 days missing before MJD {}",
                            first + k as i64
                        )));
                    }
                    let prev = *days.last().expect("first day always present");
                    days.push(prev);
                }
            }
        }
        if days.len() <= HISTORY_DAYS as usize {
            return Err(DeorbitError::Data(
                "CSSI space-weather table: fewer than 4 days of data".into(),
            ));
        }
        Ok(CssiTable {
            first_mjd: first,
            days,
            last_observed_mjd: last_observed,
        })
    }

    /// The shipped table (parsed once).
    pub fn shipped() -> &'static CssiTable {
        Self::shipped_static()
    }

    /// The shipped table behind an `Arc` (shared by [`TableSpaceWeather`] values; the same table
    /// as [`CssiTable::shipped`], not a copy of it).
    pub fn shipped_arc() -> Arc<CssiTable> {
        Self::shipped_static().clone()
    }

    fn shipped_static() -> &'static Arc<CssiTable> {
        static TABLE: OnceLock<Arc<CssiTable>> = OnceLock::new();
        TABLE.get_or_init(|| match CssiTable::parse(SHIPPED_TEXT) {
            Ok(t) => Arc::new(t),
            Err(e) => panic!("shipped space-weather table is malformed: {e}"),
        })
    }

    /// First and last covered UTC MJD.
    pub fn coverage_mjd(&self) -> (f64, f64) {
        (
            (self.first_mjd + HISTORY_DAYS) as f64,
            (self.first_mjd + self.days.len() as i64) as f64,
        )
    }

    /// Last UTC day (MJD) of observed data; later days come from the predictions.
    pub fn last_observed_mjd(&self) -> Option<i64> {
        self.last_observed_mjd
    }

    /// Indices at an epoch (errors outside the table, naming `epoch`).
    pub fn indices(
        &self,
        epoch: &Epoch,
        mode: Interpolation,
        ap_history: bool,
    ) -> Result<SpaceWeatherAt> {
        let (mjd, sec) = epoch.utc_mjd_and_seconds();
        let t = mjd as f64 + sec / DAY_S;
        let (lo, hi) = self.coverage_mjd();
        if !(t >= lo && t <= hi) {
            return Err(invalid(
                "epoch",
                format!(
                    "{} (MJD {t:.3}) is outside the space-weather table coverage MJD {lo} to {hi}",
                    epoch.to_iso_utc()
                ),
            ));
        }
        Ok(self.lookup(mjd, sec, mode, ap_history))
    }

    /// Indices at UTC day `mjd`, second `sec`, with every look-up clamped into the table.
    fn lookup(&self, mjd: i64, sec: f64, mode: Interpolation, ap_history: bool) -> SpaceWeatherAt {
        let x = (mjd - self.first_mjd) as f64 + sec.clamp(0.0, DAY_S) / DAY_S;
        let (f107, f107a, ap_daily) = match mode {
            Interpolation::Step => {
                let day = x.floor() as i64;
                (
                    self.day(day - 1).f107_obs,
                    self.day(day).f107a_obs,
                    self.day(day).ap_avg,
                )
            }
            Interpolation::Cubic => (
                self.daily_cubic(x, |t, j| t.day(j - 1).f107_obs),
                self.daily_cubic(x, |t, j| t.day(j).f107a_obs),
                self.daily_cubic(x, |t, j| t.day(j).ap_avg),
            ),
        };
        // 3-hourly Ap `m` slots (3 h each) before the epoch.
        let slot0 = (x * 8.0).floor() as i64;
        let ap_back = |m: i64| match mode {
            Interpolation::Step => self.ap3(slot0 - m),
            Interpolation::Cubic => self.ap3_cubic(x - m as f64 / 8.0),
        };
        let history = ap_history.then(|| {
            let mean = |m0: i64| (m0..m0 + 8).map(ap_back).sum::<f64>() / 8.0;
            [
                ap_daily,
                ap_back(0),
                ap_back(1),
                ap_back(2),
                ap_back(3),
                mean(4),
                mean(12),
            ]
        });
        SpaceWeatherAt {
            f107,
            f107a,
            ap_daily,
            ap_history: history,
        }
    }

    /// Day `j` counted from the first day, clamped into the table.
    fn day(&self, j: i64) -> &Day {
        &self.days[j.clamp(0, self.days.len() as i64 - 1) as usize]
    }

    /// 3-hourly Ap of slot `k` counted from the first day's 00–03 h slot (clamped).
    fn ap3(&self, k: i64) -> f64 {
        let k = k.clamp(0, self.days.len() as i64 * 8 - 1);
        self.days[(k / 8) as usize].ap3[(k % 8) as usize]
    }

    /// PCHIP through daily samples `value(j)` placed at noon of day j; `x` in days.
    fn daily_cubic(&self, x: f64, value: impl Fn(&CssiTable, i64) -> f64) -> f64 {
        let u = x - 0.5;
        let j = u.floor() as i64;
        let y = [
            value(self, j - 1),
            value(self, j),
            value(self, j + 1),
            value(self, j + 2),
        ];
        pchip4(y, u - j as f64).max(0.0)
    }

    /// PCHIP through the 3-hourly Ap placed at the middle of each slot; `x` in days.
    fn ap3_cubic(&self, x: f64) -> f64 {
        let u = x * 8.0 - 0.5;
        let k = u.floor() as i64;
        let y = [
            self.ap3(k - 1),
            self.ap3(k),
            self.ap3(k + 1),
            self.ap3(k + 2),
        ];
        pchip4(y, u - k as f64).max(0.0)
    }
}

/// A [`SpaceWeather`] source backed by a CSSI table. Epochs outside the table are clamped to
/// its ends (use [`TableSpaceWeather::try_at`] to get an error instead).
#[derive(Clone, Debug)]
pub struct TableSpaceWeather {
    pub table: Arc<CssiTable>,
    pub mode: Interpolation,
    pub ap_history: bool,
}

impl TableSpaceWeather {
    pub fn new(table: Arc<CssiTable>, mode: Interpolation, ap_history: bool) -> TableSpaceWeather {
        TableSpaceWeather {
            table,
            mode,
            ap_history,
        }
    }

    /// Backed by the shipped table.
    pub fn shipped(mode: Interpolation, ap_history: bool) -> TableSpaceWeather {
        TableSpaceWeather::new(CssiTable::shipped_arc(), mode, ap_history)
    }

    /// Indices, or an error naming `epoch` outside the table coverage.
    pub fn try_at(&self, epoch: &Epoch) -> Result<SpaceWeatherAt> {
        self.table.indices(epoch, self.mode, self.ap_history)
    }
}

impl SpaceWeather for TableSpaceWeather {
    fn coverage_mjd(&self) -> Option<(f64, f64)> {
        Some(self.table.coverage_mjd())
    }

    fn at(&self, epoch: &Epoch) -> SpaceWeatherAt {
        let (mjd, sec) = epoch.utc_mjd_and_seconds();
        let (lo, hi) = self.table.coverage_mjd();
        let t = mjd as f64 + sec / DAY_S;
        let (mjd, sec) = if t < lo {
            (lo as i64, 0.0)
        } else if t >= hi {
            (hi as i64 - 1, DAY_S)
        } else {
            (mjd, sec)
        };
        self.table.lookup(mjd, sec, self.mode, self.ap_history)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(iso: &str) -> Epoch {
        Epoch::from_iso(iso).unwrap()
    }

    const ROW_0313: &str = "2026 03 13 2626 17 33 40 23 43 17 23 30 57 267  18  27   9  32   6   9  15  67  23 1.1 5  83 118.9 0 125.4 141.3 120.3 127.1 145.2";

    #[test]
    fn plain_decimals_parse_as_str_parse_does() {
        for t in [
            "0",
            "7",
            "123",
            "123.4",
            "0.1",
            "99999.999",
            "1.",
            ".5",
            "000123.450",
            "180.0",
            "67.3",
            "999999999999999",
        ] {
            assert_eq!(
                plain_decimal(t).map(f64::to_bits),
                Some(t.parse::<f64>().unwrap().to_bits()),
                "{t}"
            );
        }
        for t in [
            "",
            ".",
            "-1",
            "+1",
            "1e3",
            "1.2.3",
            "nan",
            "1234567890123456",
            "1.1234567",
        ] {
            assert_eq!(plain_decimal(t), None, "{t}");
        }
        // every number token of the shipped table
        for line in SHIPPED_TEXT.lines() {
            for t in line.split_ascii_whitespace() {
                if let (Some(a), Ok(b)) = (plain_decimal(t), t.parse::<f64>()) {
                    assert_eq!(a.to_bits(), b.to_bits(), "{t}");
                }
            }
        }
    }

    #[test]
    fn shipped_table_covers_1957_to_2096() {
        let t = CssiTable::shipped();
        let (lo, hi) = t.coverage_mjd();
        assert_eq!(lo, (mjd_from_calendar(1957, 10, 1) + 3) as f64);
        assert_eq!(hi, mjd_from_calendar(2096, 11, 1) as f64);
        assert_eq!(t.last_observed_mjd(), Some(mjd_from_calendar(2026, 3, 15)));
    }

    #[test]
    fn step_indices_are_the_published_values() {
        let t = CssiTable::shipped();
        let sw = t
            .indices(&at("2026-03-14T10:30:00Z"), Interpolation::Step, true)
            .unwrap();
        assert_eq!(sw.f107, 120.3); // observed F10.7 of 2026-03-13
        assert_eq!(sw.f107a, 126.4); // observed Ctr81 of 2026-03-14
        assert_eq!(sw.ap_daily, 40.0);
        let h = sw.ap_history.unwrap();
        assert_eq!(&h[..5], &[40.0, 32.0, 39.0, 67.0, 80.0]);
        assert_eq!(h[5], 183.0 / 8.0); // all eight slots of 2026-03-13
        assert_eq!(h[6], 53.0 / 8.0); // all eight slots of 2026-03-12
        let no_hist = t
            .indices(&at("2026-03-14T10:30:00Z"), Interpolation::Step, false)
            .unwrap();
        assert_eq!(no_hist.ap_history, None);
    }

    #[test]
    fn cubic_passes_through_the_samples_at_their_centres() {
        let t = CssiTable::shipped();
        let noon = t
            .indices(&at("2026-03-14T12:00:00Z"), Interpolation::Cubic, false)
            .unwrap();
        assert!((noon.f107 - 120.3).abs() < 1e-9 && (noon.f107a - 126.4).abs() < 1e-9);
        assert!((noon.ap_daily - 40.0).abs() < 1e-9);
        let step = t
            .indices(&at("2026-03-14T10:30:00Z"), Interpolation::Step, true)
            .unwrap();
        let cubic = t
            .indices(&at("2026-03-14T10:30:00Z"), Interpolation::Cubic, true)
            .unwrap();
        for k in 1..7 {
            assert!(
                (step.ap_history.unwrap()[k] - cubic.ap_history.unwrap()[k]).abs() < 1e-9,
                "{k}"
            );
        }
    }

    #[test]
    fn cubic_is_continuous_across_midnight_and_step_is_not() {
        let t = CssiTable::shipped();
        let before = at("2026-03-13T23:59:59.999Z");
        let after = at("2026-03-14T00:00:00.000Z");
        let c0 = t.indices(&before, Interpolation::Cubic, true).unwrap();
        let c1 = t.indices(&after, Interpolation::Cubic, true).unwrap();
        let close = |a: f64, b: f64| (a - b).abs() < 1e-3;
        assert!(
            close(c0.f107, c1.f107) && close(c0.f107a, c1.f107a) && close(c0.ap_daily, c1.ap_daily)
        );
        for k in 0..7 {
            assert!(
                close(c0.ap_history.unwrap()[k], c1.ap_history.unwrap()[k]),
                "{k}"
            );
        }
        let s0 = t.indices(&before, Interpolation::Step, true).unwrap();
        let s1 = t.indices(&after, Interpolation::Step, true).unwrap();
        assert!((s0.f107 - s1.f107).abs() > 0.4 && (s0.ap_daily - s1.ap_daily).abs() > 10.0);
    }

    #[test]
    fn cubic_never_overshoots_below_zero_or_between_flat_samples() {
        for s in (0..=100).map(|i| i as f64 / 100.0) {
            let v = pchip4([0.0, 0.0, 10.0, 10.0], s);
            assert!((0.0..=10.0).contains(&v));
            assert_eq!(pchip4([5.0, 0.0, 0.0, 7.0], s), 0.0);
            let w = pchip4([300.0, 2.0, 0.0, 400.0], s);
            assert!((0.0..=2.0).contains(&w), "{w}");
        }
        // Scan a stormy stretch: cubic Ap stays within the range of the published values.
        let t = CssiTable::shipped();
        let start = at("2003-10-27T00:00:00Z");
        for i in 0..(6 * 24 * 4) {
            let sw = t
                .indices(
                    &start.plus_seconds(i as f64 * 900.0),
                    Interpolation::Cubic,
                    true,
                )
                .unwrap();
            let h = sw.ap_history.unwrap();
            assert!(h.iter().all(|v| (0.0..=400.0).contains(v)) && sw.f107 > 0.0);
        }
    }

    #[test]
    fn gap_between_daily_and_monthly_predictions_holds_the_last_day() {
        let t = CssiTable::shipped();
        let gap = t
            .indices(&at("2026-04-30T06:00:00Z"), Interpolation::Step, false)
            .unwrap();
        let prev = t
            .indices(&at("2026-04-29T06:00:00Z"), Interpolation::Step, false)
            .unwrap();
        assert_eq!(gap.ap_daily, prev.ap_daily);
        assert_eq!(gap.f107a, prev.f107a);
        let may = t
            .indices(&at("2026-05-15T00:00:00Z"), Interpolation::Step, false)
            .unwrap();
        assert_eq!((may.f107a, may.ap_daily), (132.6, 16.0)); // the May 2026 monthly row
    }

    #[test]
    fn outside_coverage_is_an_error_naming_epoch() {
        let t = CssiTable::shipped();
        let e = t
            .indices(&at("1957-10-02T00:00:00Z"), Interpolation::Step, false)
            .unwrap_err();
        assert!(e.to_string().contains("epoch"), "{e}");
        assert!(t
            .indices(&at("2100-01-01T00:00:00Z"), Interpolation::Cubic, false)
            .is_err());
        // The trait clamps instead.
        let src = TableSpaceWeather::shipped(Interpolation::Step, true);
        let early = src.at(&at("1900-01-01T00:00:00Z"));
        let first = src.try_at(&at("1957-10-04T00:00:00Z")).unwrap();
        assert_eq!(early, first);
        assert!(src.try_at(&at("1900-01-01T00:00:00Z")).is_err());
    }

    #[test]
    fn a_user_table_of_the_same_format_parses() {
        let mut text = String::from("DATATYPE CssiSpaceWeather\nBEGIN OBSERVED\n");
        for d in 10..16 {
            text.push_str(&ROW_0313.replacen("03 13", &format!("03 {d}"), 1));
            text.push('\n');
        }
        text.push_str("END OBSERVED\n");
        let t = CssiTable::parse(&text).unwrap();
        assert_eq!(
            t.coverage_mjd(),
            (
                (mjd_from_calendar(2026, 3, 13)) as f64,
                mjd_from_calendar(2026, 3, 16) as f64
            )
        );
        let sw = t
            .indices(&at("2026-03-14T00:00:00Z"), Interpolation::Step, false)
            .unwrap();
        assert_eq!((sw.f107, sw.f107a, sw.ap_daily), (120.3, 127.1, 23.0));
    }

    #[test]
    fn malformed_tables_are_data_errors() {
        assert!(CssiTable::parse("").is_err());
        let short = format!("BEGIN OBSERVED\n{}\nEND OBSERVED\n", &ROW_0313[..60]);
        let e = CssiTable::parse(&short).unwrap_err();
        assert!(e.to_string().contains("line 2"), "{e}");
        let neg = format!(
            "BEGIN OBSERVED\n{}\nEND OBSERVED\n",
            ROW_0313.replace("120.3", "-20.3")
        );
        assert!(CssiTable::parse(&neg).is_err());
    }
}
