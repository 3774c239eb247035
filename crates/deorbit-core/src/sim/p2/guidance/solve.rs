//! One solve: from the old trajectory's miss to a new profile, damped, with the drag-work enforcement.

use super::*;

impl<'a> GuidanceGenerator<'a> {
    /// One solve: the new profile from the old trajectory (run from the solve's epoch), the
    /// new swap at the old swap's energy, or (joint solve, `split_s`) at the old trajectory's
    /// energy at that old time. Returns the profile, its controls, the predicted error, the
    /// number of candidates and whether one of them was feasible.
    pub(super) fn solve(
        &mut self,
        run: &Run,
        old: &OldTrajectory,
        split_s: Option<f64>,
    ) -> Result<Solved> {
        let bands = match (split_s, self.settings.method) {
            (Some(t), GuidanceMethod::Joint) => old.two_bands_split_at(t),
            _ => old.two_bands(),
        };
        let phase4 = old.phase4();
        let kd = run.t.len() - 1;
        let i_f = run.incl[kd];
        let t0 = run.t[0];
        let bias = self.formula_bias(run)?;
        let old_total = old.total();
        // The target in the formula's terms: the bias it has on this trajectory removed.
        let lat_f = self.target_lat_gc - bias.0;
        let lon_f = self.target.lon_rad - bias.1;
        let spread = self.settings.spread;
        let mut candidates: Vec<Controls> = Vec::new();
        match self.settings.method {
            GuidanceMethod::Joint => {
                let arrival = OldArrival {
                    u0_rad: run.u[0],
                    raan0_rad: run.raan[0],
                    theta0_rad: OMEGA_EARTH_RAD_S * t0,
                    omega_earth_rad_s: OMEGA_EARTH_RAD_S,
                    inclination_rad: i_f,
                    total: old_total,
                };
                // Arrivals as far as the lifetime cap lets a solve move (without a cap, as far
                // as `spread` Earth turns), and one more turn for the shape's own reach.
                let window = self
                    .settings
                    .max_lifetime_change_s
                    .unwrap_or(spread as f64 * crate::constants::DAY_S)
                    + crate::constants::DAY_S;
                for jt in joint_candidates(&arrival, lat_f, lon_f, window, spread)? {
                    if let Ok(sol) = joint_solve(&bands, &phase4, &jt) {
                        candidates.push(sol.controls);
                    }
                }
            }
            GuidanceMethod::Paper => {
                let pcs = phase_candidates(lat_f, i_f, run.u[0], old_total.du_rad, 0)?;
                let g_old = run.ground.expect("de-orbited");
                let rate = self
                    .settings
                    .longitude_rate
                    .rate_rad_s(OMEGA_EARTH_RAD_S, old_total.draan_rad / old_total.dt_s);
                for pc in pcs {
                    let tcs = time_candidates(
                        old_total.dt_s,
                        g_old.lon_rad,
                        self.target.lon_rad,
                        rate,
                        spread,
                    );
                    for (_, dt_t) in tcs {
                        if let Ok(c) = closed_form_controls(
                            &bands,
                            dt_t - phase4.dt_s,
                            pc.du_total_rad - phase4.du_rad,
                        ) {
                            candidates.push(c);
                        }
                    }
                }
            }
        }
        // Filter: lifetime cap and (after the first choice) the locked de-orbit epoch.
        let mut preds = Vec::with_capacity(candidates.len());
        for c in &candidates {
            preds.push(predict(old, c).ok());
        }
        let cap = self.settings.max_lifetime_change_s;
        let within_cap = |k: usize| -> bool {
            match (&preds[k], cap) {
                (Some(p), Some(cap)) => (p.total.dt_s - old_total.dt_s).abs() <= cap,
                (Some(_), None) => true,
                (None, _) => false,
            }
        };
        let (cb10, cb20) = (old.cb1_m2_kg(), old.cb2_m2_kg());
        let feasible: Vec<usize> = (0..candidates.len())
            .filter(|&k| within_cap(k) && self.bounds.feasible(&candidates[k]))
            .collect();
        let pick: Option<usize> = match (self.settings.method, self.lock_deorbit_s) {
            (GuidanceMethod::Joint, Some(lock)) => feasible.iter().copied().min_by(|&a, &b| {
                let da = (t0 + preds[a].as_ref().unwrap().total.dt_s - lock).abs();
                let db = (t0 + preds[b].as_ref().unwrap().total.dt_s - lock).abs();
                da.total_cmp(&db)
            }),
            (GuidanceMethod::Joint, None) => feasible.iter().copied().min_by(|&a, &b| {
                relative_change(&candidates[a], cb10, cb20).total_cmp(&relative_change(
                    &candidates[b],
                    cb10,
                    cb20,
                ))
            }),
            // The paper: the first feasible in the order of smallest Δu, then smallest |k|.
            (GuidanceMethod::Paper, _) => feasible.first().copied(),
        };
        let damped = if pick.is_none() && self.settings.method == GuidanceMethod::Joint {
            self.damped_step(&candidates, &within_cap, cb10, cb20)
        } else {
            None
        };
        let controls = match (pick, damped) {
            (Some(k), _) => candidates[k],
            (None, Some(c)) => c,
            (None, None) => {
                let capped: Vec<Controls> = (0..candidates.len())
                    .filter(|&k| within_cap(k) || cap.is_none())
                    .map(|k| candidates[k])
                    .collect();
                let pool = if capped.is_empty() {
                    &candidates
                } else {
                    &capped
                };
                let target = self.target_gc();
                let choice = choose_candidate(pool, cb10, cb20, &self.bounds, |c| {
                    let p = predict(old, c)?;
                    let g = self.predicted_point(run, bias, &p.total);
                    Ok(great_circle_distance_m(&g, &target))
                });
                match choice {
                    Ok(Choice::Clipped { controls, .. }) => controls,
                    Ok(Choice::Feasible { index, .. }) => pool[index],
                    // Nothing usable at all: stay with the old profile, clipped.
                    Err(_) => self.bounds.clip(&Controls {
                        cb1_m2_kg: cb10,
                        cb2_m2_kg: cb20,
                        swap_s: old.swap_s(),
                    }),
                }
            }
        };
        let p = predict(old, &controls)?;
        if self.lock_deorbit_s.is_none() && pick.is_some() {
            self.lock_deorbit_s = Some(t0 + p.total.dt_s);
        }
        let g = self.predicted_point(run, bias, &p.total);
        let predicted_error = great_circle_distance_m(&g, &self.target_gc());
        Ok(Solved {
            profile: Profile {
                cb1: controls.cb1_m2_kg,
                cb2: controls.cb2_m2_kg,
                w_swap: p.swap_energy_J_kg,
            },
            controls,
            predicted_error_m: predicted_error,
            candidates: candidates.len(),
            feasible: pick.is_some(),
        })
    }

