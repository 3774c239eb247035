//! The NRLMSISE-00 evaluation proper, in the model's internal units (km, K, cm^-3, g/cm^3):
//! the thermosphere above 72.5 km ("gts7") and the mesosphere–troposphere extension below
//! ("gtd7"). Follows Picone, Hedin & Drob (2002) and the published reference releases.

use super::data::{coefficients, lane_pd, Coefficients, DGTR, LANE_PS, LANE_PT};
use super::harmonics::{lower, upper_all, Activity, Context};
use std::cell::Cell;

use super::profile::{blend, chem, chem2, Gravity, NodeProfile, ThermoPoint, Thermosphere};

/// Bottom of the thermosphere part / top of the mesosphere part (km).
const Z_MESO_TOP: f64 = 72.5;
/// Nodes of the middle atmosphere (km, top down).
const ZN2: [f64; 4] = [72.5, 55.0, 45.0, 32.5];
const ZN3: [f64; 5] = [32.5, 20.0, 15.0, 10.0, 0.0];
/// Below this height the species are fully mixed; between it and 72.5 km a linear transition.
const Z_MIX: f64 = 62.5;
/// Mass of one atomic mass unit in grams (the model's value).
const AMU_G: f64 = 1.66e-24;

/// Raw model result in model units.
#[derive(Clone, Copy, Debug, Default)]
pub struct Raw {
    /// He, O, N2, O2, Ar, mass (without anomalous O), H, N, anomalous O; cm^-3 and g/cm^3.
    pub d: [f64; 9],
    pub t: [f64; 2],
}

/// Thermosphere result plus the quantities the lower-atmosphere extension needs.
struct Upper {
    raw: Raw,
    /// Fully mixed N2 density at the evaluation height (cm^-3).
    dm28: f64,
    /// Temperature and gradient at the bottom node (72.5 km) of the lower thermosphere.
    t_bottom: f64,
    tg_bottom: f64,
    act: Activity,
}

fn mass_density(d: &[f64; 9]) -> f64 {
    AMU_G
        * (4.0 * d[0] + 16.0 * d[1] + 28.0 * d[2] + 32.0 * d[3] + 40.0 * d[4] + d[6] + 14.0 * d[7])
}

/// Total mass density including anomalous oxygen (the drag density of gtd7d), g/cm^3.
pub fn mass_density_with_anomalous_o(d: &[f64; 9]) -> f64 {
    mass_density(d) + AMU_G * 16.0 * d[8]
}

/// Evaluates the model at `alt` km (gtd7 convention; d[5] excludes anomalous oxygen).
pub fn evaluate(ctx: &Context, alt: f64) -> Raw {
    let c = coefficients();
    let sw = &ctx.sw.sw;
    let grav = Gravity::at_latitude(if sw[2] == 0.0 { 45.0 } else { ctx.lat_deg });
    let up = thermosphere(c, ctx, &grav, alt.max(Z_MESO_TOP));
    if alt >= Z_MESO_TOP {
        return up.raw;
    }
    let act = up.act;
    let pma = &c.pma;
    let pavgm = &c.pavgm;
    // Middle-atmosphere node temperatures: inverse temperature linear in the expansions.
    let node =
        |k: usize, switch: f64| pma[k].p[0] * pavgm[k] / (1.0 - switch * lower(&pma[k], ctx, &act));
    let tn2 = [
        up.t_bottom,
        node(0, sw[20]),
        node(1, sw[20]),
        node(2, sw[20] * sw[22]),
    ];
    let tgn2_bottom = pavgm[8]
        * pma[9].p[0]
        * (1.0 + sw[20] * sw[22] * lower(&pma[9], ctx, &act))
        * tn2[3]
        * tn2[3]
        / (pma[2].p[0] * pavgm[2]).powi(2);
    let meso = NodeProfile::new(&grav, &ZN2, &tn2, up.tg_bottom, tgn2_bottom);
    let mut pt = meso.point(&grav, alt, true);
    let mut factor = meso.density_factor(&pt, c.pdm[2][4], 0.0);
    if alt <= ZN3[0] {
        let tn3 = [
            tn2[3],
            node(3, sw[22]),
            node(4, sw[22]),
            node(5, sw[22]),
            node(6, sw[22]),
        ];
        let tgn3_bottom =
            pma[7].p[0] * pavgm[7] * (1.0 + sw[22] * lower(&pma[7], ctx, &act)) * tn3[4] * tn3[4]
                / (pma[6].p[0] * pavgm[6]).powi(2);
        let trop = NodeProfile::new(&grav, &ZN3, &tn3, tgn2_bottom, tgn3_bottom);
        pt = trop.point(&grav, alt, false);
        factor *= trop.density_factor(&pt, c.pdm[2][4], 0.0);
    }

    // Linear transition from the thermosphere's composition at 72.5 km to full mixing.
    let dmc = if alt > Z_MIX {
        1.0 - (Z_MESO_TOP - alt) / (Z_MESO_TOP - Z_MIX)
    } else {
        0.0
    };
    let s = &up.raw.d;
    let n2 = up.dm28 * factor * (1.0 + (s[2] / up.dm28 - 1.0) * dmc);
    let mixed = |k: usize, ratio: f64| n2 * ratio * (1.0 + (s[k] / (s[2] * ratio) - 1.0) * dmc);
    let mut d = [0.0; 9];
    d[2] = n2;
    d[0] = mixed(0, c.pdm[0][1]);
    d[3] = mixed(3, c.pdm[3][1]);
    d[4] = mixed(4, c.pdm[4][1]);
    d[5] = mass_density(&d);
    Raw {
        d,
        t: [up.raw.t[0], pt.tz],
    }
}

