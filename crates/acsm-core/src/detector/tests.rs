use super::*;
use proptest::prelude::*;

/// SplitMix64: a tiny seeded generator for test surfaces.
struct Rng(u64);
impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn gauss(&mut self) -> f64 {
        let u1 = self.uniform().max(1e-300);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * core::f64::consts::PI * u2).cos()
    }
}

struct Surface {
    n: usize,
    spacing: f64,
    sigma: f64,
    corr_mm: f64,
    tilt: f64,
    curve: f64,
    noise: f64,
}

const SPACING: f64 = 75.0 / 512.0;

/// The gradient detector (before issue #16): the tests of issue #2 were written for it, on
/// AR(1) texture (rough at every scale) with steep-walled cracks, and it still meets them.
const GRADIENT: DetectorConfig = DetectorConfig {
    method: Method::Gradient,
    edge_factor: 4.0,
    min_depth_sigma: 3.0,
    min_depth_rms: 2.0,
    min_score: 2.5,
    min_depth_mm: 0.3,
    min_floor_margin: 0.2,
    min_width_mm: 0.25,
    max_width_mm: 40.0,
    spike_points: 2,
    fold: 1,
};

fn surface(s: &Surface, rng: &mut Rng) -> Vec<f32> {
    // AR(1) texture with RMS σ and correlation length corr_mm, a tilt and a bow, sensor noise.
    let rho = (-s.spacing / s.corr_mm).exp();
    let mut t = rng.gauss() * s.sigma;
    (0..s.n)
        .map(|i| {
            t = rho * t + (1.0 - rho * rho).sqrt() * s.sigma * rng.gauss();
            let x = (i as f64 - (s.n - 1) as f64 / 2.0) * s.spacing;
            (t + s.tilt * x + s.curve * x * x + s.noise * rng.gauss()) as f32
        })
        .collect()
}

fn cut_crack(h: &mut [f32], spacing: f64, centre_mm: f64, width_mm: f64, depth_mm: f64) {
    let n = h.len();
    for (i, v) in h.iter_mut().enumerate() {
        let x = (i as f64 - (n - 1) as f64 / 2.0) * spacing;
        if (x - centre_mm).abs() < width_mm / 2.0 {
            *v -= depth_mm as f32;
        }
    }
}

fn base(sigma: f64) -> Surface {
    Surface {
        n: 512,
        spacing: SPACING,
        sigma,
        corr_mm: 2.0,
        tilt: 0.0,
        curve: 0.0,
        noise: 0.01,
    }
}

proptest! {
    // A fixed seed keeps CI deterministic. Runs with random seeds (PROPTEST_CASES=30000, many
    // times while developing) miss about one 6σ crack in 100 000: texture shortens a wall
    // below 60% of the depth (e.g. seed 15203144824275355495 of the case generator).
    #![proptest_config(ProptestConfig { cases: 512, rng_seed: proptest::test_runner::RngSeed::Fixed(0xAC5E_1992), ..ProptestConfig::default() })]

    /// A crack ≥ 3 spacings wide and ≥ 6 RMS roughnesses deep, anywhere wholly inside the
    /// field of view, on a random rough, tilted, bowed surface, is always found within one
    /// spacing. (At exactly 4 roughnesses the floor's own texture makes a rare miss possible:
    /// `four_roughness_cracks_are_found` measures that rate.)
    #[test]
    fn crack_is_found_within_one_spacing(
        seed in any::<u64>(),
        sigma in 0.1f64..0.5,
        corr_mm in 1.0f64..5.0,
        width_pts in 3.0f64..100.0,
        depth_factor in 6.0f64..30.0,
        position in 0.0f64..1.0,
        tilt in -0.1f64..0.1,
        curve in -0.002f64..0.002,
    ) {
        let mut rng = Rng(seed);
        let s = Surface { corr_mm, tilt, curve, ..base(sigma) };
        let mut h = surface(&s, &mut rng);
        let width = width_pts * SPACING;
        let half_fov = (s.n - 1) as f64 / 2.0 * SPACING;
        // Wholly inside: both walls at least two points from the ends.
        let room = half_fov - width / 2.0 - 2.0 * SPACING;
        let centre = -room + 2.0 * room * position;
        cut_crack(&mut h, SPACING, centre, width, depth_factor * sigma);
        let d = detect(&GRADIENT, &h, SPACING).unwrap();
        let c = d.crack().copied();
        prop_assert!(c.is_some(), "missed crack at {centre:.2} mm, {width:.2} wide: {d:?}");
        let c = c.unwrap();
        prop_assert!((c.offset_mm - centre).abs() <= SPACING, "centre {} vs {}", c.offset_mm, centre);
        prop_assert!((c.width_mm - width).abs() <= 2.0 * SPACING, "width {} vs {}", c.width_mm, width);
    }
}

/// Issue #2 asks that a crack ≥ 3 spacings wide and 4 roughnesses deep be always found. On
/// correlated texture (1–5 mm) the crack floor carries the same texture, and at 4σ a floor
/// bump or a rim bump makes the depth test fail now and then. This measures the rate
/// (5.2% missed with the seed below) and guards it: it must not grow past 6%. Raising the
/// rate means lowering `min_depth_sigma`, which costs false cracks on flat road (1.5% at 2σ).
#[test]
fn four_roughness_cracks_are_found() {
    let mut rng = Rng(99);
    let mut missed = 0;
    for _ in 0..10_000 {
        let sigma = 0.1 + 0.4 * rng.uniform();
        let corr_mm = 1.0 + 4.0 * rng.uniform();
        let s = Surface {
            corr_mm,
            tilt: 0.2 * (rng.uniform() - 0.5),
            curve: 0.004 * (rng.uniform() - 0.5),
            ..base(sigma)
        };
        let mut h = surface(&s, &mut rng);
        let width = SPACING * (3.0 + 97.0 * rng.uniform());
        let room = (s.n - 1) as f64 / 2.0 * SPACING - width / 2.0 - 2.0 * SPACING;
        let centre = room * (2.0 * rng.uniform() - 1.0);
        cut_crack(&mut h, SPACING, centre, width, 4.0 * sigma);
        match detect(&GRADIENT, &h, SPACING).unwrap().crack() {
            Some(c) if (c.offset_mm - centre).abs() <= SPACING => {}
            other => {
                let loose = DetectorConfig {
                    min_depth_sigma: 0.0,
                    min_depth_mm: 0.0,
                    ..GRADIENT
                };
                let l = detect(&loose, &h, SPACING).unwrap();
                eprintln!(
                    "missed: sigma {sigma:.3}, corr {corr_mm:.2}, width {width:.2} at {centre:.2}: {other:?}; loosely {:?}",
                    l.crack().map(|c| (
                        c.offset_mm - centre,
                        c.depth_mm / c.roughness_mm,
                        c.roughness_mm / sigma
                    ))
                );
                missed += 1;
            }
        }
    }
    assert!(
        missed <= 600,
        "{missed} of 10 000 four-roughness cracks missed"
    );
}

/// Issue #2: flat rough surfaces give "no crack" in at least 99.9% of 10 000 profiles.
#[test]
fn flat_rough_surfaces_are_no_crack() {
    let mut rng = Rng(7);
    let mut false_cracks = 0;
    for _ in 0..10_000 {
        let sigma = 0.05 + 0.45 * rng.uniform();
        let corr_mm = 1.0 + 4.0 * rng.uniform();
        let s = Surface {
            corr_mm,
            tilt: 0.2 * (rng.uniform() - 0.5),
            curve: 0.002 * (rng.uniform() - 0.5),
            ..base(sigma)
        };
        let h = surface(&s, &mut rng);
        if let Some(c) = detect(&GRADIENT, &h, SPACING).unwrap().crack() {
            eprintln!("false crack: sigma {sigma:.3} mm, correlation {corr_mm:.2} mm: {c:?}");
            false_cracks += 1;
        }
    }
    assert!(
        false_cracks <= 10,
        "{false_cracks} false cracks in 10 000 flat profiles"
    );
}

#[test]
fn single_point_spikes_are_ignored() {
    let mut rng = Rng(11);
    for trial in 0..200 {
        let mut h = surface(&base(0.2), &mut rng);
        cut_crack(&mut h, SPACING, 10.0, 6.0, 5.0);
        // Five isolated spikes, up or down, anywhere (never adjacent).
        for k in 0..5 {
            let i = 20 + k * 97 + (rng.uniform() * 40.0) as usize;
            h[i] += if rng.uniform() < 0.5 { 8.0 } else { -8.0 };
        }
        let c = detect(&GRADIENT, &h, SPACING).unwrap();
        let c = c.crack().unwrap_or_else(|| panic!("trial {trial}: {c:?}"));
        assert!(
            (c.offset_mm - 10.0).abs() <= SPACING,
            "trial {trial}: {}",
            c.offset_mm
        );
    }
}

#[test]
fn dropped_points_are_bridged() {
    let mut rng = Rng(12);
    for trial in 0..200 {
        let mut h = surface(&base(0.2), &mut rng);
        cut_crack(&mut h, SPACING, -20.0, 6.0, 5.0);
        for v in h.iter_mut() {
            if rng.uniform() < 0.2 {
                *v = f32::NAN;
            }
        }
        let c = detect(&DetectorConfig::default(), &h, SPACING).unwrap();
        let c = c.crack().unwrap_or_else(|| panic!("trial {trial}: {c:?}"));
        assert!(
            (c.offset_mm + 20.0).abs() <= 2.0 * SPACING,
            "trial {trial}: {}",
            c.offset_mm
        );
    }
}

#[test]
fn deepest_candidate_wins() {
    let mut rng = Rng(13);
    for _ in 0..100 {
        let mut h = surface(&base(0.1), &mut rng);
        cut_crack(&mut h, SPACING, -25.0, 2.0, 1.5); // a hairline side crack
        cut_crack(&mut h, SPACING, 15.0, 8.0, 6.0); // the main crack
        let c = *detect(&DetectorConfig::default(), &h, SPACING)
            .unwrap()
            .crack()
            .unwrap();
        assert!((c.offset_mm - 15.0).abs() <= SPACING, "{}", c.offset_mm);
        assert!((c.depth_mm - 6.0).abs() < 0.5, "{}", c.depth_mm);
    }
}

#[test]
fn mostly_dropped_profile_is_no_crack() {
    let mut h = vec![f32::NAN; 512];
    h[..200].fill(0.0);
    assert_eq!(
        detect(&DetectorConfig::default(), &h, SPACING).unwrap(),
        Detection::NoCrack(NoCrack::TooFewValidPoints {
            valid: 200,
            needed: 256
        })
    );
}

#[test]
fn bad_profiles_are_errors() {
    assert_eq!(
        detect(&DetectorConfig::default(), &[0.0; 8], SPACING),
        Err(ProfileError::Length {
            len: 8,
            min: MIN_POINTS,
            max: MAX_POINTS
        })
    );
    assert_eq!(
        detect(&DetectorConfig::default(), &[0.0; 64], 0.0),
        Err(ProfileError::Spacing(0.0))
    );
    // Subnormal (the fuzz target's 8e−323 mm read a crack wider than the view) and absurd.
    for s in [8e-323, 1e-9, 1e9, f64::NAN, f64::INFINITY, -0.1] {
        assert!(matches!(
            detect(&DetectorConfig::default(), &[0.0; 64], s),
            Err(ProfileError::Spacing(_))
        ));
    }
}

/// Regressions of the property test, replayed by name: a step on the crack floor (texture)
/// once read as the far wall and used up the near wall, so the real far wall found no pair.
#[test]
fn a_step_on_the_floor_does_not_cut_the_crack_short() {
    for (seed, width_pts, position) in [
        (
            11186318866196434766u64,
            38.85752471733255,
            0.2367507398792356,
        ),
        (16639506959864837983, 55.058015651639074, 0.766217473115648),
    ] {
        let mut rng = Rng(seed);
        let s = Surface {
            corr_mm: 1.0,
            ..base(0.1)
        };
        let mut h = surface(&s, &mut rng);
        let width = width_pts * SPACING;
        let room = (s.n - 1) as f64 / 2.0 * SPACING - width / 2.0 - 2.0 * SPACING;
        let centre = -room + 2.0 * room * position;
        cut_crack(&mut h, SPACING, centre, width, 0.6);
        let loose = DetectorConfig {
            min_depth_sigma: 0.0,
            min_depth_mm: 0.0,
            ..GRADIENT
        };
        let d = detect(&GRADIENT, &h, SPACING).unwrap();
        let c = *d
            .crack()
            .unwrap_or_else(|| panic!("seed {seed}: {:?}", detect(&loose, &h, SPACING)));
        assert!(
            (c.offset_mm - centre).abs() <= SPACING,
            "seed {seed}: {c:?} vs {centre}"
        );
    }
}

/// Issue #16 (found by an independent peer): heights around 1e37 together with ±inf never
/// returned — a NaN step was neither flat nor a wall, and the walk did not move on. Every
/// such profile now returns, and whatever it returns is finite.
#[test]
fn huge_and_infinite_heights_return() {
    let n = 512;
    for pattern in 0..6u32 {
        let h: Vec<f32> = (0..n)
            .map(|i| match (i as u32 + pattern) % 7 {
                0 => f32::INFINITY,
                1 => f32::NEG_INFINITY,
                2 => 1e37,
                3 => -1e37,
                4 => 3e38,
                _ => (i as f32 * 0.37).sin() * 1e37,
            })
            .collect();
        match detect(&DetectorConfig::default(), &h, 75.0 / 511.0) {
            Ok(Detection::Crack(c)) => {
                assert!(c.offset_mm.is_finite() && c.confidence.is_finite(), "{c:?}")
            }
            Ok(Detection::NoCrack(_)) | Err(_) => {}
        }
    }
}