    /// No candidate is feasible (joint solve): a damped step instead of a clipped one. Take the
    /// candidate with the smallest relative change and go along its direction in ln C_b as far as
    /// the planning bounds allow (clipping each C_b separately turns the step and, after an
    /// overshoot, can repeat the same clipped profile forever). The swap keeps its energy.
    pub(super) fn damped_step(
        &self,
        candidates: &[Controls],
        within_cap: &dyn Fn(usize) -> bool,
        cb10: f64,
        cb20: f64,
    ) -> Option<Controls> {
        let (lo, hi) = self.bounds.planning();
        let usable = |c: &Controls| {
            c.cb1_m2_kg.is_finite()
                && c.cb2_m2_kg.is_finite()
                && c.cb1_m2_kg > 0.0
                && c.cb2_m2_kg > 0.0
        };
        let k = (0..candidates.len())
            .filter(|&k| usable(&candidates[k]) && within_cap(k))
            .min_by(|&a, &b| {
                relative_change(&candidates[a], cb10, cb20).total_cmp(&relative_change(
                    &candidates[b],
                    cb10,
                    cb20,
                ))
            })?;
        let c = candidates[k];
        // Largest α in (0, 1] keeping exp(ln c0 + α (ln c − ln c0)) inside [lo, hi] for both.
        let (c10, c20) = (cb10.clamp(lo, hi), cb20.clamp(lo, hi));
        let mut alpha: f64 = 1.0;
        for (from, to) in [(c10, c.cb1_m2_kg), (c20, c.cb2_m2_kg)] {
            let d = (to / from).ln();
            if to > hi {
                alpha = alpha.min((hi / from).ln() / d);
            } else if to < lo {
                alpha = alpha.min((lo / from).ln() / d);
            }
        }
        let alpha = alpha.clamp(0.0, 1.0);
        let cb1 = (c10.ln() + alpha * (c.cb1_m2_kg / c10).ln())
            .exp()
            .clamp(lo, hi);
        let cb2 = (c20.ln() + alpha * (c.cb2_m2_kg / c20).ln())
            .exp()
            .clamp(lo, hi);
        Some(Controls {
            cb1_m2_kg: cb1,
            cb2_m2_kg: cb2,
            swap_s: c.swap_s * c.cb1_m2_kg / cb1,
        })
    }

