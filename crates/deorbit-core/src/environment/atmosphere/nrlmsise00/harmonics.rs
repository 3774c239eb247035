//! The model's spherical-harmonic / time expansions: G(L) of the upper atmosphere (paper eq. A22,
//! "globe7") and the reduced expansion of the lower atmosphere ("glob7s").
//!
//! Everything that depends only on the inputs (associated Legendre functions of latitude,
//! harmonics of local time, day of year, UT and longitude) is evaluated once per model call in
//! [`Context`]; each parameter set then costs only arithmetic. Phase-shifted cosines
//! `cos(w·(x − p_k))` use the pre-evaluated (cos, sin) of `w·p_k` stored with the tables.

use super::data::{lane_pd, ParamSet, UpperBatch, DGTR, DR, HR, LANES, LANE_PS, LANE_PT, SR};

/// Switch vector of the model, already split into the "main effect" (`sw`) and the
/// "cross term" (`swc`) factors. Index 0 is unused (units are always SI here).
#[derive(Clone, Copy, Debug)]
pub struct SwitchFactors {
    pub sw: [f64; 24],
    pub swc: [f64; 24],
}

impl SwitchFactors {
    /// From user switch values: 1 = on, 0 = off, 2 = main effect off but cross terms on;
    /// switch 9 may be −1 (3-hourly Ap history).
    pub fn from_values(values: &[i32; 24]) -> SwitchFactors {
        let mut sw = [0.0; 24];
        let mut swc = [0.0; 24];
        for (i, &v) in values.iter().enumerate() {
            if i == 9 {
                sw[i] = v as f64;
                swc[i] = v as f64;
            } else {
                sw[i] = if v == 1 { 1.0 } else { 0.0 };
                swc[i] = if v > 0 { 1.0 } else { 0.0 };
            }
        }
        SwitchFactors { sw, swc }
    }
}

/// Geomagnetic activity function values carried from one expansion to the next. The lower
/// expansions reuse the value computed by the most recent upper expansion, exactly as the model
/// is defined (its reference implementations share these through common storage).
#[derive(Clone, Copy, Debug)]
pub struct Activity {
    /// Daily-Ap activity function (switch 9 = 1).
    pub daily: f64,
    /// Ap-history activity function (switch 9 = −1).
    pub history: f64,
    /// The parameters (p43, p44) `daily` was computed with (many sets share them).
    daily_key: (f64, f64),
}

impl Default for Activity {
    fn default() -> Self {
        Activity {
            daily: 0.0,
            history: 0.0,
            daily_key: (f64::NAN, f64::NAN),
        }
    }
}

/// Input-dependent quantities shared by all expansions of one call.
#[derive(Clone, Debug)]
pub struct Context {
    /// Associated Legendre functions `leg[m][n]` = P_n^m(sin lat) (model normalisation).
    pub leg: [[f64; 8]; 4],
    pub lat_deg: f64,
    /// F10.7 − F10.7a and F10.7a − 150.
    pub df: f64,
    pub dfa: f64,
    pub ap: f64,
    pub ap_history: [f64; 7],
    pub sw: SwitchFactors,
    /// (cos, sin) of 1×, 2×, 3× the local-time angle.
    tl: [(f64, f64); 3],
    /// (cos, sin) of the annual and semi-annual day-of-year angles.
    yr: [(f64, f64); 2],
    /// (cos, sin) of the UT angle.
    ut: (f64, f64),
    /// (cos, sin) of longitude and twice longitude.
    lon: [(f64, f64); 2],
}