/// The van Herk window, the direct window and the coarse opening against brute force.
#[test]
fn windows_match_brute_force() {
    let mut rng = Rng(77);
    for _ in 0..300 {
        let n = 16 + (rng.uniform() * 600.0) as usize;
        let src: Vec<f32> = (0..n).map(|_| (rng.gauss() * 3.0) as f32).collect();
        let r = (rng.uniform() * n as f64 * 0.7) as usize;
        let brute = |i: usize, max: bool| {
            let (lo, hi) = (i.saturating_sub(r), (i + r).min(n - 1));
            let it = src[lo..=hi].iter().copied();
            if max {
                it.fold(f32::MIN, f32::max)
            } else {
                it.fold(f32::MAX, f32::min)
            }
        };
        let (mut f, mut b, mut out) = (vec![0f32; n], vec![0f32; n], vec![0f32; n]);
        super::window::<true>(&src, r, &mut f, &mut b, &mut out);
        for i in 0..n {
            assert_eq!(out[i], brute(i, true), "max n {n} r {r} i {i}");
        }
        super::window::<false>(&src, r, &mut f, &mut b, &mut out);
        for i in 0..n {
            assert_eq!(out[i], brute(i, false), "min n {n} r {r} i {i}");
        }
        let rs = 1 + (rng.uniform() * 4.0) as usize;
        let mut direct = vec![0f32; n];
        super::extreme::<true>(&src, rs, &mut direct);
        super::window::<true>(&src, rs, &mut f, &mut b, &mut out);
        assert_eq!(direct, out, "direct max n {n} r {rs}");
        super::extreme::<false>(&src, rs, &mut direct);
        super::window::<false>(&src, rs, &mut f, &mut b, &mut out);
        assert_eq!(direct, out, "direct min n {n} r {rs}");
    }
    // The one-pass 5-point window (the despiking's) on every short length and at the ends.
    for n in 5..40 {
        let src: Vec<f32> = (0..n).map(|_| (rng.gauss() * 3.0) as f32).collect();
        let (mut f, mut b, mut out, mut direct) =
            (vec![0f32; n], vec![0f32; n], vec![0f32; n], vec![0f32; n]);
        for max in [false, true] {
            if max {
                super::extreme::<true>(&src, 2, &mut direct);
                super::window::<true>(&src, 2, &mut f, &mut b, &mut out);
            } else {
                super::extreme::<false>(&src, 2, &mut direct);
                super::window::<false>(&src, 2, &mut f, &mut b, &mut out);
            }
            assert_eq!(direct, out, "5-point window, n {n}, max {max}");
        }
    }
    // The one-pass 9-point window, and the despiking's two dilations that it replaces: two
    // windows of reach r, each clipped to the profile, are one of reach 2r (issue #15).
    for n in 9..60 {
        let src: Vec<f32> = (0..n).map(|_| (rng.gauss() * 3.0) as f32).collect();
        let (mut f, mut b, mut out, mut direct) =
            (vec![0f32; n], vec![0f32; n], vec![0f32; n], vec![0f32; n]);
        let mut twice = vec![0f32; n];
        super::extreme::<true>(&src, 4, &mut direct);
        super::window::<true>(&src, 4, &mut f, &mut b, &mut out);
        assert_eq!(direct, out, "9-point window, n {n}");
        for r in 1..=4 {
            super::extreme::<true>(&src, r, &mut out);
            super::extreme::<true>(&out, r, &mut twice);
            super::extreme::<true>(&src, 2 * r, &mut direct);
            assert_eq!(twice, direct, "two dilations of reach {r}, n {n}");
            super::extreme::<false>(&src, r, &mut out);
            super::extreme::<false>(&out, r, &mut twice);
            super::extreme::<false>(&src, 2 * r, &mut direct);
            assert_eq!(twice, direct, "two erosions of reach {r}, n {n}");
        }
    }
}

/// The working arrays carry nothing from one profile to the next: a scratch full of NaN,
/// of huge values or of the last profile's work gives every method the answer a fresh one
/// gives, to the bit (issue #15: the pipeline keeps one instead of zeroing arrays a cycle).
#[test]
fn the_detectors_scratch_holds_nothing_over() {
    let mut rng = Rng(1515);
    let mut kept = Scratch::new();
    let mut cracks = 0;
    for k in 0..120 {
        let mut s = base(0.05 + 0.3 * rng.uniform());
        s.n = 16 + (rng.uniform() * 1000.0) as usize;
        s.tilt = 0.02 * (rng.uniform() - 0.5);
        let mut h = surface(&s, &mut rng);
        let half = 0.5 * (s.n - 1) as f64 * s.spacing;
        if k % 3 != 0 {
            let w = 0.5 + 8.0 * rng.uniform();
            cut_crack(
                &mut h,
                s.spacing,
                (rng.uniform() - 0.5) * (2.0 * half - w),
                w,
                1.0 + 4.0 * rng.uniform(),
            );
        }
        if k % 5 == 0 {
            h[s.n / 3] = f32::NAN;
            h[s.n / 2] -= 6.0;
        }
        let mut garbage = Scratch::new();
        let fill = if k % 2 == 0 { f32::NAN } else { 3.0e38 };
        garbage.h.fill(fill);
        let w = &mut garbage.work;
        for v in [
            &mut w.orig[..],
            &mut w.a[..],
            &mut w.o[..],
            &mut w.cum[..],
            &mut w.dec[..],
            &mut w.every4[..],
        ] {
            v.fill(fill);
        }
        for c in w.coarse.iter_mut() {
            c.fill(-fill);
        }
        for method in [Method::Groove, Method::Gradient, Method::Report] {
            let cfg = DetectorConfig {
                method,
                ..DetectorConfig::default()
            };
            let fresh = detect(&cfg, &h, s.spacing).unwrap();
            cracks += fresh.crack().is_some() as u32;
            let bits = |d: &Detection| {
                d.crack().map(|c| {
                    [
                        c.offset_mm,
                        c.width_mm,
                        c.depth_mm,
                        c.confidence,
                        c.score,
                        c.roughness_mm,
                    ]
                    .map(f64::to_bits)
                })
            };
            for scratch in [&mut garbage, &mut kept] {
                let again = detect_with(scratch, &cfg, &h, s.spacing).unwrap();
                assert_eq!(bits(&again), bits(&fresh), "profile {k}, {method:?}");
                assert_eq!(again.crack().is_some(), fresh.crack().is_some());
            }
        }
    }
    // Most of the 80 cracks, by each method: the readings compared are not all "none".
    assert!(cracks > 150, "{cracks} readings of 360");
}

/// A crack ≥ 3 spacings wide and 6–30 RMS roughnesses deep, with road beside it (the
/// notch's flank: two thirds of its width and a millimetre), on random rough AR(1) texture,
/// a cross slope up to 5 % and a bow a rut could give (±2·10⁻⁴ /mm²), with `spike_points =
/// 2` (the default of 4 takes cracks under 5 points for spikes): found, and where.
/// Measured over 4 000 cases (the rates are the assertions; the gradient detector, issue #2,
/// had every one within a spacing on steep walls — the groove detector places a wall at
/// half depth, where the floor's own texture moves it).
#[test]
fn six_roughness_cracks_are_found_and_placed() {
    let mut rng = Rng(0xAC5E_1992);
    let cfg = DetectorConfig {
        spike_points: 2,
        ..DetectorConfig::default()
    };
    let (mut found, mut within_spacing, mut within_tolerance) = (0, 0, 0);
    let cases = 4000;
    for _ in 0..cases {
        let sigma = 0.1 + 0.4 * rng.uniform();
        let s = Surface {
            corr_mm: 1.0 + 4.0 * rng.uniform(),
            tilt: 0.1 * (rng.uniform() - 0.5),
            curve: 0.0004 * (rng.uniform() - 0.5),
            ..base(sigma)
        };
        let mut h = surface(&s, &mut rng);
        let width = SPACING * (3.0 + 97.0 * rng.uniform());
        let half_fov = (s.n - 1) as f64 / 2.0 * SPACING;
        let room = half_fov - width / 2.0 - (2.0 * width / 3.0 + 1.0);
        let centre = room * (2.0 * rng.uniform() - 1.0);
        cut_crack(
            &mut h,
            SPACING,
            centre,
            width,
            (6.0 + 24.0 * rng.uniform()) * sigma,
        );
        if let Some(c) = detect(&cfg, &h, SPACING).unwrap().crack() {
            found += 1;
            let err = (c.offset_mm - centre).abs();
            within_spacing += (err <= SPACING) as usize;
            within_tolerance += (err <= (0.5 * width).max(1.5)) as usize;
        }
    }
    eprintln!(
        "found {found}, within a spacing {within_spacing}, within max(w/2, 1.5 mm) {within_tolerance} of {cases}"
    );
    // Measured: 3 998, 3 989 and 3 997 of 4 000.
    assert!(found >= 3990, "found {found} of {cases}");
    assert!(
        within_tolerance >= 3985,
        "{within_tolerance} of {cases} placed"
    );
    assert!(
        within_spacing >= 3960,
        "{within_spacing} of {cases} within a spacing"
    );
}

/// Any heights at all — NaN, ±inf, 1e37, subnormals, huge spans — with every method: the
/// detector returns (its work does not depend on the values), and what it returns is finite.
#[test]
fn any_input_returns_finite_readings() {
    let specials = [
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        1e37,
        -1e37,
        3e38,
        -3e38,
        1e-40,
        0.0,
        -0.0,
        9999.0,
        -9999.0,
        1e4,
        -1e4,
    ];
    proptest!(ProptestConfig { cases: 3000, rng_seed: proptest::test_runner::RngSeed::Fixed(0x16), ..ProptestConfig::default() },
        |(len in MIN_POINTS..=MAX_POINTS,
          picks in proptest::collection::vec((0usize..40, -50.0f32..50.0), MAX_POINTS),
          method in 0u8..3,
          fold in 0usize..3,
          spacing in 0.01f64..2.0)| {
        let h: Vec<f32> = picks[..len]
            .iter()
            .map(|&(k, v)| if k < specials.len() { specials[k] } else { v })
            .collect();
        let cfg = DetectorConfig {
            method: [Method::Groove, Method::Gradient, Method::Report][method as usize],
            fold: [1, 2, 4][fold],
            ..DetectorConfig::default()
        };
        match detect(&cfg, &h, spacing) {
            Ok(Detection::Crack(c)) => prop_assert!(
                c.offset_mm.is_finite() && c.width_mm.is_finite() && c.depth_mm.is_finite()
                    && c.confidence.is_finite() && c.score.is_finite() && c.roughness_mm.is_finite()
                    && (0.0..=1.0).contains(&c.confidence),
                "{c:?}"
            ),
            Ok(Detection::NoCrack(_)) => {}
            Err(e) => prop_assert!(false, "a valid call failed: {e}"),
        }
    });
}

/// Every parameter is checked: NaN, zero or negative where that makes no sense is an error
/// that names the key (issue #16: `edge_factor` 0, −1 or NaN was accepted silently and
/// `min_depth_sigma = NaN` gave confidence NaN).
#[test]
fn bad_parameters_are_named_errors() {
    let h = vec![0f32; 512];
    for (cfg, key) in [
        (
            DetectorConfig {
                edge_factor: 0.0,
                ..DetectorConfig::default()
            },
            "edge_factor",
        ),
        (
            DetectorConfig {
                edge_factor: -1.0,
                ..DetectorConfig::default()
            },
            "edge_factor",
        ),
        (
            DetectorConfig {
                edge_factor: f64::NAN,
                ..DetectorConfig::default()
            },
            "edge_factor",
        ),
        (
            DetectorConfig {
                min_depth_sigma: f64::NAN,
                ..DetectorConfig::default()
            },
            "min_depth_sigma",
        ),
        (
            DetectorConfig {
                min_score: -1.0,
                ..DetectorConfig::default()
            },
            "min_score",
        ),
        (
            DetectorConfig {
                max_width_mm: 0.1,
                min_width_mm: 0.2,
                ..DetectorConfig::default()
            },
            "max_width_mm",
        ),
        (
            DetectorConfig {
                spike_points: 9,
                ..DetectorConfig::default()
            },
            "spike_points",
        ),
        (
            DetectorConfig {
                fold: 3,
                ..DetectorConfig::default()
            },
            "fold",
        ),
        (
            DetectorConfig {
                fold: 0,
                ..DetectorConfig::default()
            },
            "fold",
        ),
    ] {
        match detect(&cfg, &h, SPACING) {
            Err(ProfileError::Config { key: k, .. }) => assert_eq!(k, key),
            other => panic!("{key}: {other:?}"),
        }
    }
}

/// Issue #16's outliers: two neighbouring points 4.5 and 5.5 mm down gave a crack 0.29 mm
/// wide with confidence 0.96, and a −5 mm point beside a dropped one confidence 1.0. Both are
/// spikes to the groove detector, on any texture the suite makes, at any place.
#[test]
fn adjacent_outliers_are_not_cracks() {
    let mut rng = Rng(16);
    let mut confident = 0;
    for trial in 0..500 {
        let mut h = surface(
            &Surface {
                corr_mm: 1.0 + 4.0 * rng.uniform(),
                ..base(0.05 + 0.35 * rng.uniform())
            },
            &mut rng,
        );
        let i = 10 + (rng.uniform() * 490.0) as usize;
        if trial % 2 == 0 {
            h[i] -= 4.5;
            h[i + 1] -= 5.5;
        } else {
            h[i] -= 5.0;
            h[i + 1] = f32::NAN;
        }
        if let Some(c) = detect(&DetectorConfig::default(), &h, SPACING)
            .unwrap()
            .crack()
        {
            confident += (c.confidence >= 0.5
                && (c.offset_mm - (i as f64 - 255.5) * SPACING).abs() < 1.0)
                as usize;
        }
    }
    assert_eq!(
        confident, 0,
        "{confident} of 500 outlier pairs read as confident cracks"
    );
}

/// The two methods on issue #2's AR(1) surfaces (rough at every scale, steep-walled cracks
/// 4 RMS deep; realistic tilt and bow): `cargo test --release -p acsm-core
/// ar1_surfaces_both_methods -- --ignored --nocapture` prints the rates of `docs/results.md`.
#[test]
#[ignore]
fn ar1_surfaces_both_methods() {
    for (name, cfg) in [
        (
            "groove",
            DetectorConfig {
                spike_points: 2,
                ..DetectorConfig::default()
            },
        ),
        ("gradient", GRADIENT),
    ] {
        let mut rng = Rng(99);
        let (mut missed, mut false_cracks) = (0, 0);
        for _ in 0..10_000 {
            let sigma = 0.1 + 0.4 * rng.uniform();
            let s = Surface {
                corr_mm: 1.0 + 4.0 * rng.uniform(),
                tilt: 0.1 * (rng.uniform() - 0.5),
                curve: 0.0004 * (rng.uniform() - 0.5),
                ..base(sigma)
            };
            let flat = surface(&s, &mut rng);
            false_cracks += detect(&cfg, &flat, SPACING).unwrap().crack().is_some() as usize;
            let mut h = surface(&s, &mut rng);
            let width = SPACING * (3.0 + 97.0 * rng.uniform());
            let room = (s.n - 1) as f64 / 2.0 * SPACING - width / 2.0 - (2.0 * width / 3.0 + 1.0);
            let centre = room * (2.0 * rng.uniform() - 1.0);
            cut_crack(&mut h, SPACING, centre, width, 4.0 * sigma);
            match detect(&cfg, &h, SPACING).unwrap().crack() {
                Some(c) if (c.offset_mm - centre).abs() <= (0.5 * width).max(1.5) => {}
                _ => missed += 1,
            }
        }
        eprintln!(
            "{name}: {missed} of 10 000 four-RMS cracks missed, {false_cracks} of 10 000 crack-free profiles false"
        );
    }
}

