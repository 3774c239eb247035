//! Vertical temperature and density profiles of NRLMSISE-00: the Bates exospheric temperature
//! profile with hydrostatic diffusive densities above the joining height, cubic splines in
//! inverse temperature over geopotential height below it (paper eqs. A5–A15), and the
//! corrections (turbopause mixing, chemistry/dissociation). Internal units are the model's own:
//! km, K, cm^-3, cm/s^2.

/// Gas constant in the model's units (so that R·T/(g·M) is a scale height in km).
pub const RGAS: f64 = 831.4;
/// The model caps one hydrostatic factor at 50.
const LN_50: f64 = 3.912_023_005_428_146;

/// Gravity at the surface and effective Earth radius for one latitude (the model's "glatf").
#[derive(Clone, Copy, Debug)]
pub struct Gravity {
    /// Surface gravity, cm/s^2.
    pub gsurf: f64,
    /// Effective radius, km.
    pub re: f64,
}

impl Gravity {
    pub fn at_latitude(lat_deg: f64) -> Gravity {
        let c2 = (2.0 * super::data::DGTR * lat_deg).cos();
        let gsurf = 980.616 * (1.0 - 0.0026373 * c2);
        let re = 2.0 * gsurf / (3.085462e-6 + 2.27e-9 * c2) * 1.0e-5;
        Gravity { gsurf, re }
    }

    /// Geopotential height of `z` above `zl`, km.
    #[inline]
    pub fn zeta(&self, z: f64, zl: f64) -> f64 {
        (z - zl) * (self.re + zl) / (self.re + z)
    }

    /// Gravity at height `z` (km).
    #[inline]
    pub fn g_at(&self, z: f64) -> f64 {
        let r = 1.0 + z / self.re;
        self.gsurf / (r * r)
    }

    /// Pressure scale height (km) of mass `xm` at temperature `temp` and height `alt`.
    pub fn scale_height(&self, alt: f64, xm: f64, temp: f64) -> f64 {
        RGAS * temp / (self.g_at(alt) * xm)
    }
}

/// Cubic spline through at most five nodes with prescribed end slopes, with its running integral.
#[derive(Clone, Copy, Debug)]
pub struct Spline {
    n: usize,
    x: [f64; 5],
    y: [f64; 5],
    y2: [f64; 5],
}

impl Spline {
    /// `x` ascending. End slopes `yp1`, `ypn`; a value >= 1e30 asks for a natural end instead.
    pub fn new(x: &[f64], y: &[f64], yp1: f64, ypn: f64) -> Spline {
        let n = x.len();
        let mut s = Spline {
            n,
            x: [0.0; 5],
            y: [0.0; 5],
            y2: [0.0; 5],
        };
        s.x[..n].copy_from_slice(x);
        s.y[..n].copy_from_slice(y);
        let mut u = [0.0; 5];
        if yp1 > 0.99e30 {
            s.y2[0] = 0.0;
            u[0] = 0.0;
        } else {
            s.y2[0] = -0.5;
            u[0] = (3.0 / (x[1] - x[0])) * ((y[1] - y[0]) / (x[1] - x[0]) - yp1);
        }
        for i in 1..n - 1 {
            let sig = (x[i] - x[i - 1]) / (x[i + 1] - x[i - 1]);
            let p = sig * s.y2[i - 1] + 2.0;
            s.y2[i] = (sig - 1.0) / p;
            let curv =
                (y[i + 1] - y[i]) / (x[i + 1] - x[i]) - (y[i] - y[i - 1]) / (x[i] - x[i - 1]);
            u[i] = (6.0 * curv / (x[i + 1] - x[i - 1]) - sig * u[i - 1]) / p;
        }
        let (qn, un) = if ypn > 0.99e30 {
            (0.0, 0.0)
        } else {
            (
                0.5,
                (3.0 / (x[n - 1] - x[n - 2]))
                    * (ypn - (y[n - 1] - y[n - 2]) / (x[n - 1] - x[n - 2])),
            )
        };
        s.y2[n - 1] = (un - qn * u[n - 2]) / (qn * s.y2[n - 2] + 1.0);
        for k in (0..n - 1).rev() {
            s.y2[k] = s.y2[k] * s.y2[k + 1] + u[k];
        }
        s
    }