#[allow(clippy::too_many_arguments)]
impl Context {
    pub fn new(
        doy: f64,
        sec: f64,
        lat_deg: f64,
        lon_deg: f64,
        tloc_h: f64,
        f107a: f64,
        f107: f64,
        ap: f64,
        ap_history: [f64; 7],
        sw: SwitchFactors,
    ) -> Context {
        let (c, s) = (lat_deg * DGTR).sin_cos();
        let (c2, s2) = (c * c, s * s);
        let mut leg = [[0.0; 8]; 4];
        leg[0][1] = c;
        leg[0][2] = 0.5 * (3.0 * c2 - 1.0);
        leg[0][3] = 0.5 * (5.0 * c * c2 - 3.0 * c);
        leg[0][4] = (35.0 * c2 * c2 - 30.0 * c2 + 3.0) / 8.0;
        leg[0][5] = (63.0 * c2 * c2 * c - 70.0 * c2 * c + 15.0 * c) / 8.0;
        leg[0][6] = (11.0 * c * leg[0][5] - 5.0 * leg[0][4]) / 6.0;
        leg[1][1] = s;
        leg[1][2] = 3.0 * c * s;
        leg[1][3] = 1.5 * (5.0 * c2 - 1.0) * s;
        leg[1][4] = 2.5 * (7.0 * c2 * c - 3.0 * c) * s;
        leg[1][5] = 1.875 * (21.0 * c2 * c2 - 14.0 * c2 + 1.0) * s;
        leg[1][6] = (11.0 * c * leg[1][5] - 6.0 * leg[1][4]) / 5.0;
        leg[2][2] = 3.0 * s2;
        leg[2][3] = 15.0 * s2 * c;
        leg[2][4] = 7.5 * (7.0 * c2 - 1.0) * s2;
        leg[2][5] = 3.0 * c * leg[2][4] - 2.0 * leg[2][3];
        leg[2][6] = (11.0 * c * leg[2][5] - 7.0 * leg[2][4]) / 4.0;
        leg[2][7] = (13.0 * c * leg[2][6] - 8.0 * leg[2][5]) / 5.0;
        leg[3][3] = 15.0 * s2 * s;
        leg[3][4] = 105.0 * s2 * s * c;
        leg[3][5] = (9.0 * c * leg[3][4] - 7.0 * leg[3][3]) / 2.0;
        leg[3][6] = (11.0 * c * leg[3][5] - 8.0 * leg[3][4]) / 3.0;

        // (cos, sin) of x; the multiples by the angle-addition formulas (one sin_cos per angle)
        let cs = |x: f64| {
            let (s, c) = x.sin_cos();
            (c, s)
        };
        let twice = |(c, s): (f64, f64)| (c * c - s * s, 2.0 * s * c);
        let add =
            |(c1, s1): (f64, f64), (c2, s2): (f64, f64)| (c1 * c2 - s1 * s2, s1 * c2 + c1 * s2);
        let tl1 = cs(HR * tloc_h);
        let tl2 = twice(tl1);
        let tl = [tl1, tl2, add(tl1, tl2)];
        let yr1 = cs(DR * doy);
        let yr = [yr1, twice(yr1)];
        let ut = cs(SR * sec);
        let lon1 = cs(DGTR * lon_deg);
        let lon = [lon1, twice(lon1)];
        Context {
            leg,
            lat_deg,
            df: f107 - f107a,
            dfa: f107a - 150.0,
            ap,
            ap_history,
            sw,
            tl,
            yr,
            ut,
            lon,
        }
    }

    /// cos(a − b) from (cos a, sin a) and (cos b, sin b).
    #[inline]
    fn cos_diff(a: (f64, f64), b: (f64, f64)) -> f64 {
        a.0 * b.0 + a.1 * b.1
    }

    /// cos(DR·(doy − p_k)) (annual wave with the phase parameter k).
    #[inline]
    pub fn annual(&self, set: &ParamSet, k: usize) -> f64 {
        Self::cos_diff(self.yr[0], set.ph.cs[k])
    }

    /// cos(2·DR·(doy − p_k)) (semi-annual wave).
    #[inline]
    pub fn semiannual(&self, set: &ParamSet, k: usize) -> f64 {
        Self::cos_diff(self.yr[1], set.ph.cs[k])
    }

    /// (cos, sin) of the n-th local-time harmonic (n = 1..3).
    #[inline]
    fn local_time(&self, n: usize) -> (f64, f64) {
        self.tl[n - 1]
    }
}

/// Magnetic-activity function of the daily Ap (paper eq. A24a, daily form).
fn daily_activity(p43: f64, p44: f64, ap: f64) -> f64 {
    let apd = ap - 4.0;
    let k = if p43 < 0.0 { 1.0e-5 } else { p43 };
    apd + (p44 - 1.0) * (apd + ((-k * apd).exp() - 1.0) / k)
}

/// Magnetic-activity function of the 3-hourly Ap history (paper eqs. A24a–d): an exponentially
/// weighted sum of the individual and averaged 3-hour values.
fn history_activity([p24, p25, p51, p138]: [f64; 4], lat_deg: f64, aph: &[f64; 7]) -> f64 {
    let decay = (-10800.0 * p51.abs() / (1.0 + p138 * (45.0 - lat_deg.abs())))
        .exp()
        .min(0.99999);
    let k = p24.max(1.0e-4);
    let g = |a: f64| a - 4.0 + (p25 - 1.0) * (a - 4.0 + ((-k * (a - 4.0)).exp() - 1.0) / k);
    let e = decay;
    let (e2, e3, e4) = (e * e, e * e * e, e * e * e * e);
    let e8 = e4 * e4;
    let e12 = e8 * e4;
    let tail = (1.0 - e8) / (1.0 - e);
    let weights = 1.0 + (1.0 - e.powi(19)) / (1.0 - e) * e.sqrt();
    (g(aph[1])
        + (g(aph[2]) * e
            + g(aph[3]) * e2
            + g(aph[4]) * e3
            + (g(aph[5]) * e4 + g(aph[6]) * e12) * tail))
        / weights
}

