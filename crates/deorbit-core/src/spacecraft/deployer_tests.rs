use super::*;

const DT: f64 = 0.01;

fn d3(seed: u64) -> Deployer {
    Deployer::new(DeployerConfig::default(), seed).unwrap()
}

/// Runs `command` for `seconds`; returns every step's telemetry.
fn run(dep: &mut Deployer, command: MotorCommand, seconds: f64) -> Vec<DeployerTelemetry> {
    let n = (seconds / DT).round() as usize;
    (0..n).map(|_| dep.step(DT, command).unwrap()).collect()
}

fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = values.collect();
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn derived_constants_match_the_power_figures() {
    let c = DeployerConfig::default();
    assert!((c.winding_resistance_ohm - 16.4).abs() < 1e-12);
    assert!((c.stall_current_A() - 0.5).abs() < 1e-12);
    assert!((c.running_current_A() * c.supply_voltage_V - 1.0).abs() < 1e-12);
    assert!((c.boom_speed_m_s(0.5 * c.boom_length_max_m) - 0.01).abs() < 1e-12);
    // 12 counts on a 6.35 mm wheel: 3.3 mm of boom per count.
    assert!((c.count_length_m() - 3.325e-3).abs() < 1e-6);
}

#[test]
fn deploying_draws_one_watt_and_a_stall_four_point_one() {
    let mut dep = d3(1);
    let tm = run(&mut dep, MotorCommand::Deploy, 20.0);
    let running = mean(tm[100..].iter().map(|t| t.power_W));
    assert!((running - 1.0).abs() < 0.01, "deploying power {running} W");
    // Measured current agrees with the true one within the noise.
    let measured = mean(tm[100..].iter().map(|t| t.current_A)) * D3_SUPPLY_VOLTAGE_V;
    assert!((measured - running).abs() < 0.01);
    dep.inject_fault(DeployerFault::Jam, 0.0).unwrap();
    let tm = run(&mut dep, MotorCommand::Deploy, 1.0);
    assert!(tm
        .iter()
        .all(|t| t.stalled && (t.power_W - 4.1).abs() < 1e-9));
}

#[test]
fn boom_speed_varies_with_the_spool_radius() {
    let mut dep = d3(2);
    let start = run(&mut dep, MotorCommand::Deploy, 10.0);
    let v_start = (start[999].length_m - start[499].length_m) / 5.0;
    let c = dep.config().clone();
    assert!(
        (v_start - c.boom_speed_m_s(0.075)).abs() < 2e-4,
        "{v_start}"
    );
    assert!(
        v_start > 0.011,
        "a full spool pays out faster than 1 cm/s: {v_start}"
    );
}

#[test]
fn stopping_on_the_count_lands_within_two_cm() {
    let c = DeployerConfig::default();
    let q = c.count_length_m();
    let mut worst: f64 = 0.0;
    for seed in 0..40u64 {
        for target in [0.5, 1.85, 3.0, 3.69] {
            let mut dep = d3(seed);
            let goal = (target / q).round() as i64;
            let mut t = dep.step(DT, MotorCommand::Deploy).unwrap();
            while t.counts < goal && t.time_s < 1000.0 {
                t = dep.step(DT, MotorCommand::Deploy).unwrap();
            }
            run(&mut dep, MotorCommand::Off, 1.0);
            worst = worst.max((dep.length_m() - target).abs());
        }
    }
    assert!(worst <= 0.02, "worst stop error {worst} m");
    assert!(
        worst > 0.005,
        "the rolling-radius error must show: {worst} m"
    );
}

#[test]
fn hard_stops_stall_the_motor() {
    let mut dep = d3(3);
    let tm = run(&mut dep, MotorCommand::Deploy, 400.0);
    let last = tm.last().unwrap();
    assert_eq!(last.length_m, D3_BOOM_LENGTH_M);
    assert!(last.stalled && (last.power_W - 4.1).abs() < 1e-9);
    let tm = run(&mut dep, MotorCommand::Retract, 400.0);
    let last = tm.last().unwrap();
    assert_eq!(last.length_m, 0.0);
    assert!(last.stalled && last.current_A < -0.45);
    assert!(
        last.counts.abs() <= 2,
        "back at zero counts: {}",
        last.counts
    );
}

#[test]
fn jam_stops_the_boom_and_the_counts() {
    let mut dep = d3(4);
    dep.inject_fault(DeployerFault::Jam, 30.0).unwrap();
    let tm = run(&mut dep, MotorCommand::Deploy, 60.0);
    let before = &tm[2900];
    let after: Vec<_> = tm.iter().filter(|t| t.time_s > 30.0 + DT).collect();
    assert!(before.counts > 50 && before.current_A < 0.2);
    assert!(after.iter().all(|t| t.length_m == after[0].length_m));
    assert!(after.iter().all(|t| t.counts == after[0].counts));
    assert!(after.iter().all(|t| t.current_A > 0.45));
}

