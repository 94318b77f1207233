//! Our designs against scipy.signal (fixtures/filters.json, made by
//! scripts/make_filter_fixtures.py): SOS coefficients and 64 samples of the step and
//! impulse responses, within 1e-9, for Chebyshev I and Butterworth of orders 1–8.

use acsm_core::filter::{FilterKind, LowpassSpec, SosState, design};
use serde_json::Value;

fn fixtures() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/filters.json");
    serde_json::from_str(&std::fs::read_to_string(path).expect("fixtures/filters.json")).unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn designs_match_scipy() {
    let f = fixtures();
    let cases = f["cases"].as_array().unwrap();
    assert!(cases.len() >= 200, "{} cases", cases.len());
    let mut worst = 0.0f64;
    for c in cases {
        let kind = match c["kind"].as_str().unwrap() {
            "cheby1" => FilterKind::Chebyshev1 {
                ripple_db: c["ripple_db"].as_f64().unwrap(),
            },
            "butter" => FilterKind::Butterworth,
            k => panic!("unknown kind {k}"),
        };
        let spec = LowpassSpec {
            kind,
            order: c["order"].as_u64().unwrap() as usize,
            cutoff_hz: c["cutoff_hz"].as_f64().unwrap(),
            sample_rate_hz: c["fs"].as_f64().unwrap(),
        };
        let sos = design(&spec).unwrap_or_else(|e| panic!("{spec:?}: {e}"));
        let want: Vec<Vec<f64>> = c["sos"].as_array().unwrap().iter().map(floats).collect();
        assert_eq!(sos.sections().len(), want.len(), "{spec:?}");
        for (got, w) in sos.sections().iter().zip(&want) {
            let g = [got.b[0], got.b[1], got.b[2], 1.0, got.a[0], got.a[1]];
            for k in 0..6 {
                let d = (g[k] - w[k]).abs();
                worst = worst.max(d);
                assert!(d < 1e-9, "{spec:?}: section {g:?} vs scipy {w:?}");
            }
        }
        for (name, input) in [("step", 1.0), ("impulse", 0.0)] {
            let want = floats(&c[name]);
            let mut st = SosState::new();
            for (k, w) in want.iter().enumerate() {
                let x = if name == "step" || k == 0 { 1.0 } else { input };
                let y = sos.process(&mut st, x);
                assert!(
                    (y - w).abs() < 1e-9,
                    "{spec:?} {name}[{k}]: {y} vs scipy {w}"
                );
            }
        }
    }
    eprintln!("worst coefficient difference from scipy: {worst:e}");
}
