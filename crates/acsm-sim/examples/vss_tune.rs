//! Dev-seed sweep of the bar filter's thresholds (issue #13): clean-road false tiles per
//! metre against recall on the `directions` and `lane` roads.
use acsm_lss::world::Road;
use acsm_sim::camera::{self, CameraConfig};
use acsm_vss::bar;

fn main() {
    let cam = CameraConfig::default();
    let seeds = 1..4u64;
    let frames: Vec<(String, Road, camera::Frame)> =
        ["clean", "directions", "lane", "stains", "shadows", "sealed"]
            .iter()
            .flat_map(|n| seeds.clone().map(move |s| (n.to_string(), s)))
            .map(|(n, s)| {
                let r = Road::scenario(&n, s).unwrap();
                let f = camera::render(&r, &cam, s);
                (n, r, f)
            })
            .collect();
    for high in [40.0f32, 55.0] {
        for low in [20.0f32, 28.0] {
            for min_pixels in [20u32, 32] {
                let cfg = bar::BarConfig {
                    high,
                    low,
                    min_pixels,
                    ..Default::default()
                };
                let mut line = format!("high {high} low {low} min {min_pixels}:");
                for name in ["clean", "directions", "lane", "stains", "shadows", "sealed"] {
                    let (mut fp, mut rec, mut n) = (0.0, 0.0, 0.0);
                    for (_, road, f) in frames.iter().filter(|x| x.0 == name) {
                        let d = bar::detect(&f.image(), &cfg).unwrap();
                        let s = camera::score(&d, &camera::truth_tiles(road, f));
                        fp += s.false_positive as f64 / (road.length_mm / 1000.0);
                        rec += s.recall;
                        n += 1.0;
                    }
                    line += &format!(" {name} fp/m {:.2} R {:.3} |", fp / n, rec / n);
                }
                println!("{line}");
            }
        }
    }
}
