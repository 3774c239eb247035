//! The NRLMSISE-00 coefficient tables, read from the model distribution's block-data file
//! (`data/nrlmsise00/nrlmsise-00_data.c`) on first use. Only the numbers are taken from it:
//! each named initialiser `double NAME[..] = { ... };` is scanned for its numeric literals.

use std::sync::OnceLock;

use crate::error::{DeorbitError, Result};

const DATA_TEXT: &str = include_str!("../../../../../../data/nrlmsise00/nrlmsise-00_data.c");

/// Length of one parameter set of the upper-atmosphere expansion (G(L) in the paper).
pub const UPPER_LEN: usize = 150;
/// Length of one parameter set of the lower-atmosphere expansion.
pub const LOWER_LEN: usize = 100;

/// Phase angles of one parameter set, pre-evaluated as (cos, sin) pairs so that the harmonic
/// terms `cos(w·(x − p_k))` cost a multiply–add per call instead of a transcendental.
#[derive(Clone, Debug)]
pub struct Phases {
    /// Indexed like the parameter vector; only the entries the model uses as phases are filled.
    pub cs: Vec<(f64, f64)>,
}

/// One parameter vector plus its pre-evaluated phases.
#[derive(Clone, Debug)]
pub struct ParamSet {
    pub p: Vec<f64>,
    pub ph: Phases,
}

impl ParamSet {
    fn new(p: Vec<f64>, phase_spec: &[(usize, f64)]) -> ParamSet {
        let mut cs = vec![(1.0, 0.0); p.len()];
        for &(k, w) in phase_spec {
            let a = w * p[k];
            cs[k] = (a.cos(), a.sin());
        }
        ParamSet {
            p,
            ph: Phases { cs },
        }
    }
}

/// Model constants that multiply the phase parameters (as published with the model; they are
/// slightly rounded values of 2π/365, π/180, 2π/86400 and π/12, and part of its definition).
pub const DR: f64 = 1.72142e-2;
pub const DGTR: f64 = 1.74533e-2;
pub const SR: f64 = 7.2722e-5;
pub const HR: f64 = 0.2618;

/// Phase parameters of the upper expansion: (index, angular factor).
const UPPER_PHASES: &[(usize, f64)] = &[
    (31, DR),
    (17, 2.0 * DR),
    (13, DR),
    (38, 2.0 * DR),
    (124, HR),
    (131, HR),
    (71, SR),
    (79, SR),
    (58, SR),
    (75, SR),
    (63, DGTR),
    (97, DGTR),
    (118, DGTR),
    (136, DGTR),
];

/// Phase parameters of the lower expansion.
const LOWER_PHASES: &[(usize, f64)] = &[
    (31, DR),
    (17, 2.0 * DR),
    (13, DR),
    (38, 2.0 * DR),
    (81, DR),
    (86, 2.0 * DR),
    (84, DR),
    (88, 2.0 * DR),
];

/// All tables of the model.
#[derive(Clone, Debug)]
pub struct Coefficients {
    /// Exospheric temperature.
    pub pt: ParamSet,
    /// Species densities at the lower boundary: He, O, N2, TLB, O2, Ar, H, N, hot O.
    pub pd: Vec<ParamSet>,
    /// Temperature gradient at the lower boundary.
    pub ps: ParamSet,
    /// Turbopause and chemistry correction parameters (2 × 25).
    pub pdl: [[f64; 25]; 2],
    /// Lower-thermosphere temperature nodes (4 sets).
    pub ptl: Vec<ParamSet>,
    /// Mesosphere / stratosphere / troposphere temperature nodes (10 sets).
    pub pma: Vec<ParamSet>,
    /// Mid-level scalars.
    pub ptm: [f64; 10],
    /// Per-species mid-level scalars (8 × 10).
    pub pdm: [[f64; 10]; 8],
    /// Average node temperatures of the lower atmosphere.
    pub pavgm: [f64; 10],
    /// The eleven upper-expansion sets (`pt`, `ps`, `pd[0..9]`) side by side, for evaluating them
    /// together (see [`UpperBatch`]).
    pub upper_batch: Box<UpperBatch>,
}