#[test]
fn lost_contact_moves_the_boom_without_counts() {
    let mut dep = d3(5);
    dep.inject_fault(DeployerFault::EncoderContactLost, 20.0)
        .unwrap();
    let tm = run(&mut dep, MotorCommand::Deploy, 60.0);
    let at_onset = tm.iter().find(|t| t.time_s >= 20.0).unwrap();
    let last = tm.last().unwrap();
    assert!(at_onset.counts > 40);
    assert!(last.length_m > at_onset.length_m + 0.3);
    assert!(last.counts <= at_onset.counts + 1);
    assert!(
        last.current_A < 0.2,
        "the motor runs normally: {}",
        last.current_A
    );
    // Unchecked, the boom runs to the hard stop.
    let tm = run(&mut dep, MotorCommand::Deploy, 400.0);
    assert!(tm.last().unwrap().stalled);
}

#[test]
fn dead_encoder_never_counts() {
    let mut dep = d3(6);
    dep.inject_fault(DeployerFault::EncoderDead, 0.0).unwrap();
    let tm = run(&mut dep, MotorCommand::Deploy, 60.0);
    assert!(tm.iter().all(|t| t.counts == 0 && t.direction == 0));
    assert!(tm.last().unwrap().length_m > 0.5);
}

#[test]
fn one_dead_channel_reports_one_direction_at_half_rate() {
    let mut healthy = d3(7);
    let h = run(&mut healthy, MotorCommand::Deploy, 30.0);
    let mut dep = d3(7);
    let reported = Direction::Retract;
    dep.inject_fault(DeployerFault::EncoderChannel { reported }, 0.0)
        .unwrap();
    let tm = run(&mut dep, MotorCommand::Deploy, 30.0);
    let last = tm.last().unwrap();
    assert_eq!(last.direction, -1, "deploying, but read as retracting");
    assert!(last.counts < 0);
    let ratio = -last.counts as f64 / h.last().unwrap().counts as f64;
    assert!((ratio - 0.5).abs() < 0.02, "half the counts: {ratio}");
    // Retracting matches the stuck direction: the counts keep going down.
    let back = run(&mut dep, MotorCommand::Retract, 10.0);
    assert!(back.last().unwrap().counts < last.counts);
}

#[test]
fn same_seed_same_run_other_seed_other_noise() {
    let a = run(&mut d3(9), MotorCommand::Deploy, 5.0);
    let b = run(&mut d3(9), MotorCommand::Deploy, 5.0);
    let c = run(&mut d3(10), MotorCommand::Deploy, 5.0);
    assert_eq!(a, b);
    assert_ne!(a[100].current_A, c[100].current_A);
}

#[test]
fn bad_input_names_the_field() {
    let err = |cfg: DeployerConfig| Deployer::new(cfg, 0).unwrap_err().to_string();
    let base = DeployerConfig::default();
    let e = err(DeployerConfig {
        boom_length_max_m: 3.8,
        ..base.clone()
    });
    assert!(e.contains("deployer.boom_length_max_m"), "{e}");
    let e = err(DeployerConfig {
        initial_length_m: 3.75,
        ..base.clone()
    });
    assert!(e.contains("deployer.initial_length_m"), "{e}");
    let e = err(DeployerConfig {
        supply_voltage_V: 0.0,
        ..base.clone()
    });
    assert!(e.contains("deployer.supply_voltage_V"), "{e}");
    let e = err(DeployerConfig {
        load_torque_N_m: 0.1,
        ..base.clone()
    });
    assert!(e.contains("deployer.load_torque_N_m"), "{e}");
    let e = DeployerConfig::from_power_figures(-8.2, 1.0, 4.1, 0.01).unwrap_err();
    assert!(e.to_string().contains("deployer.supply_voltage_V"));
    let e = DeployerConfig::from_power_figures(8.2, 5.0, 4.1, 0.01).unwrap_err();
    assert!(e.to_string().contains("deployer.deploy_power_W"));
    let mut dep = d3(0);
    let e = dep.step(0.0, MotorCommand::Deploy).unwrap_err().to_string();
    assert!(e.contains("deployer.dt_s"), "{e}");
    let e = dep.inject_fault(DeployerFault::Jam, -1.0).unwrap_err();
    assert!(e.to_string().contains("deployer.fault_onset_s"));
}

#[test]
fn the_fault_kinds_of_the_vocabulary_are_the_enums_tags() {
    let faults = [
        DeployerFault::Jam,
        DeployerFault::EncoderContactLost,
        DeployerFault::EncoderDead,
        DeployerFault::EncoderChannel {
            reported: Direction::Deploy,
        },
    ];
    let kinds: Vec<String> = faults
        .iter()
        .map(|f| {
            serde_json::to_value(f).unwrap()["kind"]
                .as_str()
                .unwrap()
                .to_string()
        })
        .collect();
    assert_eq!(kinds, DEPLOYER_FAULT_KINDS);
}
