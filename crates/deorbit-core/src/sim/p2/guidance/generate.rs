//! The shrinking-horizon generation loop, and the profile as a schedule.

use super::*;

impl<'a> GuidanceGenerator<'a> {
    /// Runs the generation from (epoch, r0, v0).
    pub fn generate(&mut self, r0: &Vector3, v0: &Vector3) -> Result<GuidanceResult> {
        let s = self.settings.clone();
        let start = At {
            t_s: 0.0,
            r: *r0,
            v: *v0,
            w_J_kg: 0.0,
        };
        // Initial guess: mid-range C_b, a pseudo-swap at the middle of the energy band.
        let mut profile = Profile {
            cb1: self.cb_mid,
            cb2: self.cb_mid,
            w_swap: 0.5 * self.w_term,
        };
        let mut run = self.run_profile(start, &profile, 1.0, f64::INFINITY)?;
        let mut committed: Vec<CbSegment> = Vec::new();
        let mut logs: Vec<IterationLog> = Vec::new();
        let mut kind = "initial";
        let mut predicted: Option<f64> = None;
        let mut kappa: Option<f64> = None;
        let mut residual: Option<f64> = None;
        let mut inner = 0u32;
        let mut converged = false;
        let mut replayed: Option<Replayed> = None;
        for solve_no in 0..=s.max_solves {
            let error = self.error_of(&run);
            let t0 = run.t[0];
            let t_de = run.t_deorbit.expect("a full run re-enters");
            logs.push(IterationLog {
                iteration: logs.len(),
                epoch_offset_s: t0,
                kind: kind.to_string(),
                error_m: error,
                schedule_error_m: None,
                cb1_m2_kg: profile.cb1,
                cb2_m2_kg: profile.cb2,
                deorbit_s: t_de,
                predicted_error_m: predicted,
                kappa,
                work_residual: residual,
            });
            if !(self.cancel)((t0 / t_de).clamp(0.0, 1.0)) {
                return Err(DeorbitError::Integration("cancelled".into()));
            }
            // Good enough on its own trajectory: judge the profile as it will be handed over
            // (the committed steps and this trajectory as one time schedule). Near the stop
            // error the two can fall on either side of it; if the replay misses, solve again.
            replayed = None;
            if error < s.stop_error_m {
                let mut flown = committed.clone();
                flown.extend(run.segments.iter().copied());
                let rp = self.replay_schedule(&start, merge_segments(flown))?;
                if let Some(last) = logs.last_mut() {
                    last.schedule_error_m = Some(rp.error_m);
                }
                replayed = Some(rp);
            }
            converged = replayed
                .as_ref()
                .is_some_and(|rp| rp.error_m < s.stop_error_m);
            if converged || t_de - t0 < s.min_lifetime_s || solve_no == s.max_solves {
                break;
            }
            let old = match self.old_of(&run, &profile)? {
                Some(o) => o,
                None => {
                    // A band too short to solve on: fly the current band's C_b to the terminal
                    // energy and solve again from there.
                    let here = run.t_swap.map_or(profile.cb2, |ts| {
                        if ts - t0 < s.min_band_s {
                            profile.cb2
                        } else {
                            profile.cb1
                        }
                    });
                    profile = Profile {
                        cb1: here,
                        cb2: here,
                        w_swap: 0.5 * (run.w[0] + self.w_term),
                    };
                    let at = At {
                        t_s: t0,
                        r: run.r[0],
                        v: run.v[0],
                        w_J_kg: run.w[0],
                    };
                    run = self.run_profile(at, &profile, 1.0, f64::INFINITY)?;
                    kind = "reshape";
                    predicted = None;
                    kappa = None;
                    residual = None;
                    continue;
                }
            };
            let mut old = old;
            let mut solved = self.solve(&run, &old, None)?;
            let (found, feasible) = (solved.candidates, solved.feasible);
            // With the swap pinned at the old swap's energy the reachable longitudes for a given
            // revolution count form a thin wedge (the two bands' Δλ/Δu ratios differ by a few per
            // cent); a pseudo-swap can sit anywhere, so try other places before giving up.
            // (With candidates that are all infeasible, only a feasible alternative is taken.)
            let single = old.cb1_m2_kg() == old.cb2_m2_kg();
            if single && (found == 0 || (!feasible && s.method == GuidanceMethod::Joint)) {
                for fraction in [0.8, 0.2, 0.95, 0.05] {
                    let Some(alt) = self.old_of_at(&run, &profile, fraction)? else {
                        continue;
                    };
                    let sol = self.solve(&run, &alt, None)?;
                    if (found == 0 && sol.candidates > 0) || sol.feasible {
                        solved = sol;
                        old = alt;
                        break;
                    }
                }
            } else if !feasible && !single && s.method == GuidanceMethod::Joint {
                // The same wedge with a real swap: nothing feasible with the swap at its energy.
                // Let the swap move (the paper's profile has three parameters): split the old
                // trajectory at other energies of the band and solve there.
                // (An old trajectory always reaches the terminal energy: `old_of` checked it.)
                let t_term = run.t_term.unwrap_or(f64::NEG_INFINITY);
                for fraction in [0.8, 0.2, 0.95, 0.05, 0.65, 0.35] {
                    let w = run.w[0] + fraction * (self.w_term - run.w[0]);
                    let t_split = run.time_at_work(w);
                    if t_split - t0 < s.min_band_s || t_term - t_split < s.min_band_s {
                        continue;
                    }
                    let sol = self.solve(&run, &old, Some(t_split - t0))?;
                    if sol.feasible {
                        solved = sol;
                        break;
                    }
                }
            }
            predicted = Some(solved.predicted_error_m);
            let at = At {
                t_s: t0,
                r: run.r[0],
                v: run.v[0],
                w_J_kg: run.w[0],
            };
            profile = solved.profile;
            if inner < s.inner_iterations {
                inner += 1;
                run = self.run_profile(at, &profile, 1.0, f64::INFINITY)?;
                kind = "inner";
                kappa = None;
                residual = None;
                continue;
            }
            inner = 0;
            // Commit t_g of the new profile, then propagate the rest: the new old trajectory.
            let t_g = (t0 + s.step_s).min(t_de);
            let (seg, k) = if s.drag_work_enforcement {
                let (r, k, res) = self.enforce(at, &profile, &solved.controls, &old, t_g)?;
                residual = Some(res);
                (r, Some(k))
            } else {
                (self.run_profile(at, &profile, 1.0, t_g)?, None)
            };
            kappa = k;
            if seg.t_deorbit.is_some() {
                run = seg;
                replayed = None;
                break;
            }
            committed.extend(seg.segments.iter().copied());
            let rest = self.run_profile(seg.end(), &profile, 1.0, f64::INFINITY)?;
            run = rest;
            kind = "step";
        }
        committed.extend(run.segments.iter().copied());
        let mut profile_out = merge_segments(committed);
        let own_error = self.error_of(&run);
        let rp = match replayed {
            Some(rp) => rp,
            None => {
                let rp = self.replay_schedule(&start, profile_out.clone())?;
                if let Some(last) = logs.last_mut() {
                    last.schedule_error_m = Some(rp.error_m);
                }
                converged = rp.error_m < s.stop_error_m;
                rp
            }
        };
        if let Some(last) = logs.last_mut() {
            last.kind = "final".into();
        }
        // The terminal C_b is held to the replay's de-orbit.
        if let Some(last) = profile_out.last_mut() {
            last.end_s = rp.reentry_s;
        }
        Ok(GuidanceResult {
            profile: profile_out,
            reentry_s: rp.reentry_s,
            reentry_lat_rad: rp.ground.lat_rad,
            reentry_lon_rad: rp.ground.lon_rad,
            error_m: rp.error_m,
            own_error_m: own_error,
            converged,
            iterations: logs,
            propagations: self.propagations,
            terminal_cb_m2_kg: self.cb_term,
            terminal_drag_work_J_kg: self.w_term,
        })
    }
}

/// Adjacent segments with the same C_b merged; zero-length ones dropped.
fn merge_segments(segs: Vec<CbSegment>) -> Vec<CbSegment> {
    let mut out: Vec<CbSegment> = Vec::new();
    for s in segs {
        if s.end_s <= s.start_s {
            continue;
        }
        match out.last_mut() {
            Some(last) if last.cb_m2_kg == s.cb_m2_kg && (last.end_s - s.start_s).abs() < 1e-6 => {
                last.end_s = s.end_s;
            }
            _ => out.push(s),
        }
    }
    out
}

/// The profile as a time schedule (switch times and values) from the guidance epoch.
pub fn profile_schedule(profile: &[CbSegment]) -> Result<BallisticSchedule> {
    if profile.is_empty() {
        return Err(invalid("guidance.profile", "is empty"));
    }
    let times: Vec<f64> = profile.iter().skip(1).map(|s| s.start_s).collect();
    let values: Vec<f64> = profile.iter().map(|s| s.cb_m2_kg).collect();
    BallisticSchedule::piecewise(times, values)
}