/// Number of lanes of [`UpperBatch`]: the eleven upper-expansion sets and one spare lane, so that
/// the lanes fill whole SIMD registers of 2 and 4 doubles.
pub const LANES: usize = 12;
/// Lane of the exospheric-temperature set `pt`.
pub const LANE_PT: usize = 0;
/// Lane of the lower-boundary gradient set `ps`.
pub const LANE_PS: usize = 1;

/// Lane of the boundary-density set `pd[k]` (k = 0..9; `pd[3]` is the lower-boundary temperature).
pub const fn lane_pd(k: usize) -> usize {
    2 + k
}

/// The upper-expansion parameter sets stored lane-major: `p[k][lane]` is parameter k of the set in
/// `lane`, and `c[k][lane]`, `s[k][lane]` the cosine and sine of its phase k (1 and 0 where k is not
/// a phase). One pass over the lanes then evaluates every set with the same operations, which the
/// compiler turns into SIMD arithmetic; each lane's operations are exactly those of one set.
#[derive(Clone, Debug)]
pub struct UpperBatch {
    pub p: [[f64; LANES]; UPPER_LEN],
    pub c: [[f64; LANES]; UPPER_LEN],
    pub s: [[f64; LANES]; UPPER_LEN],
    /// For each lane, the first lane with the same daily-activity parameters (p43, p44), so that
    /// the activity function is evaluated once per distinct pair.
    pub daily_first: [usize; LANES],
}

impl UpperBatch {
    fn new(sets: &[&ParamSet]) -> Box<UpperBatch> {
        let mut b = Box::new(UpperBatch {
            p: [[0.0; LANES]; UPPER_LEN],
            c: [[1.0; LANES]; UPPER_LEN],
            s: [[0.0; LANES]; UPPER_LEN],
            daily_first: [0; LANES],
        });
        // the spare lane repeats the last set (its result is never read; it keeps every lane finite)
        let last = sets[sets.len() - 1];
        for j in 0..LANES {
            let set = sets.get(j).copied().unwrap_or(last);
            for k in 0..UPPER_LEN {
                b.p[k][j] = set.p[k];
                (b.c[k][j], b.s[k][j]) = set.ph.cs[k];
            }
        }
        for j in 0..LANES {
            let key = |i: usize| (b.p[43][i], b.p[44][i]);
            b.daily_first[j] = (0..j).find(|&i| key(i) == key(j)).unwrap_or(j);
        }
        b
    }
}

/// The parsed tables (parsed once; the shipped file is known good, a failure is a build defect).
pub fn coefficients() -> &'static Coefficients {
    static TABLES: OnceLock<Coefficients> = OnceLock::new();
    TABLES.get_or_init(|| match parse_coefficients(DATA_TEXT) {
        Ok(c) => c,
        Err(e) => panic!("shipped NRLMSISE-00 coefficient file is malformed: {e}"),
    })
}

/// Parses the block-data source text into the tables.
pub fn parse_coefficients(text: &str) -> Result<Coefficients> {
    let clean = strip_comments(text);
    let pt = named_array(&clean, "pt", UPPER_LEN)?;
    let pd = named_array(&clean, "pd", 9 * UPPER_LEN)?;
    let ps = named_array(&clean, "ps", UPPER_LEN)?;
    let pdl = named_array(&clean, "pdl", 50)?;
    let ptl = named_array(&clean, "ptl", 4 * LOWER_LEN)?;
    let pma = named_array(&clean, "pma", 10 * LOWER_LEN)?;
    let ptm = named_array(&clean, "ptm", 10)?;
    let pdm = named_array(&clean, "pdm", 80)?;
    let pavgm = named_array(&clean, "pavgm", 10)?;
    // `sam` is part of the distribution but unused by the model; still check it is present.
    named_array(&clean, "sam", LOWER_LEN)?;

    let rows = |v: &[f64], n: usize, spec: &[(usize, f64)]| -> Vec<ParamSet> {
        v.chunks(n)
            .map(|c| ParamSet::new(c.to_vec(), spec))
            .collect()
    };
    let mut pdl2 = [[0.0; 25]; 2];
    for (r, chunk) in pdl.chunks(25).enumerate() {
        pdl2[r].copy_from_slice(chunk);
    }
    let mut pdm2 = [[0.0; 10]; 8];
    for (r, chunk) in pdm.chunks(10).enumerate() {
        pdm2[r].copy_from_slice(chunk);
    }
    let mut ptm2 = [0.0; 10];
    ptm2.copy_from_slice(&ptm[..10]);
    let mut pavgm2 = [0.0; 10];
    pavgm2.copy_from_slice(&pavgm);
    let pt = ParamSet::new(pt, UPPER_PHASES);
    let pd = rows(&pd, UPPER_LEN, UPPER_PHASES);
    let ps = ParamSet::new(ps, UPPER_PHASES);
    let mut lanes = vec![&pt, &ps];
    lanes.extend(pd.iter());
    let upper_batch = UpperBatch::new(&lanes);
    Ok(Coefficients {
        pt,
        pd,
        ps,
        upper_batch,
        pdl: pdl2,
        ptl: rows(&ptl, LOWER_LEN, LOWER_PHASES),
        pma: rows(&pma, LOWER_LEN, LOWER_PHASES),
        ptm: ptm2,
        pdm: pdm2,
        pavgm: pavgm2,
    })
}

