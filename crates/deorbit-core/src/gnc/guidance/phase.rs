//! Phase scaling (Omar & Bevilacqua 2019, eqs 3–5 and Fig 5) and the closed-form control
//! parameters (eqs 6–8); docs/models.md#drag-re-entry-targeting.
//!
//! Under the paper's assumptions (circular orbit, spherical Earth, density a fixed function of
//! altitude) the time and argument of latitude a spacecraft spends crossing a given energy band
//! scale as 1/C_b (eqs 3–4), and the node drifts at a rate independent of C_b (eq 5). A recorded
//! "old" trajectory (profile C_b10 until its swap, C_b20 until the terminal energy, C_bterm after)
//! therefore predicts, without propagation, where a "new" profile (C_b1, C_b2, t_s) ends.

use crate::error::{invalid, Result};

/// Time, argument of latitude (unwrapped) and right ascension of the node spent over a stretch
/// of a trajectory.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Amounts {
    pub dt_s: f64,
    pub du_rad: f64,
    pub draan_rad: f64,
}

impl Amounts {
    pub fn scaled(&self, s: f64) -> Amounts {
        Amounts {
            dt_s: s * self.dt_s,
            du_rad: s * self.du_rad,
            draan_rad: s * self.draan_rad,
        }
    }

    pub fn plus(&self, o: &Amounts) -> Amounts {
        Amounts {
            dt_s: self.dt_s + o.dt_s,
            du_rad: self.du_rad + o.du_rad,
            draan_rad: self.draan_rad + o.draan_rad,
        }
    }

    pub fn minus(&self, o: &Amounts) -> Amounts {
        self.plus(&o.scaled(-1.0))
    }
}

/// One recorded sample of the old trajectory: time since its start, the unwrapped argument of
/// latitude and the right ascension of the node, and an energy coordinate that is monotone along
/// the trajectory (the total energy with the J2 potential, or the cumulative drag work).
#[allow(non_snake_case)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackSample {
    pub t_s: f64,
    pub u_rad: f64,
    pub raan_rad: f64,
    pub energy_J_kg: f64,
}

/// Two stretches of constant C_b of the old trajectory: start → old swap (C_b10, Δt10, Δu10,
/// ΔΩ10) and old swap → terminal point (C_b20, ...).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoBands {
    pub cb10_m2_kg: f64,
    pub band1: Amounts,
    pub cb20_m2_kg: f64,
    pub band2: Amounts,
}

/// The recorded old trajectory: its profile, its samples from the start (t = 0) to the terminal
/// point, and the phase-4 amounts (terminal point → de-orbit, identical for every profile with the
/// same terminal energy and C_bterm). Between samples, values are interpolated linearly in time,
/// so the record should be dense (e.g. every integrator step).
#[derive(Clone, Debug, PartialEq)]
pub struct OldTrajectory {
    cb1_m2_kg: f64,
    cb2_m2_kg: f64,
    swap_s: f64,
    track: Vec<TrackSample>,
    phase4: Amounts,
}

fn positive(field: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(field, format!("must be finite and > 0; got {v}")))
    }
}

impl OldTrajectory {
    /// Errors (naming the field) unless the C_b's are > 0, the track has at least two samples,
    /// starts at t = 0 and increases strictly in time, all finite, the swap lies strictly inside
    /// it, and the phase-4 time is ≥ 0.
    pub fn new(
        cb1_m2_kg: f64,
        cb2_m2_kg: f64,
        swap_s: f64,
        track: Vec<TrackSample>,
        phase4: Amounts,
    ) -> Result<Self> {
        positive("guidance.old.cb1_m2_kg", cb1_m2_kg)?;
        positive("guidance.old.cb2_m2_kg", cb2_m2_kg)?;
        if track.len() < 2 || track[0].t_s != 0.0 {
            return Err(invalid(
                "guidance.old.track",
                "needs at least two samples, the first at t = 0",
            ));
        }
        for (i, s) in track.iter().enumerate() {
            let finite = [s.t_s, s.u_rad, s.raan_rad, s.energy_J_kg]
                .iter()
                .all(|v| v.is_finite());
            if !finite || (i > 0 && s.t_s <= track[i - 1].t_s) {
                return Err(invalid(
                    "guidance.old.track",
                    format!("sample {i} is not finite or not later than the one before"),
                ));
            }
        }
        let term = track[track.len() - 1].t_s;
        if !(swap_s > 0.0 && swap_s < term) {
            return Err(invalid(
                "guidance.old.swap_s",
                format!("must lie strictly inside (0, {term}) s; got {swap_s}"),
            ));
        }
        let p4 = [phase4.dt_s, phase4.du_rad, phase4.draan_rad];
        if !(p4.iter().all(|v| v.is_finite()) && phase4.dt_s >= 0.0) {
            return Err(invalid(
                "guidance.old.phase4",
                "must be finite with a time >= 0",
            ));
        }
        Ok(OldTrajectory {
            cb1_m2_kg,
            cb2_m2_kg,
            swap_s,
            track,
            phase4,
        })
    }