/// A crack the end of the field of view cuts (30–70 % of its width in view, at either end,
/// as at a sharp turn: seen over the serial rig at turn45's corner, where a texture valley
/// at −4 mm was read while the crack lay at +34 mm) is read on its side, within half its
/// width of its centre — and, where the view holds only road, nothing is read at the ends.
#[test]
fn a_crack_cut_by_the_view_is_read_at_its_end() {
    let mut rng = Rng(31);
    let (mut found, mut wrong, cases) = (0, 0, 400);
    let half = 0.5 * 511.0 * SPACING;
    for k in 0..cases {
        let sigma = 0.05 + 0.25 * rng.uniform();
        let width = 4.0 + 8.0 * rng.uniform();
        let depth = 3.0 + 7.0 * rng.uniform();
        let in_view = 0.3 + 0.4 * rng.uniform();
        let side = if k % 2 == 0 { 1.0 } else { -1.0 };
        let centre = side * (half + (0.5 - in_view) * width);
        let mut h = surface(&base(sigma), &mut rng);
        cut_crack(&mut h, SPACING, centre, width, depth);
        match detect(&DetectorConfig::default(), &h, SPACING)
            .unwrap()
            .crack()
        {
            Some(c) if (c.offset_mm - centre).abs() <= 0.5 * width => found += 1,
            Some(c) => {
                eprintln!("crack at {centre:.1} mm ({width:.1} wide): read {c:?}");
                wrong += 1;
            }
            None => eprintln!("crack at {centre:.1} mm ({width:.1} wide, {depth:.1} deep): none"),
        }
    }
    eprintln!("{found} of {cases} found, {wrong} read elsewhere");
    assert!(found >= cases * 95 / 100, "{found} of {cases}");
    assert!(wrong <= cases / 100, "{wrong} read elsewhere");
}

/// A coarse surface written here, not by the emulator: rounded stones 5–12 mm wide and
/// 1.5–4 mm high on a flat binder, gaps of 1–15 mm between them, 0.05 mm sensor noise, and a
/// roll of up to ±1°. Its gaps are notches as deep as a crack's walls are high.
fn stones_on_binder(rng: &mut Rng) -> Vec<f32> {
    stones_rolled(rng, 1.0)
}

/// Stones on a binder, the road rolled by up to `max_roll_deg`.
fn stones_rolled(rng: &mut Rng, max_roll_deg: f64) -> Vec<f32> {
    let n = 512;
    let roll = (2.0 * rng.uniform() - 1.0) * max_roll_deg.to_radians().tan();
    let mut h = vec![0f64; n];
    let x = |i: usize| (i as f64 - (n - 1) as f64 / 2.0) * SPACING;
    let mut at = -40.0 + 10.0 * rng.uniform();
    while at < 40.0 {
        let (w, top) = (5.0 + 7.0 * rng.uniform(), 1.5 + 2.5 * rng.uniform());
        for (i, v) in h.iter_mut().enumerate() {
            let u = (x(i) - at - 0.5 * w) / (0.5 * w);
            if u.abs() < 1.0 {
                *v = v.max(top * (1.0 - u * u).sqrt());
            }
        }
        at += w + 1.0 + 14.0 * rng.uniform();
    }
    h.iter()
        .enumerate()
        .map(|(i, &v)| (v + roll * x(i) + 0.05 * rng.gauss()) as f32)
        .collect()
}

/// Issue #16's coarse textures: a gap between two stones reaches only the binder, which the
/// texture shows elsewhere; a crack is cut below it. With the floor test (default) almost no
/// crack-free profile reads a crack, without it (`min_floor_margin = 0`) many do (0 and 43
/// of 400); of cracks cut 2.5–6 mm below the binder, 3–12 mm wide, V or box, 299 of 400 are
/// found, 183 without the test (the notches it lets read below `min_score`).
#[test]
fn gaps_between_stones_are_not_cracks_but_cracks_below_the_binder_are() {
    let mut rng = Rng(0x57_0E5);
    let off = DetectorConfig {
        min_floor_margin: 0.0,
        ..DetectorConfig::default()
    };
    let (mut with, mut without) = (0, 0);
    let cases = 400;
    for _ in 0..cases {
        let h = stones_on_binder(&mut rng);
        with += detect(&DetectorConfig::default(), &h, SPACING)
            .unwrap()
            .crack()
            .is_some() as usize;
        without += detect(&off, &h, SPACING).unwrap().crack().is_some() as usize;
    }
    eprintln!(
        "crack-free stones: {with} of {cases} read a crack, {without} without the floor test"
    );
    assert!(with * 100 <= cases, "{with} of {cases} false cracks");
    assert!(
        without >= 5 * with.max(2),
        "the test is no test: {without} without it"
    );

    let (mut found, mut found_off) = (0, 0);
    for k in 0..cases {
        let mut h = stones_on_binder(&mut rng);
        let (w, d) = (3.0 + 9.0 * rng.uniform(), 2.5 + 3.5 * rng.uniform());
        let centre = (2.0 * rng.uniform() - 1.0) * (30.0 - w);
        let n = h.len();
        for (i, v) in h.iter_mut().enumerate() {
            let u = ((i as f64 - (n - 1) as f64 / 2.0) * SPACING - centre) / (0.5 * w);
            if u.abs() < 1.0 {
                // Cut from the binder's level down, whatever stood there.
                let floor = if k % 2 == 0 { -d * (1.0 - u.abs()) } else { -d };
                *v = (*v).min(floor as f32 + 0.05 * rng.gauss() as f32);
            }
        }
        if let Some(c) = detect(&DetectorConfig::default(), &h, SPACING)
            .unwrap()
            .crack()
        {
            found += ((c.offset_mm - centre).abs() <= (0.5 * w).max(1.5)) as usize;
        }
        if let Some(c) = detect(&off, &h, SPACING).unwrap().crack() {
            found_off += ((c.offset_mm - centre).abs() <= (0.5 * w).max(1.5)) as usize;
        }
    }
    eprintln!(
        "cracks below the binder: {found} of {cases} found, {found_off} without the floor test"
    );
    // The floor test and the deep notches it admits find this texture's cracks: most of
    // them, and a fifth of the cases more than without the test, where the stones' gaps
    // compete with them. On a binder floor the notches scoring down to a fifth of
    // `min_score` are read when cut below it: 321 of 400 (305 without them; 299 and 183
    // before session 15 left smooth stretches out of the background's spread).
    assert!(
        found * 100 >= cases * 79 && found >= found_off + cases / 5,
        "{found} of {cases} cracks found, {found_off} without the floor test"
    );
}

/// Issue #16: a binder floor — several gaps whose deepest points lie at one level — is what
/// stones on a binder show and a dense texture's valleys, at random depths, do not: of 400
/// profiles of each (levelled: the detector takes the frame the road lay in and the one its
/// tilt levels), more than half of the stones (230: five or so stones in the view leave
/// few gaps, and the test asks for four) and at most 2 % of the dense textures (AR(1), RMS
/// 0.2–0.4 mm, correlation 2–8 mm, the families' dense-graded range; none) have one.
#[test]
fn a_binder_floor_is_told_from_a_dense_texture() {
    let mut rng = Rng(0xB1DE);
    let mut scratch = [0f32; MAX_POINTS + 1];
    let zero = [0f32; 512];
    let binder = |h: &[f32], scratch: &mut [f32]| {
        let q: Vec<f32> = h.iter().map(|v| -v).collect();
        binder_floor(&q, &zero, [0..q.len(), 0..0], 0.0, scratch, 1)
    };
    let cases = 400;
    let stones = (0..cases)
        .filter(|_| binder(&stones_rolled(&mut rng, 0.0), &mut scratch))
        .count();
    let dense = (0..cases)
        .filter(|_| {
            let s = Surface {
                corr_mm: 2.0 + 6.0 * rng.uniform(),
                ..base(0.2 + 0.2 * rng.uniform())
            };
            binder(&surface(&s, &mut rng), &mut scratch)
        })
        .count();
    eprintln!("binder floors: stones {stones} of {cases}, dense texture {dense} of {cases}");
    assert!(stones * 2 > cases, "{stones} of {cases} stones");
    assert!(dense * 50 <= cases, "{dense} of {cases} dense textures");
}

/// A crack between a pothole's edge and the end of the view, on the high side: the floor
/// test does not judge it from the low road beyond the step (judged so, 63 of these 100
/// are found against 90 without the test, and 9 of 400 `pothole-step` profiles were lost).
#[test]
fn a_crack_between_a_pothole_edge_and_the_end_of_the_view_is_found() {
    let mut rng = Rng(0xB07);
    let off = DetectorConfig {
        min_floor_margin: 0.0,
        ..DetectorConfig::default()
    };
    let (mut found, mut found_off) = (0, 0);
    for _ in 0..100 {
        let mut h = surface(&base(0.2 + 0.2 * rng.uniform()), &mut rng);
        let step_at = 15.0 + 5.0 * rng.uniform();
        let drop = 5.0 + 5.0 * rng.uniform();
        let n = h.len();
        for (i, v) in h.iter_mut().enumerate() {
            if (i as f64 - (n - 1) as f64 / 2.0) * SPACING < step_at {
                *v -= drop as f32;
            }
        }
        let (w, d) = (3.0 + 5.0 * rng.uniform(), 2.0 + 4.0 * rng.uniform());
        let centre = 0.5 * (step_at + 37.5);
        cut_crack(&mut h, SPACING, centre, w.min(37.5 - step_at - 6.0), d);
        if let Some(c) = detect(&DetectorConfig::default(), &h, SPACING)
            .unwrap()
            .crack()
        {
            found += ((c.offset_mm - centre).abs() <= 1.5_f64.max(0.5 * w)) as usize;
        }
        if let Some(c) = detect(&off, &h, SPACING).unwrap().crack() {
            found_off += ((c.offset_mm - centre).abs() <= 1.5_f64.max(0.5 * w)) as usize;
        }
    }
    eprintln!("beside a pothole's edge: {found} of 100, {found_off} without the floor test");
    assert!(
        found + 1 >= found_off,
        "{found} of 100 cracks beside a pothole's edge found, {found_off} without the floor test"
    );
}

/// Every point of `h` (512 over 75 mm) past `at_mm` on `side` (±1) raised by `by_mm`: a
/// pothole's rim, a fault.
fn raise_beyond(h: &mut [f32], at_mm: f64, side: f64, by_mm: f64) {
    for (i, v) in h.iter_mut().enumerate() {
        if ((i as f64 - 255.5) * SPACING - at_mm) * side > 0.0 {
            *v += by_mm as f32;
        }
    }
}

/// The road's roughness beside a crack is measured on the crack's side of a pothole's
/// edge: a line fitted through the edge measures the edge (session 27: 3–8 times the
/// texture's RMS beside a 5–10 mm step, and cracks fell to `min_depth_rms`). AR(1) texture
/// (RMS 0.2–0.4 mm), a crack 3–10 mm wide and 4–8 RMS deep on a pothole's floor, its rim
/// 5–10 mm high 2–8 mm past the crack's wall on either side: 174 of 200 read and 81 of
/// them rougher than 2 RMS with the line through the edge, 196 and 1 now.
#[test]
fn the_roughness_beside_a_crack_is_measured_on_its_side_of_a_step() {
    let mut rng = Rng(0x57E9);
    let cfg = DetectorConfig::default();
    let (mut found, mut rough, cases) = (0, 0, 200);
    for _ in 0..cases {
        let sigma = 0.2 + 0.2 * rng.uniform();
        let mut h = surface(&base(sigma), &mut rng);
        let (w, d) = (
            3.0 + 7.0 * rng.uniform(),
            sigma * (4.0 + 4.0 * rng.uniform()),
        );
        let centre = -15.0 + 30.0 * rng.uniform();
        let side = if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
        let step_at = centre + side * (0.5 * w + 2.0 + 6.0 * rng.uniform());
        raise_beyond(&mut h, step_at, side, 5.0 + 5.0 * rng.uniform());
        cut_crack(&mut h, SPACING, centre, w, d);
        if let Some(c) = detect(&cfg, &h, SPACING).unwrap().crack() {
            if (c.offset_mm - centre).abs() <= 1.5_f64.max(0.5 * w) {
                found += 1;
                rough += (c.roughness_mm > 2.0 * sigma) as usize;
            }
        }
    }
    eprintln!("beside a step: {found} of {cases} read, {rough} of them rougher than 2 RMS");
    assert!(
        found * 100 >= cases * 97,
        "{found} of {cases} cracks beside a step read"
    );
    assert!(
        rough * 50 <= found,
        "{rough} of {found} read the step as roughness"
    );
}

/// A crack has two walls (`LOW_WALL_SHARE`): a valley whose floor runs out into a road
/// lower than the one it fell from — one wall and a ramp — is no crack, and a faulted crack,
/// its far side down by up to half its depth, still is. AR(1) texture (RMS 0.1–0.2 mm), a
/// box 4–10 mm wide and 1–3 mm deep; beyond it the road lies lower by 80–90 % of the depth
/// (one wall) or by 0–50 % (faulted): without the rule 83 of 200 one-walled valleys read,
/// with it 14; the faulted cracks 197 of 200 either way.
#[test]
fn a_valley_with_one_wall_is_no_crack_but_a_faulted_crack_is() {
    let mut rng = Rng(0xFA17);
    let cfg = DetectorConfig::default();
    let (mut one_walled, mut faulted, cases) = (0, 0, 200);
    for k in 0..2 * cases {
        let sigma = 0.1 + 0.1 * rng.uniform();
        let mut h = surface(&base(sigma), &mut rng);
        let (w, d) = (4.0 + 6.0 * rng.uniform(), 1.0 + 2.0 * rng.uniform());
        let centre = -15.0 + 30.0 * rng.uniform();
        let side = if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
        let one_wall = k % 2 == 0;
        let drop = d * if one_wall {
            0.8 + 0.1 * rng.uniform()
        } else {
            0.5 * rng.uniform()
        };
        raise_beyond(&mut h, centre + side * 0.5 * w, side, -drop);
        cut_crack(&mut h, SPACING, centre, w, d);
        let read = detect(&cfg, &h, SPACING)
            .unwrap()
            .crack()
            .is_some_and(|c| (c.offset_mm - centre).abs() <= 1.5_f64.max(0.5 * w));
        if one_wall {
            one_walled += read as usize;
        } else {
            faulted += read as usize;
        }
    }
    eprintln!("of {cases}: one wall {one_walled} read, faulted {faulted} read");
    assert!(
        one_walled * 10 <= cases,
        "{one_walled} of {cases} one-walled valleys read"
    );
    assert!(
        faulted * 100 >= cases * 97,
        "{faulted} of {cases} faulted cracks read"
    );
}

