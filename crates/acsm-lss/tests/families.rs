//! The groove detector on the emulator's profile families (issue #16), on seeds used neither
//! while developing (1–400) nor for the table in `docs/results.md` (1001–1200): the rates it
//! must keep. Each bound is the rate measured on these seeds less a margin of a few
//! profiles; where the goal is not met, the bound is what it does and the gap is
//! said (and in `docs/results.md`).

use acsm_core::detector::DetectorConfig;
use acsm_lss::families::{Family, Figures, Sampling, evaluate, evaluate_sampled};

const FIRST: u64 = 5001;
const PROFILES: usize = 200;

fn run(name: &str, keep: impl Fn(&acsm_lss::families::Case) -> bool) -> Figures {
    let fam = Family::by_name(name).expect("a family");
    let f = evaluate(fam, &DetectorConfig::default(), FIRST, PROFILES, keep);
    eprintln!(
        "{name}: {} profiles, hit {:.1} %, wrong {}, false {:.1} % ({} ≥ 0.5), error median {:.2} / 95th {:.2} mm",
        f.profiles,
        100.0 * f.hit_rate(),
        f.wrong,
        100.0 * f.false_rate(),
        f.confident_false,
        f.error_quantile(0.5),
        f.error_quantile(0.95)
    );
    f
}

/// A family's figures on these seeds as another sensor samples the scan line.
fn sampled(name: &str, sampling: Sampling) -> Figures {
    let fam = Family::by_name(name).expect("a family");
    evaluate_sampled(
        fam,
        &DetectorConfig::default(),
        FIRST,
        PROFILES,
        sampling,
        |_| true,
    )
}

/// V and U grooves with wall slope ≥ 0.2 and depth ≥ 3× the texture RMS.
#[test]
fn sloped_and_rounded_grooves_are_found() {
    let steep_enough = |c: &acsm_lss::families::Case| {
        c.truth
            .is_some_and(|t| t.slope() >= 0.2 && t.depth_mm >= 3.0 * t.roughness_mm)
    };
    for (name, least) in [
        ("v-flat", 0.99),
        ("u-flat", 0.99),
        ("v-dense", 0.90),
        ("u-dense", 0.94),
    ] {
        let f = run(name, steep_enough);
        assert!(f.hit_rate() >= least, "{name}: {:.3}", f.hit_rate());
        // When it hits it is precise.
        assert!(
            f.error_quantile(0.5) <= 0.15,
            "{name}: median error {}",
            f.error_quantile(0.5)
        );
    }
}

/// Cracks on the coarse textures (stones on a binder, RMS 0.8–1.5 mm), where a gap between
/// two stones is a notch as deep as a crack's: the binder floor's notches (issue #16,
/// session 15) took these seeds from 91.0 and 94.0 % to 94.0 and 96.0 %.
#[test]
fn cracks_on_coarse_textures_are_found() {
    for (name, least) in [("open-graded", 0.92), ("chip-seal", 0.94)] {
        let f = run(name, |_| true);
        assert!(f.hit_rate() >= least, "{name}: {:.3}", f.hit_rate());
    }
}

/// A forked crack (two branches side by side; each branch's floor test took the other for
/// road: 84–87 % on three seed sets before, session 16) and cracks on tined concrete, whose
/// grooves are notches as narrow and deep as a fine crack's.
#[test]
fn forks_and_cracks_among_tines_are_found() {
    for (name, least) in [("branched", 0.95), ("tined", 0.95), ("tined-across", 0.95)] {
        let f = run(name, |_| true);
        assert!(f.hit_rate() >= least, "{name}: {:.3}", f.hit_rate());
    }
}

/// The V grooves on tined concrete: a V twice as deep as the tines scores under
/// `min_score` among them and is read as cut below their row (session 17; these seeds:
/// 35 → 38 of the 38 V grooves, development seeds 1–400 89 → 98 %).
#[test]
fn v_grooves_among_tines_are_found() {
    let f = run("tined", |c| {
        c.scan.section == acsm_lss::emulator::Section::V
    });
    assert!(f.profiles >= 30, "{}", f.profiles);
    assert!(f.hit_rate() >= 0.95, "{:.3}", f.hit_rate());
}