/// Upper-atmosphere expansion G(L) of one parameter set; returns `p[30] + Σ sw·term`.
/// Updates `act` with this set's activity function, as the model does. The model evaluates all
/// sets at once with [`upper_all`]; this one-set form is the reference it is tested against.
#[cfg(test)]
pub fn upper(set: &ParamSet, ctx: &Context, act: &mut Activity) -> f64 {
    let p = &set.p[..];
    let l = &ctx.leg;
    let SwitchFactors { sw, swc } = ctx.sw;
    let (df, dfa) = (ctx.df, ctx.dfa);
    let mut t = [0.0; 14];

    let cd32 = ctx.annual(set, 31);
    let cd18 = ctx.semiannual(set, 17);
    let cd14 = ctx.annual(set, 13);
    let cd39 = ctx.semiannual(set, 38);

    // Solar flux.
    let flux = p[19] * df + p[20] * df * df;
    t[0] = p[19] * df * (1.0 + p[59] * dfa) + p[20] * df * df + p[21] * dfa + p[29] * dfa * dfa;
    let f1 = 1.0 + (p[47] * dfa + flux) * swc[1];
    let f2 = 1.0 + (p[49] * dfa + flux) * swc[1];
    // Time independent, annual and semi-annual.
    t[1] = (p[1] * l[0][2] + p[2] * l[0][4] + p[22] * l[0][6])
        + p[14] * l[0][2] * dfa * swc[1]
        + p[26] * l[0][1];
    t[2] = p[18] * cd32;
    t[3] = (p[15] + p[16] * l[0][2]) * cd18;
    t[4] = f1 * (p[9] * l[0][1] + p[10] * l[0][3]) * cd14;
    t[5] = p[37] * l[0][1] * cd39;
    // Tides.
    let asym = cd14 * swc[5];
    if sw[7] != 0.0 {
        let (c1, s1) = ctx.local_time(1);
        let a = p[3] * l[1][1] + p[4] * l[1][3] + p[27] * l[1][5] + p[11] * l[1][2] * asym;
        let b = p[6] * l[1][1] + p[7] * l[1][3] + p[28] * l[1][5] + p[12] * l[1][2] * asym;
        t[6] = f2 * (a * c1 + b * s1);
    }
    if sw[8] != 0.0 {
        let (c2, s2) = ctx.local_time(2);
        let a = p[5] * l[2][2] + p[41] * l[2][4] + (p[23] * l[2][3] + p[35] * l[2][5]) * asym;
        let b = p[8] * l[2][2] + p[42] * l[2][4] + (p[33] * l[2][3] + p[36] * l[2][5]) * asym;
        t[7] = f2 * (a * c2 + b * s2);
    }
    if sw[14] != 0.0 {
        let (c3, s3) = ctx.local_time(3);
        let a = p[39] * l[3][3] + (p[93] * l[3][4] + p[46] * l[3][6]) * asym;
        let b = p[40] * l[3][3] + (p[94] * l[3][4] + p[48] * l[3][6]) * asym;
        t[13] = f2 * (a * s3 + b * c3);
    }
    // Geomagnetic activity.
    let history_mode = sw[9] == -1.0;
    let (c1, s1) = ctx.local_time(1);
    let lt_shift = |k: usize| Context::cos_diff((c1, s1), set.ph.cs[k]);
    let mut have_history = false;
    if history_mode {
        if p[51] != 0.0 {
            act.history =
                history_activity([p[24], p[25], p[51], p[138]], ctx.lat_deg, &ctx.ap_history);
            have_history = true;
            t[8] = act.history
                * (p[50]
                    + p[96] * l[0][2]
                    + p[54] * l[0][4]
                    + (p[125] * l[0][1] + p[126] * l[0][3] + p[127] * l[0][5]) * asym
                    + (p[128] * l[1][1] + p[129] * l[1][3] + p[130] * l[1][5])
                        * swc[7]
                        * lt_shift(131));
        }
    } else {
        if act.daily_key != (p[43], p[44]) {
            act.daily = daily_activity(p[43], p[44], ctx.ap);
            act.daily_key = (p[43], p[44]);
        }
        if sw[9] != 0.0 {
            t[8] = act.daily
                * (p[32]
                    + p[45] * l[0][2]
                    + p[34] * l[0][4]
                    + (p[100] * l[0][1] + p[101] * l[0][3] + p[102] * l[0][5]) * asym
                    + (p[121] * l[1][1] + p[122] * l[1][3] + p[123] * l[1][5])
                        * swc[7]
                        * lt_shift(124));
        }
    }
    // Longitude and UT.
    if sw[10] != 0.0 {
        let (clon, slon) = ctx.lon[0];
        if sw[11] != 0.0 {
            let a = p[64] * l[1][2]
                + p[65] * l[1][4]
                + p[66] * l[1][6]
                + p[103] * l[1][1]
                + p[104] * l[1][3]
                + p[105] * l[1][5]
                + swc[5] * (p[109] * l[1][1] + p[110] * l[1][3] + p[111] * l[1][5]) * cd14;
            let b = p[90] * l[1][2]
                + p[91] * l[1][4]
                + p[92] * l[1][6]
                + p[106] * l[1][1]
                + p[107] * l[1][3]
                + p[108] * l[1][5]
                + swc[5] * (p[112] * l[1][1] + p[113] * l[1][3] + p[114] * l[1][5]) * cd14;
            t[10] = (1.0 + p[80] * dfa * swc[1]) * (a * clon + b * slon);
        }
        let ut_shift = |k: usize| Context::cos_diff(ctx.ut, set.ph.cs[k]);
        let lon_shift = |k: usize| Context::cos_diff(ctx.lon[0], set.ph.cs[k]);
        if sw[12] != 0.0 {
            let ut = (1.0 + p[95] * l[0][1])
                * (1.0 + p[81] * dfa * swc[1])
                * (1.0 + p[119] * l[0][1] * swc[5] * cd14)
                * ((p[68] * l[0][1] + p[69] * l[0][3] + p[70] * l[0][5]) * ut_shift(71));
            // cos(SR·(sec − p79) + 2·longitude)
            let (ca, sa) = (
                ut_shift(79),
                ctx.ut.1 * set.ph.cs[79].0 - ctx.ut.0 * set.ph.cs[79].1,
            );
            let (cb, sb) = ctx.lon[1];
            let wave = ca * cb - sa * sb;
            t[11] = ut
                + swc[11]
                    * (p[76] * l[2][3] + p[77] * l[2][5] + p[78] * l[2][7])
                    * wave
                    * (1.0 + p[137] * dfa * swc[1]);
        }
        if sw[13] != 0.0 {
            if history_mode {
                if have_history {
                    let a = act.history;
                    t[12] = a
                        * swc[11]
                        * (1.0 + p[132] * l[0][1])
                        * ((p[52] * l[1][2] + p[98] * l[1][4] + p[67] * l[1][6]) * lon_shift(97))
                        + a * swc[11]
                            * swc[5]
                            * (p[133] * l[1][1] + p[134] * l[1][3] + p[135] * l[1][5])
                            * cd14
                            * lon_shift(136)
                        + a * swc[12]
                            * (p[55] * l[0][1] + p[56] * l[0][3] + p[57] * l[0][5])
                            * ut_shift(58);
                }
            } else {
                let a = act.daily;
                t[12] = a
                    * swc[11]
                    * (1.0 + p[120] * l[0][1])
                    * ((p[60] * l[1][2] + p[61] * l[1][4] + p[62] * l[1][6]) * lon_shift(63))
                    + a * swc[11]
                        * swc[5]
                        * (p[115] * l[1][1] + p[116] * l[1][3] + p[117] * l[1][5])
                        * cd14
                        * lon_shift(118)
                    + a * swc[12]
                        * (p[83] * l[0][1] + p[84] * l[0][3] + p[85] * l[0][5])
                        * ut_shift(75);
            }
        }
    }
    p[30] + weighted_sum(&t, &sw)
}