/// What a laser-line head's camera, `camera_deg` off the laser in the line's plane and
/// looking from +x, does not see of `h`: a point with a higher one beyond it above the ray
/// from it to the camera (a ray cast on the sensor's points). Those are dropped (NaN).
fn shadowed(h: &mut [f32], camera_deg: f64) {
    let rise = (SPACING / camera_deg.to_radians().tan()) as f32;
    // The highest ray from beyond, carried back a point at a time.
    let mut ray = f32::NEG_INFINITY;
    let mut hidden = vec![false; h.len()];
    for i in (0..h.len()).rev() {
        ray -= rise;
        hidden[i] = h[i] < ray;
        ray = ray.max(h[i]);
    }
    for (v, &dark) in h.iter_mut().zip(&hidden) {
        if dark {
            *v = f32::NAN;
        }
    }
}

/// The first look alone: the dropped points bridged by lines, as before the shadow's second
/// look ([`detect_with`]).
fn first_look(h: &[f32]) -> Detection {
    let cfg = DetectorConfig::default();
    let mut scratch = Scratch::new();
    let Scratch { h: h_all, work } = &mut scratch;
    bridge(h, &mut h_all[..h.len()], Bridge::Line, 0.0);
    groove_method(h_all, work, &cfg, h, SPACING, Bridge::Line)
}

/// A hairline crack (a V 1–2 mm wide, 3–10 mm deep) in AR(1) texture (RMS 0.2–0.4 mm) seen
/// by a camera 30° off the laser is mostly shadow: its floor and the wall beyond are dropped,
/// and the line bridged across them leaves a dip a few tenths deep. Held at the floor's
/// level, the shadow is the crack (issue #16, session 28): 84 of 200 read by the first look,
/// 157 with the second (140 with [`SHADOW_SLOPE`] 1, 159 if every dropped run of 2 or more
/// were taken for a shadow). And a crack-free texture with dark runs (2–12 points, 1 in 60
/// of its points starts one) reads no more false cracks for it: 1 of 200 either way (4 if
/// every run were a shadow, 2 at a slope of 0.3 — a dark run's ends differ by the texture's
/// few tenths, however long it is).
#[test]
fn a_hairline_crack_in_its_wall_s_shadow_is_read() {
    let mut rng = Rng(0x4A1E);
    let cfg = DetectorConfig::default();
    let (mut before, mut after, cases) = (0, 0, 200);
    for _ in 0..cases {
        let sigma = 0.2 + 0.2 * rng.uniform();
        let mut h = surface(&base(sigma), &mut rng);
        let (w, d) = (1.0 + rng.uniform(), 3.0 + 7.0 * rng.uniform());
        let centre = -25.0 + 50.0 * rng.uniform();
        cut_v(&mut h, centre, w, d);
        shadowed(&mut h, 30.0);
        let hit = |d: Detection| {
            d.crack()
                .is_some_and(|c| (c.offset_mm - centre).abs() <= 1.5_f64.max(0.5 * w))
        };
        before += hit(first_look(&h)) as usize;
        after += hit(detect(&cfg, &h, SPACING).unwrap()) as usize;
    }
    let (mut false_before, mut false_after) = (0, 0);
    for _ in 0..cases {
        let sigma = 0.2 + 0.2 * rng.uniform();
        let mut h = surface(&base(sigma), &mut rng);
        let mut i = 0;
        while i < h.len() {
            if rng.uniform() < 1.0 / 60.0 {
                let run = 2 + (11.0 * rng.uniform()) as usize;
                h[i..(i + run).min(512)].fill(f32::NAN);
                i += run;
            }
            i += 1;
        }
        false_before += first_look(&h).crack().is_some() as usize;
        false_after += detect(&cfg, &h, SPACING).unwrap().crack().is_some() as usize;
    }
    eprintln!(
        "hairline cracks in shadow: {before} → {after} of {cases} read; \
         dark runs, no crack: {false_before} → {false_after} false"
    );
    assert!(
        after * 100 >= cases * 65,
        "{after} of {cases} hairline cracks read"
    );
    assert!(
        after >= before + cases / 4,
        "{before} → {after}: the shadow's look adds little"
    );
    assert!(
        false_after <= false_before,
        "dark runs: {false_before} → {false_after} false"
    );
}

/// The second look reads only a shadow: a reading is on one if a run of 2 or more dropped
/// points whose ends differ by half their distance lies within its span and half a
/// millimetre beside it — not a single dropped point, not a run whose ends are level, not a
/// shadow a millimetre away.
#[test]
fn a_second_look_s_reading_lies_on_a_shadow() {
    let rise = shadow_rise(SPACING);
    let mut h = vec![0f32; 512];
    let at = |mm: f64| (mm / SPACING + 255.5).round() as usize;
    // A shadow 4 points long at +10 mm (its ends 1 mm apart), a level dark run at −10 mm
    // and a single dropped point beside a 1 mm drop at 0.
    let s = at(10.0);
    h[s..s + 4].fill(f32::NAN);
    h[s + 4] = -1.0;
    let d = at(-10.0);
    h[d..d + 4].fill(f32::NAN);
    h[at(0.0)] = f32::NAN;
    h[at(0.0) + 1] = -1.0;
    let reading = |offset_mm: f64, width_mm: f64| CrackReading {
        offset_mm,
        width_mm,
        depth_mm: 1.0,
        confidence: 0.9,
        score: 5.0,
        roughness_mm: 0.1,
    };
    let run_mm = 4.0 * SPACING;
    assert!(on_a_shadow(
        &h,
        SPACING,
        rise,
        &reading(10.0 + 0.5 * run_mm, 1.0)
    ));
    assert!(on_a_shadow(&h, SPACING, rise, &reading(10.0 - 0.9, 1.0)));
    assert!(!on_a_shadow(&h, SPACING, rise, &reading(10.0 - 1.5, 1.0)));
    assert!(!on_a_shadow(
        &h,
        SPACING,
        rise,
        &reading(-10.0 + 0.5 * run_mm, 1.0)
    ));
    assert!(!on_a_shadow(&h, SPACING, rise, &reading(0.0, 1.0)));
}

/// On a quantised sensor a valley one quantum deep may be none (`QUANTUM_DEPTH`): AR(1)
/// texture (RMS 0.2–0.4 mm, correlation 2–8 mm) quantised at 0.1–0.4 mm reads fewer false
/// cracks than the same heights dithered off the grid by a micrometre (which the detector
/// cannot tell from an unquantised sensor's), and a crack on it — a box 3–15 mm wide and at
/// least 3 RMS and 1 mm deep — is read as often. (300 roads: 16 false dithered, 7 on the
/// grid; 200 cracks: 188 read either way.)
#[test]
fn a_valley_one_quantum_deep_is_no_crack() {
    let mut rng = Rng(0x0A47);
    let cfg = DetectorConfig::default();
    let quantised = |rng: &mut Rng, crack: bool| {
        let sigma = 0.2 + 0.2 * rng.uniform();
        let mut s = base(sigma);
        s.corr_mm = 2.0 + 6.0 * rng.uniform();
        let mut h = surface(&s, rng);
        let (centre, w) = (-25.0 + 50.0 * rng.uniform(), 3.0 + 12.0 * rng.uniform());
        if crack {
            cut_crack(
                &mut h,
                SPACING,
                centre,
                w,
                (3.0 * sigma).max(1.0) * (1.0 + rng.uniform()),
            );
        }
        let q = (0.1 + 0.3 * rng.uniform()) as f32;
        for v in h.iter_mut() {
            *v = (*v / q).round() * q;
        }
        let dithered: Vec<f32> = h.iter().map(|&v| v + 1e-3 * rng.uniform() as f32).collect();
        (h, dithered, centre, w)
    };
    let (mut false_on_grid, mut false_dithered) = (0, 0);
    for _ in 0..300 {
        let (h, d, _, _) = quantised(&mut rng, false);
        assert!(quantum_of(&h) > 0.0 && quantum_of(&d) == 0.0);
        false_on_grid += detect(&cfg, &h, SPACING).unwrap().crack().is_some() as usize;
        false_dithered += detect(&cfg, &d, SPACING).unwrap().crack().is_some() as usize;
    }
    let (mut read_on_grid, mut read_dithered) = (0, 0);
    for _ in 0..200 {
        let (h, d, centre, w) = quantised(&mut rng, true);
        let hit = |x: &[f32]| {
            detect(&cfg, x, SPACING)
                .unwrap()
                .crack()
                .is_some_and(|c| (c.offset_mm - centre).abs() <= 1.5_f64.max(0.5 * w))
                as usize
        };
        read_on_grid += hit(&h);
        read_dithered += hit(&d);
    }
    eprintln!(
        "quantised roads: {false_dithered} → {false_on_grid} false of 300; cracks \
         {read_dithered} → {read_on_grid} of 200"
    );
    assert!(
        false_on_grid * 2 <= false_dithered,
        "{false_dithered} → {false_on_grid} false"
    );
    assert!(
        read_on_grid + 2 >= read_dithered,
        "{read_dithered} → {read_on_grid} cracks"
    );
}

/// Issue #16, the sealed crack: the background's sample leaves out the blocks of a band
/// smoother than the texture around it, and only those; a smooth road with a crack (nothing
/// smoother than its median block) and a profile of fewer than three blocks are taken whole.
#[test]
fn a_smooth_band_is_left_out_of_the_background_and_nothing_else() {
    let mut rng = Rng(16);
    let texture = surface(
        &Surface {
            corr_mm: 0.5,
            ..base(0.3)
        },
        &mut rng,
    );
    let mut out = [0f32; MAX_POINTS / 4];
    let zeros = [0f32; 512];
    // The texture alone: every 4th point.
    assert_eq!(
        sample_off_smooth(&texture, &zeros, &texture, &mut out, 1, 0.3).0,
        128
    );
    assert!(
        out[..128]
            .iter()
            .zip(texture.iter().step_by(4))
            .all(|(a, b)| a == b)
    );
    // A band over points 150..330: blocks 5..=9 lie wholly in it (160..320); the blocks it
    // only enters keep their texture's spread and stay.
    let mut banded = texture.clone();
    for (i, v) in banded.iter_mut().enumerate().take(330).skip(150) {
        *v = 0.4 + 0.001 * (i % 3) as f32;
    }
    let m = sample_off_smooth(&banded, &zeros, &banded, &mut out, 1, 0.3).0;
    assert_eq!(m, 128 - 5 * 8);
    let kept: Vec<f32> = (0..128)
        .filter(|&k| !(40..80).contains(&k))
        .map(|k| banded[4 * k])
        .collect();
    assert_eq!(&out[..m], &kept[..]);
    // A smooth road (a quantised flat line) with a crack: nothing is left out.
    let mut road = vec![0f32; 512];
    cut_crack(&mut road, SPACING, 5.0, 6.0, 3.0);
    assert_eq!(
        sample_off_smooth(&road, &zeros, &road, &mut out, 1, 0.3).0,
        128
    );
    // Two blocks: too few to tell smooth from usual.
    assert_eq!(
        sample_off_smooth(
            &banded[150..214],
            &zeros[150..214],
            &banded[150..214],
            &mut out,
            1,
            0.3
        )
        .0,
        16
    );
}

/// Issue #16, session 26: a flush seal's band — sealant levelled with the road's mean, as
/// still as the sensor's noise — is no road for the floor test. Counted as road, its points
/// at the mean thinned the road's deepest 5 % and narrowed its spread until the texture's
/// own valleys beside it cleared the floor. The same AR(1) textures (correlation 2–8 mm,
/// RMS 0.2–0.4 mm) with and without a band 20–30 mm wide over a fifth to three fifths of the
/// view: 22 false cracks of 400 with it, 30 while the band was road (8 without it, 3 since
/// the widest notch's spread is grown from the level below's, session 30 — the band's 22
/// the same); a calm patch of texture is no band, nor a flat binder.
#[test]
fn a_flush_seal_is_no_road_for_the_floor_test() {
    let mut rng = Rng(2026);
    let cfg = DetectorConfig::default();
    let (mut plain, mut banded, cases) = (0, 0, 400);
    for _ in 0..cases {
        let texture = surface(
            &Surface {
                corr_mm: 2.0 + 6.0 * rng.uniform(),
                noise: 0.02 + 0.03 * rng.uniform(),
                ..base(0.2 + 0.2 * rng.uniform())
            },
            &mut rng,
        );
        let width = 20.0 + 10.0 * rng.uniform();
        let from = -37.5 + 15.0 + (45.0 - width) * rng.uniform();
        let mut sealed = texture.clone();
        for (i, v) in sealed.iter_mut().enumerate() {
            let x = (i as f64 - 255.5) * SPACING;
            if x >= from && x < from + width {
                *v *= 0.1;
            }
        }
        plain += detect(&cfg, &texture, SPACING).unwrap().crack().is_some() as usize;
        banded += detect(&cfg, &sealed, SPACING).unwrap().crack().is_some() as usize;
    }
    eprintln!("false cracks of {cases}: {plain} on the textures, {banded} with a flush band");
    assert!(
        banded <= 25 && plain <= 10,
        "{banded} false cracks of {cases} with a flush band, {plain} without"
    );
    // The band's blocks are found, and no calm block of the plain texture.
    let mut rng = Rng(7);
    let texture = surface(&base(0.3), &mut rng);
    let mut sealed = texture.clone();
    for v in &mut sealed[160..320] {
        *v *= 0.02;
    }
    let zeros = [0f32; 512];
    let mut out = [0f32; MAX_POINTS / 4];
    let depression = |h: &[f32]| h.iter().map(|v| -v).collect::<Vec<f32>>();
    let (q, p) = (depression(&sealed), depression(&texture));
    assert_eq!(
        sample_off_smooth(&q, &zeros, &q, &mut out, 1, 0.3).2,
        0b11111 << 5
    );
    assert_eq!(sample_off_smooth(&p, &zeros, &p, &mut out, 1, 0.3).2, 0);
    // A flat binder beside rounded stones 3 mm high is smooth and still too, but it lies at
    // the road's floor, not its mean: it stays road, and the gap between two stones, whose
    // floor is that binder, is no crack (as `tests/python/test_detector.py` has it).
    let mut gaps = 0;
    for seed in 0..50 {
        let mut rng = Rng(seed);
        let stones: Vec<f32> = (0..512)
            .map(|i| {
                let x = (i as f64 - 255.5) * SPACING;
                let top = [-3.0, 16.0, 24.0, 36.0].iter().fold(0f64, |h, &c| {
                    let u = (x - c) / 6.0;
                    h.max(3.0 * (1.0 - u * u).max(0.0).sqrt())
                });
                (top + 0.05 * rng.gauss()) as f32
            })
            .collect();
        gaps += detect(&cfg, &stones, SPACING).unwrap().crack().is_some() as usize;
    }
    eprintln!("gaps between stones read: {gaps} of 50");
    assert_eq!(
        gaps, 0,
        "{gaps} of 50 gaps between stones on a binder read as cracks"
    );
}

