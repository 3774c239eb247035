//! Parsing of the IAGA coefficient files: the SHC format (IGRF-13, IGRF-14) and the older
//! IAGA table format with a final secular-variation column (IGRF-12).
//!
//! Both are turned into one shape: a list of epochs (decimal years) with a full set of Schmidt
//! semi-normalised Gauss coefficients (nT) at each, linear in time between them. For the table
//! format the secular-variation column is turned into one more epoch, 5 years after the last
//! main-field epoch (`g(t_last + 5) = g(t_last) + 5 * sv`), which is exactly the IAGA rule for the
//! prediction interval.

use crate::error::{DeorbitError, Result};

/// Highest degree of every IGRF generation here.
pub const N_MAX: usize = 13;

/// One set of Gauss coefficients: `g[n][m]`, `h[n][m]` in nT, `n` in 1..=13, `m` in 0..=n.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaussSet {
    pub g: [[f64; N_MAX + 1]; N_MAX + 1],
    pub h: [[f64; N_MAX + 1]; N_MAX + 1],
}

impl GaussSet {
    pub const ZERO: GaussSet = GaussSet {
        g: [[0.0; N_MAX + 1]; N_MAX + 1],
        h: [[0.0; N_MAX + 1]; N_MAX + 1],
    };
}

/// A whole generation: epochs (ascending decimal years) and the coefficients at each.
#[derive(Clone, Debug)]
pub struct CoefficientTable {
    pub epochs: Vec<f64>,
    pub sets: Vec<GaussSet>,
}

fn data_err(what: &str, line_no: usize) -> DeorbitError {
    DeorbitError::Data(format!(
        "IGRF coefficient file, line {}: {what}",
        line_no + 1
    ))
}

fn parse_floats(cols: &[&str], line_no: usize) -> Result<Vec<f64>> {
    cols.iter()
        .map(|c| {
            c.parse::<f64>()
                .map_err(|_| data_err(&format!("not a number: {c:?}"), line_no))
        })
        .collect()
}

fn check_degree(n: i64, m: i64, line_no: usize) -> Result<(usize, usize)> {
    if n < 1 || n as usize > N_MAX || m.unsigned_abs() as i64 > n {
        return Err(data_err(&format!("bad degree/order {n} {m}"), line_no));
    }
    Ok((n as usize, m.unsigned_abs() as usize))
}

/// Parses an SHC file: comment lines `#`, a header line `nmin nmax ntimes order steps ...`,
/// a line of epochs, then rows `n m c(t0) c(t1) ...` with `m < 0` meaning `h[n][|m|]`.
pub fn parse_shc(text: &str) -> Result<CoefficientTable> {
    let mut lines = text.lines().enumerate().filter(|(_, l)| {
        let t = l.trim();
        !t.is_empty() && !t.starts_with('#')
    });
    let (hno, header) = lines.next().ok_or_else(|| data_err("missing header", 0))?;
    let hcols: Vec<&str> = header.split_whitespace().collect();
    if hcols.len() < 3 {
        return Err(data_err("short header", hno));
    }
    let ntimes: usize = hcols[2]
        .parse()
        .map_err(|_| data_err("bad number of epochs", hno))?;
    let (eno, eline) = lines
        .next()
        .ok_or_else(|| data_err("missing epoch line", hno))?;
    let epochs = parse_floats(&eline.split_whitespace().collect::<Vec<_>>(), eno)?;
    if epochs.len() != ntimes || ntimes < 2 {
        return Err(data_err("epoch count does not match header", eno));
    }
    let mut sets = vec![GaussSet::ZERO; ntimes];
    let mut rows = 0usize;
    for (no, line) in lines {
        let cols: Vec<&str> = line.split_whitespace().collect();
        if cols.len() != ntimes + 2 {
            return Err(data_err("wrong number of columns", no));
        }
        let n: i64 = cols[0].parse().map_err(|_| data_err("bad degree", no))?;
        let m: i64 = cols[1].parse().map_err(|_| data_err("bad order", no))?;
        let (nu, mu) = check_degree(n, m, no)?;
        let vals = parse_floats(&cols[2..], no)?;
        for (set, v) in sets.iter_mut().zip(vals) {
            if m >= 0 {
                set.g[nu][mu] = v;
            } else {
                set.h[nu][mu] = v;
            }
        }
        rows += 1;
    }
    if rows != N_MAX * (N_MAX + 2) {
        return Err(DeorbitError::Data(format!(
            "IGRF SHC file: expected 195 rows, found {rows}"
        )));
    }
    Ok(CoefficientTable { epochs, sets })
}