/// The upper expansions of all eleven sets, and the activity functions the lower expansions see.
#[derive(Clone, Copy, Debug)]
pub struct UpperValues {
    /// G(L) of each lane (see [`LANE_PT`], [`LANE_PS`], [`lane_pd`]).
    pub g: [f64; LANES],
    /// The activity after the temperature sets (`pt`, `ps`, `pd[3]`), as the model's sequence of
    /// evaluations leaves it for the lower-thermosphere nodes.
    pub after_temperatures: Activity,
    /// The activity after every set (for the middle atmosphere).
    pub after_all: Activity,
}

/// The order in which the model evaluates the upper sets (temperatures, then the species from
/// N2), which decides the activity function the lower expansions reuse.
const TEMPERATURE_LANES: [usize; 3] = [LANE_PT, LANE_PS, lane_pd(3)];
const SPECIES_LANES: [usize; 8] = [
    lane_pd(2),
    lane_pd(0),
    lane_pd(1),
    lane_pd(4),
    lane_pd(5),
    lane_pd(6),
    lane_pd(7),
    lane_pd(8),
];

/// G(L) of every upper set at once (bit for bit what [`upper`] gives for each), plus the activity
/// functions the sequential evaluation would leave behind. `with_pt` / `with_ps`: whether the
/// model evaluates the exospheric-temperature and gradient sets at this height (it skips them
/// low down, which matters only for the history-mode activity it carries on).
pub fn upper_all(b: &UpperBatch, ctx: &Context, with_pt: bool, with_ps: bool) -> UpperValues {
    let history_mode = ctx.sw.sw[9] == -1.0;
    let (daily, hist) = activity_lanes(b, ctx);
    let mut g = [0.0; LANES];
    upper_lanes(b, ctx, &daily, &hist, &mut g);

    // The activity as the one-set evaluations in the model's order would leave it: the daily
    // form is the last set's; the history form the last set's that has one (p51 ≠ 0).
    let carry = |act: &mut Activity, j: usize| {
        if history_mode {
            if b.p[51][j] != 0.0 {
                act.history = hist[j];
            }
        } else {
            act.daily = daily[j];
            act.daily_key = (b.p[43][j], b.p[44][j]);
        }
    };
    let mut act = Activity::default();
    for j in TEMPERATURE_LANES {
        if (j == LANE_PT && !with_pt) || (j == LANE_PS && !with_ps) {
            continue;
        }
        carry(&mut act, j);
    }
    let after_temperatures = act;
    for j in SPECIES_LANES {
        carry(&mut act, j);
    }
    UpperValues {
        g,
        after_temperatures,
        after_all: act,
    }
}

