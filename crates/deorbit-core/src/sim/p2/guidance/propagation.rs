//! Running and replaying C_b profiles with the guidance's own model, and their miss of the target.

use super::*;

impl<'a> GuidanceGenerator<'a> {
    /// Propagates `profile` from `start` to the de-orbit altitude, or until `until_s`.
    pub(super) fn run_profile(
        &mut self,
        start: At,
        profile: &Profile,
        kappa: f64,
        until_s: f64,
    ) -> Result<Run> {
        self.propagations += 1;
        let phases = [
            (profile.cb1 * kappa, Some(profile.w_swap)),
            (profile.cb2 * kappa, Some(self.w_term)),
            (self.cb_term * kappa, None),
        ];
        let mut run = Run::default();
        let mut at = start;
        let limit_s = (start.t_s + self.settings.max_horizon_s).min(until_s);
        let (mut prev_u, mut prev_raan) = (f64::NAN, f64::NAN);
        for (p, (cb, level)) in phases.iter().enumerate() {
            if let Some(lv) = level {
                if at.w_J_kg <= *lv {
                    continue;
                }
            }
            if at.t_s >= limit_s - 1e-9 {
                break;
            }
            let req = PropagationRequest {
                epoch: self.epoch.plus_seconds(at.t_s),
                r0_gcrf_m: at.r,
                v0_gcrf_m_s: at.v,
                drag_work0_J_kg: at.w_J_kg,
                duration_s: limit_s - at.t_s,
                ballistic: BallisticSchedule::Constant(*cb),
                stop_altitude_m: Some(self.settings.deorbit_altitude_m),
                stop_drag_work_J_kg: *level,
                // Sampled here from every step's interpolant (the step ends exactly, inside a
                // step every record_step_s), so the integrator needs no 7th-order dense output.
                output_step_s: None,
            };
            let every = self.settings.record_step_s;
            let mut samples: Vec<(f64, [f64; 7])> = vec![(
                0.0,
                [at.r.x, at.r.y, at.r.z, at.v.x, at.v.y, at.v.z, at.w_J_kg],
            )];
            let res = self.prop.run_with(&req, &mut |seg| {
                let mut t = (seg.t0 / every).floor() * every + every;
                while t < seg.t1 - 1e-6 {
                    let y = seg.eval(t);
                    samples.push((t, [y[0], y[1], y[2], y[3], y[4], y[5], y[6]]));
                    t += every;
                }
                let y = seg.eval(seg.t1);
                samples.push((seg.t1, [y[0], y[1], y[2], y[3], y[4], y[5], y[6]]));
                true
            })?;
            // The end exactly as the propagator reports it.
            let f = res.final_state;
            match samples.last_mut() {
                Some(last) if (last.0 - res.final_t_s).abs() < 1e-9 => *last = (res.final_t_s, f),
                _ => samples.push((res.final_t_s, f)),
            }
            let skip = usize::from(!run.t.is_empty());
            for (t_rel, y) in samples.iter().skip(skip) {
                let r = Vector3::new(y[0], y[1], y[2]);
                let v = Vector3::new(y[3], y[4], y[5]);
                let (u, raan, incl) = angles(&(self.frozen * r), &(self.frozen * v));
                let (u, raan) = if prev_u.is_nan() {
                    (u, raan)
                } else {
                    (unwrap_near(u, prev_u), unwrap_near(raan, prev_raan))
                };
                prev_u = u;
                prev_raan = raan;
                run.t.push(at.t_s + t_rel);
                run.r.push(r);
                run.v.push(v);
                run.w.push(y[6]);
                run.u.push(u);
                run.raan.push(raan);
                run.incl.push(incl);
            }
            let f = res.final_state;
            let t_end = at.t_s + res.final_t_s;
            run.segments.push(CbSegment {
                start_s: at.t_s,
                end_s: t_end,
                cb_m2_kg: *cb,
            });
            at = At {
                t_s: t_end,
                r: Vector3::new(f[0], f[1], f[2]),
                v: Vector3::new(f[3], f[4], f[5]),
                w_J_kg: f[6],
            };
            match res.stop {
                StopReason::DragWork if p == 0 => run.t_swap = Some(t_end),
                StopReason::DragWork => run.t_term = Some(t_end),
                StopReason::Altitude => {
                    run.t_deorbit = Some(t_end);
                    break;
                }
                StopReason::Callback => {
                    return Err(DeorbitError::Integration("cancelled".into()));
                }
                StopReason::Duration => break,
            }
        }
        if run.t.is_empty() {
            return Err(invalid("guidance", "nothing to propagate"));
        }
        if let Some(td) = run.t_deorbit {
            let e = self.epoch.plus_seconds(td);
            run.ground = Some(geodetic_ground_point(&mut self.frame, &e, &run.end().r));
        } else if until_s >= start.t_s + self.settings.max_horizon_s {
            return Err(invalid(
                "guidance",
                format!(
                    "the profile does not re-enter within guidance.max_horizon_s = {} days",
                    self.settings.max_horizon_s / crate::constants::DAY_S
                ),
            ));
        }
        Ok(run)
    }

