//! The VSS from pixels (issue #13): rendering the camera's lines and each detector on them,
//! per strip of one tile row across the whole 12 ft (32 lines of 2 304 pixels) of the
//! built-in `lane` road. The camera at 2 MPH takes 563 lines/s: a strip every 57 ms.

use acsm_core::geometry::Point;
use acsm_lss::world::Road;
use acsm_sim::camera::{self, CameraConfig};
use acsm_vss::{Image, bar, histogram};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

fn vss(c: &mut Criterion) {
    let road = Road::scenario("lane", 1).expect("a built-in road");
    let cam = CameraConfig::default();
    // 128 lines (4 tile rows: the bar filter's strip) where transverse and longitudinal
    // cracks, a stain and paint lie.
    let origin = Point::new(5000.0, -(cam.pixels as f64) * cam.pixel_mm / 2.0);
    let lines = 128;
    let frame = camera::render_window(&road, &cam, 1, origin, lines, cam.pixels);
    let image = Image::new(&frame.pixels, frame.width, frame.lines).expect("sized");
    let mut g = c.benchmark_group("vss");
    g.throughput(Throughput::Elements(lines as u64));
    g.bench_function("render_128_lines", |b| {
        b.iter(|| camera::render_window(black_box(&road), &cam, 1, origin, lines, cam.pixels))
    });
    let hcfg = histogram::HistogramConfig::default();
    g.bench_function("histogram_128_lines", |b| {
        b.iter(|| histogram::detect(black_box(&image), &hcfg).expect("valid"))
    });
    let bcfg = bar::BarConfig::default();
    g.bench_function("bar_128_lines", |b| {
        b.iter(|| bar::detect(black_box(&image), &bcfg).expect("valid"))
    });
    g.finish();
}

criterion_group!(benches, vss);
criterion_main!(benches);
