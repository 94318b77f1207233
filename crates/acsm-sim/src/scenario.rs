//! Built-in cracks. All lie in the GMF A-510 + slide workspace (x ≈ −50..1150 mm at y = 0,
//! |y| ≤ 561 mm) and are monotonic in x, as App. F requires.

use acsm_core::geometry::Point;
use acsm_lss::Crack;
use acsm_lss::rng::Rng;

/// A built-in scenario: the crack (by seed), where the tool starts, and the VSS/VOC errors
/// it prescribes (§4.8.2), in one row.
pub struct Scenario {
    pub name: &'static str,
    pub about: &'static str,
    /// The tool starts this far to the left of the crack's start (mm), as if badly taught.
    pub start_offset_mm: f64,
    crack: fn(u64) -> Crack,
    errors: fn(u64, &mut crate::SimConfig),
}

impl Scenario {
    /// The crack for `seed` (only the rough ones depend on it).
    pub fn crack(&self, seed: u64) -> Crack {
        (self.crack)(seed)
    }

    /// Lays the scenario's VSS/VOC errors over `cfg`.
    pub fn configure(&self, seed: u64, cfg: &mut crate::SimConfig) {
        (self.errors)(seed, cfg)
    }
}

const fn row(
    name: &'static str,
    about: &'static str,
    start_offset_mm: f64,
    crack: fn(u64) -> Crack,
    errors: fn(u64, &mut crate::SimConfig),
) -> Scenario {
    Scenario {
        name,
        about,
        start_offset_mm,
        crack,
        errors,
    }
}

fn exact(_: u64, _: &mut crate::SimConfig) {}

/// Every built-in scenario, in the order `acsm scenarios` lists them.
pub const SCENARIOS: &[Scenario] = &[
    row(
        "wandering",
        "the default: a gently wandering crack with a 45° bend and a 20 mm gap",
        0.0,
        |_| wandering(),
        exact,
    ),
    row(
        "report-yx",
        "Fig 4.12a: the line y = x, the tool starting 1 in off it",
        25.4,
        |_| {
            Crack::from_vertices(
                &[Point::new(0.0, -350.0), Point::new(650.0, 300.0)],
                6.0,
                10.0,
            )
        },
        exact,
    ),
    row(
        "report-kink",
        "Fig 4.12b: y = x, then slope 0.5 (continuous), the tool starting 1 in off it",
        25.4,
        |_| {
            let p = Point::new;
            Crack::from_vertices(
                &[p(0.0, -350.0), p(400.0, 50.0), p(1000.0, 350.0)],
                6.0,
                10.0,
            )
        },
        exact,
    ),
    row(
        "straight",
        "a straight crack along x",
        0.0,
        |_| Crack::from_vertices(&[Point::new(0.0, 0.0), Point::new(1000.0, 0.0)], 6.0, 10.0),
        exact,
    ),
    row(
        "turn25",
        "a 25° turn (the largest the report expects, §4.7.3)",
        0.0,
        |_| turn(25.0),
        exact,
    ),
    row(
        "turn45",
        "a 45° turn (very hard for the report's loop, §6)",
        0.0,
        |_| turn(45.0),
        exact,
    ),
    row("turn60", "a 60° turn", 0.0, |_| turn(60.0), exact),
    row(
        "rough",
        "a rough random-walk crack with 45–60° kinks (seeded)",
        0.0,
        rough,
        exact,
    ),
    row(
        "gap",
        "a straight crack with gaps of 20 and 40 mm",
        0.0,
        |_| gap(),
        exact,
    ),
    row(
        "sharp-turn",
        "a 70° turn: the crack leaves the field of view sideways",
        0.0,
        |_| turn(70.0),
        exact,
    ),
    row(
        "voc-1in",
        "the wandering crack, the VSS/VOC path 1 in off (and drifting 5 mm/m)",
        0.0,
        |_| wandering(),
        |_, c| voc_error(1.0, c),
    ),
    row(
        "voc-2in",
        "the same, 2 in off (10 mm/m drift)",
        0.0,
        |_| wandering(),
        |_, c| voc_error(2.0, c),
    ),
    row(
        "voc-3in",
        "the same, 3 in off (15 mm/m drift)",
        0.0,
        |_| wandering(),
        |_, c| voc_error(3.0, c),
    ),
    row(
        "voc-4in",
        "the same, 4 in off (20 mm/m drift)",
        0.0,
        |_| wandering(),
        |_, c| voc_error(4.0, c),
    ),
    row(
        "vss-noisy",
        "the wandering crack, 15% of its tiles missed by the VSS and 1% speckle",
        0.0,
        |_| wandering(),
        |_, c| {
            c.vss.miss_probability = 0.15;
            c.vss.speckle_probability = 0.01;
        },
    ),
    row(
        "rough-voc",
        "a rough crack (seeded), its VSS/VOC path off by a random 1–4 in and drifting",
        0.0,
        rough,
        random_voc_error,
    ),
    row(
        "rough-pixels",
        "a rough crack (seeded) as the VSS finds it in the camera's image (the bar filter), carried 40 ft by the VOC's wheel encoders",
        0.0,
        rough,
        |_, c| {
            c.vss.source = crate::vss::VssSource::Image;
            c.vss.detector = crate::vss::VssDetector::Bar;
            c.vss.voc.model = crate::voc::VocModel::Encoders;
        },
    ),
    row(
        "false-crack",
        "a sealed crack: the VSS sees it, the LSS finds nothing (§4.8.2)",
        0.0,
        |_| false_crack(),
        exact,
    ),
];

