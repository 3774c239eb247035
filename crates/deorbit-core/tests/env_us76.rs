//! US76 validation against the published 1976 tables (U.S. Standard Atmosphere 1976,
//! NOAA-S/T 76-1562, Table I values, and a fuller reference grid that reproduces them to 0.05 %);
//! the model is described in docs/models.md#us76.

use deorbit_core::environment::atmosphere::Us76;

/// 0.1 %: the tables print 4–5 significant figures and our profile is integrated numerically
/// (RK4, 25 m, Hermite-interpolated every 250 m; docs/models.md#us76).
const TOL_REL: f64 = 1e-3;

/// (km, kg/m^3) — US76 Table I values (NOAA-S/T 76-1562).
const PUBLISHED: [(f64, f64); 7] = [
    (86.0, 6.958e-6),
    (100.0, 5.604e-7),
    (150.0, 2.076e-9),
    (200.0, 2.541e-10),
    (300.0, 1.916e-11),
    (500.0, 5.215e-13),
    (1000.0, 3.561e-15),
];

/// (km, kg/m^3) — a fuller reference grid consistent with Table I to 0.05 %.
const GRID: [(f64, f64); 22] = [
    (86.0, 6.9607e-6),
    (90.0, 3.4163e-6),
    (95.0, 1.3935e-6),
    (100.0, 5.6018e-7),
    (110.0, 9.7068e-8),
    (120.0, 2.2206e-8),
    (130.0, 8.1488e-9),
    (140.0, 3.8319e-9),
    (160.0, 1.2333e-9),
    (180.0, 5.1944e-10),
    (200.0, 2.5400e-10),
    (250.0, 6.0725e-11),
    (300.0, 1.9151e-11),
    (350.0, 7.0134e-12),
    (400.0, 2.8027e-12),
    (450.0, 1.1843e-12),
    (500.0, 5.2129e-13),
    (600.0, 1.1365e-13),
    (700.0, 3.0694e-14),
    (800.0, 1.1359e-14),
    (900.0, 5.7581e-15),
    (1000.0, 3.5595e-15),
];

fn check(list: &[(f64, f64)], name: &str) -> f64 {
    let m = Us76::new();
    let mut worst = 0.0f64;
    for &(z_km, want) in list {
        let got = m.density_at_altitude(z_km * 1e3).unwrap();
        let rel = (got - want) / want;
        println!("{name} {z_km:6.1} km: ours {got:.5e}  table {want:.5e}  rel {rel:+.2e}");
        assert!(
            rel.abs() <= TOL_REL,
            "{name} at {z_km} km: {got:e} vs {want:e} ({rel:+e})"
        );
        worst = worst.max(rel.abs());
    }
    worst
}

#[test]
fn us76_density_matches_published_tables() {
    let a = check(&PUBLISHED, "published");
    let b = check(&GRID, "grid");
    println!("max relative error: published {a:.2e}, grid {b:.2e}");
}

#[test]
fn us76_lower_atmosphere_table_values() {
    // US76 Table I: (km, T K, p Pa, rho kg/m^3)
    let m = Us76::new();
    for (z, t, p, rho) in [
        (0.0, 288.15, 101_325.0, 1.2250),
        (5.0, 255.676, 54_048.3, 0.736_429),
        (11.0, 216.774, 22_699.9, 0.364_801),
        (25.0, 221.552, 2_549.22, 0.040_084_1),
        (50.0, 270.65, 79.779, 1.0269e-3),
        (80.0, 198.639, 1.0524, 1.845_8e-5),
    ] {
        let zm = z * 1e3;
        let (tt, pp, rr) = (
            m.temperature_at_altitude(zm).unwrap(),
            m.pressure_at_altitude(zm).unwrap(),
            m.density_at_altitude(zm).unwrap(),
        );
        assert!((tt - t).abs() < 0.01, "T at {z} km: {tt} vs {t}");
        assert!(((pp - p) / p).abs() < 1e-4, "p at {z} km: {pp} vs {p}");
        assert!(
            ((rr - rho) / rho).abs() < 1e-4,
            "rho at {z} km: {rr} vs {rho}"
        );
    }
}