    /// Flies `profile` as a time schedule from the guidance epoch's state to the de-orbit
    /// altitude (one propagation: what the spacecraft is given, in the guidance's model).
    pub(super) fn replay_schedule(
        &mut self,
        start: &At,
        profile: Vec<CbSegment>,
    ) -> Result<Replayed> {
        self.propagations += 1;
        let res = self.prop.run(&PropagationRequest {
            epoch: self.epoch.plus_seconds(start.t_s),
            r0_gcrf_m: start.r,
            v0_gcrf_m_s: start.v,
            drag_work0_J_kg: start.w_J_kg,
            duration_s: self.settings.max_horizon_s,
            ballistic: profile_schedule(&profile)?,
            stop_altitude_m: Some(self.settings.deorbit_altitude_m),
            stop_drag_work_J_kg: None,
            output_step_s: None,
        })?;
        let Some(t_de) = res.reentry_time_s else {
            return Err(invalid(
                "guidance",
                format!(
                    "the profile replayed as a time schedule does not re-enter within \
                     guidance.max_horizon_s = {} days",
                    self.settings.max_horizon_s / crate::constants::DAY_S
                ),
            ));
        };
        let f = res.final_state;
        let e = self.epoch.plus_seconds(start.t_s + t_de);
        let ground = geodetic_ground_point(&mut self.frame, &e, &Vector3::new(f[0], f[1], f[2]));
        Ok(Replayed {
            reentry_s: start.t_s + t_de,
            error_m: great_circle_distance_m(&ground, &self.target_geodetic()),
            ground,
        })
    }

    pub(super) fn error_of(&self, run: &Run) -> f64 {
        run.ground
            .map(|g| great_circle_distance_m(&g, &self.target_geodetic()))
            .unwrap_or(f64::INFINITY)
    }

    /// The old trajectory of the phase scaling from a run that starts at the solve's epoch.
    /// A swap already passed (or a constant profile) becomes a pseudo-swap at the middle of the
    /// remaining energy band; a swap leaving a band shorter than min_band_s gives None (the
    /// caller re-shapes the profile: a swap right at the epoch makes the solve singular).
    pub(super) fn old_of(&self, run: &Run, profile: &Profile) -> Result<Option<OldTrajectory>> {
        self.old_of_at(run, profile, 0.5)
    }

    /// As [`Self::old_of`], a pseudo-swap put at `fraction` of the remaining energy band.
    pub(super) fn old_of_at(
        &self,
        run: &Run,
        profile: &Profile,
        fraction: f64,
    ) -> Result<Option<OldTrajectory>> {
        let (Some(t_term), Some(t_de)) = (run.t_term, run.t_deorbit) else {
            return Err(invalid(
                "guidance",
                "the trajectory re-enters before the terminal energy (the C_b range is too high for the start)",
            ));
        };
        let t0 = run.t[0];
        let single = run.t_swap.is_none() || profile.cb1 == profile.cb2;
        let (swap, cb1, cb2) = if single {
            let cb = if run.t_swap.is_none() {
                profile.cb2
            } else {
                profile.cb1
            };
            let w = run.w[0] + fraction * (self.w_term - run.w[0]);
            (run.time_at_work(w), cb, cb)
        } else {
            let ts = run.t_swap.expect("a swap ahead");
            if ts - t0 < self.settings.min_band_s || t_term - ts < self.settings.min_band_s {
                return Ok(None);
            }
            (ts, profile.cb1, profile.cb2)
        };
        let k_term = run.index_at(t_term);
        let mut track: Vec<TrackSample> = (0..=k_term)
            .map(|k| TrackSample {
                t_s: run.t[k] - t0,
                u_rad: run.u[k],
                raan_rad: run.raan[k],
                energy_J_kg: run.w[k],
            })
            .collect();
        track.dedup_by(|cur, prev| cur.t_s <= prev.t_s);
        let kd = run.t.len() - 1;
        let phase4 = Amounts {
            dt_s: t_de - run.t[k_term],
            du_rad: run.u[kd] - run.u[k_term],
            draan_rad: run.raan[kd] - run.raan[k_term],
        };
        Ok(Some(OldTrajectory::new(
            cb1,
            cb2,
            swap - t0,
            track,
            phase4,
        )?))
    }

    /// Ground point (geocentric latitude) of a predicted final (Δt, Δu, ΔΩ) from the solve at
    /// run.t[0], with the formula's bias on the old trajectory added.
    pub(super) fn predicted_point(
        &self,
        run: &Run,
        bias: (f64, f64),
        total: &Amounts,
    ) -> GroundPoint {
        let kd = run.t.len() - 1;
        let g = ground_point(
            run.u[0] + total.du_rad,
            run.raan[0] + total.draan_rad,
            run.incl[kd],
            OMEGA_EARTH_RAD_S * (run.t[0] + total.dt_s),
        );
        GroundPoint {
            lat_rad: g.lat_rad + bias.0,
            lon_rad: wrap_pi(g.lon_rad + bias.1),
        }
    }

    /// The target with a geocentric latitude (at the de-orbit altitude).
    pub(super) fn target_gc(&self) -> GroundPoint {
        GroundPoint {
            lat_rad: self.target_lat_gc,
            lon_rad: self.target.lon_rad,
        }
    }

    /// The actual de-orbit point (geocentric latitude) minus the formula's, on the old
    /// trajectory: what the spherical, frozen-frame formula misses (a few metres to kilometres).
    pub(super) fn formula_bias(&self, run: &Run) -> Result<(f64, f64)> {
        let kd = run.t.len() - 1;
        let f = ground_point(
            run.u[kd],
            run.raan[kd],
            run.incl[kd],
            OMEGA_EARTH_RAD_S * run.t[kd],
        );
        let a = run.ground.expect("de-orbited");
        let lat_gc = geocentric_latitude(a.lat_rad, self.settings.deorbit_altitude_m)?;
        Ok((lat_gc - f.lat_rad, wrap_pi(a.lon_rad - f.lon_rad)))
    }
}