    pub fn cb1_m2_kg(&self) -> f64 {
        self.cb1_m2_kg
    }

    pub fn cb2_m2_kg(&self) -> f64 {
        self.cb2_m2_kg
    }

    /// Old swap time since the start, s.
    pub fn swap_s(&self) -> f64 {
        self.swap_s
    }

    /// Terminal point time since the start, s.
    pub fn terminal_s(&self) -> f64 {
        self.track[self.track.len() - 1].t_s
    }

    pub fn phase4(&self) -> Amounts {
        self.phase4
    }

    /// The track at `t_s` (clamped to [0, terminal]), interpolated linearly.
    pub fn at(&self, t_s: f64) -> TrackSample {
        let t = t_s.clamp(0.0, self.terminal_s());
        let j = self
            .track
            .partition_point(|s| s.t_s <= t)
            .clamp(1, self.track.len() - 1);
        let (a, b) = (&self.track[j - 1], &self.track[j]);
        let w = (t - a.t_s) / (b.t_s - a.t_s);
        let lerp = |x: f64, y: f64| x + w * (y - x);
        TrackSample {
            t_s: t,
            u_rad: lerp(a.u_rad, b.u_rad),
            raan_rad: lerp(a.raan_rad, b.raan_rad),
            energy_J_kg: lerp(a.energy_J_kg, b.energy_J_kg),
        }
    }

    /// Amounts between old times `a_s` and `b_s` (each clamped to the track).
    pub fn between(&self, a_s: f64, b_s: f64) -> Amounts {
        let (a, b) = (self.at(a_s), self.at(b_s));
        Amounts {
            dt_s: b.t_s - a.t_s,
            du_rad: b.u_rad - a.u_rad,
            draan_rad: b.raan_rad - a.raan_rad,
        }
    }

    /// The two constant-C_b stretches before the terminal point (the inputs of eqs 6–8).
    pub fn two_bands(&self) -> TwoBands {
        TwoBands {
            cb10_m2_kg: self.cb1_m2_kg,
            band1: self.between(0.0, self.swap_s),
            cb20_m2_kg: self.cb2_m2_kg,
            band2: self.between(self.swap_s, self.terminal_s()),
        }
    }

    /// The two stretches split at old time `t_split_s` instead of at the old swap, each
    /// normalised to its own nominal C_b (C_b10 before the split, C_b20 after): where a stretch
    /// was flown at the other C_b, its amounts are scaled by that C_b over the nominal one. With
    /// these bands, X = C_b10/C_b1 and Y = C_b20/C_b2 scale a new profile whose swap falls at the
    /// old trajectory's energy at `t_split_s` (new swap time X·Δt1), and [`predict`] agrees.
    /// `t_split_s` is clamped to the track; at the old swap this is [`Self::two_bands`].
    pub fn two_bands_split_at(&self, t_split_s: f64) -> TwoBands {
        let (c10, c20) = (self.cb1_m2_kg, self.cb2_m2_kg);
        let (s, term) = (self.swap_s, self.terminal_s());
        let t = t_split_s.clamp(0.0, term);
        let (band1, band2) = if t <= s {
            let moved = self.between(t, s).scaled(c10 / c20);
            (self.between(0.0, t), moved.plus(&self.between(s, term)))
        } else {
            let moved = self.between(s, t).scaled(c20 / c10);
            (self.between(0.0, s).plus(&moved), self.between(t, term))
        };
        TwoBands {
            cb10_m2_kg: c10,
            band1,
            cb20_m2_kg: c20,
            band2,
        }
    }

    /// The old trajectory's own amounts from the start to de-orbit.
    pub fn total(&self) -> Amounts {
        self.between(0.0, self.terminal_s()).plus(&self.phase4)
    }
}

/// The control parameters: C_b1 from the start to the swap, C_b2 from the swap to the terminal
/// point; the swap time is since the start.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Controls {
    pub cb1_m2_kg: f64,
    pub cb2_m2_kg: f64,
    pub swap_s: f64,
}