/// Each lane's activity function: the daily form (one evaluation per distinct (p43, p44)), or in
/// Ap-history mode the history form of the lanes that have one (p51 ≠ 0); the other is zero.
#[allow(clippy::needless_range_loop)] // lanes index several arrays at once
fn activity_lanes(b: &UpperBatch, ctx: &Context) -> ([f64; LANES], [f64; LANES]) {
    let mut daily = [0.0; LANES];
    let mut hist = [0.0; LANES];
    if ctx.sw.sw[9] == -1.0 {
        for j in 0..LANES {
            if b.p[51][j] != 0.0 {
                let q = [b.p[24][j], b.p[25][j], b.p[51][j], b.p[138][j]];
                hist[j] = history_activity(q, ctx.lat_deg, &ctx.ap_history);
            }
        }
    } else {
        for j in 0..LANES {
            let first = b.daily_first[j];
            daily[j] = if first < j {
                daily[first]
            } else {
                daily_activity(b.p[43][j], b.p[44][j], ctx.ap)
            };
        }
    }
    (daily, hist)
}

/// Chooses the widest SIMD form of [`upper_lanes_body`] this processor runs.
fn upper_lanes(
    b: &UpperBatch,
    ctx: &Context,
    daily: &[f64; LANES],
    hist: &[f64; LANES],
    g: &mut [f64; LANES],
) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor was just found to support AVX2, the only requirement of
            // `upper_lanes_avx2` (it is the same safe code compiled with AVX2 enabled; no fused
            // multiply-add, so every lane still rounds exactly as the scalar form does).
            unsafe { upper_lanes_avx2(b, ctx, daily, hist, g) };
            return;
        }
    }
    upper_lanes_body(b, ctx, daily, hist, g);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn upper_lanes_avx2(
    b: &UpperBatch,
    ctx: &Context,
    daily: &[f64; LANES],
    hist: &[f64; LANES],
    g: &mut [f64; LANES],
) {
    upper_lanes_body(b, ctx, daily, hist, g);
}

