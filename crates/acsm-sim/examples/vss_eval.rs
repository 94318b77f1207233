//! The VSS table of `docs/results.md` (issue #13): every built-in road rendered for seeds
//! FIRST ‥ FIRST + SEEDS − 1, both detectors (and the report's with offset lines) scored
//! against the true crack tiles, as markdown.
//!
//! `cargo run --release -p acsm-sim --example vss_eval -- [FIRST_SEED [SEEDS [CONFIG.toml]]]`
//! (held-out: 1001 5; the thresholds were chosen on 1‥3 with the default camera;
//! `docs/configs/camera-harsh.toml` is a harder day).
use acsm_lss::world::Road;
use acsm_sim::camera::{self, CameraConfig, TileScore};
use acsm_vss::{TileDirections, bar, histogram};

type Detector = (&'static str, Box<dyn Fn(&camera::Frame) -> TileDirections>);

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let first: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(1001);
    let seeds: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(5);
    let cfg: CameraConfig = match args.get(3) {
        Some(path) => {
            let text = std::fs::read_to_string(path).expect("a readable config");
            let sim = acsm_sim::SimConfig::default()
                .with_toml(&text)
                .expect("a valid config");
            sim.check().expect("a valid config");
            sim.vss.camera
        }
        None => CameraConfig::default(),
    };
    let detectors: Vec<Detector> = vec![
        (
            "histogram (report)",
            Box::new(|f| histogram::detect(&f.image(), &Default::default()).unwrap()),
        ),
        (
            "histogram, offset lines",
            Box::new(|f| {
                let c = histogram::HistogramConfig {
                    offset_lines: true,
                    ..Default::default()
                };
                histogram::detect(&f.image(), &c).unwrap()
            }),
        ),
        (
            "bar filter",
            Box::new(|f| bar::detect(&f.image(), &Default::default()).unwrap()),
        ),
    ];
    println!(
        "| road | detector | crack tiles | precision | recall | F1 | direction error | > 1 step off | false tiles / lane-m |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for name in Road::SCENARIOS {
        let mut totals = vec![TileScore::default(); detectors.len()];
        let (mut metres, mut dir) = (0.0, vec![(0.0, 0.0); detectors.len()]);
        for seed in first..first + seeds {
            let road = Road::scenario(name, seed).expect("a built-in road");
            let frame = camera::render(&road, &cfg, seed);
            let truth = camera::truth_tiles(&road, &frame);
            metres += frame.lines as f64 * frame.pixel_mm / 1000.0;
            for (k, (_, detect)) in detectors.iter().enumerate() {
                let s = camera::score(&detect(&frame), &truth);
                let t = &mut totals[k];
                t.true_positive += s.true_positive;
                t.false_positive += s.false_positive;
                t.missed += s.missed;
                t.truth += s.truth;
                // Direction errors weighted by the tiles they were measured on.
                let on = s.true_positive as f64;
                dir[k].0 += s.direction_error_deg * on;
                dir[k].1 += s.direction_wrong * on;
            }
        }
        for (k, (label, _)) in detectors.iter().enumerate() {
            let t = &totals[k];
            let found = t.true_positive + t.false_positive;
            let fp_m = t.false_positive as f64 / metres;
            if t.truth == 0 {
                println!("| {name} | {label} | 0 | — | — | — | — | — | {fp_m:.2} |");
                continue;
            }
            let p = t.true_positive as f64 / found.max(1) as f64;
            let r = 1.0 - t.missed as f64 / t.truth as f64;
            let on = t.true_positive.max(1) as f64;
            println!(
                "| {name} | {label} | {} | {p:.3} | {r:.3} | {:.3} | {:.1}° | {:.1} % | {fp_m:.2} |",
                t.truth,
                2.0 * p * r / (p + r).max(1e-9),
                dir[k].0 / on,
                100.0 * dir[k].1 / on,
            );
        }
    }
}