/// Issue #16 found the gradient detector worse the denser a profile was sampled (V grooves
/// 19, 15, 13 of 50 at 256, 512, 1023 points). The groove detector's rates hold at half and
/// twice the MVS-30's 512 points over the same 75 mm (measured on these seeds, session 16:
/// V grooves 96.5 % at both, crack-free dense texture 0 and 1.5 % false).
#[test]
fn rates_hold_at_half_and_twice_the_sampling() {
    for points in [256, 1024] {
        let sampling = Sampling {
            points,
            fov_mm: 75.0,
        };
        for (name, least, most_false) in [
            ("v-dense", 0.92, 0.0),
            ("u-dense", 0.94, 0.0),
            ("dense+each-half", 0.90, 0.0),
            ("second-crack", 0.92, 0.0),
            ("none-dense", 0.0, 0.03),
            ("none-dense-graded", 0.0, 0.05),
        ] {
            let f = sampled(name, sampling);
            if least > 0.0 {
                assert!(
                    f.hit_rate() >= least,
                    "{name} at {points}: {:.3}",
                    f.hit_rate()
                );
            } else {
                assert!(
                    f.false_rate() <= most_false,
                    "{name} at {points}: {:.3}",
                    f.false_rate()
                );
            }
        }
    }
}

/// Another sensor's points over the same 75 mm: the detector looks at them on the
/// reference's 512 (resampled, or folded from twice them), so its rules span what they were
/// set on. Measured on these seeds (session 19), pooled over 384, 640 and 768 points:
/// two-outlier profiles 21 false of 600 before (3.5 %), 8 after; crack-free dense-graded 12
/// before, 8 after; cracks beside a pothole step at 128 points 35 % found before, 89 % after.
#[test]
fn another_sensors_points_read_as_the_references() {
    let (mut outliers, mut dense_graded, mut profiles) = (0usize, 0usize, 0usize);
    for points in [384, 640, 768] {
        let sampling = Sampling {
            points,
            fov_mm: 75.0,
        };
        let at = |name: &str| sampled(name, sampling);
        let f = at("two-outliers");
        outliers += f.false_cracks;
        profiles += f.profiles;
        dense_graded += at("none-dense-graded").false_cracks;
        let v = at("v-dense");
        assert!(
            v.hit_rate() >= 0.93,
            "v-dense at {points}: {:.3}",
            v.hit_rate()
        );
    }
    let share = |k: usize| k as f64 / profiles as f64;
    assert!(
        share(outliers) <= 0.02,
        "two outliers: {outliers} of {profiles}"
    );
    assert!(
        share(dense_graded) <= 0.0175,
        "dense-graded: {dense_graded} of {profiles}"
    );
    let coarse = Sampling {
        points: 128,
        fov_mm: 75.0,
    };
    let f = sampled("pothole-step", coarse);
    assert!(
        f.hit_rate() >= 0.80,
        "pothole-step at 128: {:.3}",
        f.hit_rate()
    );
}

/// Each sensor effect alone, and each with probability ½.
#[test]
fn sensor_effects_are_survived() {
    for (name, least) in [
        ("dense+noise", 0.95),
        ("dense+quantum", 0.93),
        ("dense+occlusion", 0.92),
        ("dense+blur", 0.95),
        ("dense+dropout-runs", 0.93),
        ("dense+spikes", 0.92),
        ("dense+roll-slope", 0.92),
        // A bowed line (session 23): 93.7–94.4 % on three seed sets of 1 000 before the bow
        // came out with the tilt, 94.6–95.7 % since.
        ("dense+bow", 0.92),
        ("dense+each-half", 0.90),
    ] {
        let f = run(name, |_| true);
        assert!(f.hit_rate() >= least, "{name}: {:.3}", f.hit_rate());
    }
}

/// A hairline crack, mostly the camera's shadow (session 28): 74.5 % of these 200 read
/// before a shadow was looked at again held at its floor's level, 90.0 % since (seed sets
/// 1 / 1001 / 3001 of 1 000: 74.3 / 74.0 / 74.5 → 91.3 / 91.7 / 90.6 %).
#[test]
fn hairline_cracks_in_the_camera_s_shadow_are_found() {
    let f = run("hairline", |_| true);
    assert!(f.hit_rate() >= 0.87, "hairline: {:.3}", f.hit_rate());
    assert!(f.wrong <= 6, "hairline: {} wrong picks", f.wrong);
}