/// [`upper`] for every lane, written lane by lane so that each loop vectorises: every expression is
/// the one-set expression with `p[k]` read from the lane, in the same order of operations.
#[inline(always)]
fn upper_lanes_body(
    b: &UpperBatch,
    ctx: &Context,
    daily: &[f64; LANES],
    hist: &[f64; LANES],
    g: &mut [f64; LANES],
) {
    let l = &ctx.leg;
    let sw = &ctx.sw.sw;
    let swc = &ctx.sw.swc;
    let (df, dfa) = (ctx.df, ctx.dfa);
    let pp = &b.p;
    // cos(x − p_k) from (cos x, sin x) and the lane's (cos p_k, sin p_k)
    let shift = |a: (f64, f64), k: usize, j: usize| a.0 * b.c[k][j] + a.1 * b.s[k][j];
    let mut t = [[0.0; LANES]; 14];
    let mut cd14 = [0.0; LANES];
    let mut asym = [0.0; LANES];
    let mut f2 = [0.0; LANES];

    for j in 0..LANES {
        let p = |k: usize| pp[k][j];
        let cd32 = shift(ctx.yr[0], 31, j);
        let cd18 = shift(ctx.yr[1], 17, j);
        let c14 = shift(ctx.yr[0], 13, j);
        let cd39 = shift(ctx.yr[1], 38, j);
        // Solar flux.
        let flux = p(19) * df + p(20) * df * df;
        t[0][j] =
            p(19) * df * (1.0 + p(59) * dfa) + p(20) * df * df + p(21) * dfa + p(29) * dfa * dfa;
        let f1 = 1.0 + (p(47) * dfa + flux) * swc[1];
        f2[j] = 1.0 + (p(49) * dfa + flux) * swc[1];
        // Time independent, annual and semi-annual.
        t[1][j] = (p(1) * l[0][2] + p(2) * l[0][4] + p(22) * l[0][6])
            + p(14) * l[0][2] * dfa * swc[1]
            + p(26) * l[0][1];
        t[2][j] = p(18) * cd32;
        t[3][j] = (p(15) + p(16) * l[0][2]) * cd18;
        t[4][j] = f1 * (p(9) * l[0][1] + p(10) * l[0][3]) * c14;
        t[5][j] = p(37) * l[0][1] * cd39;
        cd14[j] = c14;
        asym[j] = c14 * swc[5];
    }
    // Tides.
    if sw[7] != 0.0 {
        let (c1, s1) = ctx.local_time(1);
        for j in 0..LANES {
            let p = |k: usize| pp[k][j];
            let a = p(3) * l[1][1] + p(4) * l[1][3] + p(27) * l[1][5] + p(11) * l[1][2] * asym[j];
            let bb = p(6) * l[1][1] + p(7) * l[1][3] + p(28) * l[1][5] + p(12) * l[1][2] * asym[j];
            t[6][j] = f2[j] * (a * c1 + bb * s1);
        }
    }
    if sw[8] != 0.0 {
        let (c2, s2) = ctx.local_time(2);
        for j in 0..LANES {
            let p = |k: usize| pp[k][j];
            let a =
                p(5) * l[2][2] + p(41) * l[2][4] + (p(23) * l[2][3] + p(35) * l[2][5]) * asym[j];
            let bb =
                p(8) * l[2][2] + p(42) * l[2][4] + (p(33) * l[2][3] + p(36) * l[2][5]) * asym[j];
            t[7][j] = f2[j] * (a * c2 + bb * s2);
        }
    }
    if sw[14] != 0.0 {
        let (c3, s3) = ctx.local_time(3);
        for j in 0..LANES {
            let p = |k: usize| pp[k][j];
            let a = p(39) * l[3][3] + (p(93) * l[3][4] + p(46) * l[3][6]) * asym[j];
            let bb = p(40) * l[3][3] + (p(94) * l[3][4] + p(48) * l[3][6]) * asym[j];
            t[13][j] = f2[j] * (a * s3 + bb * c3);
        }
    }
    // Geomagnetic activity.
    let history_mode = sw[9] == -1.0;
    let lt1 = ctx.local_time(1);
    if history_mode {
        for j in 0..LANES {
            let p = |k: usize| pp[k][j];
            let v = hist[j]
                * (p(50)
                    + p(96) * l[0][2]
                    + p(54) * l[0][4]
                    + (p(125) * l[0][1] + p(126) * l[0][3] + p(127) * l[0][5]) * asym[j]
                    + (p(128) * l[1][1] + p(129) * l[1][3] + p(130) * l[1][5])
                        * swc[7]
                        * shift(lt1, 131, j));
            t[8][j] = if p(51) != 0.0 { v } else { 0.0 };
        }
    } else if sw[9] != 0.0 {
        for j in 0..LANES {
            let p = |k: usize| pp[k][j];
            t[8][j] = daily[j]
                * (p(32)
                    + p(45) * l[0][2]
                    + p(34) * l[0][4]
                    + (p(100) * l[0][1] + p(101) * l[0][3] + p(102) * l[0][5]) * asym[j]
                    + (p(121) * l[1][1] + p(122) * l[1][3] + p(123) * l[1][5])
                        * swc[7]
                        * shift(lt1, 124, j));
        }
    }
    // Longitude and UT.
    if sw[10] != 0.0 {
        let (clon, slon) = ctx.lon[0];
        if sw[11] != 0.0 {
            for j in 0..LANES {
                let p = |k: usize| pp[k][j];
                let a = p(64) * l[1][2]
                    + p(65) * l[1][4]
                    + p(66) * l[1][6]
                    + p(103) * l[1][1]
                    + p(104) * l[1][3]
                    + p(105) * l[1][5]
                    + swc[5] * (p(109) * l[1][1] + p(110) * l[1][3] + p(111) * l[1][5]) * cd14[j];
                let bb = p(90) * l[1][2]
                    + p(91) * l[1][4]
                    + p(92) * l[1][6]
                    + p(106) * l[1][1]
                    + p(107) * l[1][3]
                    + p(108) * l[1][5]
                    + swc[5] * (p(112) * l[1][1] + p(113) * l[1][3] + p(114) * l[1][5]) * cd14[j];
                t[10][j] = (1.0 + p(80) * dfa * swc[1]) * (a * clon + bb * slon);
            }
        }
        if sw[12] != 0.0 {
            let (cb, sb) = ctx.lon[1];
            for j in 0..LANES {
                let p = |k: usize| pp[k][j];
                let ut = (1.0 + p(95) * l[0][1])
                    * (1.0 + p(81) * dfa * swc[1])
                    * (1.0 + p(119) * l[0][1] * swc[5] * cd14[j])
                    * ((p(68) * l[0][1] + p(69) * l[0][3] + p(70) * l[0][5])
                        * shift(ctx.ut, 71, j));
                // cos(SR·(sec − p79) + 2·longitude)
                let ca = shift(ctx.ut, 79, j);
                let sa = ctx.ut.1 * b.c[79][j] - ctx.ut.0 * b.s[79][j];
                let wave = ca * cb - sa * sb;
                t[11][j] = ut
                    + swc[11]
                        * (p(76) * l[2][3] + p(77) * l[2][5] + p(78) * l[2][7])
                        * wave
                        * (1.0 + p(137) * dfa * swc[1]);
            }
        }
        if sw[13] != 0.0 {
            let lon1 = ctx.lon[0];
            if history_mode {
                for j in 0..LANES {
                    let p = |k: usize| pp[k][j];
                    let a = hist[j];
                    let v = a
                        * swc[11]
                        * (1.0 + p(132) * l[0][1])
                        * ((p(52) * l[1][2] + p(98) * l[1][4] + p(67) * l[1][6])
                            * shift(lon1, 97, j))
                        + a * swc[11]
                            * swc[5]
                            * (p(133) * l[1][1] + p(134) * l[1][3] + p(135) * l[1][5])
                            * cd14[j]
                            * shift(lon1, 136, j)
                        + a * swc[12]
                            * (p(55) * l[0][1] + p(56) * l[0][3] + p(57) * l[0][5])
                            * shift(ctx.ut, 58, j);
                    t[12][j] = if p(51) != 0.0 { v } else { 0.0 };
                }
            } else {
                for j in 0..LANES {
                    let p = |k: usize| pp[k][j];
                    let a = daily[j];
                    t[12][j] = a
                        * swc[11]
                        * (1.0 + p(120) * l[0][1])
                        * ((p(60) * l[1][2] + p(61) * l[1][4] + p(62) * l[1][6])
                            * shift(lon1, 63, j))
                        + a * swc[11]
                            * swc[5]
                            * (p(115) * l[1][1] + p(116) * l[1][3] + p(117) * l[1][5])
                            * cd14[j]
                            * shift(lon1, 118, j)
                        + a * swc[12]
                            * (p(83) * l[0][1] + p(84) * l[0][3] + p(85) * l[0][5])
                            * shift(ctx.ut, 75, j);
                }
            }
        }
    }
    // p30 + Σ |sw[i+1]|·t[i], summed in the one-set order.
    let w: [f64; 14] = std::array::from_fn(|i| sw[i + 1].abs());
    for j in 0..LANES {
        let mut acc = -0.0;
        for (i, ti) in t.iter().enumerate() {
            acc += w[i] * ti[j];
        }
        g[j] = pp[30][j] + acc;
    }
}