    /// Value at `x` (the end cubics extend beyond the nodes).
    pub fn value(&self, x: f64) -> f64 {
        let (mut lo, mut hi) = (0, self.n - 1);
        while hi - lo > 1 {
            let k = (hi + lo) / 2;
            if self.x[k] > x {
                hi = k;
            } else {
                lo = k;
            }
        }
        let h = self.x[hi] - self.x[lo];
        let a = (self.x[hi] - x) / h;
        let b = (x - self.x[lo]) / h;
        a * self.y[lo]
            + b * self.y[hi]
            + ((a * a * a - a) * self.y2[lo] + (b * b * b - b) * self.y2[hi]) * h * h / 6.0
    }

    /// Integral from the first node to `x` (the last interval extends beyond the last node).
    pub fn integral(&self, x: f64) -> f64 {
        let mut sum = 0.0;
        let (mut lo, mut hi) = (0, 1);
        while x > self.x[lo] && hi < self.n {
            let xx = if hi < self.n - 1 {
                x.min(self.x[hi])
            } else {
                x
            };
            let h = self.x[hi] - self.x[lo];
            let a = (self.x[hi] - xx) / h;
            let b = (xx - self.x[lo]) / h;
            let (a2, b2) = (a * a, b * b);
            sum += ((1.0 - a2) * self.y[lo] / 2.0
                + b2 * self.y[hi] / 2.0
                + ((-(1.0 + a2 * a2) / 4.0 + a2 / 2.0) * self.y2[lo]
                    + (b2 * b2 / 4.0 - b2 / 2.0) * self.y2[hi])
                    * h
                    * h
                    / 6.0)
                * h;
            lo += 1;
            hi += 1;
        }
        sum
    }
}

/// A temperature profile defined on spline nodes in inverse temperature over geopotential
/// height (nodes listed from the top down), with its hydrostatic integral.
#[derive(Clone, Copy, Debug)]
pub struct NodeProfile {
    /// Top node height (km), temperature there, and the geopotential span to the bottom node.
    z_top: f64,
    t_top: f64,
    z_bottom: f64,
    zgdif: f64,
    spline: Spline,
    /// Gravity at the top node (cm/s^2).
    g_top: f64,
}

/// Temperature (K) and the normalised hydrostatic integral at one height of a [`NodeProfile`].
#[derive(Clone, Copy, Debug)]
pub struct NodePoint {
    pub tz: f64,
    pub integral: f64,
    /// ln(T_top / T).
    ln_ratio: f64,
}

impl NodeProfile {
    /// `z` and `t` node heights/temperatures from the top down; `tg_top`, `tg_bottom` the
    /// temperature gradients (K/km) at the end nodes.
    pub fn new(grav: &Gravity, z: &[f64], t: &[f64], tg_top: f64, tg_bottom: f64) -> NodeProfile {
        let n = z.len();
        let (z1, z2) = (z[0], z[n - 1]);
        let (t1, t2) = (t[0], t[n - 1]);
        let zgdif = grav.zeta(z2, z1);
        let mut xs = [0.0; 5];
        let mut ys = [0.0; 5];
        for k in 0..n {
            xs[k] = grav.zeta(z[k], z1) / zgdif;
            ys[k] = 1.0 / t[k];
        }
        let ratio = (grav.re + z2) / (grav.re + z1);
        let yd1 = -tg_top / (t1 * t1) * zgdif;
        let yd2 = -tg_bottom / (t2 * t2) * zgdif * (ratio * ratio);
        NodeProfile {
            z_top: z1,
            t_top: t1,
            z_bottom: z2,
            zgdif,
            spline: Spline::new(&xs[..n], &ys[..n], yd1, yd2),
            g_top: grav.g_at(z1),
        }
    }

    /// Profile at `alt` (clamped at the bottom node, as the model does for its upper segments;
    /// pass `clamp = false` for the lowest segment).
    pub fn point(&self, grav: &Gravity, alt: f64, clamp: bool) -> NodePoint {
        let z = if clamp { alt.max(self.z_bottom) } else { alt };
        let x = grav.zeta(z, self.z_top) / self.zgdif;
        let tz = 1.0 / self.spline.value(x);
        NodePoint {
            tz,
            integral: self.spline.integral(x),
            ln_ratio: (self.t_top / tz).ln(),
        }
    }