/// Parses the IAGA table format (`igrfNNcoeffs.txt`): a header row whose epoch columns start
/// after `g/h n m`, then rows `g|h n m c(t0) ... c(tK) sv`.
pub fn parse_iaga_table(text: &str) -> Result<CoefficientTable> {
    let mut epochs: Vec<f64> = Vec::new();
    let mut sets: Vec<GaussSet> = Vec::new();
    let mut rows = 0usize;
    for (no, line) in text.lines().enumerate() {
        let cols: Vec<&str> = line.split_whitespace().collect();
        if cols.first() == Some(&"g/h") {
            // `g/h n m 1900.0 ... 2015.0 2015-20`: every column that parses is a main-field epoch.
            epochs = cols[3..]
                .iter()
                .filter_map(|c| c.parse::<f64>().ok())
                .collect();
            if epochs.len() < 2 {
                return Err(data_err("too few epochs in header", no));
            }
            sets = vec![GaussSet::ZERO; epochs.len() + 1];
            continue;
        }
        let kind = match cols.first() {
            Some(&"g") => 'g',
            Some(&"h") => 'h',
            _ => continue,
        };
        if sets.is_empty() {
            return Err(data_err("coefficient row before the epoch header", no));
        }
        let k = epochs.len();
        if cols.len() != k + 4 {
            return Err(data_err("wrong number of columns", no));
        }
        let n: i64 = cols[1].parse().map_err(|_| data_err("bad degree", no))?;
        let m: i64 = cols[2].parse().map_err(|_| data_err("bad order", no))?;
        let (nu, mu) = check_degree(n, m, no)?;
        let vals = parse_floats(&cols[3..], no)?;
        let predicted = vals[k - 1] + 5.0 * vals[k];
        for (i, set) in sets.iter_mut().enumerate() {
            let v = if i < k { vals[i] } else { predicted };
            if kind == 'g' {
                set.g[nu][mu] = v;
            } else {
                set.h[nu][mu] = v;
            }
        }
        rows += 1;
    }
    if rows != N_MAX * (N_MAX + 2) {
        return Err(DeorbitError::Data(format!(
            "IGRF table file: expected 195 rows, found {rows}"
        )));
    }
    let last = *epochs.last().unwrap_or(&0.0);
    epochs.push(last + 5.0);
    Ok(CoefficientTable { epochs, sets })
}

impl CoefficientTable {
    /// Coefficients linearly interpolated (or extrapolated with the last interval's rate) at
    /// decimal year `year`, which the caller keeps inside `[epochs[0], epochs[last]]`.
    pub fn at_year(&self, year: f64) -> GaussSet {
        let e = &self.epochs;
        let last = e.len() - 2;
        let i = e
            .iter()
            .skip(1)
            .position(|&t| year < t)
            .unwrap_or(last)
            .min(last);
        let w = (year - e[i]) / (e[i + 1] - e[i]);
        let (a, b) = (&self.sets[i], &self.sets[i + 1]);
        let mut out = GaussSet::ZERO;
        for n in 1..=N_MAX {
            for m in 0..=n {
                out.g[n][m] = a.g[n][m] + w * (b.g[n][m] - a.g[n][m]);
                out.h[n][m] = a.h[n][m] + w * (b.h[n][m] - a.h[n][m]);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SHC14: &str = include_str!("../../../../../../data/igrf/IGRF14.shc");
    const TAB12: &str = include_str!("../../../../../../data/igrf/igrf12coeffs.txt");

    #[test]
    fn shc_parses_known_values() {
        let t = parse_shc(SHC14).unwrap();
        assert_eq!(t.epochs.len(), 27);
        assert_eq!(t.epochs[26], 2030.0);
        let i2020 = t.epochs.iter().position(|&e| e == 2020.0).unwrap();
        assert_eq!(t.sets[i2020].g[1][0], -29403.41);
        assert_eq!(t.sets[i2020].h[1][1], 4653.35);
        assert_eq!(t.sets[0].h[2][2], 1121.0);
    }

    #[test]
    fn table_parses_and_builds_prediction_epoch() {
        let t = parse_iaga_table(TAB12).unwrap();
        assert_eq!(*t.epochs.last().unwrap(), 2020.0);
        let k = t.epochs.len() - 2;
        assert_eq!(t.epochs[k], 2015.0);
        assert_eq!(t.sets[k].g[1][0], -29442.0);
        assert!((t.sets[k + 1].g[1][0] - (-29442.0 + 5.0 * 10.3)).abs() < 1e-9);
        assert_eq!(t.sets[k].h[13][13], -0.8);
    }

    #[test]
    fn interpolation_is_linear_and_hits_nodes() {
        let t = parse_shc(SHC14).unwrap();
        let a = t.at_year(2020.0).g[1][0];
        let b = t.at_year(2025.0).g[1][0];
        let mid = t.at_year(2022.5).g[1][0];
        assert_eq!(a, -29403.41);
        assert_eq!(b, -29350.0);
        assert!((mid - 0.5 * (a + b)).abs() < 1e-9);
        assert_eq!(t.at_year(2030.0).g[1][0], -29287.0);
    }

    #[test]
    fn malformed_files_are_data_errors() {
        assert!(parse_shc("# nothing\n").is_err());
        assert!(parse_shc("1 13 2 2 1\n2000.0 2005.0\n 1 0 1.0\n").is_err());
        assert!(parse_iaga_table("g 1 0 1 2\n").is_err());
    }
}
