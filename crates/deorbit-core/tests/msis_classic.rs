//! NRLMSISE-00 against the 17 classic test cases of the model distribution
//! (inputs of `data/nrlmsise00/nrlmsise-00_test.c`, outputs `msis_testoutput.txt`, CGS units,
//! gtd7 convention). Tolerance: 1e-6 relative on every density and temperature (the reference
//! values are printed with 7 significant digits).

use deorbit_core::environment::atmosphere::nrlmsise00::{MsisInput, Nrlmsise00, Switches};

const REFERENCE: &str = include_str!("../../../data/nrlmsise00/msis_testoutput.txt");

fn cases() -> Vec<MsisInput> {
    let base = MsisInput {
        doy: 172.0,
        sec: 29000.0,
        alt_km: 400.0,
        g_lat_deg: 60.0,
        g_lon_deg: -70.0,
        lst_h: 16.0,
        f107a: 150.0,
        f107: 150.0,
        ap: 4.0,
        ap_array: None,
    };
    let mut v = vec![base; 17];
    v[1].doy = 81.0;
    v[2].sec = 75000.0;
    v[2].alt_km = 1000.0;
    v[3].alt_km = 100.0;
    v[10].alt_km = 0.0;
    v[11].alt_km = 10.0;
    v[12].alt_km = 30.0;
    v[13].alt_km = 50.0;
    v[14].alt_km = 70.0;
    v[16].alt_km = 100.0;
    v[4].g_lat_deg = 0.0;
    v[5].g_lon_deg = 0.0;
    v[6].lst_h = 4.0;
    v[7].f107a = 70.0;
    v[8].f107 = 180.0;
    v[9].ap = 40.0;
    v[15].ap_array = Some([100.0; 7]);
    v[16].ap_array = Some([100.0; 7]);
    v
}

fn reference() -> Vec<[f64; 11]> {
    REFERENCE
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|t| t.parse().unwrap()).collect();
            assert_eq!(v.len(), 11);
            let mut a = [0.0; 11];
            a.copy_from_slice(&v);
            a
        })
        .collect()
}

#[test]
fn seventeen_classic_cases_to_1e_6() {
    let model = Nrlmsise00::new();
    let refs = reference();
    assert_eq!(refs.len(), 17);
    let mut worst: f64 = 0.0;
    for (i, (input, r)) in cases().iter().zip(&refs).enumerate() {
        let out = model.gtd7(input).unwrap();
        // SI -> CGS of the reference file.
        let mut ours = [0.0; 11];
        for (o, d) in ours.iter_mut().zip(&out.d) {
            *o = d * 1e-6;
        }
        ours[5] = out.d[5] * 1e-3;
        ours[9] = out.t[0];
        ours[10] = out.t[1];
        for k in 0..11 {
            let (a, b) = (ours[k], r[k]);
            let rel = if b == 0.0 {
                a.abs()
            } else {
                ((a - b) / b).abs()
            };
            worst = worst.max(rel);
            assert!(
                rel <= 1e-6,
                "case {i} field {k}: ours {a:e} reference {b:e} rel {rel:e}"
            );
        }
    }
    println!("worst relative difference over 17 cases x 11 outputs: {worst:e}");
}

#[test]
fn explicit_history_switch_matches_implicit() {
    let mut sw = Switches::default();
    sw.0[9] = -1;
    let explicit = Nrlmsise00::with_switches(sw).unwrap();
    let implicit = Nrlmsise00::new();
    let input = cases()[15];
    assert_eq!(
        explicit.gtd7(&input).unwrap(),
        implicit.gtd7(&input).unwrap()
    );
    let mut no_array = input;
    no_array.ap_array = None;
    let e = explicit.gtd7(&no_array).unwrap_err();
    assert!(e.to_string().contains("ap_array"));
}