    /// Density factor from the top node down to the point for mass `xm` and thermal-diffusion
    /// exponent `alpha`: (T_top/T)^(1+alpha) · exp(−γ ∫).
    pub fn density_factor(&self, pt: &NodePoint, xm: f64, alpha: f64) -> f64 {
        if pt.tz <= 0.0 {
            return 0.0; // non-physical node temperatures
        }
        let gamm = xm * self.g_top * self.zgdif / RGAS;
        let expl = (gamm * pt.integral).min(50.0);
        // (T_top/T)^(1+alpha)·exp(−expl) as one exponential.
        ((1.0 + alpha) * pt.ln_ratio - expl).exp()
    }
}

/// Thermosphere profile: Bates temperature above the joining height `za`, spline nodes below.
/// The spline is built on the first point below `za` (many evaluations never need it).
#[derive(Clone, Debug)]
pub struct Thermosphere {
    pub tinf: f64,
    pub tlb: f64,
    /// Temperature-gradient shape factor (1/km).
    pub s: f64,
    /// Lower-boundary height (km).
    pub zlb: f64,
    /// Joining height (km).
    pub za: f64,
    /// Gravity at the lower boundary.
    g_lb: f64,
    grav: Gravity,
    /// Node heights and temperatures (the top one replaced by the Bates temperature at `za`) and
    /// the end gradients, from which the spline nodes below `za` are built when first needed.
    zn: [f64; 5],
    tn: [f64; 5],
    tg_top: f64,
    tg_bottom: f64,
    nodes: std::cell::OnceCell<NodeProfile>,
}

/// One evaluation height of a [`Thermosphere`].
#[derive(Clone, Copy, Debug)]
pub struct ThermoPoint {
    /// Geopotential height above zlb of max(alt, za).
    zg2: f64,
    /// Bates temperature at max(alt, za).
    tt: f64,
    /// ln(tlb / tt).
    ln_ratio: f64,
    /// Spline part when alt < za.
    below: Option<NodePoint>,
}

impl ThermoPoint {
    /// Temperature at the point (K).
    pub fn temperature(&self) -> f64 {
        match self.below {
            Some(b) => b.tz,
            None => self.tt,
        }
    }
}

impl Thermosphere {
    /// `lower_nodes`: heights (top down, the first being `za`) and temperatures of the nodes
    /// below the joining height (the first temperature is replaced by the Bates value), and the
    /// temperature gradient at the bottom node.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        grav: &Gravity,
        tinf: f64,
        tlb: f64,
        s: f64,
        zlb: f64,
        zn: &[f64; 5],
        tn: &[f64; 5],
        tg_bottom: f64,
    ) -> Thermosphere {
        let za = zn[0];
        let zg_a = grav.zeta(za, zlb);
        let ta = tinf - (tinf - tlb) * (-s * zg_a).exp();
        let ratio = (grav.re + zlb) / (grav.re + za);
        let dta = (tinf - ta) * s * (ratio * ratio);
        let mut t = *tn;
        t[0] = ta;
        let r = 1.0 + zlb / grav.re;
        Thermosphere {
            tinf,
            tlb,
            s,
            zlb,
            za,
            g_lb: grav.gsurf / (r * r),
            grav: *grav,
            zn: *zn,
            tn: t,
            tg_top: dta,
            tg_bottom,
            nodes: std::cell::OnceCell::new(),
        }
    }

    /// The spline-node profile below `za`.
    fn nodes(&self) -> &NodeProfile {
        self.nodes.get_or_init(|| {
            NodeProfile::new(&self.grav, &self.zn, &self.tn, self.tg_top, self.tg_bottom)
        })
    }

    pub fn point(&self, grav: &Gravity, alt: f64) -> ThermoPoint {
        let z = alt.max(self.za);
        let zg2 = grav.zeta(z, self.zlb);
        let tt = self.tinf - (self.tinf - self.tlb) * (-self.s * zg2).exp();
        let below = if alt < self.za {
            Some(self.nodes().point(grav, alt, true))
        } else {
            None
        };
        ThermoPoint {
            zg2,
            tt,
            ln_ratio: (self.tlb / tt).ln(),
            below,
        }
    }

    /// Diffusive density at the point for boundary density `dlb`, mass `xm`, thermal-diffusion
    /// exponent `alpha`.
    pub fn density(&self, pt: &ThermoPoint, dlb: f64, xm: f64, alpha: f64) -> f64 {
        if pt.tt <= 0.0 {
            return 0.0; // non-physical Bates temperature
        }
        let gamma = xm * self.g_lb / (self.s * RGAS * self.tinf);
        // dlb·(tlb/tt)^(1+alpha+gamma)·min(exp(−s·gamma·zg2), 50), with one exponential.
        let hydro = (-self.s * gamma * pt.zg2).min(LN_50);
        let dens = dlb * ((1.0 + alpha + gamma) * pt.ln_ratio + hydro).exp();
        match &pt.below {
            None => dens,
            Some(b) => dens * self.nodes().density_factor(b, xm, alpha),
        }
    }
}