/// Per-species constants of the thermosphere part: density table row, mid-level row, mass,
/// thermal-diffusion exponent.
struct Species {
    pd: usize,
    pdm: usize,
    mass: f64,
    alpha: f64,
}

const HE: Species = Species {
    pd: 0,
    pdm: 0,
    mass: 4.0,
    alpha: -0.38,
};
const O: Species = Species {
    pd: 1,
    pdm: 1,
    mass: 16.0,
    alpha: 0.0,
};
const N2: Species = Species {
    pd: 2,
    pdm: 2,
    mass: 28.0,
    alpha: 0.0,
};
const O2: Species = Species {
    pd: 4,
    pdm: 3,
    mass: 32.0,
    alpha: 0.0,
};
const AR: Species = Species {
    pd: 5,
    pdm: 4,
    mass: 40.0,
    alpha: 0.17,
};
const H: Species = Species {
    pd: 6,
    pdm: 5,
    mass: 1.0,
    alpha: -0.38,
};
const N: Species = Species {
    pd: 7,
    pdm: 6,
    mass: 14.0,
    alpha: 0.0,
};
const HOT_O: Species = Species {
    pd: 8,
    pdm: 7,
    mass: 16.0,
    alpha: 0.0,
};

fn thermosphere(c: &Coefficients, ctx: &Context, grav: &Gravity, z: f64) -> Upper {
    let sw = &ctx.sw.sw;
    let ptm = &c.ptm;
    let pdl = &c.pdl;
    let pdm = &c.pdm;
    let za = pdl[1][15];
    let zn1 = [za, 110.0, 100.0, 90.0, Z_MESO_TOP];
    // Every upper expansion at once; the exospheric temperature and its gradient only count
    // above za and 72.5 km.
    let (with_pt, with_ps) = (z > za, z > Z_MESO_TOP);
    let up = upper_all(&c.upper_batch, ctx, with_pt, with_ps);
    let g = &up.g;

    // Exospheric temperature, lower-boundary gradient and temperature.
    let tinf = if with_pt {
        ptm[0] * c.pt.p[0] * (1.0 + sw[16] * g[LANE_PT])
    } else {
        ptm[0] * c.pt.p[0]
    };
    let g0 = if with_ps {
        ptm[3] * c.ps.p[0] * (1.0 + sw[19] * g[LANE_PS])
    } else {
        ptm[3] * c.ps.p[0]
    };
    let tlb = ptm[1] * (1.0 + sw[17] * g[lane_pd(3)]) * c.pd[3].p[0];
    let act = up.after_temperatures;
    let s = g0 / (tinf - tlb);

    // Lower-thermosphere node temperatures (their variations matter only below 300 km).
    let ptl = &c.ptl;
    let vary = if z < 300.0 { sw[18] } else { 0.0 };
    let node = |k: usize, mid: f64, switch: f64| {
        let v = if switch == 0.0 {
            0.0
        } else {
            switch * lower(&ptl[k], ctx, &act)
        };
        mid * ptl[k].p[0] / (1.0 - v)
    };
    let tn1 = [
        0.0, // replaced by the Bates temperature at za
        node(0, ptm[6], vary),
        node(1, ptm[2], vary),
        node(2, ptm[7], vary),
        node(3, ptm[4], vary * sw[20]),
    ];
    let grad_switch = vary * sw[20];
    let grad_var = if grad_switch == 0.0 {
        0.0
    } else {
        grad_switch * lower(&c.pma[8], ctx, &act)
    };
    let tgn1_bottom = ptm[8] * c.pma[8].p[0] * (1.0 + grad_var) * tn1[4] * tn1[4]
        / (ptm[4] * ptl[3].p[0]).powi(2);
    let zlb = ptm[5];
    let th = Thermosphere::new(grav, tinf, tlb, s, zlb, &zn1, &tn1, tgn1_bottom);
    let here = th.point(grav, z);

    // Turbopause height variation and mean mixed mass.
    let zhf = pdl[1][24]
        * (1.0 + sw[5] * pdl[0][24] * (DGTR * ctx.lat_deg).sin() * ctx.annual(&c.pt, 13));
    let xmm = pdm[2][4];
    let mixing = sw[15] != 0.0;
    let zhm = pdm[2][3] * pdl[1][5];
    let flux_ratio = 1.0 + sw[1] * pdl[0][23] * (ctx.dfa);

    // Boundary density of a species from its expansion.
    let boundary = |sp: &Species| {
        let g = sw[21] * g[lane_pd(sp.pd)];
        pdm[sp.pdm][0] * g.exp() * c.pd[sp.pd].p[0]
    };
    // Mixed density at the turbopause height zh (relative to the boundary), and at z.
    // Several species share a turbopause height: remember the evaluated points.
    let memo: Cell<[Option<(f64, ThermoPoint)>; 4]> = Cell::new([None; 4]);
    let point_at = |zh: f64| {
        let mut m = memo.get();
        if let Some((_, p)) = m.iter().flatten().find(|(h, _)| *h == zh) {
            return *p;
        }
        let p = th.point(grav, zh);
        if let Some(slot) = m.iter_mut().find(|e| e.is_none()) {
            *slot = Some((zh, p));
            memo.set(m);
        }
        p
    };
    let mixed_at = |db: f64, sp: &Species, zh: f64| {
        let b = th.density(&point_at(zh), db, sp.mass - xmm, sp.alpha - 1.0);
        let dm = th.density(&here, b, xmm, 0.0);
        (b, dm)
    };

    let mut d = [0.0; 9];
    // N2 first: its mixed density b28 anchors the other species' mixing ratios.
    let db28 = boundary(&N2);
    d[2] = th.density(&here, db28, N2.mass, N2.alpha);
    let zh28 = pdm[2][2] * zhf;
    let b28 = th.density(&th.point(grav, zh28), db28, N2.mass - xmm, N2.alpha - 1.0);
    let dm28 = th.density(&here, b28, xmm, N2.alpha);
    if mixing && z <= 160.0 {
        d[2] = blend(d[2], dm28, zhm, xmm, N2.mass);
    }

    let db04 = boundary(&HE);
    d[0] = th.density(&here, db04, HE.mass, HE.alpha);
    if mixing && z < 200.0 {
        let (b04, dm04) = mixed_at(db04, &HE, pdm[0][2]);
        d[0] = blend(d[0], dm04, zhm, xmm, HE.mass);
        let rl = (b28 * pdm[0][1] / b04).ln();
        d[0] *= chem(z, rl, pdm[0][5] * pdl[1][1], pdm[0][4] * pdl[1][0]);
    }

    let db16 = boundary(&O);
    d[1] = th.density(&here, db16, O.mass, O.alpha);
    if mixing && z <= 300.0 {
        let (_, dm16) = mixed_at(db16, &O, pdm[1][2]);
        d[1] = blend(d[1], dm16, zhm, xmm, O.mass);
        let rl = pdm[1][1] * pdl[1][16] * flux_ratio;
        d[1] *= chem2(
            z,
            rl,
            pdm[1][5] * pdl[1][3],
            pdm[1][4] * pdl[1][2],
            pdm[1][5] * pdl[1][4],
        );
        d[1] *= chem(
            z,
            pdm[1][3] * pdl[1][14],
            pdm[1][7] * pdl[1][13],
            pdm[1][6] * pdl[1][12],
        );
    }

    let db32 = boundary(&O2);
    d[3] = th.density(&here, db32, O2.mass, O2.alpha);
    if mixing {
        if z <= 250.0 {
            let (b32, dm32) = mixed_at(db32, &O2, pdm[3][2]);
            d[3] = blend(d[3], dm32, zhm, xmm, O2.mass);
            let rl = (b28 * pdm[3][1] / b32).ln();
            d[3] *= chem(z, rl, pdm[3][5] * pdl[1][7], pdm[3][4] * pdl[1][6]);
        }
        // Departure from diffusive equilibrium above the lower boundary.
        let rc32 = pdm[3][3] * pdl[1][23] * flux_ratio;
        d[3] *= chem2(
            z,
            rc32,
            pdm[3][7] * pdl[1][22],
            pdm[3][6] * pdl[1][21],
            pdm[3][7] * pdl[0][22],
        );
    }

    let db40 = boundary(&AR);
    d[4] = th.density(&here, db40, AR.mass, AR.alpha);
    if mixing && z <= 240.0 {
        let (b40, dm40) = mixed_at(db40, &AR, pdm[4][2]);
        d[4] = blend(d[4], dm40, zhm, xmm, AR.mass);
        let rl = (b28 * pdm[4][1] / b40).ln();
        d[4] *= chem(z, rl, pdm[4][5] * pdl[1][9], pdm[4][4] * pdl[1][8]);
    }

    let db01 = boundary(&H);
    d[6] = th.density(&here, db01, H.mass, H.alpha);
    if mixing && z <= 320.0 {
        let (b01, dm01) = mixed_at(db01, &H, pdm[5][2]);
        d[6] = blend(d[6], dm01, zhm, xmm, H.mass);
        let rl = (b28 * pdm[5][1] * pdl[1][17].abs() / b01).ln();
        d[6] *= chem(z, rl, pdm[5][5] * pdl[1][11], pdm[5][4] * pdl[1][10]);
        d[6] *= chem(
            z,
            pdm[5][3] * pdl[1][20],
            pdm[5][7] * pdl[1][19],
            pdm[5][6] * pdl[1][18],
        );
    }

    let db14 = boundary(&N);
    d[7] = th.density(&here, db14, N.mass, N.alpha);
    if mixing && z <= 450.0 {
        let (b14, dm14) = mixed_at(db14, &N, pdm[6][2]);
        d[7] = blend(d[7], dm14, zhm, xmm, N.mass);
        let rl = (b28 * pdm[6][1] * pdl[0][2].abs() / b14).ln();
        d[7] *= chem(z, rl, pdm[6][5] * pdl[0][1], pdm[6][4] * pdl[0][0]);
        d[7] *= chem(
            z,
            pdm[6][3] * pdl[0][5],
            pdm[6][7] * pdl[0][4],
            pdm[6][6] * pdl[0][3],
        );
    }

    // Anomalous (hot) oxygen: isothermal at tho with a chapman-like shape above zmho.
    let db16h = boundary(&HOT_O);
    let tho = pdm[7][9] * pdl[0][6];
    let hot = Thermosphere::new(grav, tho, tho, s, zlb, &zn1, &tn1, tgn1_bottom);
    let dd = hot.density(&hot.point(grav, z), db16h, HOT_O.mass, HOT_O.alpha);
    let zsht = pdm[7][5];
    let zmho = pdm[7][4];
    let zsho = grav.scale_height(zmho, 16.0, tho);
    d[8] = dd * (-zsht / zsho * ((-(z - zmho) / zsht).exp() - 1.0)).exp();

    d[5] = mass_density(&d);
    Upper {
        raw: Raw {
            d,
            t: [tinf, here.temperature()],
        },
        dm28,
        t_bottom: tn1[4],
        tg_bottom: tgn1_bottom,
        act: up.after_all,
    }
}