/// A forked crack, written here: two round-floored branches side by side, each a third of
/// the fork's width, the intact ridge between them, on the AR(1) texture. Each branch is
/// a notch of its own whose floor test, with the other branch taken for road, failed (the
/// emulator's `branched` family: 86.5 % before, development seeds); the reading must now
/// be one of the branches or the fork's middle.
#[test]
fn a_forked_crack_is_read_on_a_branch() {
    let mut rng = Rng(77);
    let (mut found, cases) = (0, 200);
    for _ in 0..cases {
        let sigma = 0.05 + 0.25 * rng.uniform();
        let width = 9.0 + 12.0 * rng.uniform();
        let depth = (6.0 * sigma).max(1.5) + 6.0 * rng.uniform();
        let centre = -15.0 + 30.0 * rng.uniform();
        let mut h = surface(&base(sigma), &mut rng);
        let b = width / 6.0;
        for (i, v) in h.iter_mut().enumerate() {
            let x = (i as f64 - 255.5) * SPACING - centre;
            let e = (x.abs() - 2.0 * b).abs() / b;
            if e < 1.0 && x.abs() < 3.0 * b {
                *v -= (depth * (1.0 - e * e).sqrt()) as f32;
            }
        }
        match detect(&DetectorConfig::default(), &h, SPACING)
            .unwrap()
            .crack()
        {
            Some(c) if (c.offset_mm - centre).abs() <= 0.5 * width => found += 1,
            r => eprintln!("fork at {centre:.1} mm ({width:.1} wide, {depth:.1} deep): {r:?}"),
        }
    }
    eprintln!("{found} of {cases} forks read");
    assert!(found >= cases * 95 / 100, "{found} of {cases}");
}

/// A smooth mortar (RMS 0.03–0.13 mm) with tines raked into it, 2.5–3.5 mm wide every 12–20
/// mm, the row's depth 1.5 mm to `deepest_mm` and each groove's its own (±25 %); returns the
/// heights, the row's depth and its pitch.
fn tined_mortar(rng: &mut Rng, deepest_mm: f64) -> (Vec<f32>, f64, f64) {
    let mut h = surface(
        &Surface {
            corr_mm: 2.0,
            ..base(0.03 + 0.1 * rng.uniform())
        },
        rng,
    );
    let spacing = 12.0 + 8.0 * rng.uniform();
    let tine = 1.5 + (deepest_mm - 1.5) * rng.uniform();
    let phase = spacing * rng.uniform();
    let mut x0 = -37.5 - phase;
    while x0 < 40.0 {
        let w = 2.5 + rng.uniform();
        let d = tine * (0.75 + 0.5 * rng.uniform());
        cut_crack(&mut h, SPACING, x0, w, d);
        x0 += spacing;
    }
    (h, tine, spacing)
}

/// Tining, written here: grooves 2.5–3.5 mm wide raked every 12–20 mm (at least three in
/// view) into a smooth mortar, each groove's depth its own (±25 %). No groove is a crack —
/// each is one of a row of like notches — but a crack twice as deep as the tines, at least
/// 4 mm wide, among them is read.
#[test]
fn tines_are_not_cracks_but_a_crack_among_them_is() {
    let mut rng = Rng(2024);
    let (mut false_cracks, mut found, cases) = (0, 0, 200);
    for k in 0..cases {
        let (mut h, tine, spacing) = tined_mortar(&mut rng, 4.0);
        let with_crack = k % 2 == 1;
        let (centre, width) = (-25.0 + 50.0 * rng.uniform(), 4.0 + 8.0 * rng.uniform());
        if with_crack {
            let depth = 2.0 * tine + (8.0 - tine).max(0.0) * rng.uniform();
            cut_crack(&mut h, SPACING, centre, width, depth);
        }
        let reading = detect(&DetectorConfig::default(), &h, SPACING).unwrap();
        match (with_crack, reading.crack()) {
            (false, Some(c)) => {
                eprintln!("tines every {spacing:.1} mm, {tine:.1} deep: read {c:?}");
                false_cracks += 1;
            }
            (true, Some(c)) if (c.offset_mm - centre).abs() <= 0.5 * width => found += 1,
            (true, r) => eprintln!("crack at {centre:.1} mm among tines: {r:?}"),
            _ => {}
        }
    }
    tines_and_cracks_among_them(false_cracks, found, cases / 2, "rows of tines", "cracks");
}

/// Of `cases` crack-free views of tines (`what`) at most 2 % read a crack, and of as many
/// with a crack (`cracks`) at least 95 % read it.
fn tines_and_cracks_among_them(
    false_cracks: usize,
    found: usize,
    cases: usize,
    what: &str,
    cracks: &str,
) {
    eprintln!(
        "{false_cracks} of {cases} {what} read a crack; {found} of {cases} {cracks} among them found"
    );
    assert!(false_cracks <= cases / 50, "{false_cracks} false cracks");
    assert!(found >= cases * 95 / 100, "{found} {cracks} found");
}

/// A V groove (walls sloping straight from the rims to the bottom at the centre).
fn cut_v(h: &mut [f32], centre_mm: f64, width_mm: f64, depth_mm: f64) {
    let n = h.len();
    for (i, v) in h.iter_mut().enumerate() {
        let d = ((i as f64 - (n - 1) as f64 / 2.0) * SPACING - centre_mm).abs();
        if d < 0.5 * width_mm {
            *v -= (depth_mm * (1.0 - d / (0.5 * width_mm))) as f32;
        }
    }
}

/// The same tining with a V groove among the tines, 5–14 mm wide and twice to three times
/// as deep as they are: a V's notch shares its mean with the tines' of its width and scores
/// 0.5–2.5, under `min_score`, so it is read only as cut below the row of like grooves
/// ([`super::below_a_row`]; before it, 82 of 100 here). And the row's own grooves are still
/// no crack: a tine is never below its row.
#[test]
fn a_v_groove_cut_below_a_row_of_tines_is_read() {
    let mut rng = Rng(1613);
    let (mut false_cracks, mut found, cases) = (0, 0, 200);
    for k in 0..cases {
        let (mut h, tine, spacing) = tined_mortar(&mut rng, 3.5);
        let with_crack = k % 2 == 1;
        let (centre, width) = (-25.0 + 50.0 * rng.uniform(), 5.0 + 9.0 * rng.uniform());
        if with_crack {
            cut_v(&mut h, centre, width, tine * (2.0 + rng.uniform()));
        }
        let reading = detect(&DetectorConfig::default(), &h, SPACING).unwrap();
        match (with_crack, reading.crack()) {
            (false, Some(c)) => {
                eprintln!("tines every {spacing:.1} mm, {tine:.1} deep: read {c:?}");
                false_cracks += 1;
            }
            (true, Some(c)) if (c.offset_mm - centre).abs() <= (0.5 * width).max(1.5) => found += 1,
            (true, r) => eprintln!("V at {centre:.1} mm, {width:.1} wide among tines: {r:?}"),
            _ => {}
        }
    }
    tines_and_cracks_among_them(false_cracks, found, cases / 2, "rows of tines", "V grooves");
}

/// A spalled crack (§2.1's weathered crack): a core half the width at full depth, shoulders
/// at 30 % of it out to the rims.
fn cut_spalled(h: &mut [f32], centre_mm: f64, width_mm: f64, depth_mm: f64) {
    let n = h.len();
    let hw = 0.5 * width_mm;
    for (i, v) in h.iter_mut().enumerate() {
        let d = ((i as f64 - (n - 1) as f64 / 2.0) * SPACING - centre_mm).abs();
        if d < 0.5 * hw {
            *v -= depth_mm as f32;
        } else if d < hw {
            *v -= (0.3 * depth_mm * (hw - d) / (0.5 * hw)) as f32;
        }
    }
}

/// Of two cracks in view the deeper is read (issue #16: "picks the larger of two cracks"),
/// whichever notch scores higher. Written here, on the AR(1) texture: a spalled crack 4–7 mm
/// wide and a narrow one beside it, 0.2–0.4 of its width and 0.3–0.7 of its depth, whose
/// sharp core can score higher at the narrowest widths than the wide crack's core with its
/// shoulders (the emulator's `second-crack` family: 10 of 400 read the second). Before session
/// 16 the strongest notch was read: 138 of 200 here, 62 the narrow one.
#[test]
fn of_two_cracks_the_deeper_is_read() {
    let mut rng = Rng(4242);
    let (mut deeper, mut other, cases) = (0, 0, 200);
    for _ in 0..cases {
        let sigma = 0.05 + 0.2 * rng.uniform();
        let (w, d) = (
            4.0 + 3.0 * rng.uniform(),
            (8.0 * sigma).max(2.5) + 6.0 * rng.uniform(),
        );
        let (w2, d2) = (
            w * (0.2 + 0.2 * rng.uniform()),
            d * (0.3 + 0.4 * rng.uniform()),
        );
        let gap = 0.5 * (w + w2) + 4.0 + 10.0 * rng.uniform();
        let side = if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
        let centre = -side * 0.5 * gap;
        let mut h = surface(&base(sigma), &mut rng);
        cut_spalled(&mut h, centre, w, d);
        cut_spalled(&mut h, centre + side * gap, w2, d2);
        match detect(&DetectorConfig::default(), &h, SPACING)
            .unwrap()
            .crack()
        {
            Some(c) if (c.offset_mm - centre).abs() <= 0.5 * w => deeper += 1,
            Some(c) if (c.offset_mm - centre - side * gap).abs() <= 1.5 => {
                eprintln!("{w:.1} × {d:.1} beside {w2:.1} × {d2:.1}: read the shallower");
                other += 1;
            }
            r => eprintln!("{w:.1} × {d:.1} beside {w2:.1} × {d2:.1}: {r:?}"),
        }
    }
    eprintln!("{deeper} of {cases} read the deeper, {other} the shallower");
    assert!(deeper >= cases * 97 / 100, "{deeper} of {cases}");
    assert!(other <= cases / 100, "{other} read the shallower");
}

/// Two tines in view, written here: a smooth mortar (RMS 0.03–0.13 mm) with two grooves
/// raked 20–30 mm apart (a wide pitch, or a scan line across the tining at an angle), the
/// first 2.5–3.5 mm wide and 1.5–4 mm deep, the second alike (its width within ±15 %, its
/// depth within 0.8–1.25 of the first's). A row needs three like grooves; two are twins —
/// no one profile tells them from two cracks — so neither is read (`NoCrack::Twins`, both
/// placed within a millimetre: 90 of 100 here; 8 more are no crack by the floor test, each
/// groove as deep as the deepest 5 % of the rest; before the twins 92 of 100 such views read
/// a crack). A crack twice as deep as the tine beside it and 4–12 mm wide is read: a crack
/// is no tine's twin.
#[test]
fn two_like_tines_are_twins_and_a_crack_beside_one_is_read() {
    let mut rng = Rng(3581);
    let (mut twins, mut read_as_crack, mut found, cases) = (0, 0, 0, 200);
    for k in 0..cases {
        let mut h = surface(
            &Surface {
                corr_mm: 2.0,
                ..base(0.03 + 0.1 * rng.uniform())
            },
            &mut rng,
        );
        let pitch = 20.0 + 10.0 * rng.uniform();
        let first = -30.0 + (60.0 - pitch) * rng.uniform();
        let (w1, d1) = (2.5 + rng.uniform(), 1.5 + 2.5 * rng.uniform());
        cut_crack(&mut h, SPACING, first, w1, d1);
        let second = first + pitch;
        let with_crack = k % 2 == 1;
        let (w2, d2) = if with_crack {
            (4.0 + 8.0 * rng.uniform(), 2.0 * d1 + 3.0 * rng.uniform())
        } else {
            (
                w1 * (0.85 + 0.3 * rng.uniform()),
                d1 * (0.8 + 0.45 * rng.uniform()),
            )
        };
        cut_crack(&mut h, SPACING, second, w2, d2);
        let reading = detect(&DetectorConfig::default(), &h, SPACING).unwrap();
        match (with_crack, reading) {
            (false, Detection::NoCrack(NoCrack::Twins { reading, twin })) => {
                let (a, b) = if reading.offset_mm < twin.offset_mm {
                    (reading, twin)
                } else {
                    (twin, reading)
                };
                if (a.offset_mm - first).abs() <= 1.0 && (b.offset_mm - second).abs() <= 1.0 {
                    twins += 1;
                } else {
                    eprintln!("tines at {first:.1} and {second:.1}: twins at {a:?} and {b:?}");
                }
            }
            (false, r) => {
                eprintln!("tines at {first:.1} and {second:.1} ({d1:.1}, {d2:.1} deep): {r:?}");
                read_as_crack += r.crack().is_some() as usize;
            }
            (true, Detection::Crack(c)) if (c.offset_mm - second).abs() <= 0.5 * w2 => found += 1,
            (true, r) => eprintln!("crack at {second:.1} beside a tine at {first:.1}: {r:?}"),
        }
    }
    eprintln!("{twins} of {} tine pairs twins", cases / 2);
    assert!(twins >= cases / 2 * 85 / 100, "{twins} twins");
    tines_and_cracks_among_them(
        read_as_crack,
        found,
        cases / 2,
        "tine pairs",
        "cracks beside a tine",
    );
}