/// Σ |sw[i+1]|·t[i].
#[inline]
fn weighted_sum(t: &[f64; 14], sw: &[f64; 24]) -> f64 {
    t.iter().zip(&sw[1..15]).map(|(ti, si)| si.abs() * ti).sum()
}

/// Lower-atmosphere expansion of one parameter set (no constant term). Uses the activity
/// function of the most recent upper expansion.
pub fn lower(set: &ParamSet, ctx: &Context, act: &Activity) -> f64 {
    let p = &set.p[..];
    let l = &ctx.leg;
    let SwitchFactors { sw, swc } = ctx.sw;
    let mut t = [0.0; 14];
    let cd32 = ctx.annual(set, 31);
    let cd18 = ctx.semiannual(set, 17);
    let cd14 = ctx.annual(set, 13);
    let cd39 = ctx.semiannual(set, 38);

    t[0] = p[21] * ctx.dfa;
    t[1] = p[1] * l[0][2]
        + p[2] * l[0][4]
        + p[22] * l[0][6]
        + p[26] * l[0][1]
        + p[14] * l[0][3]
        + p[59] * l[0][5];
    t[2] = (p[18] + p[47] * l[0][2] + p[29] * l[0][4]) * cd32;
    t[3] = (p[15] + p[16] * l[0][2] + p[30] * l[0][4]) * cd18;
    t[4] = (p[9] * l[0][1] + p[10] * l[0][3] + p[20] * l[0][5]) * cd14;
    t[5] = p[37] * l[0][1] * cd39;
    let asym = cd14 * swc[5];
    if sw[7] != 0.0 {
        let (c1, s1) = ctx.local_time(1);
        let a = p[3] * l[1][1] + p[4] * l[1][3] + p[11] * l[1][2] * asym;
        let b = p[6] * l[1][1] + p[7] * l[1][3] + p[12] * l[1][2] * asym;
        t[6] = a * c1 + b * s1;
    }
    if sw[8] != 0.0 {
        let (c2, s2) = ctx.local_time(2);
        let a = p[5] * l[2][2] + p[41] * l[2][4] + (p[23] * l[2][3] + p[35] * l[2][5]) * asym;
        let b = p[8] * l[2][2] + p[42] * l[2][4] + (p[33] * l[2][3] + p[36] * l[2][5]) * asym;
        t[7] = a * c2 + b * s2;
    }
    if sw[14] != 0.0 {
        let (c3, s3) = ctx.local_time(3);
        t[13] = p[39] * l[3][3] * s3 + p[40] * l[3][3] * c3;
    }
    if sw[9] == 1.0 {
        t[8] = act.daily * (p[32] + p[45] * l[0][2] * swc[2]);
    } else if sw[9] == -1.0 {
        t[8] = p[50] * act.history + p[96] * l[0][2] * act.history * swc[2];
    }
    if sw[10] != 0.0 && sw[11] != 0.0 {
        let seasonal = 1.0
            + l[0][1]
                * (p[80] * swc[5] * ctx.annual(set, 81) + p[85] * swc[6] * ctx.semiannual(set, 86))
            + p[83] * swc[3] * ctx.annual(set, 84)
            + p[87] * swc[4] * ctx.semiannual(set, 88);
        let (clon, slon) = ctx.lon[0];
        let a = p[64] * l[1][2]
            + p[65] * l[1][4]
            + p[66] * l[1][6]
            + p[74] * l[1][1]
            + p[75] * l[1][3]
            + p[76] * l[1][5];
        let b = p[90] * l[1][2]
            + p[91] * l[1][4]
            + p[92] * l[1][6]
            + p[77] * l[1][1]
            + p[78] * l[1][3]
            + p[79] * l[1][5];
        t[10] = seasonal * (a * clon + b * slon);
    }
    weighted_sum(&t, &sw)
}