/// Look-alikes beside the crack: the larger of two cracks, a pothole step, a paint edge;
/// and a crack the end of the view cuts, read on its side (no texture valley elsewhere).
#[test]
fn look_alikes_beside_the_crack_are_not_taken_for_it() {
    for (name, least) in [
        // Of two cracks the deeper (session 16: 99.0 %, none read the second, on these seeds).
        ("second-crack", 0.97),
        // Beside a pothole's edge (session 27: 97.0 % on these seeds since the road's
        // roughness and its level beside the crack are measured on the crack's side of the
        // edge; 97.5–98.0 % on three seed sets of 1 000, 94.3–94.7 % before).
        ("pothole-step", 0.94),
        ("paint-edge", 0.95),
        ("cut-by-view", 0.88),
    ] {
        let f = run(name, |_| true);
        assert!(f.hit_rate() >= least, "{name}: {:.3}", f.hit_rate());
        if name == "second-crack" {
            assert!(
                f.wrong_second <= 2,
                "second crack picked {} times",
                f.wrong_second
            );
        }
    }
}

/// No crack in view: on dense-graded and value-noise texture at most 1 %; on the coarse
/// textures (open-graded, chip seal, RMS 0.8–1.5 mm), on the dense-graded texture of the
/// crack families (correlation 2–8 mm: 2.5–3 % false on three seed sets, its own valleys
/// 3–17 mm wide and 0.5–1.3 mm deep) and over a sealed crack the goal of 1 % is not met
/// (issue #16 stays open on it): these bounds hold what it does.
#[test]
fn crack_free_profiles_are_mostly_no_crack() {
    for (name, most) in [
        ("none-value", 0.01),
        ("none-dense", 0.01),
        ("none-dense-graded", 0.04),
        // The same texture seen by a bowed line (0.3–2 mm, session 23): 13.5–14.3 % false on
        // three seed sets of 1 000 before the bow came out with the tilt, 5.0–5.6 % since —
        // what is left are bows whose parabola the texture's own long waves spoil (a fit
        // that misses an end is not taken out: the droop it leaves is the texture's); 3.6–4.5 %
        // since the widest notch's spread is grown from the level below's (session 30; 5.5 →
        // 4.0 % on these seeds).
        ("none-bowed", 0.06),
        // The same texture through each sensor effect with probability ½ (session 28):
        // 4.5 / 4.2 / 6.9 % false on three seed sets of 1 000 (4.5 % on these seeds, 3.5 % now) — far
        // over the 1 % goal; by effect alone (1 000 each, seed set 1 / 1001 / 3001) the
        // quantisation's 0.1–0.4 mm terraces 3.1–4.3 %, the bow 4.9–5.8 %, the others
        // 0.9–2.9 %. The shadow's second look adds 1 / 1 / 2 of 1 000; a crack two of the
        // sensor's quanta deep (`QUANTUM_DEPTH`) takes 3.6 / 4.1 / 6.0 % (quantisation alone
        // 1.4 / 1.5 / 2.2 %).
        ("none-each-half", 0.07),
        ("two-outliers", 0.04),
        ("none-open-graded", 0.10),
        ("none-chip-seal", 0.20),
        // A flush seal: 4.5–5.6 % false on three seed sets of 1 000 until its band was no
        // road for the floor test (session 26), 4.0–5.2 % since (4.5 % on these seeds) —
        // what is left are mostly views where a region of the texture stands out of the
        // background beside the band and is kept out of every level's spread (20 of the
        // 26 false readings of seeds 1–600 had one; of the 538 views without, 6 read).
        ("sealed", 0.07),
        // Tining: 9.5–17 % false on three seed sets before a row of like notches was told
        // from a crack (session 16); what is left are views of two grooves only (spacing
        // 25 mm or more), which no single profile tells from two cracks.
        ("none-tined", 0.05),
        // A paint stripe or an overbanded seal over all but 10–25 mm of the view (session
        // 20): 86–90 % false on three seed sets; 56–59 % since a coating beside a cut
        // crack's wall is told from a road (smooth to the sensor's noise, rougher pavement
        // beyond, no higher than 3 mm); 26–28 % since no level's spread is measured on a
        // coating (session 21); 18–19.5 % since a notch at the stripe's foot is measured
        // from the road it lies in, the stripe's edge split by a block is still a step, and
        // the strip's few wide notches may raise the spread they borrow (session 22);
        // 15.6–16.9 % since the road beyond a cut crack's wall is weighed over its whole
        // length (session 23); 9.3–10.4 % since a pavement block is "still" only as still as
        // the coating and at its level, a coating found beside a cut crack's wall is its
        // edge, a calm block between still ones is the coating's and no pavement block may
        // lie deeper than a coating is thick (session 25); 6.1–7.2 % since nothing may
        // stand out of a background of fewer than 12 points, the strip's few calm ones
        // (session 26; 6.5 % on these seeds); 4.9–5.5 % since a crack must have a wall on
        // each side, the valley at the foot of a slope has one (session 27; 5.0 % on these
        // seeds). The limit this holds: what is left are stripes
        // the coating test does not find (a pavement stretch too short, or more than 3 mm
        // below the stripe: the strip read whole as a crack the view cuts) and the strip's
        // own valleys scored in the few notches it holds.
        ("none-paint-stripe", 0.07),
        // An overbanded seal, 30–100 mm of sealant 0.5–3 mm above the road over a sealed
        // crack (session 25): 18.0–18.9 % false on three seed sets of 1 000 when the family
        // came, 7.8–9.1 % since (10.5 % on these seeds), 7.2–8.5 % since nothing may stand
        // out of a background of fewer than 12 points (session 26; 9.5 % on these seeds) —
        // what is left are valleys in the pavement beside the band, scored in the few
        // notches its strip holds.
        ("none-overband", 0.11),
    ] {
        let f = run(name, |_| true);
        assert!(f.false_rate() <= most, "{name}: {:.3}", f.false_rate());
    }
}