/// Two tines, the deeper one far from the view's ends and the shallower a quarter less deep
/// (a tine's depth varies by a quarter): the deeper groove's wide notch has a flank on the
/// groove's wall, its road half way up it — the other groove then fell short of its levels
/// and the pair was no twins (crack-free tined concrete, held-out family seed 1309: 17 of
/// 400 false there before, 9 after). Measured from the groove's own flanks, they are twins.
#[test]
fn a_tine_a_quarter_shallower_is_still_a_twin() {
    let mut rng = Rng(1309);
    let mut read = 0;
    for _ in 0..40 {
        let mut h = surface(
            &Surface {
                corr_mm: 2.0,
                ..base(0.05 + 0.1 * rng.uniform())
            },
            &mut rng,
        );
        let deeper = -14.0 + 2.0 * rng.uniform();
        cut_crack(&mut h, SPACING, deeper, 2.4, 2.7);
        cut_crack(&mut h, SPACING, deeper + 22.0, 2.5, 2.7 * 0.75);
        let reading = detect(&DetectorConfig::default(), &h, SPACING).unwrap();
        if let Detection::Crack(c) = reading {
            eprintln!("tines at {deeper:.1} and {:.1}: {c:?}", deeper + 22.0);
            read += 1;
        }
    }
    assert!(read <= 1, "{read} of 40 tine pairs read as a crack");
}

/// Sparse open-graded asphalt: a flat binder with two stones standing 2–3 mm out of it,
/// 16–30 mm apart, and binder elsewhere. The opening bridges the stones (its element is 40
/// mm), so its means on either side of a stone's edge differ as at a pothole's step; the
/// binder between the stones then read as a crack below a raised road with no floor to
/// judge it from (held-out crack-free open-graded seeds 1333 and 1965): 15 of these 40
/// pairs before. The binder is the level of most of either side: no step. Still read: 8 of
/// 40 — judged against the whole road now, most fall short of its floor but pass as a
/// fork's branch below it (`fork_below_the_floor`), one clears the floor by 2 µm of a
/// margin that a flat binder keeps small (not solved; `docs/results.md`).
#[test]
fn the_binder_between_two_stones_is_no_crack() {
    let mut rng = Rng(1333);
    let mut read = 0;
    let cases = 40;
    for _ in 0..cases {
        // The binder's own fine texture, 0.1 mm RMS.
        let mut h = surface(&base(0.1), &mut rng);
        let first = -30.0 + 10.0 * rng.uniform();
        let gap = 16.0 + 14.0 * rng.uniform();
        for (centre, width, height) in [
            (first, 7.0 + 4.0 * rng.uniform(), 2.0 + rng.uniform()),
            (first + gap, 7.0 + 4.0 * rng.uniform(), 2.0 + rng.uniform()),
        ] {
            for (i, v) in h.iter_mut().enumerate() {
                let x = (i as f64 - 255.5) * SPACING - centre;
                let u = 2.0 * x / width;
                if u.abs() < 1.0 {
                    // A rounded stone: a half ellipse.
                    *v += (height * (1.0 - u * u).sqrt()) as f32;
                }
            }
        }
        if let Detection::Crack(c) = detect(&DetectorConfig::default(), &h, SPACING).unwrap() {
            eprintln!("stones at {first:.1} and {:.1}: {c:?}", first + gap);
            read += 1;
        }
    }
    assert!(
        read <= 10,
        "{read} of {cases} pairs of stones read as a crack"
    );
}

/// A run of up to `spike_points` outliers is a spike wherever it lies — near an end of the
/// view too, where the gradient method's second opinion looks (issue #16: it had taken only
/// pairs out, and a run of 3 or 4 points 5 mm down within 3 mm of an end read as a crack
/// at confidence 1.0; and a run that touches an end is beyond any opening's reach). A crack
/// twice as wide there is still read.
#[test]
fn a_run_of_outliers_near_an_end_is_a_spike() {
    let mut rng = Rng(1367);
    let cfg = DetectorConfig::default();
    for start in [0usize, 2, 9, 16, 490, 500, 505, 512] {
        for run in 1..=cfg.spike_points as usize {
            for sign in [-1f32, 1.0] {
                let mut h = surface(&base(0.05), &mut rng);
                // (512: the run that ends the view.)
                let first = start.min(512 - run);
                for v in &mut h[first..first + run] {
                    *v += sign * 5.0;
                }
                let d = detect(&cfg, &h, SPACING).unwrap();
                assert!(
                    d.crack().is_none(),
                    "a run of {run} at {start}, {sign} × 5 mm: {d:?}"
                );
            }
        }
        // Eight points (1.2 mm), 5 mm deep: a crack.
        let mut h = surface(&base(0.05), &mut rng);
        let at = start.min(503);
        for v in &mut h[at..at + 8] {
            *v -= 5.0;
        }
        let c = detect(&cfg, &h, SPACING).unwrap();
        let c = c.crack().expect("a crack 8 points wide");
        let truth = (at as f64 + 3.5 - 255.5) * SPACING;
        assert!(
            (c.offset_mm - truth).abs() < 0.6,
            "{c:?} against {truth:.2}"
        );
    }
}

/// A steep roll — 5–10° between the sensor's line and the road (a superelevated curve's
/// cross-slope and the head's own roll) — is taken out and the crack read: the flat
/// element's opening of a road tilted by 6–13 mm across the view steps where the tops it
/// hangs from change, and one such jump had read as a pothole's step, which kept the tilt
/// in and left the floor test a road 8 mm high to judge from (issue #16: on the
/// independent profiles a 6° roll read 84 of 100 cracks, 10° 78). A pothole's step on a
/// level road is still a step (`a_crack_between_a_pothole_edge_and_the_end_of_the_view_is_found`).
#[test]
fn a_crack_on_a_steeply_rolled_road_is_read() {
    let mut rng = Rng(1368);
    let cases = 60;
    let mut read = 0;
    for k in 0..cases {
        let roll_deg = 5.0 + 5.0 * rng.uniform();
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        let s = Surface {
            corr_mm: 1.0 + 3.0 * rng.uniform(),
            tilt: sign * f64::tan(roll_deg.to_radians()),
            ..base(0.2 + 0.2 * rng.uniform())
        };
        let mut h = surface(&s, &mut rng);
        let width = 4.0 + 8.0 * rng.uniform();
        let centre = 20.0 * (2.0 * rng.uniform() - 1.0);
        cut_crack(&mut h, SPACING, centre, width, 3.0 + 3.0 * rng.uniform());
        match detect(&DetectorConfig::default(), &h, SPACING)
            .unwrap()
            .crack()
        {
            Some(c) if (c.offset_mm - centre).abs() <= 0.5 * width => read += 1,
            other => eprintln!("roll {roll_deg:.1}°, {width:.1} mm at {centre:.1}: {other:?}"),
        }
    }
    assert!(
        read >= cases - 3,
        "{read} of {cases} cracks on a rolled road read"
    );
}

/// A paint stripe `height` mm proud over the points of `h` (512 over 75 mm) whose
/// `side`-signed place is short of `edge` (mm): paint fills the texture, its top the road's
/// mean plus its height, and the sensor's noise.
fn paint_stripe(h: &mut [f32], side: f64, edge: f64, height: f64, rng: &mut Rng) {
    for (i, v) in h.iter_mut().enumerate() {
        let x = side * (i as f64 - 255.5) * SPACING;
        if x < edge {
            *v = (height + 0.02 * rng.gauss()) as f32;
        }
    }
}

/// Whether `striped` reads a crack against the view's end (the strip beside a stripe read
/// whole as a crack the view cuts), and whether a crack 4–8 mm wide and deep, half of it in
/// view at the `side` end of `road`, is read.
fn strip_and_cut_crack(
    striped: &[f32],
    mut road: Vec<f32>,
    side: f64,
    rng: &mut Rng,
) -> (bool, bool) {
    let d = detect(&DetectorConfig::default(), striped, SPACING).unwrap();
    let strip = d
        .crack()
        .filter(|c| c.offset_mm.abs() + 0.5 * c.width_mm > 37.0);
    if let Some(c) = strip {
        eprintln!("the strip at the {side} end read: {c:?}");
    }
    let width = 4.0 + 4.0 * rng.uniform();
    cut_crack(
        &mut road,
        SPACING,
        side * 37.5,
        width,
        4.0 + 4.0 * rng.uniform(),
    );
    let crack = detect(&DetectorConfig::default(), &road, SPACING)
        .unwrap()
        .crack()
        .is_some();
    (strip.is_some(), crack)
}

/// Over `cases` roads, a band on each (`band(side, rng)` makes the banded profile and the
/// bare road under it, the band's far end at the `side` end of the view, +1 and −1 in turn):
/// at most `strips_at_most` of the pavement strips beside the bands read as a crack the view
/// cuts, and all but 2 of the cracks the view cuts on the same roads are read.
fn strips_beside_bands_are_no_cut_cracks(
    seed: u64,
    cases: usize,
    strips_at_most: usize,
    band: impl Fn(f64, &mut Rng) -> (Vec<f32>, Vec<f32>),
) {
    let mut rng = Rng(seed);
    let (mut strips, mut cracks) = (0, 0);
    for k in 0..cases {
        let side = if k % 2 == 0 { 1.0 } else { -1.0 };
        let (h, road) = band(side, &mut rng);
        let (strip, crack) = strip_and_cut_crack(&h, road, side, &mut rng);
        strips += strip as usize;
        cracks += crack as usize;
    }
    eprintln!("strips {strips} of {cases} read as cut cracks, {cracks} of {cases} cracks read");
    assert!(
        strips <= strips_at_most,
        "{strips} of {cases} strips beside a band read as a crack the view cuts"
    );
    assert!(
        cracks >= cases - 2,
        "{cracks} of {cases} cracks the view cuts read"
    );
}

/// The pavement's strip at the end of the view beside a paint stripe (or an overbanded
/// seal) that covers the rest is no crack the view cuts: the stripe is smooth to the sensor's
/// noise and the strip rougher than it (issue #16: `none-paint-stripe`; 26 of these 40 read
/// so before). A crack the view cuts on the same road is still read.
#[test]
fn the_road_beside_a_paint_stripe_is_no_crack_cut_by_the_view() {
    strips_beside_bands_are_no_cut_cracks(1369, 40, 2, |side, rng| {
        let sigma = 0.2 + 0.2 * rng.uniform();
        let edge = 37.5 - 10.0 - 15.0 * rng.uniform();
        let height = 0.5 + 2.5 * rng.uniform();
        let road = surface(&base(sigma), rng);
        let mut h = road.clone();
        paint_stripe(&mut h, side, edge, height, rng);
        // (A valley of the strip's own texture read inside it is the next test's: scored in
        // a spread the smooth stripe shrank until its blocks were known as a coating's.)
        (h, road)
    });
}

/// Over `cases` roads, a strip of pavement `strip` mm (least, range) long at one end of the
/// view, +1 and −1 in turn, beside a paint stripe `height` mm (least, range) proud over the
/// rest, on the texture `texture(σ, rng)` of RMS σ 0.2–0.4 mm: how many strips read a crack,
/// and how many of the cracks 3–6 mm wide and 10–15 σ deep then cut in the strip's middle
/// are read there.
fn strips_beside_stripes(
    seed: u64,
    cases: usize,
    strip: (f64, f64),
    height: (f64, f64),
    texture: impl Fn(f64, &mut Rng) -> Surface,
) -> (usize, usize) {
    let mut rng = Rng(seed);
    let (mut valleys, mut cracks) = (0, 0);
    for k in 0..cases {
        let sigma = 0.2 + 0.2 * rng.uniform();
        let side = if k % 2 == 0 { 1.0 } else { -1.0 };
        let edge = 37.5 - strip.0 - strip.1 * rng.uniform();
        let height = height.0 + height.1 * rng.uniform();
        let surface_of = texture(sigma, &mut rng);
        let mut h = surface(&surface_of, &mut rng);
        paint_stripe(&mut h, side, edge, height, &mut rng);
        if let Detection::Crack(c) = detect(&DetectorConfig::default(), &h, SPACING).unwrap() {
            eprintln!(
                "stripe to {:.1} mm, {height:.1} mm high: {c:?}",
                side * edge
            );
            valleys += 1;
        }
        let width = 3.0 + 3.0 * rng.uniform();
        let middle = side * 0.5 * (edge + 37.5);
        cut_crack(
            &mut h,
            SPACING,
            middle,
            width,
            sigma * (10.0 + 5.0 * rng.uniform()),
        );
        match detect(&DetectorConfig::default(), &h, SPACING).unwrap() {
            Detection::Crack(c) if (c.offset_mm - middle).abs() <= 0.5 * width => cracks += 1,
            other => eprintln!("crack at {middle:.1} mm, {width:.1} mm wide: {other:?}"),
        }
    }
    eprintln!("{valleys} of {cases} strips read a crack, {cracks} of {cases} cracks in them read");
    (valleys, cracks)
}

/// The pavement beside a paint stripe is scored in its own texture (issue #16): a stripe
/// over most of the view has no texture, and measured with it every level's spread of notch
/// responses shrank until the pavement's own valleys read as cracks (before the coating's
/// blocks were left out: 16 of these 40 read, 1 after). A crack in that pavement, 10–15 σ
/// deep as on any road, is still read (40 and 39 of 40). The pavement 15–25 mm long, the
/// stripe 1–3 mm proud.
#[test]
fn the_pavement_beside_a_paint_stripe_is_scored_in_its_own_texture() {
    let cases = 40;
    let (valleys, cracks) =
        strips_beside_stripes(2412, cases, (15.0, 10.0), (1.0, 2.0), |sigma, _| {
            base(sigma)
        });
    assert!(
        valleys <= 3,
        "{valleys} of {cases} stripes' pavements read as a crack"
    );
    assert!(
        cracks >= cases - 3,
        "{cracks} of {cases} cracks beside a stripe read"
    );
}

/// A strip of pavement 10–18 mm long beside a paint stripe 0.5–3 mm proud over the rest of
/// the view, its texture long-waved (correlation 2–8 mm): the background's sample is then
/// mostly the strip's own valleys, and the few calm points it keeps say nothing of what
/// stands out (issue #16, session 26: [`BACKGROUND_KEPT`]). Of these 200 strips 14 read a
/// crack while a region could stand out of those few, 3 since; a crack in the strip's
/// middle is read as often as before (199 and 199 of 200).
#[test]
fn a_strip_beside_a_stripe_lets_nothing_stand_out_of_its_few_calm_points() {
    let cases = 200;
    let (valleys, cracks) =
        strips_beside_stripes(2612, cases, (10.0, 8.0), (0.5, 2.5), |sigma, rng| Surface {
            corr_mm: 2.0 + 6.0 * rng.uniform(),
            noise: 0.02 + 0.03 * rng.uniform(),
            ..base(sigma)
        });
    assert!(
        valleys <= 7,
        "{valleys} of {cases} strips beside a stripe read a crack"
    );
    assert!(
        cracks >= cases - 4,
        "{cracks} of {cases} cracks in the strip read"
    );
}

