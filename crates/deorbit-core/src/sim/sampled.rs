//! The generic sampled-data closed loop (docs/architecture.md#the-sampled-data-loop): a plant
//! integrated step by step under actuator inputs held constant (zero-order hold), a controller
//! sampled at the start of every cycle, a timeline of phases per cycle (each with its own input
//! and number of integration steps), stop conditions, output, progress and cancellation.
//!
//! One cycle k starts at t_k with a sample: the controller reads the plant (its sensors) and
//! returns a command; the command's input for phase p is held over that phase's steps. The
//! recorder sees the plant at every sample (before the command of that sample is applied) and the
//! controller's bookkeeping sees every step (e.g. engine on-time).

use crate::error::{invalid, DeorbitError, Result};

/// How one integration step ended.
pub enum StepEnd<S> {
    /// The step ran to its end.
    Continue(S),
    /// A stop condition was met inside the step at `t_s`; `y` is the state the plant keeps
    /// (its state at `t_s`). The loop ends there: its outcome's time is `t_s`, not the step's end.
    Stop { t_s: f64, y: S },
}

/// Something integrated over one step under a held input.
pub trait Plant {
    type State: Clone;
    type Input: Clone;
    /// Advances from (t, y) over `h` with `u` held.
    fn step(
        &mut self,
        t: f64,
        y: &Self::State,
        h: f64,
        u: &Self::Input,
    ) -> Result<StepEnd<Self::State>>;
}

/// A discrete controller on the loop.
pub trait Controller<P: Plant> {
    type Command: Clone;
    /// Samples the sensors at t and computes the command for the next cycle.
    fn sample(&mut self, t: f64, y: &P::State, plant: &P) -> Result<Self::Command>;
    /// The input held during phase `phase` of a cycle under `command`.
    fn input(&self, command: &Self::Command, phase: usize) -> P::Input;
    /// Bookkeeping after a step of length `dt_s` of phase `phase` (e.g. engine on-time).
    fn after_step(&mut self, _command: &Self::Command, _phase: usize, _dt_s: f64) {}
    /// An end the controller decides as it goes (e.g. some time after the re-entry of the
    /// guidance it follows now), checked after every sample; the timeline's duration stays the
    /// bound. None: the timeline's duration alone.
    fn end_s(&self) -> Option<f64> {
        None
    }
}

/// Sees the loop at every sample instant (before the sample's command takes effect).
pub trait Recorder<P: Plant, C: Controller<P>> {
    fn at_sample(&mut self, t: f64, y: &P::State, command: &C::Command, plant: &P);
}

/// One phase of a cycle: its length and the number of equal integration steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Phase {
    pub duration_s: f64,
    pub steps: usize,
}

/// The cycle timeline and the run length.
#[derive(Clone, Debug, PartialEq)]
pub struct Timeline {
    pub phases: Vec<Phase>,
    pub duration_s: f64,
    /// Progress is reported (and cancellation checked) every this many cycles.
    pub progress_every_cycles: u64,
}

impl Timeline {
    pub fn cycle_s(&self) -> f64 {
        self.phases.iter().map(|p| p.duration_s).sum()
    }

    pub fn cycles(&self) -> u64 {
        (self.duration_s / self.cycle_s()).ceil() as u64
    }

    fn validate(&self) -> Result<()> {
        if self.phases.is_empty()
            || self
                .phases
                .iter()
                .any(|p| !(p.duration_s.is_finite() && p.duration_s > 0.0) || p.steps == 0)
        {
            return Err(invalid(
                "timeline",
                "needs at least one phase, each with a duration > 0 and >= 1 step",
            ));
        }
        if !(self.duration_s.is_finite() && self.duration_s > 0.0) {
            return Err(invalid("duration_s", "must be a finite number > 0"));
        }
        Ok(())
    }
}

/// How the loop ended.
#[derive(Clone, Debug)]
pub struct LoopOutcome<S, C> {
    /// Time and state at the end: at the stop (the crossing time the plant reported, inside
    /// the step), or after the last cycle.
    pub t_s: f64,
    pub y: S,
    /// When a stop condition ended the run.
    pub stopped_at_s: Option<f64>,
    /// The command in force at the end (the last sample's).
    pub command: C,
    pub cycles: u64,
    pub steps: u64,
}