#[cfg(test)]
mod tests {
    use super::super::data::coefficients;
    use super::*;

    /// The sets in the order the model evaluates them, with their lanes.
    fn sequence(with_pt: bool, with_ps: bool) -> Vec<(usize, &'static ParamSet)> {
        let c = coefficients();
        let mut out = Vec::new();
        if with_pt {
            out.push((LANE_PT, &c.pt));
        }
        if with_ps {
            out.push((LANE_PS, &c.ps));
        }
        out.push((lane_pd(3), &c.pd[3]));
        for k in [2, 0, 1, 4, 5, 6, 7, 8] {
            out.push((lane_pd(k), &c.pd[k]));
        }
        out
    }

    #[test]
    fn all_sets_at_once_equal_the_one_set_form_bit_for_bit() {
        let c = coefficients();
        let history = [4.0, 56.0, 12.0, 300.0, 7.0, 15.0, 80.0];
        let mut switch_sets = vec![[1; 24]];
        for off in [7, 8, 9, 10, 11, 12, 13, 14] {
            let mut v = [1; 24];
            v[off] = 0;
            switch_sets.push(v);
        }
        let mut hist = [1; 24];
        hist[9] = -1;
        switch_sets.push(hist);
        let mut cross = [1; 24];
        cross[5] = 2;
        cross[11] = 2;
        switch_sets.push(cross);
        let mut n = 0;
        for values in switch_sets {
            let sw = SwitchFactors::from_values(&values);
            for i in 0..40 {
                let x = i as f64;
                let ctx = Context::new(
                    1.0 + (x * 37.3) % 365.0,
                    (x * 7919.0) % 86400.0,
                    -89.0 + (x * 41.7) % 178.0,
                    -180.0 + (x * 97.1) % 360.0,
                    (x * 5.3) % 24.0,
                    70.0 + (x * 13.0) % 200.0,
                    65.0 + (x * 29.0) % 250.0,
                    (x * 11.0) % 300.0,
                    history,
                    sw,
                );
                for (with_pt, with_ps) in [(true, true), (false, true), (false, false)] {
                    let batch = upper_all(&c.upper_batch, &ctx, with_pt, with_ps);
                    // the portable form (the one used without AVX2) gives the same lanes
                    let (daily, hist) = activity_lanes(&c.upper_batch, &ctx);
                    let mut portable = [0.0; LANES];
                    upper_lanes_body(&c.upper_batch, &ctx, &daily, &hist, &mut portable);
                    assert_eq!(portable.map(f64::to_bits), batch.g.map(f64::to_bits));
                    assert!(batch.g.iter().all(|g| g.is_finite()), "{:?}", batch.g);
                    let mut act = Activity::default();
                    for (step, (lane, set)) in sequence(with_pt, with_ps).into_iter().enumerate() {
                        let g = upper(set, &ctx, &mut act);
                        assert_eq!(
                            g.to_bits(),
                            batch.g[lane].to_bits(),
                            "lane {lane}, case {i}"
                        );
                        let temperatures = usize::from(with_pt) + usize::from(with_ps) + 1;
                        if step + 1 == temperatures {
                            let a = batch.after_temperatures;
                            assert_eq!(
                                (act.daily.to_bits(), act.history.to_bits()),
                                (a.daily.to_bits(), a.history.to_bits())
                            );
                        }
                        n += 1;
                    }
                    let a = batch.after_all;
                    assert_eq!(
                        (act.daily.to_bits(), act.history.to_bits()),
                        (a.daily.to_bits(), a.history.to_bits())
                    );
                }
            }
        }
        assert!(n > 1000);
    }
}
