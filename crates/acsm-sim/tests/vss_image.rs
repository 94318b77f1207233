//! The VSS from pixels (issue #13): the camera's images and both tile detectors on roads
//! with known cracks and look-alikes.

use acsm_core::geometry::Point;
use acsm_lss::Crack;
use acsm_lss::world::{Mark, MarkKind, Road};
use acsm_sim::camera::{self, CameraConfig, Frame};
use acsm_vss::{TileDirections, bar, direction_steps, histogram};

/// A window of 24 × 24 tiles (1.22 m square) centred on `centre`.
const WINDOW_TILES: usize = 24;

fn window(road: &Road, centre: Point, seed: u64) -> Frame {
    let half = WINDOW_TILES as f64 * 50.8 / 2.0;
    let px = WINDOW_TILES * acsm_vss::TILE_PX;
    camera::render_window(
        road,
        &CameraConfig::default(),
        seed,
        centre - Point::new(half, half),
        px,
        px,
    )
}

/// The detectors, each with the share of a straight crack's tiles it must mark themselves
/// at every heading (within one tile, all find ≥ 95 %): the report's grids rasterise the
/// in-between directions (22.5°, 67.5°, …) through the centre tile's centre, so a crack
/// passing elsewhere misses its D tiles — it marks 40–60 % of their tiles (all at the four
/// main directions); with the offset lines 72–92 %; the bar filter 84–100 % (a tile the
/// crack clips at a corner holds too few of its pixels).
fn detectors() -> [(&'static str, fn(&Frame) -> TileDirections, f64); 3] {
    [
        (
            "histogram",
            |f| histogram::detect(&f.image(), &histogram::HistogramConfig::default()).unwrap(),
            0.35,
        ),
        (
            "bar",
            |f| bar::detect(&f.image(), &bar::BarConfig::default()).unwrap(),
            0.8,
        ),
        (
            "histogram with offset lines",
            |f| {
                let cfg = histogram::HistogramConfig {
                    offset_lines: true,
                    ..Default::default()
                };
                histogram::detect(&f.image(), &cfg).unwrap()
            },
            0.7,
        ),
    ]
}

/// The tiles at least three from the window's edge (the report's 5 × 5 grid has no
/// centre within two of it).
fn interior(i: usize, j: usize) -> bool {
    (3..WINDOW_TILES - 3).contains(&i) && (3..WINDOW_TILES - 3).contains(&j)
}

#[test]
fn a_straight_crack_at_each_of_16_headings_is_found_with_its_direction_number() {
    let centre = Point::new(1500.0, 0.0);
    for (name, detect, least) in detectors() {
        for k in 0..16u8 {
            let h = (k as f64 * 22.5).to_radians();
            let d = Point::new(h.cos(), h.sin()) * 800.0;
            let mut road = Road::lane(3000.0);
            road.cracks
                .push(Crack::from_vertices(&[centre - d, centre + d], 6.0, 10.0));
            let seed = 40 + k as u64;
            let frame = window(&road, centre, seed);
            let truth = camera::truth_tiles(&road, &frame);
            let found = detect(&frame);
            let want = k % 8;
            // A crack tile is found when a detected tile lies within one tile of it (the
            // planner joins neighbours, §4.3.3); a detected tile on it must have its
            // direction.
            let (mut on, mut hit, mut right, mut seen) = (0, 0, 0, 0);
            for j in 0..WINDOW_TILES {
                for i in 0..WINDOW_TILES {
                    if truth.get(i, j).is_some() && interior(i, j) {
                        on += 1;
                        let near = (i - 1..=i + 1)
                            .any(|a| (j - 1..=j + 1).any(|b| found.get(a, b).is_some()));
                        hit += near as usize;
                        if let Some(n) = found.get(i, j) {
                            seen += 1;
                            right += (direction_steps(n, want) == 0) as usize;
                        }
                    }
                }
            }
            assert!(on >= 12, "{name} {k}: {on} interior crack tiles");
            assert!(
                hit as f64 >= 0.95 * on as f64,
                "{name} heading {}°: {hit} of {on} crack tiles found within one tile",
                k as f64 * 22.5
            );
            assert!(
                seen as f64 >= least * on as f64,
                "{name} heading {}°: {seen} of {on} crack tiles marked themselves",
                k as f64 * 22.5
            );
            assert!(
                right as f64 >= 0.9 * seen as f64,
                "{name} heading {}°: {right} of {seen} with direction {want}",
                k as f64 * 22.5
            );
        }
    }
}

/// Detected tiles within two tiles of a look-alike's edge.
fn near_edge(mark: &Mark, frame: &Frame, found: &TileDirections) -> usize {
    let reach = 2.5 * 50.8;
    (0..WINDOW_TILES)
        .flat_map(|j| (0..WINDOW_TILES).map(move |i| (i, j)))
        .filter(|&(i, j)| found.get(i, j).is_some())
        .filter(|&(i, j)| mark.signed_distance(frame.tile_centre(i, j)).abs() <= reach)
        .count()
}

#[test]
fn a_stain_a_shadow_edge_and_a_sealed_crack_fool_the_reports_detector_and_not_the_bar_filter() {
    let centre = Point::new(1500.0, 0.0);
    let sealed = {
        let d = Point::new(0.3, 1.0) * 800.0;
        let c = Crack::from_rows(&[(centre - d, 0.0, 10.0), (centre + d, 0.0, 10.0)]);
        // A sealed crack is a band of sealant: as a mark, for its edge distance.
        let mut m = Mark::new(MarkKind::Tyre, vec![centre - d, centre + d]);
        m.width_mm = CameraConfig::default().sealant_band_mm;
        (c, m)
    };
    let cases: Vec<(&str, Road, Mark)> = {
        let mut stain = Road::lane(3000.0);
        let blob: Vec<Point> = (0..24)
            .map(|k| {
                let t = k as f64 / 24.0 * std::f64::consts::TAU;
                centre + Point::new(t.cos() * 260.0, t.sin() * 200.0)
            })
            .collect();
        stain.marks.push(Mark::new(MarkKind::Stain, blob));
        let mut shadow = Road::lane(3000.0);
        shadow.marks.push(Mark::new(
            MarkKind::Shadow,
            // A pole's shadow edge, 15° to the lane.
            vec![
                Point::new(0.0, -2000.0),
                Point::new(3000.0, -2000.0),
                Point::new(3000.0, 400.0),
                Point::new(0.0, -404.0),
            ],
        ));
        let mut seal = Road::lane(3000.0);
        seal.cracks.push(sealed.0.clone());
        vec![
            ("stain", stain.clone(), stain.marks[0].clone()),
            ("shadow", shadow.clone(), shadow.marks[0].clone()),
            ("sealed crack", seal, sealed.1.clone()),
        ]
    };
    for (what, road, mark) in &cases {
        let (mut hist, mut bar) = (0, 0);
        for seed in 1..=3 {
            let frame = window(road, centre, seed);
            assert_eq!(camera::truth_tiles(road, &frame).count(), 0, "{what}");
            let [(_, h, _), (_, b, _), _] = detectors();
            hist += near_edge(mark, &frame, &h(&frame));
            bar += near_edge(mark, &frame, &b(&frame));
        }
        // The report's detector sees contrast, and an edge is contrast (§4.3.3 names
        // stains, shadows and sealed cracks); docs/results.md gives the rates per metre.
        assert!(
            hist >= 6,
            "{what}: the histogram detector marked {hist} tiles"
        );
        assert!(bar <= 1, "{what}: the bar filter marked {bar} tiles");
    }
}

#[test]
fn a_crack_is_darker_the_deeper_and_wider_it_is_and_the_image_repeats_by_seed() {
    let centre = Point::new(1500.0, 0.0);
    let mean_on = |width: f64, depth: f64| {
        let mut road = Road::lane(3000.0);
        let d = Point::new(800.0, 0.0);
        road.cracks.push(Crack::from_vertices(
            &[centre - d, centre + d],
            width,
            depth,
        ));
        let f = window(&road, centre, 5);
        // The line of pixels on the centreline (y = 0 is pixel 384's near edge).
        let p = WINDOW_TILES * 16;
        let sum: f64 = (0..f.lines).map(|l| f.pixels[l * f.width + p] as f64).sum();
        sum / f.lines as f64
    };
    let road = mean_on(6.0, 0.0001);
    let (shallow, deep) = (mean_on(6.0, 2.0), mean_on(6.0, 12.0));
    let (hair, wide) = (mean_on(0.5, 10.0), mean_on(10.0, 10.0));
    assert!(
        deep < shallow - 20.0 && shallow < road - 20.0,
        "{road} {shallow} {deep}"
    );
    assert!(
        hair > wide + 30.0 && hair < road - 5.0,
        "{hair} {wide} {road}"
    );

    let lane = Road::scenario("lane", 2).unwrap();
    let a = window(&lane, Point::new(5000.0, 0.0), 9);
    assert_eq!(a, window(&lane, Point::new(5000.0, 0.0), 9));
    assert_ne!(a.pixels, window(&lane, Point::new(5000.0, 0.0), 10).pixels);
}

#[test]
fn the_png_a_person_looks_at_holds_the_image() {
    let road = Road::scenario("lane", 1).unwrap();
    let frame = window(&road, Point::new(2500.0, 0.0), 1);
    let path = std::env::temp_dir().join(format!("acsm-vss-{}.png", std::process::id()));
    frame.write_png(&path).unwrap();
    let back = image::open(&path).unwrap().into_luma8();
    std::fs::remove_file(&path).ok();
    assert_eq!(
        (back.width() as usize, back.height() as usize),
        (frame.width, frame.lines)
    );
    assert_eq!(back.into_raw(), frame.pixels);
}

#[test]
fn the_score_counts_one_tile_of_tolerance() {
    let mut truth = TileDirections::empty(10, 10);
    for i in 0..10 {
        truth.set(i, 5, Some(0));
    }
    let perfect = camera::score(&truth, &truth);
    assert_eq!(
        (perfect.precision, perfect.recall, perfect.f1),
        (1.0, 1.0, 1.0)
    );
    let mut shifted = TileDirections::empty(10, 10);
    for i in 0..10 {
        shifted.set(i, 6, Some(1));
    }
    shifted.set(0, 0, Some(3));
    let s = camera::score(&shifted, &truth);
    assert_eq!((s.true_positive, s.false_positive, s.missed), (10, 1, 0));
    assert_eq!(
        camera::score(&TileDirections::empty(10, 10), &truth).recall,
        0.0
    );
}

fn image_config(detector: &str, mode: u8) -> acsm_sim::SimConfig {
    acsm_sim::SimConfig::default()
        .with_toml(&format!(
            "[supervisor]\nmode = {mode}\n[vss]\nsource = \"image\"\ndetector = \"{detector}\"\n"
        ))
        .unwrap()
}

#[test]
fn modes_1_and_3_follow_a_crack_from_the_tiles_the_bar_filter_finds_in_pixels() {
    let crack = Crack::from_vertices(
        &[
            Point::new(0.0, 0.0),
            Point::new(400.0, 60.0),
            Point::new(900.0, -40.0),
        ],
        6.0,
        10.0,
    );
    for mode in [1, 3] {
        let cfg = image_config("bar", mode);
        cfg.check().unwrap();
        let out = acsm_sim::run(&crack, &cfg, 7, &mut acsm_sim::sim::NoRecorder).unwrap();
        let s = &out.summary;
        assert!(s.completed, "Mode {mode}: {}", s.end);
        // Mode 3 follows with the LSS; Mode 1 follows the planned path alone, to within
        // the tiles' quantisation (half a 50.8 mm tile).
        let bound = if mode == 3 { 12.7 } else { 25.4 };
        assert!(
            s.max_offset_mm < bound,
            "Mode {mode}: max {}",
            s.max_offset_mm
        );
    }
}

#[test]
fn a_road_where_the_camera_sees_no_crack_ends_the_run_before_it_starts() {
    // A crack sealed its whole length: the bar filter sees a sealant band, not a crack.
    let crack = Crack::from_rows(&[
        (Point::new(0.0, 0.0), 0.0, 10.0),
        (Point::new(900.0, 30.0), 0.0, 10.0),
    ]);
    let out = acsm_sim::run(
        &crack,
        &image_config("bar", 3),
        2,
        &mut acsm_sim::sim::NoRecorder,
    )
    .unwrap();
    let s = &out.summary;
    assert!(!s.completed);
    assert_eq!(s.end.code(), "no_path", "{}", s.end);
    assert!(s.end.to_string().contains("no crack tiles"), "{}", s.end);
    assert_eq!(s.followed_mm, 0.0);
}

#[test]
fn an_image_source_with_tiles_unlike_the_cameras_is_refused_by_key() {
    let cfg = acsm_sim::SimConfig::default()
        .with_toml("[vss]\nsource = \"image\"\ntile_mm = 40.0\n")
        .unwrap();
    let e = cfg.check().unwrap_err().to_string();
    assert!(e.contains("vss.tile_mm") && e.contains("pixel_mm"), "{e}");
    let bad = acsm_sim::SimConfig::default()
        .with_toml("[vss.histogram]\nmargin = 0.5\n")
        .unwrap();
    assert!(
        bad.check()
            .unwrap_err()
            .to_string()
            .contains("vss.histogram.margin")
    );
}