/// Runs the loop from (0, y0). `progress(fraction)` returning `false` cancels with an error.
pub fn run_sampled_loop<P: Plant, C: Controller<P>, R: Recorder<P, C>>(
    plant: &mut P,
    controller: &mut C,
    recorder: &mut R,
    timeline: &Timeline,
    y0: P::State,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<LoopOutcome<P::State, C::Command>> {
    timeline.validate()?;
    let every = timeline.progress_every_cycles.max(1);
    let mut y = y0;
    let mut t = 0.0;
    let mut command = controller.sample(0.0, &y, plant)?;
    let mut cycles = 0u64;
    let mut steps = 0u64;
    for k in 0..timeline.cycles() {
        if k % every == 0 && !progress(t / timeline.duration_s) {
            return Err(DeorbitError::Integration("cancelled".into()));
        }
        recorder.at_sample(t, &y, &command, plant);
        for (p, phase) in timeline.phases.iter().enumerate() {
            let u = controller.input(&command, p);
            let h = phase.duration_s / phase.steps as f64;
            for _ in 0..phase.steps {
                let end = plant.step(t, &y, h, &u)?;
                steps += 1;
                match end {
                    StepEnd::Continue(y_new) => {
                        controller.after_step(&command, p, h);
                        y = y_new;
                        t += h;
                    }
                    StepEnd::Stop { t_s, y: y_new } => {
                        controller.after_step(&command, p, t_s - t);
                        return Ok(LoopOutcome {
                            t_s,
                            y: y_new,
                            stopped_at_s: Some(t_s),
                            command,
                            cycles,
                            steps,
                        });
                    }
                }
            }
        }
        cycles += 1;
        command = controller.sample(t, &y, plant)?;
        if t >= timeline.duration_s - 1e-9 || controller.end_s().is_some_and(|e| t >= e - 1e-9) {
            break;
        }
    }
    progress(1.0);
    Ok(LoopOutcome {
        t_s: t,
        y,
        stopped_at_s: None,
        command,
        cycles,
        steps,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ẋ = u, integrated exactly; stops when x reaches `stop`.
    struct Integrator {
        stop: f64,
    }

    impl Plant for Integrator {
        type State = f64;
        type Input = f64;
        fn step(&mut self, t: f64, y: &f64, h: f64, u: &f64) -> Result<StepEnd<f64>> {
            let y1 = y + u * h;
            if y1 >= self.stop && *u > 0.0 {
                let t_s = t + (self.stop - y) / u;
                return Ok(StepEnd::Stop { t_s, y: self.stop });
            }
            Ok(StepEnd::Continue(y1))
        }
    }

    /// Bang-bang toward a set point, input only in phase 0; counts on-time.
    struct Toward {
        set: f64,
        on_time_s: f64,
        samples: Vec<f64>,
    }

    impl Controller<Integrator> for Toward {
        type Command = f64;
        fn sample(&mut self, t: f64, y: &f64, _p: &Integrator) -> Result<f64> {
            self.samples.push(t);
            Ok(if *y < self.set { 1.0 } else { 0.0 })
        }
        fn input(&self, c: &f64, phase: usize) -> f64 {
            if phase == 0 {
                *c
            } else {
                0.0
            }
        }
        fn after_step(&mut self, c: &f64, phase: usize, dt: f64) {
            if phase == 0 && *c > 0.0 {
                self.on_time_s += dt;
            }
        }
    }

    struct Log(Vec<(f64, f64)>);
    impl Recorder<Integrator, Toward> for Log {
        fn at_sample(&mut self, t: f64, y: &f64, _c: &f64, _p: &Integrator) {
            self.0.push((t, *y));
        }
    }

    fn timeline(duration_s: f64) -> Timeline {
        Timeline {
            phases: vec![
                Phase {
                    duration_s: 4.0,
                    steps: 2,
                },
                Phase {
                    duration_s: 1.0,
                    steps: 1,
                },
            ],
            duration_s,
            progress_every_cycles: 1,
        }
    }

    /// Toward whose end moves later once it has seen t = 10 s (a refreshed guidance that
    /// re-enters later than the one before).
    struct MovingEnd {
        inner: Toward,
        end_s: f64,
    }

    impl Controller<Integrator> for MovingEnd {
        type Command = f64;
        fn sample(&mut self, t: f64, y: &f64, p: &Integrator) -> Result<f64> {
            if t >= 10.0 {
                self.end_s = 22.0;
            }
            self.inner.sample(t, y, p)
        }
        fn input(&self, c: &f64, phase: usize) -> f64 {
            self.inner.input(c, phase)
        }
        fn end_s(&self) -> Option<f64> {
            Some(self.end_s)
        }
    }

    #[test]
    fn the_controller_end_moves_within_the_timeline() {
        let run = |bound: f64| {
            let mut ctl = MovingEnd {
                inner: Toward {
                    set: 1e9,
                    on_time_s: 0.0,
                    samples: vec![],
                },
                end_s: 12.0,
            };
            let out = run_sampled_loop(
                &mut Integrator { stop: 1e9 },
                &mut ctl,
                &mut NoLog,
                &timeline(bound),
                0.0,
                &mut |_| true,
            )
            .unwrap();
            (out.t_s, out.cycles)
        };
        // The end moved from 12 s to 22 s at the sample of t = 10 s: the loop stops at the first
        // sample at or after 22 s (cycles of 5 s), not at 12 s...
        assert_eq!(run(100.0), (25.0, 5));
        // ...and never past the timeline's duration.
        assert_eq!(run(15.0), (15.0, 3));
    }

    struct NoLog;
    impl Recorder<Integrator, MovingEnd> for NoLog {
        fn at_sample(&mut self, _t: f64, _y: &f64, _c: &f64, _p: &Integrator) {}
    }

    #[test]
    fn zero_order_hold_per_phase_and_samples_at_cycle_starts() {
        let mut plant = Integrator { stop: 1e9 };
        let mut ctl = Toward {
            set: 10.0,
            on_time_s: 0.0,
            samples: vec![],
        };
        let mut log = Log(vec![]);
        let out = run_sampled_loop(
            &mut plant,
            &mut ctl,
            &mut log,
            &timeline(20.0),
            0.0,
            &mut |_| true,
        )
        .unwrap();
        // input 1 for 4 s of every 5 s cycle while below 10: 0 → 4 → 8 → 12, then held off
        assert_eq!(
            log.0,
            vec![(0.0, 0.0), (5.0, 4.0), (10.0, 8.0), (15.0, 12.0)]
        );
        assert_eq!(out.y, 12.0);
        assert_eq!(out.cycles, 4);
        assert_eq!(out.steps, 12);
        assert_eq!(ctl.on_time_s, 12.0);
        assert_eq!(ctl.samples, vec![0.0, 5.0, 10.0, 15.0, 20.0]);
        assert!(out.stopped_at_s.is_none());
    }

    #[test]
    fn a_stop_inside_a_step_ends_the_run_with_the_partial_bookkeeping() {
        let mut plant = Integrator { stop: 5.0 };
        let mut ctl = Toward {
            set: 10.0,
            on_time_s: 0.0,
            samples: vec![],
        };
        let out = run_sampled_loop(
            &mut plant,
            &mut ctl,
            &mut Log(vec![]),
            &timeline(100.0),
            0.0,
            &mut |_| true,
        )
        .unwrap();
        // 4 in cycle 0, then 1 more in the first step of cycle 1 (t = 5 → 6 of a step 5 → 7)
        assert_eq!(out.stopped_at_s, Some(6.0));
        assert!((ctl.on_time_s - 5.0).abs() < 1e-12);
        // the run ends at the crossing (6 s) with the state there, not at the step's end (7 s)
        assert_eq!(out.t_s, 6.0);
        assert_eq!(out.y, 5.0);
        assert_eq!(out.steps, 4);
    }

    #[test]
    fn cancellation_and_bad_timelines_are_errors() {
        let mut plant = Integrator { stop: 1e9 };
        let mut ctl = Toward {
            set: 10.0,
            on_time_s: 0.0,
            samples: vec![],
        };
        let mut calls = 0;
        let r = run_sampled_loop(
            &mut plant,
            &mut ctl,
            &mut Log(vec![]),
            &timeline(100.0),
            0.0,
            &mut |_| {
                calls += 1;
                calls < 3
            },
        );
        assert!(r.unwrap_err().to_string().contains("cancelled"));
        let mut bad = timeline(10.0);
        bad.phases[1].steps = 0;
        assert!(run_sampled_loop(
            &mut plant,
            &mut ctl,
            &mut Log(vec![]),
            &bad,
            0.0,
            &mut |_| true
        )
        .is_err());
    }
}