#[derive(Debug, thiserror::Error)]
#[error("unknown scenario {0:?}; built in: {list}", list = SCENARIOS.iter().map(|s| s.name).collect::<Vec<_>>().join(", "))]
pub struct UnknownScenario(pub String);

/// The scenario called `name`.
pub fn find(name: &str) -> Result<&'static Scenario, UnknownScenario> {
    SCENARIOS
        .iter()
        .find(|s| s.name == name)
        .ok_or_else(|| UnknownScenario(name.to_string()))
}

/// The VSS/VOC errors a scenario prescribes, laid over `cfg` (§4.8.2); none for an unknown
/// name.
pub fn configure(name: &str, seed: u64, cfg: &mut crate::SimConfig) {
    if let Ok(s) = find(name) {
        s.configure(seed, cfg);
    }
}

/// The crack and the start offset (mm, + = left) a scenario prescribes.
pub fn build(name: &str, seed: u64) -> Result<(Crack, f64), UnknownScenario> {
    let s = find(name)?;
    Ok((s.crack(seed), s.start_offset_mm))
}

/// A VOC error of `inches`: mostly across the lane (encoder slip shows as a sideways shift
/// at the robot), partly along it, which moves where the path's turns are; drifting
/// 5 mm/m per inch.
fn voc_error(inches: f64, cfg: &mut crate::SimConfig) {
    let e = 25.4 * inches;
    cfg.vss.voc_offset_mm = [0.5 * e, 0.866 * e];
    cfg.vss.voc_drift_mm_per_m = 5.0 * inches;
}

/// A VOC error of 1–4 in in a random direction, drifting up to ±10 mm/m (seeded).
fn random_voc_error(seed: u64, cfg: &mut crate::SimConfig) {
    let mut rng = Rng::new(seed ^ 0x0000_0C0C);
    let e = 25.4 * (1.0 + 3.0 * rng.uniform());
    let a = std::f64::consts::TAU * rng.uniform();
    cfg.vss.voc_offset_mm = [e * a.cos(), e * a.sin()];
    cfg.vss.voc_drift_mm_per_m = 20.0 * (rng.uniform() - 0.5);
}

fn gap() -> Crack {
    let p = Point::new;
    Crack::from_rows(&[
        (p(0.0, 0.0), 6.0, 10.0),
        (p(350.0, 0.0), 0.0, 10.0),
        (p(370.0, 0.0), 6.0, 10.0),
        (p(650.0, 0.0), 0.0, 10.0),
        (p(690.0, 0.0), 6.0, 10.0),
        (p(1000.0, 0.0), 6.0, 10.0),
    ])
}

fn wandering() -> Crack {
    let mut rows = Vec::new();
    for k in 0..=100 {
        let x = k as f64 * 10.0;
        // A slow meander, then a 45° bend at x = 550 flattening out again.
        let mut y = -150.0 + 25.0 * (x / 130.0).sin() + 10.0 * (x / 47.0).sin();
        if x > 550.0 {
            y += (x - 550.0).min(180.0);
        }
        let w = if (450.0..470.0).contains(&x) {
            0.0
        } else {
            5.0 + 2.0 * (x / 90.0).sin()
        };
        rows.push((Point::new(x, y), w, 8.0));
    }
    Crack::from_rows(&rows)
}

/// Sealed all along (width 0, SPEC §2.1): dark to the camera, flat to the laser.
fn false_crack() -> Crack {
    let rows: Vec<(Point, f64, f64)> = (0..=20)
        .map(|k| {
            (
                Point::new(50.0 * k as f64, -100.0 + 30.0 * (k as f64 / 4.0).sin()),
                0.0,
                10.0,
            )
        })
        .collect();
    Crack::from_rows(&rows)
}

