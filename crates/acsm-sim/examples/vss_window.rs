//! The VSS image of a simulation's tile grid with the tiles found and the path planned
//! (issue #13): `cargo run --release -p acsm-sim --example vss_window -- SCENARIO SEED
//! CONFIG.toml OUT.png`.
use acsm_sim::camera::{self, Overlay};
use acsm_sim::config::SimConfig;
use acsm_sim::sweep::RunSpec;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let (scenario, seed) = (a[1].as_str(), a[2].parse().unwrap());
    let base = SimConfig::default()
        .with_toml(&std::fs::read_to_string(&a[3]).unwrap())
        .unwrap();
    let (crack, cfg) = RunSpec {
        scenario,
        seed,
        mode: None,
        base: &base,
    }
    .prepare()
    .unwrap();
    let acsm_sim::vss::View {
        frame,
        map: tiles,
        found,
        truth,
    } = acsm_sim::vss::view(&crack, &[], &cfg.vss, seed);
    let plan = acsm_icu::planner::plan(&tiles, &cfg.planner);
    let path: Vec<_> = plan.as_ref().map(|p| p.points.clone()).unwrap_or_default();
    println!(
        "plan: {:?}",
        plan.as_ref()
            .map(|p| p.stats.clone())
            .map_err(|e| e.to_string())
    );
    println!("path: {:?}", path.iter().take(5).collect::<Vec<_>>());
    let marks = Overlay {
        tiles: vec![(&truth, [255, 220, 0]), (&found, [230, 30, 30])],
        paths: vec![(&path, [0, 200, 0])],
    };
    camera::overlay(&frame, &marks, 1).save(&a[4]).unwrap();
}
