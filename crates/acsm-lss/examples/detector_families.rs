//! The detector on the emulator's profile families (issue #16): the table of
//! `docs/results.md`, for the groove detector, the gradient detector it replaced and §3.2's
//! rule as written.
//!
//!   cargo run --release -p acsm-lss --example detector_families -- [PROFILES] [FIRST_SEED] [--calibrate]
//!
//! `--calibrate` prints the share of the groove detector's readings that were the crack, per
//! band of score at the band's mean score, pooled to be monotone: the knots of
//! `acsm_core::detector::CALIBRATION` (and the shares of the readings under `min_score`, the
//! binder floor's and the deep notches' confidences); every run ends with the reliability of
//! the confidence as it is;
//! `--scores` the quantiles of the score of right and wrong readings per family;
//! `--only=NAME,NAME` restricts the table to those families; `--points=N` and `--fov=MM`
//! sample the scan line as another sensor would (default 512 over 75 mm), `--max-width=MM`
//! sets the detector's `max_width_mm`, `--fold=K` its `fold` (1, 2 or 4), `--min-score=S`
//! its `min_score`.

use acsm_core::detector::{DetectorConfig, Method};
use acsm_lss::emulator::Section;
use acsm_lss::families::{FAMILIES, Family, Figures, Kind, Sampling, evaluate_sampled};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let calibrate = args.iter().any(|a| a == "--calibrate");
    let nums: Vec<u64> = args.iter().filter_map(|a| a.parse().ok()).collect();
    let profiles = *nums.first().unwrap_or(&200) as usize;
    let first = *nums.get(1).unwrap_or(&1);
    let only: Option<Vec<&str>> = args
        .iter()
        .find_map(|a| a.strip_prefix("--only="))
        .map(|l| l.split(',').collect());
    let wanted = |name: &str| only.as_ref().is_none_or(|o| o.contains(&name));
    let option = |key: &str| {
        args.iter()
            .find_map(|a| a.strip_prefix(key)?.parse::<f64>().ok())
    };
    let sampling = Sampling {
        points: option("--points=").map_or(512, |p| p as usize),
        fov_mm: option("--fov=").unwrap_or(75.0),
    };
    let evaluate = |fam: &Family,
                    cfg: &DetectorConfig,
                    first,
                    profiles,
                    keep: &dyn Fn(&acsm_lss::families::Case) -> bool| {
        evaluate_sampled(fam, cfg, first, profiles, sampling, keep)
    };
    let methods = [Method::Groove, Method::Gradient, Method::Report];
    // The groove method's set-up (`--fold`; the others ignore it).
    let groove = DetectorConfig {
        fold: option("--fold=").map_or(1, |k| k as u32),
        min_score: option("--min-score=").unwrap_or(DetectorConfig::default().min_score),
        ..DetectorConfig::default()
    };
    println!(
        "| family | groove | gradient | §3.2 rule | groove error median / 95th / max (mm) | groove wrong pick |"
    );
    println!("|---|---|---|---|---|---|");
    let mut all: Vec<(f64, f64, bool)> = Vec::new();
    for fam in FAMILIES.iter().filter(|f| wanted(f.name)) {
        let figs: Vec<Figures> = methods
            .iter()
            .map(|&method| {
                let cfg = DetectorConfig {
                    method,
                    max_width_mm: option("--max-width=")
                        .unwrap_or(DetectorConfig::default().max_width_mm),
                    ..groove
                };
                evaluate(fam, &cfg, first, profiles, &|_| true)
            })
            .collect();
        all.extend(&figs[0].readings);
        let crack_free = fam.crack_free();
        let cell = |f: &Figures| {
            if crack_free && fam.kind == Kind::TwoOutliers {
                format!(
                    "{:.1} % false ({} ≥ 0.5); the pair's: {} ({} ≥ 0.5)",
                    100.0 * f.false_rate(),
                    f.confident_false,
                    f.outlier_false,
                    f.confident_outlier_false
                )
            } else if crack_free {
                format!(
                    "{:.1} % false ({} ≥ 0.5)",
                    100.0 * f.false_rate(),
                    f.confident_false
                )
            } else {
                format!("{:.1} %", 100.0 * f.hit_rate())
            }
        };
        let g = &figs[0];
        let errors = if crack_free {
            "–".to_string()
        } else {
            format!(
                "{:.2} / {:.2} / {:.2}",
                g.error_quantile(0.5),
                g.error_quantile(0.95),
                g.error_quantile(1.0)
            )
        };
        let wrong = if crack_free {
            "–".to_string()
        } else if matches!(fam.kind, Kind::SecondCrack) {
            format!(
                "{:.1} % ({} on the second)",
                100.0 * g.wrong as f64 / g.profiles as f64,
                g.wrong_second
            )
        } else {
            format!("{:.1} %", 100.0 * g.wrong as f64 / g.profiles as f64)
        };
        println!(
            "| {} | {} | {} | {} | {} | {} |",
            fam.name,
            cell(&figs[0]),
            cell(&figs[1]),
            cell(&figs[2]),
            errors,
            wrong
        );
    }
    // The first goal is of V and U grooves (slope ≥ 0.2, depth ≥ 3× the texture's
    // RMS, as every crack family makes them) on every texture: the families with a random
    // section, split by it.
    println!("\n| texture (family) | V grooves | U grooves |\n|---|---|---|");
    for name in ["dense", "open-graded", "chip-seal", "tined"]
        .into_iter()
        .filter(|n| wanted(n))
    {
        let fam = Family::by_name(name).expect("a family");
        let cfg = groove;
        let rate = |section: Section| {
            let f = evaluate(fam, &cfg, first, profiles, &|c| c.scan.section == section);
            format!("{:.1} % of {}", 100.0 * f.hit_rate(), f.profiles)
        };
        println!("| {name} | {} | {} |", rate(Section::V), rate(Section::U));
    }
    if args.iter().any(|a| a == "--scores") {
        // Score quantiles of the groove detector's readings: the crack's, and the others'.
        let cfg = DetectorConfig {
            min_score: 0.0,
            ..DetectorConfig::default()
        };
        for fam in FAMILIES {
            let f = evaluate(fam, &cfg, first, profiles, &|_| true);
            let mut right: Vec<f64> = f.readings.iter().filter(|r| r.2).map(|r| r.0).collect();
            let mut other: Vec<f64> = f.readings.iter().filter(|r| !r.2).map(|r| r.0).collect();
            right.sort_by(f64::total_cmp);
            other.sort_by(f64::total_cmp);
            let q = |v: &[f64], q: f64| {
                if v.is_empty() {
                    f64::NAN
                } else {
                    v[((v.len() - 1) as f64 * q) as usize]
                }
            };
            println!(
                "{:20} crack n {:4} q01 {:6.2} q05 {:6.2} q50 {:6.2} | other n {:4} q50 {:6.2} q95 {:6.2} q99 {:6.2} max {:6.2}",
                fam.name,
                right.len(),
                q(&right, 0.01),
                q(&right, 0.05),
                q(&right, 0.5),
                other.len(),
                q(&other, 0.5),
                q(&other, 0.95),
                q(&other, 0.99),
                q(&other, 1.0)
            );
        }
    }
    if calibrate {
        // The knots of `acsm_core::detector::CALIBRATION` and the weak readings' confidences.
        let min_score = DetectorConfig::default().min_score;
        let (knots, [binder, deep]) = acsm_lss::families::calibration(&all, min_score);
        println!("\ncalibration knots (score, share that were the crack, readings in the band):");
        for (at, share, n) in &knots {
            println!("    ({at:.2}, {share:.3}), // {n} readings");
        }
        println!(
            "on a binder floor (BINDER_CONFIDENCE): {:.3} of {} readings; deep notches (DEEP_CONFIDENCE): {:.3} of {}",
            binder.0, binder.1, deep.0, deep.1
        );
    }
    println!("\ncurrent confidence, reliability over every family:");
    reliability(&all, |_| f64::NAN);
}

/// Observed share of readings that were the crack, per band of confidence (finer near 1,
/// where most readings lie).
fn reliability(r: &[(f64, f64, bool)], conf: impl Fn(f64) -> f64) {
    println!("| confidence | readings | mean confidence | were the crack |");
    println!("|---|---|---|---|");
    let with: Vec<(f64, f64, bool)> = r
        .iter()
        .map(|&(s, c, y)| (s, if conf(s).is_nan() { c } else { conf(s) }, y))
        .collect();
    let edges = [
        0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.97, 0.98, 0.99, 0.995, 1.0,
    ];
    for (lo, hi, n, mean, share) in acsm_lss::families::reliability(&with, &edges) {
        println!(
            "| {lo:.3}–{hi:.3} | {n} | {mean:.3} | {:.1} % |",
            100.0 * share
        );
    }
}