/// Turbopause blending of diffusive density `dd` and fully mixed density `dm` (model "dnet").
pub fn blend(dd: f64, dm: f64, zhm: f64, xmm: f64, xm: f64) -> f64 {
    let a = zhm / (xmm - xm);
    if !(dm > 0.0 && dd > 0.0) {
        // Degenerate inputs (a species vanishing): keep the one that is not zero.
        if dm <= 0.0 && dd <= 0.0 {
            return 0.0;
        }
        return if dm <= 0.0 { dd } else { dm };
    }
    let ylog = a * (dm / dd).ln();
    if ylog < -10.0 {
        dd
    } else if ylog > 10.0 {
        dm
    } else {
        dd * (1.0 + ylog.exp()).powf(1.0 / a)
    }
}

/// Chemistry/dissociation correction factor (model "ccor"): ratio `r` (log), transition scale
/// `h1`, half-way height `zh`.
pub fn chem(alt: f64, r: f64, h1: f64, zh: f64) -> f64 {
    let e = (alt - zh) / h1;
    if e > 70.0 {
        1.0
    } else if e < -70.0 {
        r.exp()
    } else {
        (r / (1.0 + e.exp())).exp()
    }
}

/// Two-scale chemistry correction factor (model "ccor2").
pub fn chem2(alt: f64, r: f64, h1: f64, zh: f64, h2: f64) -> f64 {
    let e1 = (alt - zh) / h1;
    let e2 = (alt - zh) / h2;
    if e1 > 70.0 || e2 > 70.0 {
        1.0
    } else if e1 < -70.0 && e2 < -70.0 {
        r.exp()
    } else {
        (r / (1.0 + 0.5 * (e1.exp() + e2.exp()))).exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spline_reproduces_a_cubic_and_its_integral() {
        // y = x^3 on 5 nodes with exact end slopes: the clamped spline is exact.
        let x = [0.0, 0.25, 0.5, 0.75, 1.0];
        let y: Vec<f64> = x.iter().map(|v| v * v * v).collect();
        let s = Spline::new(&x, &y, 0.0, 3.0);
        for &v in &[0.1, 0.33, 0.6, 0.9] {
            assert!((s.value(v) - v * v * v).abs() < 1e-12);
            assert!((s.integral(v) - v.powi(4) / 4.0).abs() < 1e-12, "{v}");
        }
        assert_eq!(s.integral(0.0), 0.0);
    }

    #[test]
    fn corrections_have_their_limits() {
        assert_eq!(chem(1000.0, 2.0, 1.0, 100.0), 1.0);
        assert!((chem(0.0, 2.0, 1.0, 100.0) - 2.0f64.exp()).abs() < 1e-12);
        assert!((chem(100.0, 2.0, 1.0, 100.0) - 1.0f64.exp()).abs() < 1e-12);
        assert_eq!(chem2(1000.0, 2.0, 1.0, 100.0, 2.0), 1.0);
        assert_eq!(blend(5.0, 0.0, 10.0, 28.95, 4.0), 5.0);
        assert_eq!(blend(0.0, 0.0, 10.0, 28.95, 4.0), 0.0);
        // Deep below the turbopause the mixed density wins, far above the diffusive one.
        assert_eq!(blend(1.0, 1e30, 28.0, 28.95, 4.0), 1e30);
        assert_eq!(blend(1.0, 1e-30, 28.0, 28.95, 4.0), 1.0);
    }

    #[test]
    fn gravity_matches_model_constants() {
        let g = Gravity::at_latitude(45.0);
        assert!((g.gsurf - 980.616).abs() < 0.01);
        assert!((g.re - 6356.77).abs() < 1.0, "{}", g.re);
        assert!(g.zeta(100.0, 0.0) < 100.0);
    }
}
