//! One profile of a family, its truth and every method's reading (for looking at a miss).
//!   cargo run --release -p acsm-lss --example family_case -- FAMILY SEED [--dump]
//!   cargo run --release -p acsm-lss --example family_case -- FAMILY misses COUNT [FIRST_SEED]
//! (`--fold=K` anywhere: the groove method folded, `[detector] fold`)
use acsm_core::detector::{DetectorConfig, Method, detect};
use acsm_lss::families::{Family, score};

fn main() {
    let all: Vec<String> = std::env::args().skip(1).collect();
    let fold = all
        .iter()
        .find_map(|a| a.strip_prefix("--fold=")?.parse().ok())
        .unwrap_or(1);
    let args: Vec<String> = all
        .into_iter()
        .filter(|a| !a.starts_with("--fold="))
        .collect();
    let fam = Family::by_name(&args[0]).expect("family name");
    if args[1] == "misses" {
        // Every groove miss of the first N seeds, with what a loose detector reads there.
        let n: u64 = args[2].parse().expect("count");
        let first: u64 = args.get(3).map_or(1, |a| a.parse().expect("first seed"));
        let strict = DetectorConfig {
            fold,
            ..DetectorConfig::default()
        };
        let loose = DetectorConfig {
            min_score: 0.0,
            min_depth_sigma: 0.0,
            min_depth_mm: 0.0,
            ..strict
        };
        for seed in first..first + n {
            let case = fam.case(seed);
            let d = detect(&strict, &case.heights_mm, case.spacing_mm).unwrap();
            let o = score(&case, &d);
            if !matches!(
                o,
                acsm_lss::families::Outcome::Hit(_) | acsm_lss::families::Outcome::Clear
            ) {
                let l = detect(&loose, &case.heights_mm, case.spacing_mm).unwrap();
                let t = case
                    .truth
                    .map(|t| (t.offset_mm, t.width_mm, t.depth_mm, t.roughness_mm));
                println!(
                    "seed {seed} {:?} {o:?} truth {t:.2?} loose {:?}",
                    case.scan.section,
                    l.crack().map(|c| (
                        c.offset_mm,
                        c.width_mm,
                        c.depth_mm,
                        c.score,
                        c.depth_mm / c.roughness_mm
                    ))
                );
            }
        }
        return;
    }
    let seed: u64 = args[1].parse().expect("seed");
    let case = fam.case(seed);
    println!("truth {:?}", case.truth);
    for method in [Method::Groove, Method::Gradient, Method::Report] {
        let cfg = DetectorConfig {
            method,
            fold,
            ..DetectorConfig::default()
        };
        let d = detect(&cfg, &case.heights_mm, case.spacing_mm).unwrap();
        println!("{method:?}: {:?} -> {:?}", d, score(&case, &d));
    }
    if args.iter().any(|a| a == "--dump") {
        for (i, h) in case.heights_mm.iter().enumerate() {
            println!("{i} {h}");
        }
    }
}