/// An overbanded seal — sealant squeegeed 40–60 mm wide over a crack, its top 0.5–3 mm
/// above the road's mean and smooth to the sensor's noise — leaves less pavement in view than
/// the top-hat's element (`max_width_mm`, 40 mm): that pavement lies under an opening that
/// hangs from the band, stands out whole and leaves every spread, so a valley of its texture
/// is read only as a deep notch is, by its floor (issue #16, session 31; `groove`'s
/// `short_road`). Of these 300 views (a long-waved texture, correlation 2–8 mm) 5 read a
/// crack before, 3 since: two weak readings (confidence 0.87) and a band whose pavement
/// blocks lie more than `COATING_BLOCK_MM` below it, which no coating test finds.
#[test]
fn the_pavement_beside_an_overband_reads_only_deep_notches() {
    let mut rng = Rng(3131);
    let cases = 300;
    let mut valleys = 0;
    for _ in 0..cases {
        let sigma = 0.2 + 0.2 * rng.uniform();
        let texture = Surface {
            corr_mm: 2.0 + 6.0 * rng.uniform(),
            noise: 0.02 + 0.03 * rng.uniform(),
            ..base(sigma)
        };
        let mut h = surface(&texture, &mut rng);
        let width = 40.0 + 20.0 * rng.uniform();
        let centre = (37.5 - 0.5 * width) * (2.0 * rng.uniform() - 1.0);
        let height = 0.5 + 2.5 * rng.uniform();
        for (i, v) in h.iter_mut().enumerate() {
            let x = (i as f64 - 255.5) * SPACING;
            if (x - centre).abs() < 0.5 * width {
                *v = (height + 0.02 * rng.gauss()) as f32;
            }
        }
        if let Some(c) = detect(&DetectorConfig::default(), &h, SPACING)
            .unwrap()
            .crack()
        {
            eprintln!("band {width:.1} mm at {centre:.1}, {height:.1} mm high: {c:?}");
            valleys += 1;
        }
    }
    eprintln!("{valleys} of {cases} overbanded views read a crack");
    assert!(
        valleys <= 3,
        "{valleys} of {cases} overbanded views read a crack"
    );
}

proptest! {
    /// The blocks' median without a sort is the sorted middle, ties and all (a few distinct
    /// values make many ties).
    #[test]
    fn the_median_without_a_sort_is_the_sorted_middle(
        v in prop::collection::vec(prop_oneof![0f32..1.0, (0u8..4).prop_map(|k| k as f32)], 1..=32)
    ) {
        let mut sorted = v.clone();
        sorted.sort_unstable_by(f32::total_cmp);
        prop_assert_eq!(median_of(&v).to_bits(), sorted[v.len() / 2].to_bits());
    }

    /// The background's clipping stopped at its fixed point gives what the five passes gave.
    #[test]
    fn the_clipping_stops_where_it_would_not_change(
        v in prop::collection::vec(-1f32..3.0, 8..=128)
    ) {
        let (mean, _, _) = clipped(&v, f32::INFINITY);
        let (mut mu, mut sd, _) = clipped(&v, mean);
        for _ in 0..3 {
            (mu, sd, _) = clipped(&v, mu + 3.0 * sd);
        }
        let (mut fmu, mut fsd, mut kept) = clipped(&v, mean);
        for _ in 0..3 {
            let (m, s, k) = clipped(&v, fmu + 3.0 * fsd);
            if k == kept {
                break;
            }
            (fmu, fsd, kept) = (m, s, k);
        }
        prop_assert_eq!((mu.to_bits(), sd.to_bits()), (fmu.to_bits(), fsd.to_bits()));
    }
}

/// Folded (`fold` 2 or 4: the groove method on the means of 2 or 4 points), cracks at least
/// 2 mm wide and 6 RMS deep on the AR(1) texture are found and placed as at full resolution
/// (within a full-resolution spacing of the centre for 95 % of them), and crack-free
/// surfaces stay clear: the lengths the method counts in points are the same millimetres at
/// any fold. (Here: all 200 found at every fold, within a spacing 200 / 197 / 194 at folds
/// 1 / 2 / 4, false 0 / 0 / 2 of 200.)
#[test]
fn a_folded_profile_finds_and_places_cracks() {
    for fold in [2, 4] {
        let cfg = DetectorConfig {
            fold,
            ..DetectorConfig::default()
        };
        let mut rng = Rng(4000 + fold as u64);
        let (mut found, mut placed, mut false_cracks, cases) = (0, 0, 0, 200);
        for _ in 0..cases {
            let sigma = 0.05 + 0.25 * rng.uniform();
            let mut h = surface(
                &Surface {
                    corr_mm: 1.0 + 3.0 * rng.uniform(),
                    ..base(sigma)
                },
                &mut rng,
            );
            if detect(&cfg, &h, SPACING).unwrap().crack().is_some() {
                false_cracks += 1;
            }
            let (centre, width) = (-25.0 + 50.0 * rng.uniform(), 2.0 + 10.0 * rng.uniform());
            cut_crack(
                &mut h,
                SPACING,
                centre,
                width,
                6.0 * sigma + 2.0 * rng.uniform(),
            );
            if let Some(c) = detect(&cfg, &h, SPACING).unwrap().crack() {
                if (c.offset_mm - centre).abs() <= 0.5 * width {
                    found += 1;
                    placed += ((c.offset_mm - centre).abs() <= SPACING) as usize;
                }
            }
        }
        eprintln!(
            "fold {fold}: {found} of {cases} found, {placed} within a spacing, {false_cracks} false"
        );
        assert!(found >= cases * 97 / 100, "fold {fold}: {found} found");
        assert!(placed >= found * 95 / 100, "fold {fold}: {placed} placed");
        assert!(
            false_cracks <= cases / 100,
            "fold {fold}: {false_cracks} false"
        );
    }
}

/// A profile whose length is no multiple of the fold is folded from its first point, its
/// last few left out: the offsets are moved back by the half of them, so a box crack on a
/// flat road reads within half a point of where the unfolded detector reads it, at every
/// length (without the move, up to 1.5 points off at fold 4).
#[test]
fn a_folded_profile_of_any_length_reads_true_offsets() {
    for n in [509, 510, 511, 512] {
        for centre in [-20.0, 3.3, 17.0] {
            let mut h: Vec<f32> = (0..n)
                .map(|i| (((i * 7919) % 13) as f32 - 6.0) * 0.005)
                .collect();
            cut_crack(&mut h, SPACING, centre, 6.0, 3.0);
            let at = |fold| {
                let cfg = DetectorConfig {
                    fold,
                    ..DetectorConfig::default()
                };
                detect(&cfg, &h, SPACING)
                    .unwrap()
                    .crack()
                    .expect("the crack")
                    .offset_mm
            };
            let full = at(1);
            for fold in [2, 4] {
                assert!(
                    (at(fold) - full).abs() <= 0.5 * SPACING,
                    "{n} points, fold {fold}: {} against {full} (centre {centre})",
                    at(fold)
                );
            }
        }
    }
}

/// Resampling onto the reference's points keeps a level either way; onto more points a
/// line too, where a point's cell lies inside the profile (at the ends the view cuts the
/// cell); onto fewer, the heights' integral (each point the height over its own cell).
#[test]
fn resampling_keeps_a_level_a_line_and_the_integral() {
    let m = super::REFERENCE_POINTS;
    for n in [16usize, 128, 384, 500, 530, 640, 768, 1000, 1024] {
        let c = (n - 1) as f32 / (m - 1) as f32;
        let mut out = vec![0f32; m];
        super::resample(&vec![-2.5f32; n], &mut out);
        assert!(out.iter().all(|&v| (v + 2.5).abs() < 1e-5), "{n}: a level");
        if c < 1.0 {
            let line: Vec<f32> = (0..n).map(|i| 0.3 - 0.01 * i as f32).collect();
            super::resample(&line, &mut out);
            for (j, &v) in out.iter().enumerate() {
                let u = j as f32 * c;
                if u - 0.5 * c >= 0.0 && u + 0.5 * c <= (n - 1) as f32 {
                    let want = 0.3 - 0.01 * u;
                    assert!((v - want).abs() < 1e-4, "{n}: point {j} {v} against {want}");
                }
            }
        } else {
            let wavy: Vec<f32> = (0..n).map(|i| ((i * 37) % 11) as f32 - 5.0).collect();
            super::resample(&wavy, &mut out);
            // Each output cell's width: c, cut to [-½, n − ½] at the ends.
            let integral: f64 = out
                .iter()
                .enumerate()
                .map(|(j, &v)| {
                    let u = j as f64 * c as f64;
                    let w =
                        (u + 0.5 * c as f64).min(n as f64 - 0.5) - (u - 0.5 * c as f64).max(-0.5);
                    v as f64 * w
                })
                .sum();
            let want: f64 = wavy.iter().map(|&v| v as f64).sum();
            assert!(
                (integral - want).abs() < 1e-2,
                "{n}: {integral} against {want}"
            );
        }
    }
}

/// Another sensor's points over the same view — coarser, finer, or not a power of two of
/// the reference's — read a crack where it is and as wide as it is (the reading is mapped
/// back from the grid the detector looks at, [`super::resampled_points`]).
#[test]
fn another_sensors_points_read_the_crack_where_it_is() {
    for n in [128usize, 256, 384, 512, 640, 768, 1023, 1024] {
        let sp = 75.0 / (n - 1) as f64;
        let h: Vec<f32> = (0..n)
            .map(|i| {
                let x = (i as f64 - 0.5 * (n - 1) as f64) * sp;
                // A faint texture at a fixed wavelength in millimetres, and the crack.
                let t = 0.05 * (libm::sin(2.1 * x) + libm::sin(5.3 * x + 1.0)) as f32;
                t - if (x - 7.0).abs() < 3.0 { 5.0 } else { 0.0 }
            })
            .collect();
        let d = detect(&DetectorConfig::default(), &h, sp).unwrap();
        let c = d.crack().unwrap_or_else(|| panic!("{n}: {d:?}"));
        assert!((c.offset_mm - 7.0).abs() < 0.3, "{n}: {c:?}");
        assert!((c.width_mm - 6.0).abs() < 0.6, "{n}: {c:?}");
        assert!((c.depth_mm - 5.0).abs() < 0.3, "{n}: {c:?}");
    }
}

/// A shallow sag of the pavement at the foot of a raised edge (a paint stripe's) is no
/// crack: its depth is taken from the road it lies in, not from halfway up the edge (issue
/// #16: `none-paint-stripe`). A crack cut at the same place is still read.
#[test]
fn a_sag_at_the_foot_of_a_raised_edge_is_measured_from_its_own_road() {
    let mut rng = Rng(5150);
    let cases = 40;
    let (mut sags, mut cracks) = (0, 0);
    for k in 0..cases {
        let sigma = 0.03 + 0.05 * rng.uniform();
        let side = if k % 2 == 0 { 1.0 } else { -1.0 };
        let edge = -10.0 + 20.0 * rng.uniform();
        let height = 1.0 + 2.0 * rng.uniform();
        let road = surface(&base(sigma), &mut rng);
        let width = 4.0 + 4.0 * rng.uniform();
        let centre = side * (edge + 0.5 * width);
        // A cosine sag 0.1–0.2 mm deep (under the sensor's resolution, `min_depth_mm`).
        let depth = 0.1 + 0.1 * rng.uniform();
        let mut h = road.clone();
        for (i, v) in h.iter_mut().enumerate() {
            let x = (i as f64 - 255.5) * SPACING - centre;
            if x.abs() < 0.5 * width {
                *v -=
                    (0.5 * depth * (1.0 + (2.0 * core::f64::consts::PI * x / width).cos())) as f32;
            }
        }
        paint_stripe(&mut h, side, edge, height, &mut rng);
        if let Detection::Crack(c) = detect(&DetectorConfig::default(), &h, SPACING).unwrap() {
            if (c.offset_mm - centre).abs() <= width {
                eprintln!("sag {depth:.2} mm deep at {centre:.1} mm beside {height:.1} mm: {c:?}");
                sags += 1;
            }
        }
        let mut h = road;
        cut_crack(&mut h, SPACING, centre, width, 1.5 + 1.5 * rng.uniform());
        paint_stripe(&mut h, side, edge, height, &mut rng);
        match detect(&DetectorConfig::default(), &h, SPACING).unwrap() {
            Detection::Crack(c) if (c.offset_mm - centre).abs() <= 0.5 * width => cracks += 1,
            other => eprintln!("crack at {centre:.1} mm, {width:.1} mm wide: {other:?}"),
        }
    }
    assert!(sags <= 2, "{sags} of {cases} sags read as a crack");
    assert!(cracks >= cases - 2, "{cracks} of {cases} cracks read");
}

/// A V crack on a road the head sees rolled 6–10° (a superelevated curve's cross-slope and
/// the head's own roll): the flat element's opening hangs from one level at the view's low
/// end and jumps where it meets the road past the crack — no step, a roll, levelled as one
/// (issue #16: the independent generator's `any-spectral-rolled`, 86.5–88 % before). A
/// pothole's step on a level road beside a crack is still a step, and the crack still read.
#[test]
fn a_crack_on_a_steep_roll_is_read_and_a_step_stays_a_step() {
    let mut rng = Rng(6010);
    let cases = 40;
    let (mut rolled, mut stepped) = (0, 0);
    for k in 0..cases {
        let side = if k % 2 == 0 { 1.0 } else { -1.0 };
        let roll = side * (6.0 + 4.0 * rng.uniform()) * core::f64::consts::PI / 180.0;
        let width = 15.0 + 10.0 * rng.uniform();
        let depth = (0.2 + 0.3 * rng.uniform()) * width;
        let centre = -8.0 + 16.0 * rng.uniform();
        let mut h = surface(
            &Surface {
                tilt: roll.tan(),
                ..base(0.2)
            },
            &mut rng,
        );
        cut_v(&mut h, centre, width, depth);
        match detect(&DetectorConfig::default(), &h, SPACING).unwrap() {
            Detection::Crack(c) if (c.offset_mm - centre).abs() <= 0.5 * width => rolled += 1,
            other => eprintln!(
                "V {width:.1} × {depth:.1} mm at {centre:.1} on {:.1}°: {other:?}",
                roll.to_degrees()
            ),
        }
        // A level road stepping down 5–10 mm, the crack 4–10 mm wide 2–12 mm before it.
        let mut h = surface(&base(0.2), &mut rng);
        let (width, at) = (4.0 + 6.0 * rng.uniform(), -10.0 + 20.0 * rng.uniform());
        let centre = at - side * (0.5 * width + 2.0 + 10.0 * rng.uniform());
        let drop = 5.0 + 5.0 * rng.uniform();
        for (i, v) in h.iter_mut().enumerate() {
            if side * ((i as f64 - 255.5) * SPACING - at) > 0.0 {
                *v -= drop as f32;
            }
        }
        cut_crack(&mut h, SPACING, centre, width, 3.0 + 3.0 * rng.uniform());
        match detect(&DetectorConfig::default(), &h, SPACING).unwrap() {
            Detection::Crack(c) if (c.offset_mm - centre).abs() <= 0.5 * width => stepped += 1,
            other => {
                eprintln!("crack at {centre:.1} beside a {drop:.1} mm step at {at:.1}: {other:?}")
            }
        }
    }
    assert!(
        rolled >= cases - 4,
        "{rolled} of {cases} cracks on a steep roll read"
    );
    assert!(
        stepped >= cases - 2,
        "{stepped} of {cases} cracks beside a step read"
    );
}

