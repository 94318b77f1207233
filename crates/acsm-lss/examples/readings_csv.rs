//! Every reading of the default detector over the families, as CSV (for looking at what
//! separates the crack from texture).
//!   cargo run --release -p acsm-lss --example readings_csv -- FIRST COUNT [HEIGHTS.f32] > readings.csv
//!
//! With HEIGHTS.f32, every profile's heights too (512 little-endian f32 a profile, in the
//! order of the rows): what the floor test of issue #16 was prototyped on.
use acsm_core::detector::{DetectorConfig, detect};
use acsm_lss::families::{FAMILIES, Outcome, score};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let first: u64 = args[0].parse().expect("first seed");
    let count: u64 = args[1].parse().expect("count");
    let cfg = DetectorConfig::default();
    // With a third argument, every profile's heights as raw little-endian f32 to that file.
    let mut raw = args
        .get(2)
        .map(|p| std::io::BufWriter::new(std::fs::File::create(p).expect("raw file")));
    println!(
        "family,seed,outcome,offset,width,depth,score,confidence,roughness,t_offset,t_width,t_depth,t_rms,section"
    );
    for fam in FAMILIES.iter() {
        for seed in first..first + count {
            let case = fam.case(seed);
            if let Some(w) = raw.as_mut() {
                use std::io::Write;
                for h in &case.heights_mm {
                    w.write_all(&h.to_le_bytes()).expect("write");
                }
            }
            let d = detect(&cfg, &case.heights_mm, case.spacing_mm).unwrap();
            let o = score(&case, &d);
            let tag = match o {
                Outcome::Hit(_) => "hit",
                Outcome::Wrong { .. } => "wrong",
                Outcome::Missed => "missed",
                Outcome::False => "false",
                Outcome::Clear => "clear",
            };
            let c = d.crack();
            let t = case.truth;
            println!(
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{:?}",
                fam.name,
                seed,
                tag,
                c.map_or(f64::NAN, |c| c.offset_mm),
                c.map_or(f64::NAN, |c| c.width_mm),
                c.map_or(f64::NAN, |c| c.depth_mm),
                c.map_or(f64::NAN, |c| c.score),
                c.map_or(f64::NAN, |c| c.confidence),
                c.map_or(f64::NAN, |c| c.roughness_mm),
                t.map_or(f64::NAN, |t| t.offset_mm),
                t.map_or(f64::NAN, |t| t.width_mm),
                t.map_or(f64::NAN, |t| t.depth_mm),
                case.scan.roughness_mm,
                case.scan.section,
            );
        }
    }
}