fn strip_comments(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(start) = rest.find("/*") {
        out.push_str(&rest[..start]);
        match rest[start + 2..].find("*/") {
            Some(end) => rest = &rest[start + 2 + end + 2..],
            None => {
                rest = "";
                break;
            }
        }
    }
    out.push_str(rest);
    out
}

/// The numbers of the initialiser of `double NAME[...]... = { ... };`, exactly `expected` of them
/// (a declared size larger than the initialiser, as for `ptm[50]`, is allowed: the remainder is
/// zero in C and unused by the model).
fn named_array(text: &str, name: &str, expected: usize) -> Result<Vec<f64>> {
    let err = |m: String| DeorbitError::Data(format!("NRLMSISE-00 table `{name}`: {m}"));
    let mut search = 0;
    let body = loop {
        let Some(pos) = text[search..].find("double") else {
            return Err(err("declaration not found".into()));
        };
        let after = &text[search + pos + "double".len()..];
        let trimmed = after.trim_start();
        let ident: String = trimmed
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        if ident == name && trimmed[ident.len()..].trim_start().starts_with('[') {
            let open = after
                .find('{')
                .ok_or_else(|| err("no initialiser".into()))?;
            let close = after[open..]
                .find("};")
                .ok_or_else(|| err("unterminated initialiser".into()))?;
            break &after[open + 1..open + close];
        }
        search += pos + "double".len();
    };
    let mut values = Vec::with_capacity(expected);
    for token in
        body.split(|c: char| c == ',' || c == '{' || c == '}' || c == '\\' || c.is_whitespace())
    {
        if token.is_empty() {
            continue;
        }
        let v: f64 = token
            .parse()
            .map_err(|_| err(format!("bad number `{token}`")))?;
        values.push(v);
    }
    if values.len() != expected {
        return Err(err(format!(
            "expected {expected} numbers, found {}",
            values.len()
        )));
    }
    Ok(values)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_tables_parse_with_known_entries() {
        let c = coefficients();
        assert_eq!(c.pd.len(), 9);
        assert_eq!(c.pma.len(), 10);
        assert_eq!(c.ptl.len(), 4);
        assert_eq!(c.pt.p[0], 9.86573e-01);
        assert_eq!(c.pt.p[149], 0.0);
        assert_eq!(c.pdl[1][24], 9.49154e-01);
        assert_eq!(c.pavgm[9], 0.0);
        assert_eq!(c.pavgm[6], 2.86760e+02);
        // Every lower-atmosphere set carries the parameter-set tag 2 at index 99.
        assert!(c.pma.iter().chain(c.ptl.iter()).all(|s| s.p[99] == 2.0));
        let (cz, sz) = c.pt.ph.cs[13];
        assert!(
            (cz - (DR * c.pt.p[13]).cos()).abs() < 1e-15
                && (sz - (DR * c.pt.p[13]).sin()).abs() < 1e-15
        );
    }

    #[test]
    fn malformed_tables_are_errors() {
        assert!(parse_coefficients("double pt[150] = { 1.0, 2.0 };").is_err());
        assert!(parse_coefficients("nothing here").is_err());
        let bad = DATA_TEXT.replacen("9.86573E-01", "9.86x73E-01", 1);
        assert!(parse_coefficients(&bad).is_err());
    }
}