fn turn(deg: f64) -> Crack {
    let a = deg.to_radians();
    let c = Point::new(450.0, -150.0);
    Crack::from_vertices(
        &[
            Point::new(0.0, -150.0),
            c,
            c + Point::new(a.cos(), a.sin()) * 500.0,
        ],
        6.0,
        10.0,
    )
}

/// A rough crack: a random walk in heading (6 mm steps, 0.04 rad RMS per step, pulled gently
/// back toward the mean direction), kinks of 45–60° every 200–400 mm, width 3–8 mm, depth
/// 4–12 mm, and gaps of 6–30 mm every 300–600 mm. Kept monotonic in x (|heading| ≤ 65°) and within |y| ≤ 300 mm
/// by choosing each kink's side toward the middle of the lane.
pub fn rough(seed: u64) -> Crack {
    let mut rng = Rng::new(seed ^ 0xC0FF_EE);
    let mut pt = Point::new(0.0, -100.0 + 200.0 * rng.uniform());
    let mut heading: f64 = 0.3 * (rng.uniform() - 0.5);
    let mut rows = vec![(pt, 6.0, 10.0)];
    let mut next_kink = 150.0 + 150.0 * rng.uniform();
    let mut next_gap = 150.0 + 300.0 * rng.uniform();
    let mut gap_left = 0.0;
    let mut s = 0.0;
    let limit = 65f64.to_radians();
    while pt.x < 1000.0 {
        let step = 6.0;
        // Wander, with a weak pull back toward heading 0 and toward y = 0.
        heading += 0.04 * rng.gauss() - 0.02 * heading - 0.00003 * pt.y;
        if s > next_kink {
            // Turn toward the side with room, and never past the monotonic limit.
            let sign = if heading > 0.15 || pt.y > 120.0 {
                -1.0
            } else if heading < -0.15 || pt.y < -120.0 {
                1.0
            } else if rng.uniform() < 0.5 {
                -1.0
            } else {
                1.0
            };
            heading += sign * (45.0 + 15.0 * rng.uniform()).to_radians();
            next_kink = s + 200.0 + 200.0 * rng.uniform();
        }
        heading = heading.clamp(-limit, limit);
        pt += Point::new(heading.cos(), heading.sin()) * step;
        s += step;
        if s > next_gap {
            gap_left = 6.0 + 24.0 * rng.uniform();
            next_gap = s + 300.0 + 300.0 * rng.uniform();
        }
        let width = if gap_left > 0.0 {
            0.0
        } else {
            3.0 + 5.0 * rng.uniform()
        };
        gap_left -= step;
        rows.push((pt, width, 4.0 + 8.0 * rng.uniform()));
    }
    Crack::from_rows(&rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn every_scenario_is_monotonic_in_x_and_in_the_workspace() {
        for name in SCENARIOS.iter().map(|s| s.name) {
            for seed in 0..5 {
                let (c, _) = build(name, seed).unwrap();
                for s in &c.segments {
                    assert!(s.b.x > s.a.x, "{name}: not monotonic");
                    assert!(s.a.y.abs() < 450.0, "{name}: y {}", s.a.y);
                }
                assert!(c.length_mm() > 500.0);
                let mut cfg = crate::SimConfig::default();
                configure(name, seed, &mut cfg);
                if name.starts_with("voc-") {
                    let e = cfg.vss.voc_offset_mm;
                    let inches = (e[0].hypot(e[1]) / 25.4).round();
                    assert_eq!(format!("voc-{inches}in"), *name);
                }
            }
        }
        assert!(
            build("nope", 0)
                .unwrap_err()
                .to_string()
                .contains("wandering")
        );
    }

    /// The rough cracks keep to the spec: kinks of 45–60°, which with the wander make local
    /// turns of up to 85° over 48 mm; most cracks have a turn of 45° or more; all have gaps.
    #[test]
    fn rough_cracks_turn_45_to_60_degrees() {
        let mut sharp = 0;
        for seed in 0..50 {
            let c = rough(seed);
            let h: Vec<f64> = c
                .segments
                .iter()
                .map(|g| (g.b.y - g.a.y).atan2(g.b.x - g.a.x))
                .collect();
            let mut worst: f64 = 0.0;
            for w in h.windows(9) {
                worst = worst.max((w[8] - w[0]).abs().to_degrees());
            }
            assert!(worst < 85.0, "seed {seed}: a {worst:.0}° turn");
            if worst >= 45.0 {
                sharp += 1;
            }
            assert!(
                c.segments.iter().any(|g| !g.visible()),
                "seed {seed}: no gap"
            );
        }
        assert!(
            sharp >= 40,
            "only {sharp} of 50 rough cracks have a 45° turn"
        );
    }
}