/// A band of constant C_b in both trajectories (Fig 5): the old and new C_b and amounts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Band {
    pub cb_old_m2_kg: f64,
    pub cb_new_m2_kg: f64,
    pub old: Amounts,
    pub new: Amounts,
}

/// The phase-scaling prediction of a new profile.
#[allow(non_snake_case)]
#[derive(Clone, Debug, PartialEq)]
pub struct Prediction {
    /// The three bands before the terminal point, in order of decreasing energy.
    pub bands: [Band; 3],
    /// Old time at which the old trajectory has the new swap's energy (t_eq), s.
    pub swap_old_time_s: f64,
    /// Energy coordinate of the new swap (where a propagation should switch C_b1 → C_b2).
    pub swap_energy_J_kg: f64,
    /// Whether the new swap comes after the old one (in energy).
    pub swap_after_old: bool,
    /// New amounts from the start to the terminal point.
    pub to_terminal: Amounts,
    /// New amounts from the start to de-orbit (phase 4 copied from the old trajectory).
    pub total: Amounts,
}

/// Predicts the new profile's amounts from the old trajectory (eqs 3–5 band by band).
///
/// The new swap's energy is the old trajectory's at t_eq = t_s,new·C_b1/C_b10 if that is before the
/// old swap, otherwise t_eq = t_s,old + (C_b1/C_b20)(t_s,new − t_s,old·C_b10/C_b1) (the mapping
/// continues past the old swap at the second band's ratio); a swap below the terminal energy is
/// placed at it (C_b2 is then never used before the terminal point). Each band's new time,
/// argument of latitude and node change are its old ones times C_old/C_new.
pub fn predict(old: &OldTrajectory, new: &Controls) -> Result<Prediction> {
    positive("guidance.new.cb1_m2_kg", new.cb1_m2_kg)?;
    positive("guidance.new.cb2_m2_kg", new.cb2_m2_kg)?;
    if !(new.swap_s.is_finite() && new.swap_s >= 0.0) {
        return Err(invalid(
            "guidance.new.swap_s",
            format!("must be finite and >= 0; got {}", new.swap_s),
        ));
    }
    let (c10, c20) = (old.cb1_m2_kg, old.cb2_m2_kg);
    let (c1, c2) = (new.cb1_m2_kg, new.cb2_m2_kg);
    let s_old = old.swap_s;
    let term = old.terminal_s();
    let first = new.swap_s * c1 / c10;
    let swap_after_old = first > s_old;
    let t_eq = if swap_after_old {
        s_old + (c1 / c20) * (new.swap_s - s_old * c10 / c1)
    } else {
        first
    }
    .min(term);
    // (old time interval, C_old, C_new) of each band.
    let spans = if swap_after_old {
        [
            (0.0, s_old, c10, c1),
            (s_old, t_eq, c20, c1),
            (t_eq, term, c20, c2),
        ]
    } else {
        [
            (0.0, t_eq, c10, c1),
            (t_eq, s_old, c10, c2),
            (s_old, term, c20, c2),
        ]
    };
    let bands = spans.map(|(a, b, c_old, c_new)| {
        let o = old.between(a, b);
        Band {
            cb_old_m2_kg: c_old,
            cb_new_m2_kg: c_new,
            old: o,
            new: o.scaled(c_old / c_new),
        }
    });
    let to_terminal = bands
        .iter()
        .fold(Amounts::default(), |acc, b| acc.plus(&b.new));
    Ok(Prediction {
        bands,
        swap_old_time_s: t_eq,
        swap_energy_J_kg: old.at(t_eq).energy_J_kg,
        swap_after_old,
        to_terminal,
        total: to_terminal.plus(&old.phase4),
    })
}

