//! Dev-seed sweep of the bar filter's thresholds (issue #13): false tiles per lane-metre on
//! the clean road, the shadows and the stains against recall on the `directions` and `lane`
//! roads, under the default and the harsh camera (the first 6 m of each road, seeds 1–2).
//! `cargo run --release -p acsm-sim --example vss_tune`
use acsm_core::geometry::Point;
use acsm_lss::world::Road;
use acsm_sim::camera::{self, CameraConfig};
use acsm_vss::bar;

fn main() {
    let harsh = acsm_sim::SimConfig::default()
        .with_toml(include_str!("../../../docs/configs/camera-harsh.toml"))
        .expect("the harsh camera")
        .vss
        .camera;
    let roads = ["clean", "directions", "lane", "shadows", "stains"];
    let mut frames = Vec::new();
    for (cam_name, cam) in [("default", CameraConfig::default()), ("harsh", harsh)] {
        for name in roads {
            for seed in 1..=2u64 {
                let road = Road::scenario(name, seed).expect("a built-in road");
                let lines = (6000.0 / cam.pixel_mm) as usize;
                let origin = Point::new(0.0, -(cam.pixels as f64) * cam.pixel_mm / 2.0);
                let f = camera::render_window(&road, &cam, seed, origin, lines, cam.pixels);
                frames.push((cam_name, name, road, f));
            }
        }
    }
    for (low, high) in [(2.0f32, 4.0f32), (2.5, 4.0), (3.0, 4.5), (3.0, 5.0)] {
        for (min_relative, min_pixels) in [(0.05f32, 24u32), (0.1, 24), (0.1, 32)] {
            let cfg = bar::BarConfig {
                low,
                high,
                min_relative,
                min_pixels,
                ..Default::default()
            };
            let mut line =
                format!("low {low} high {high} min_rel {min_relative} min_px {min_pixels}:");
            for cam_name in ["default", "harsh"] {
                for name in roads {
                    let (mut fp, mut rec, mut n) = (0.0, 0.0, 0.0);
                    for (_, _, road, f) in frames.iter().filter(|x| x.0 == cam_name && x.1 == name)
                    {
                        let d = bar::detect(&f.image(), &cfg).expect("valid");
                        let s = camera::score(&d, &camera::truth_tiles(road, f));
                        fp += s.false_positive as f64 / 6.0;
                        rec += s.recall;
                        n += 1.0;
                    }
                    line += &format!(" {cam_name}/{name} fp/m {:.2} R {:.3} |", fp / n, rec / n);
                }
            }
            println!("{line}");
        }
    }
}