/// Issue #16: no false crack with confidence ≥ 0.5 from two-point outliers. The family's
/// false cracks are its texture's (the same on the profile without the pair); the pair
/// itself makes none — while the gradient method, on the same profiles, reads the pair as a
/// crack nearly every time (the test can tell).
#[test]
fn two_adjacent_outliers_make_no_false_crack() {
    let f = run("two-outliers", |_| true);
    assert_eq!(
        (f.outlier_false, f.confident_outlier_false),
        (0, 0),
        "{f:?}"
    );
    let fam = Family::by_name("two-outliers").unwrap();
    let gradient = DetectorConfig {
        method: acsm_core::detector::Method::Gradient,
        ..DetectorConfig::default()
    };
    let g = evaluate(fam, &gradient, FIRST, PROFILES, |_| true);
    assert!(g.confident_outlier_false >= PROFILES * 9 / 10, "{g:?}");
}

/// Issue #16: the confidence is calibrated — on these held-out seeds, over every family, the
/// readings of each band of confidence (with readings enough to say) were the crack about as
/// often as their confidence says, and the uncertain ones (under 0.98, a tenth of the
/// readings: the weak routes and the low scores) as a whole within 2 points. The knots were
/// measured on seeds 1–1000; those of session 16 read these seeds' uncertain readings 5.5
/// points too confident (0.958 against 90.3 % the crack).
#[test]
fn the_confidence_says_how_often_a_reading_is_the_crack() {
    let mut all = Vec::new();
    for fam in acsm_lss::families::FAMILIES {
        all.extend(evaluate(fam, &DetectorConfig::default(), FIRST, PROFILES, |_| true).readings);
    }
    let edges = [0.8, 0.9, 0.95, 0.97, 0.98, 0.99, 0.995, 1.0];
    for (lo, hi, n, mean, share) in acsm_lss::families::reliability(&all, &edges) {
        eprintln!("confidence {lo}–{hi}: {n} readings, mean {mean:.3}, {share:.3} the crack");
        // Three binomial standard errors and a point.
        let allowed = 3.0 * (mean * (1.0 - mean) / n as f64).sqrt() + 0.01;
        if n >= 100 {
            assert!(
                (share - mean).abs() <= allowed,
                "{lo}–{hi}: {mean:.3} against {share:.3} of {n}"
            );
        }
    }
    let uncertain: Vec<_> = all.iter().copied().filter(|r| r.1 < 0.98).collect();
    let [(_, _, n, mean, share)] = acsm_lss::families::reliability(&uncertain, &[0.0, 0.98])[..]
    else {
        panic!("no uncertain readings");
    };
    assert!(n >= 200, "{n} uncertain readings");
    assert!(
        (share - mean).abs() <= 0.02,
        "under 0.98: {mean:.3} against {share:.3} of {n}"
    );
}