/// The closed form of eqs 6–8: the (C_b1, C_b2, t_s) that take `dt_t_s` and `du_t_rad` from the
/// start to the terminal point, with the new swap at the old swap's energy:
///
/// C_b2 = C_b20 (Δt20 Δu10 − Δt10 Δu20) / (Δt_t Δu10 − Δt10 Δu_t)   (6)
/// C_b1 = Δu10 C_b10 C_b2 / (Δu_t C_b2 − Δu20 C_b20)                (7)
/// t_s  = t_s,old C_b10 / C_b1   (t_s,old = Δt10)                    (8)
///
/// Errors (field `guidance.targets`) if a denominator vanishes or a C_b is not positive (the
/// requested totals cannot be reached by any profile of this form). Bounds are not applied here.
pub fn closed_form_controls(bands: &TwoBands, dt_t_s: f64, du_t_rad: f64) -> Result<Controls> {
    let (c10, c20) = (bands.cb10_m2_kg, bands.cb20_m2_kg);
    let (dt10, du10) = (bands.band1.dt_s, bands.band1.du_rad);
    let (dt20, du20) = (bands.band2.dt_s, bands.band2.du_rad);
    let den6 = dt_t_s * du10 - dt10 * du_t_rad;
    let cb2 = c20 * (dt20 * du10 - dt10 * du20) / den6;
    let den7 = du_t_rad * cb2 - du20 * c20;
    let cb1 = du10 * c10 * cb2 / den7;
    if !(cb1.is_finite() && cb2.is_finite() && cb1 > 0.0 && cb2 > 0.0) {
        return Err(invalid(
            "guidance.targets",
            format!(
                "no positive (C_b1, C_b2) reaches dt = {dt_t_s} s, du = {du_t_rad} rad from these bands (got {cb1}, {cb2})"
            ),
        ));
    }
    Ok(Controls {
        cb1_m2_kg: cb1,
        cb2_m2_kg: cb2,
        swap_s: dt10 * c10 / cb1,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gnc::guidance::test_support::synthetic_old;
    use proptest::prelude::*;

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * a.abs().max(b.abs()).max(1e-300)
    }

    #[test]
    fn old_trajectory_refuses_bad_records() {
        let t = |t_s| TrackSample {
            t_s,
            u_rad: 0.0,
            raan_rad: 0.0,
            energy_J_kg: 0.0,
        };
        let p4 = Amounts::default();
        let e = OldTrajectory::new(0.1, 0.1, 0.5, vec![t(0.0), t(1.0)], p4);
        assert!(e.is_ok());
        let e = OldTrajectory::new(0.1, 0.1, 1.0, vec![t(0.0), t(1.0)], p4).unwrap_err();
        assert!(e.to_string().contains("swap_s"));
        let e = OldTrajectory::new(0.1, 0.1, 0.5, vec![t(0.0), t(0.0)], p4).unwrap_err();
        assert!(e.to_string().contains("track"));
        let e = OldTrajectory::new(0.0, 0.1, 0.5, vec![t(0.0), t(1.0)], p4).unwrap_err();
        assert!(e.to_string().contains("cb1_m2_kg"));
    }

    #[test]
    fn both_orderings_give_the_fig5_bands() {
        let old = synthetic_old(0.1, 0.08, 0.5);
        let s_old = old.swap_s();
        // New swap before the old one in energy.
        let p = predict(
            &old,
            &Controls {
                cb1_m2_kg: 0.12,
                cb2_m2_kg: 0.05,
                swap_s: 0.3 * s_old,
            },
        )
        .unwrap();
        assert!(!p.swap_after_old);
        let cbs: Vec<_> = p
            .bands
            .iter()
            .map(|b| (b.cb_old_m2_kg, b.cb_new_m2_kg))
            .collect();
        assert_eq!(cbs, vec![(0.1, 0.12), (0.1, 0.05), (0.08, 0.05)]);
        assert!(close(p.swap_old_time_s, 0.3 * s_old * 0.12 / 0.1, 1e-14));
        // New swap after the old one: the mapping continues at C_b1/C_b20.
        let new = Controls {
            cb1_m2_kg: 0.05,
            cb2_m2_kg: 0.2,
            swap_s: 3.0 * s_old,
        };
        let p = predict(&old, &new).unwrap();
        assert!(p.swap_after_old);
        let cbs: Vec<_> = p
            .bands
            .iter()
            .map(|b| (b.cb_old_m2_kg, b.cb_new_m2_kg))
            .collect();
        assert_eq!(cbs, vec![(0.1, 0.05), (0.08, 0.05), (0.08, 0.2)]);
        // The new trajectory's time to its swap is the sum of its first two bands.
        let to_swap = p.bands[0].new.dt_s + p.bands[1].new.dt_s;
        assert!(
            close(to_swap, new.swap_s, 1e-12),
            "{to_swap} vs {}",
            new.swap_s
        );
        assert!(close(
            p.swap_energy_J_kg,
            old.at(p.swap_old_time_s).energy_J_kg,
            1e-15
        ));
        // Node changes follow the band times at the old band's mean rate (eq 5).
        for b in &p.bands {
            if b.old.dt_s > 0.0 {
                let rate_old = b.old.draan_rad / b.old.dt_s;
                assert!(close(b.new.draan_rad, rate_old * b.new.dt_s, 1e-12));
            }
        }
    }

    #[test]
    fn a_swap_below_the_terminal_energy_keeps_c_b1_to_the_end() {
        let old = synthetic_old(0.1, 0.1, 0.5);
        let new = Controls {
            cb1_m2_kg: 0.1,
            cb2_m2_kg: 0.2,
            swap_s: 10.0 * old.terminal_s(),
        };
        let p = predict(&old, &new).unwrap();
        assert_eq!(p.swap_old_time_s, old.terminal_s());
        assert_eq!(p.bands[2].old.dt_s, 0.0);
        assert!(close(p.to_terminal.dt_s, old.terminal_s(), 1e-14));
    }

    proptest! {
        #[test]
        fn the_old_profile_predicts_the_old_result(cb1 in 0.005..0.2f64, cb2 in 0.005..0.2f64,
                                                   f in 0.05..0.95f64) {
            let old = synthetic_old(cb1, cb2, f);
            let same = Controls { cb1_m2_kg: cb1, cb2_m2_kg: cb2, swap_s: old.swap_s() };
            let p = predict(&old, &same).unwrap();
            let t = old.total();
            prop_assert!(close(p.total.dt_s, t.dt_s, 1e-14));
            prop_assert!(close(p.total.du_rad, t.du_rad, 1e-14));
            prop_assert!(close(p.total.draan_rad, t.draan_rad, 1e-13));
        }

        #[test]
        fn scaling_every_c_b_scales_time_and_phase(cb1 in 0.005..0.2f64, cb2 in 0.005..0.2f64,
                                                   f in 0.05..0.95f64, s in 0.2..5.0f64) {
            let old = synthetic_old(cb1, cb2, f);
            let scaled = Controls {
                cb1_m2_kg: s * cb1,
                cb2_m2_kg: s * cb2,
                swap_s: old.swap_s() / s,
            };
            let p = predict(&old, &scaled).unwrap();
            let o = old.between(0.0, old.terminal_s());
            prop_assert!(close(p.to_terminal.dt_s, o.dt_s / s, 1e-12));
            prop_assert!(close(p.to_terminal.du_rad, o.du_rad / s, 1e-12));
            prop_assert!(close(p.to_terminal.draan_rad, o.draan_rad / s, 1e-12));
            prop_assert!(close(p.total.dt_s - p.to_terminal.dt_s, old.phase4().dt_s, 1e-9));
        }

        #[test]
        fn closed_form_reproduces_the_requested_totals(
            n1 in 1.1e-3..1.2e-3f64, dn in 0.002..0.05f64,
            dt10 in 1.0e5..1.0e6f64, dt20 in 1.0e5..1.0e6f64,
            c10 in 0.01..0.2f64, c20 in 0.01..0.2f64,
            x in 0.5..2.0f64, y in 0.5..2.0f64,
        ) {
            let bands = TwoBands {
                cb10_m2_kg: c10,
                band1: Amounts { dt_s: dt10, du_rad: n1 * dt10, draan_rad: 0.0 },
                cb20_m2_kg: c20,
                band2: Amounts { dt_s: dt20, du_rad: n1 * (1.0 + dn) * dt20, draan_rad: 0.0 },
            };
            let dt_t = x * dt10 + y * dt20;
            let du_t = x * bands.band1.du_rad + y * bands.band2.du_rad;
            let c = closed_form_controls(&bands, dt_t, du_t).unwrap();
            // Eqs 3–4 applied to the two bands with the new C_b's.
            let (xn, yn) = (c10 / c.cb1_m2_kg, c20 / c.cb2_m2_kg);
            let dt = xn * dt10 + yn * dt20;
            let du = xn * bands.band1.du_rad + yn * bands.band2.du_rad;
            prop_assert!(close(dt, dt_t, 1e-12), "{} vs {}", dt, dt_t);
            prop_assert!(close(du, du_t, 1e-12), "{} vs {}", du, du_t);
            // Eq 8: the new swap is at the old swap's energy.
            prop_assert!(close(c.swap_s * c.cb1_m2_kg / c10, dt10, 1e-14));
        }
    }

    #[test]
    fn closed_form_refuses_unreachable_totals() {
        let bands = TwoBands {
            cb10_m2_kg: 0.1,
            band1: Amounts {
                dt_s: 1.0e5,
                du_rad: 110.0,
                draan_rad: 0.0,
            },
            cb20_m2_kg: 0.1,
            band2: Amounts {
                dt_s: 1.0e5,
                du_rad: 120.0,
                draan_rad: 0.0,
            },
        };
        // A mean motion outside both bands' cannot be met with positive time scalings.
        let e = closed_form_controls(&bands, 2.0e5, 300.0).unwrap_err();
        assert!(e.to_string().contains("guidance.targets"), "{e}");
    }
}