    /// Drag-work enforcement over [t0, t_end] (eqs 11–12): the scale κ on the profile's C_b
    /// such that the drag work at t_end meets the phase-scaling target W_old(t_eq), t_eq being
    /// the old time with the same energy (mapped band by band); secant iterations on κ. A step
    /// that reaches the terminal energy is not enforced (κ = 1).
    pub(super) fn enforce(
        &mut self,
        start: At,
        profile: &Profile,
        controls: &Controls,
        old: &OldTrajectory,
        t_end: f64,
    ) -> Result<(Run, f64, f64)> {
        let tau = t_end - start.t_s;
        let p = predict(old, controls)?;
        let (mut new_acc, mut old_acc) = (0.0, 0.0);
        let mut t_eq = None;
        for b in &p.bands {
            if new_acc + b.new.dt_s >= tau {
                t_eq = Some(old_acc + (tau - new_acc) * b.cb_new_m2_kg / b.cb_old_m2_kg);
                break;
            }
            new_acc += b.new.dt_s;
            old_acc += b.old.dt_s;
        }
        let Some(t_eq) = t_eq else {
            return Ok((self.run_profile(start, profile, 1.0, t_end)?, 1.0, 0.0));
        };
        let w_target = old.at(t_eq).energy_J_kg;
        let scale = (w_target - start.w_J_kg).abs();
        let tol = self.settings.drag_work_rtol * scale;
        let mut k0 = 1.0;
        let mut r0 = self.run_profile(start, profile, k0, t_end)?;
        let mut f0 = r0.end().w_J_kg - w_target;
        if f0.abs() <= tol {
            return Ok((r0, k0, f0 / scale));
        }
        // W_d over the step is proportional to κ to first order.
        let dw = r0.end().w_J_kg - start.w_J_kg;
        let mut k1 = k0 * (1.0 - f0 / dw);
        for _ in 0..8 {
            if !(k1.is_finite() && k1 > 0.0) {
                break;
            }
            let r1 = self.run_profile(start, profile, k1, t_end)?;
            let f1 = r1.end().w_J_kg - w_target;
            if f1.abs() <= tol || r1.t_deorbit.is_some() {
                return Ok((r1, k1, f1 / scale));
            }
            let k2 = k1 - f1 * (k1 - k0) / (f1 - f0);
            (k0, f0, r0) = (k1, f1, r1);
            k1 = k2;
        }
        if f0.abs() > tol {
            return Err(DeorbitError::Integration(format!(
                "drag-work enforcement did not converge (residual {:.3e} of the step's work)",
                f0 / dw
            )));
        }
        Ok((r0, k0, f0 / scale))
    }
}
