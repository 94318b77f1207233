//! Issue #11: every numeric key of the configuration × {NaN, inf, −1, 0, 1e308}. Each
//! value is either refused — by the TOML types, by the check naming that very key, or by
//! the run with a typed error (a start out of reach) — or, if accepted, runs without a
//! panic and within its own limits (finite figures, no speed
//! above `plant.speed_mm_s`). Before the ranges, 10 of 321 such runs panicked and 143
//! non-finite or absurd values were accepted.

use acsm_sim::SimConfig;
use acsm_sim::sweep::RunSpec;

/// Every numeric key of the default configuration, as `section.key` (arrays by index).
fn numeric_keys() -> Vec<(String, String, Option<usize>)> {
    let v = toml::Value::try_from(SimConfig::default()).unwrap();
    let mut keys = Vec::new();
    for (section, table) in v.as_table().unwrap() {
        let Some(table) = table.as_table() else {
            continue;
        };
        for (key, value) in table {
            match value {
                toml::Value::Integer(_) | toml::Value::Float(_) => {
                    keys.push((section.clone(), key.clone(), None))
                }
                toml::Value::Array(a) if a.iter().all(|x| x.is_float() || x.is_integer()) => {
                    for i in 0..a.len() {
                        keys.push((section.clone(), key.clone(), Some(i)));
                    }
                }
                _ => {}
            }
        }
    }
    keys
}

fn with(section: &str, key: &str, index: Option<usize>, value: f64) -> toml::Value {
    let mut v = toml::Value::try_from(SimConfig::default()).unwrap();
    let slot = &mut v[section][key];
    let new = if slot.is_integer() || slot.as_array().is_some_and(|a| a[0].is_integer()) {
        // An integer key given a float is refused by its type; given a whole number, tried.
        if value.fract() == 0.0 && value.abs() < 9e18 {
            toml::Value::Integer(value as i64)
        } else {
            toml::Value::Float(value)
        }
    } else {
        toml::Value::Float(value)
    };
    match index {
        Some(i) => slot.as_array_mut().unwrap()[i] = new,
        None => *slot = new,
    }
    v
}

#[test]
fn every_numeric_key_is_refused_by_name_or_runs_within_its_limits() {
    let keys = numeric_keys();
    assert!(keys.len() > 60, "{} keys", keys.len());
    let (mut refused_by_type, mut refused_by_check, mut refused_by_run, mut ran) = (0, 0, 0, 0);
    for (section, key, index) in &keys {
        for value in [f64::NAN, f64::INFINITY, -1.0, 0.0, 1e308] {
            let what = format!("{section}.{key}{index:?} = {value}");
            let Ok(cfg) = with(section, key, *index, value).try_into::<SimConfig>() else {
                refused_by_type += 1;
                continue;
            };
            match cfg.check() {
                Err(e) => {
                    refused_by_check += 1;
                    let named = format!("{section}.{key}");
                    // A key the controller reads under another name ([scan] mounts the
                    // sensor: mount.*; [slide] and [run] give its limits).
                    let alias = match named.as_str() {
                        "scan.lookahead_mm" => "mount.lookahead_mm",
                        "scan.fov_mm" => "mount.fov_mm",
                        "slide.monotonic_tolerance_mm" => "limits.monotonic_tolerance_mm",
                        "run.end_tolerance_mm" => "limits.end_tolerance_mm",
                        "slide.min_mm" => "limits.slide_min_mm",
                        "slide.max_mm" => "limits.slide_max_mm",
                        "slide.arc_radius_mm" => "limits.arc_radius_mm",
                        _ => "",
                    };
                    // A key bounded by another (max by min, cutoff by rate) may name either.
                    let related = matches!(
                        (e.key, named.as_str()),
                        ("filter.cutoff_hz", "scan.rate_hz")
                            | ("detector.max_width_mm", "detector.min_width_mm")
                            | ("slide.max_mm", "slide.min_mm")
                            | ("planner.workspace_x_mm[1]", "planner.workspace_x_mm")
                    );
                    assert!(
                        e.key.starts_with(&named) || e.key == alias || related,
                        "{what}: the error names {} ({e})",
                        e.key
                    );
                }
                Ok(()) => {
                    ran += 1;
                    let spec = RunSpec {
                        scenario: "straight",
                        seed: 1,
                        mode: None,
                        base: &cfg,
                    };
                    let s = match std::panic::catch_unwind(|| spec.run()) {
                        Err(_) => panic!("{what}: a panic"),
                        // A typed refusal of the run itself (a start out of reach, say).
                        Ok(Err(e)) => {
                            assert!(!e.to_string().is_empty());
                            refused_by_run += 1;
                            continue;
                        }
                        Ok(Ok(s)) => s,
                    };
                    assert!(
                        s.rms_offset_mm.is_finite() && s.max_offset_mm.is_finite(),
                        "{what}: {s:?}"
                    );
                    assert!(
                        s.mean_speed_mm_s <= cfg.plant.speed_mm_s * 1.05 + 1e-9,
                        "{what}: {} mm/s",
                        s.mean_speed_mm_s
                    );
                }
            }
        }
    }
    eprintln!(
        "{} keys × 5 values: {refused_by_type} refused by type, {refused_by_check} by the check, {refused_by_run} by the run, {ran} ran",
        keys.len()
    );
    assert!(ran > 50 && refused_by_check > 200);
}
