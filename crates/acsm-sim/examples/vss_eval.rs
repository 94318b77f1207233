//! Renders the built-in roads and scores both VSS detectors against the truth (issue #13):
//! `cargo run --release -p acsm-sim --example vss_eval -- [FIRST_SEED [SEEDS [PNG_DIR]]]`.
use acsm_lss::world::Road;
use acsm_sim::camera::{self, CameraConfig};
use acsm_vss::{bar, histogram};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let first: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(1);
    let seeds: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let png = args.get(3);
    if std::env::var("WHERE").is_ok() {
        where_false("clean", 1);
        return;
    }
    if std::env::var("CROP").is_ok() {
        crop_false("clean", 1, "/tmp/vss");
        return;
    }
    let cfg = CameraConfig::default();
    for name in Road::SCENARIOS {
        for seed in first..first + seeds {
            let road = Road::scenario(name, seed).unwrap();
            let t = Instant::now();
            let frame = camera::render(&road, &cfg, seed);
            let render_s = t.elapsed().as_secs_f64();
            if let Some(dir) = png {
                frame
                    .write_png(&std::path::Path::new(dir).join(format!("{name}-{seed}.png")))
                    .unwrap();
            }
            let truth = camera::truth_tiles(&road, &frame);
            let t = Instant::now();
            let h =
                histogram::detect(&frame.image(), &histogram::HistogramConfig::default()).unwrap();
            let h_s = t.elapsed().as_secs_f64();
            let t = Instant::now();
            let b = bar::detect(&frame.image(), &bar::BarConfig::default()).unwrap();
            let b_s = t.elapsed().as_secs_f64();
            let (hs, bs) = (camera::score(&h, &truth), camera::score(&b, &truth));
            let m = road.length_mm / 1000.0;
            println!(
                "{name:10} {seed:4}  render {:.0} lines/s  hist P {:.2} R {:.2} F1 {:.2} dir {:.1}° fp/m {:.1} ({:.0} ms) | bar P {:.2} R {:.2} F1 {:.2} dir {:.1}° fp/m {:.1} ({:.0} ms)",
                frame.lines as f64 / render_s,
                hs.precision,
                hs.recall,
                hs.f1,
                hs.direction_error_deg,
                hs.false_positive as f64 / m,
                h_s * 1e3,
                bs.precision,
                bs.recall,
                bs.f1,
                bs.direction_error_deg,
                bs.false_positive as f64 / m,
                b_s * 1e3,
            );
        }
    }
}

#[allow(dead_code)]
fn where_false(name: &str, seed: u64) {
    let road = Road::scenario(name, seed).unwrap();
    let frame = camera::render(&road, &CameraConfig::default(), seed);
    let b = bar::detect(&frame.image(), &bar::BarConfig::default()).unwrap();
    let h = histogram::detect(&frame.image(), &histogram::HistogramConfig::default()).unwrap();
    let mut js = std::collections::BTreeMap::new();
    let mut hs = std::collections::BTreeMap::new();
    for j in 0..b.across {
        for i in 0..b.along {
            if b.get(i, j).is_some() {
                *js.entry(j).or_insert(0) += 1;
            }
            if h.get(i, j).is_some() {
                *hs.entry(j).or_insert(0) += 1;
            }
        }
    }
    println!("bar by row {js:?}\nhist by row {hs:?}");
}

#[allow(dead_code)]
fn crop_false(name: &str, seed: u64, dir: &str) {
    let road = Road::scenario(name, seed).unwrap();
    let frame = camera::render(&road, &CameraConfig::default(), seed);
    let b = bar::detect(&frame.image(), &bar::BarConfig::default()).unwrap();
    let mut n = 0;
    for j in 2..b.across - 2 {
        for i in 2..b.along - 2 {
            if b.get(i, j).is_some() && n < 4 {
                let (l0, p0) = ((i - 2) * 32, (j - 2) * 32);
                let mut out = vec![0u8; 160 * 160];
                for l in 0..160 {
                    for p in 0..160 {
                        out[l * 160 + p] = frame.pixels[(l0 + l) * frame.width + p0 + p];
                    }
                }
                image::save_buffer(
                    format!("{dir}/false-{n}.png"),
                    &out,
                    160,
                    160,
                    image::ColorType::L8,
                )
                .unwrap();
                println!("false {n}: tile {i},{j} dir {:?}", b.get(i, j));
                n += 1;
            }
        }
    }
}