/// A bowed sensor line — its ends 0.8–2 mm above or below its middle, quadratic in between
/// (an uncalibrated lens's distortion, a laser fan that is not quite a plane) — reads no
/// crack on a crack-free road and still reads a crack on one: the bow comes out with the
/// tilt (`bow_of`). Before it did not, the flat element bridged a sag's middle and the ends
/// of a droop read as cracks the view cuts (issue #16: the independent generator's bowed
/// sensor read 10–12.5 % false cracks; here 27 of 80 crack-free profiles before, 5 now, and
/// 79 of 80 cracks both).
#[test]
fn a_bowed_line_is_no_crack_and_a_crack_seen_by_one_is_read() {
    let mut rng = Rng(2312);
    let cases = 80;
    let mut k = 0;
    let (falses, read) = false_and_read(cases, || {
        let bow = (0.8 + 1.2 * rng.uniform()) * if k % 2 == 0 { 1.0 } else { -1.0 };
        k += 1;
        let s = Surface {
            corr_mm: 1.0 + 3.0 * rng.uniform(),
            // curve·x² at either end (x = ±37.5 mm) is the bow.
            curve: bow / (37.5 * 37.5),
            ..base(0.1 + 0.15 * rng.uniform())
        };
        let clear = surface(&s, &mut rng);
        let mut h = surface(&s, &mut rng);
        let width = 4.0 + 8.0 * rng.uniform();
        let centre = 25.0 * (2.0 * rng.uniform() - 1.0);
        cut_crack(&mut h, SPACING, centre, width, 2.0 + 3.0 * rng.uniform());
        (clear, h, centre, width, format!("bow {bow:.2} mm"))
    });
    eprintln!("bowed: {falses} false of {cases}, {read} of {cases} cracks read");
    assert!(
        falses <= 8,
        "{falses} of {cases} crack-free bowed profiles read a crack"
    );
    assert!(
        read >= cases - 2,
        "{read} of {cases} cracks on a bowed line read"
    );
}

/// The pavement's strip at the end of the view beside a stripe that covers the rest and
/// keeps a tenth of the texture under it (a thin thermoplastic, the emulator's paint): the
/// strip's own texture over its few millimetres can be as smooth as the stripe beside its
/// wall, but over the whole stripe the stripe is the smoother — the strip is the pavement,
/// no crack the view cuts (issue #16, session 23: `none-paint-stripe` 17.9–19.3 → 15.5–16.9 %
/// false; here 8 of 60 read so before, 3 after, 2 since session 25). A crack the view cuts
/// on the same road is still read.
#[test]
fn a_stripe_that_keeps_some_texture_is_judged_over_its_whole_length() {
    strips_beside_bands_are_no_cut_cracks(2323, 60, 4, |side, rng| {
        let s = Surface {
            corr_mm: 10.0 + 10.0 * rng.uniform(),
            noise: 0.02 + 0.03 * rng.uniform(),
            ..base(0.2 + 0.2 * rng.uniform())
        };
        let edge = 37.5 - 10.0 - 15.0 * rng.uniform();
        let height = 0.5 + 2.5 * rng.uniform();
        // Smooth over 2 mm (a dense asphalt's relief is its aggregate's: little of it at the
        // sensor's spacing), the noise added after.
        let rough = surface(&Surface { noise: 0.0, ..s }, rng);
        let road: Vec<f32> = (0..rough.len())
            .map(|i| {
                let w = &rough[i.saturating_sub(7)..(i + 8).min(rough.len())];
                w.iter().sum::<f32>() / w.len() as f32 + (s.noise * rng.gauss()) as f32
            })
            .collect();
        let mut h = road.clone();
        for (i, v) in h.iter_mut().enumerate() {
            if side * (i as f64 - 255.5) * SPACING < edge {
                *v = (height + 0.1 * *v as f64 + 0.02 * rng.gauss()) as f32;
            }
        }
        (h, road)
    });
}

/// The pavement's strip at the end of the view beside an overbanded seal is no crack the
/// view cuts, even where the band's edge is no smooth wall: the sealant fills the texture's
/// voids up to its top, the stones that stand higher show through, and over its last 3 mm
/// it feathers down to the road (issue #16, session 25: the emulator's `none-overband`;
/// here 7 of 60 read so before the coating the block test finds was trusted beside a cut
/// crack's wall, 1 now). A crack the view cuts on the same road is still read.
#[test]
fn the_road_beside_a_feathered_overband_is_no_crack_cut_by_the_view() {
    strips_beside_bands_are_no_cut_cracks(2525, 60, 3, |side, rng| {
        let s = Surface {
            corr_mm: 1.0 + 9.0 * rng.uniform(),
            noise: 0.02 + 0.03 * rng.uniform(),
            ..base(0.1 + 0.2 * rng.uniform())
        };
        // The band's edge 3–20 mm from the end of the view, its top 0.5–3 mm above the
        // road's mean.
        let edge = 37.5 - 3.0 - 17.0 * rng.uniform();
        let height = 0.5 + 2.5 * rng.uniform();
        let road = surface(&s, rng);
        let mut h = road.clone();
        for (i, v) in h.iter_mut().enumerate() {
            let inside = edge - side * (i as f64 - 255.5) * SPACING;
            if inside > 0.0 {
                let top = height * (inside / 3.0).min(1.0);
                let smooth = top + 0.1 * *v as f64 + 0.02 * rng.gauss();
                *v = (*v as f64).max(smooth) as f32;
            }
        }
        (h, road)
    });
}

/// A coating's run length at a point: the set bits through that point's block, and 0 off
/// it — at either end of the mask too.
#[test]
fn a_coatings_run_is_counted_through_the_point() {
    let c = Coating {
        mask: 0b1100_0000_0000_0000_0000_0000_0111_0110 | 1 << 16,
        block: 32,
    };
    let runs: Vec<u32> = (0..32).map(|b| c.run_at(b * 32 + 5)).collect();
    let mut want = [0u32; 32];
    want[1] = 2;
    want[2] = 2;
    want[4] = 3;
    want[5] = 3;
    want[6] = 3;
    want[16] = 1;
    want[30] = 2;
    want[31] = 2;
    assert_eq!(runs, want);
    assert_eq!(c.run_at(32 * 32), 0);
    assert_eq!(
        Coating {
            mask: u32::MAX,
            block: 16
        }
        .run_at(0),
        32
    );
    assert_eq!(
        Coating {
            mask: u32::MAX,
            block: 16
        }
        .run_at(511),
        32
    );
    assert_eq!(Coating::NONE.run_at(0), 0);
}

/// What [`coatings`] finds in 16 blocks of 32 points with these top-hat variances and
/// levels (in the depression: larger is lower), the sensor's noise 0.02 mm everywhere.
fn coated_blocks(variance: &[f32; 16], levels: &[f32; 16]) -> u32 {
    let mut rng = Rng(7);
    let orig: Vec<f32> = (0..16 * 32).map(|_| (0.02 * rng.gauss()) as f32).collect();
    let opening = vec![0f32; 16 * 32];
    let mut mean = *levels;
    coatings::<32>(&orig, &opening, variance, &mut mean, 0.3).0
}

/// A coating over blocks 0–9 (noise-smooth, 1.5 mm above the road), its edge in block 10,
/// rough pavement in 11–15: the variances and levels the tests below start from.
fn a_coating_and_its_pavement() -> ([f32; 16], [f32; 16]) {
    let mut variance = [0.0004f32; 16];
    let mut levels = [-1.5f32; 16];
    variance[10] = 0.14;
    levels[10] = -0.7;
    for (b, (v, l)) in [
        (0.03, 0.1),
        (0.02, -0.2),
        (0.05, 0.0),
        (0.03, 0.2),
        (0.02, -0.1),
    ]
    .into_iter()
    .enumerate()
    {
        variance[11 + b] = v;
        levels[11 + b] = l;
    }
    (variance, levels)
}

const BLOCKS_0_TO_9: u32 = (1 << 10) - 1;

/// Issue #16, session 25: the block test's three rules of the overband. The coating alone is
/// found; so it is with two calm patches in its pavement (still as the coating, but a
/// coating's thickness below it: pavement), with a stone showing through it (one calm block
/// at its level between still ones), and with its pavement 3–3.5 mm below it where a
/// texture's trough lies under a 3 mm overband — but not with a crack's floor, 4.5 mm down,
/// in the blocks it would call pavement.
#[test]
fn the_coating_test_finds_an_overband_past_calm_pavement_stones_and_troughs_but_no_crack() {
    let (variance, levels) = a_coating_and_its_pavement();
    assert_eq!(coated_blocks(&variance, &levels), BLOCKS_0_TO_9);
    // Calm patches of the pavement at its own level.
    let (mut calm, mut calm_levels) = (variance, levels);
    for b in [12, 14] {
        calm[b] = 0.0005;
        calm_levels[b] = 0.1;
    }
    assert_eq!(coated_blocks(&calm, &calm_levels), BLOCKS_0_TO_9);
    // The same patches at the coating's level are more of the coating: no pavement there.
    let mut high = calm_levels;
    high[12] = -1.4;
    high[14] = -1.45;
    assert_eq!(coated_blocks(&calm, &high) & BLOCKS_0_TO_9, 0);
    // A stone through the sealant: block 5 calm, not still, at the coating's level.
    let mut stone = variance;
    stone[5] = 0.003;
    assert_eq!(coated_blocks(&stone, &levels), BLOCKS_0_TO_9);
    // A 3 mm overband over a trough of the texture: the pavement 3.1 mm below on average.
    let mut trough = levels;
    for l in &mut trough[..10] {
        *l = -3.1;
    }
    assert_eq!(coated_blocks(&variance, &trough), BLOCKS_0_TO_9);
    // A crack's floor in the "pavement", 4.5 mm below the stripe: no coating.
    let mut crack = levels;
    crack[12] = 3.0;
    let mut crack_variance = variance;
    crack_variance[12] = 0.04;
    assert_eq!(coated_blocks(&crack_variance, &crack), 0);
}

/// Over `cases` draws of a crack-free profile, the same road with a crack, the crack's centre
/// and width and a label for what was drawn: how many crack-free profiles the default
/// detector reads a crack on, and on how many cracked ones it reads the crack (within half
/// its width).
fn false_and_read(
    cases: usize,
    mut draw: impl FnMut() -> (Vec<f32>, Vec<f32>, f64, f64, String),
) -> (usize, usize) {
    let cfg = DetectorConfig::default();
    let (mut falses, mut read) = (0, 0);
    for _ in 0..cases {
        let (clear, cracked, centre, width, what) = draw();
        if let Some(c) = detect(&cfg, &clear, SPACING).unwrap().crack() {
            falses += 1;
            eprintln!("{what}, no crack: read {c:?}");
        }
        match detect(&cfg, &cracked, SPACING).unwrap().crack() {
            Some(c) if (c.offset_mm - centre).abs() <= 0.5 * width => read += 1,
            other => eprintln!("{what}, {width:.1} mm at {centre:.1}: {other:?}"),
        }
    }
    (falses, read)
}

/// A road whose relief grows with the length looked at — dense texture over a Brownian long
/// wave, the unevenness of ISO 8608 (a displacement PSD ∝ n⁻²) — varies most over the
/// widest notch, of which a 75 mm view holds no two clear of each other: its spread is
/// grown from the level below's by √2, not taken as it is (issue #16, session 30: 28 of
/// these 300 crack-free profiles read a crack before, 22 since; what is left are narrower
/// valleys of the wave). Cracks 10–25 mm wide on the same roads are still read (299 either
/// way).
#[test]
fn a_long_waved_road_s_widest_notches_are_no_crack_and_a_wide_crack_on_one_is_read() {
    let mut rng = Rng(3030);
    let cases = 300;
    let (falses, read) = false_and_read(cases, || {
        let s = Surface {
            corr_mm: 1.0 + 3.0 * rng.uniform(),
            ..base(0.1 + 0.2 * rng.uniform())
        };
        // The wave's RMS change over the whole view, 0.5–2 mm.
        let step = (0.5 + 1.5 * rng.uniform()) / (s.n as f64).sqrt();
        let wave = |h: &mut Vec<f32>, rng: &mut Rng| {
            let mut w = 0.0;
            for v in h.iter_mut() {
                w += step * rng.gauss();
                *v += w as f32;
            }
        };
        let mut clear = surface(&s, &mut rng);
        wave(&mut clear, &mut rng);
        let mut h = surface(&s, &mut rng);
        wave(&mut h, &mut rng);
        let width = 10.0 + 15.0 * rng.uniform();
        let centre = (37.5 - width / 2.0 - 5.0) * (2.0 * rng.uniform() - 1.0);
        cut_crack(&mut h, SPACING, centre, width, 3.0 + 3.0 * rng.uniform());
        (clear, h, centre, width, format!("step {step:.3} mm"))
    });
    eprintln!("long-waved: {falses} false of {cases}, {read} of {cases} wide cracks read");
    assert!(
        falses <= 24,
        "{falses} of {cases} crack-free long-waved profiles read a crack"
    );
    assert!(
        read >= cases - 4,
        "{read} of {cases} wide cracks on a long-waved road read"
    );
}
