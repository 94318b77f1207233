//! Named families of single profiles with known truth, for judging a crack detector
//! (issue #16): cross-sections, textures, sensor effects and look-alikes, all made by the
//! emulator's own `[scan]` options — so a closed-loop run can use any of them too — and
//! scored the way the independent testers scored `acsm.detect_crack`: a hit is a reading
//! within max(w/2, 1.5 mm) of the true centre, w the crack's width along the scan line.
//!
//! Every profile is a fresh emulator and a straight crack crossing the scan line at a random
//! offset and angle (±25° off the heading); `seed` fixes all of it. The families are built
//! from the physics of the road and the sensor, not from any detector's failures: ranges are
//! those of road surveys (texture RMS, crack widths and depths) and of triangulation sensors
//! (spot size, camera angle, resolution).

use crate::crack::Crack;
use crate::emulator::{LssEmulator, ScanConfig, Section};
use crate::rng::Rng;
use crate::texture::TextureKind;
use acsm_core::detector::{Detection, DetectorConfig, detect};
use acsm_core::geometry::{Point, Pose};

/// What a family varies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    /// A crack of `section` on a flat road (RMS 0.02 mm), 0.02 mm noise.
    Flat(Option<Section>),
    /// A crack on dense-graded asphalt (RMS 0.2–0.4 mm), depth ≥ 3× the RMS, wall slope
    /// 2d/w ≥ 0.2, and one sensor effect (or none, or each with probability ½).
    Dense(Option<Section>, Effect),
    /// Two cracks: the main one and a narrower, shallower one beside it.
    SecondCrack,
    /// A crack beside a pothole step of 5–10 mm.
    PotholeStep,
    /// A crack beside the edge of a paint stripe.
    PaintEdge,
    /// A crack on dense asphalt that the end of the field of view cuts: 30–70 % of its width
    /// in view, at either end (as at a sharp turn, before the tracker turns with it).
    CutByView,
    /// A crack on a coarse texture (RMS 0.8–1.5 mm): open-graded or chip seal.
    Coarse(TextureKind),
    /// A hairline crack: a V 1–2 mm wide and 3–10 mm deep (at least 3 RMS) in dense-graded
    /// asphalt, seen by a camera 15–35° off the laser from either side ([`Effect::Occlusion`])
    /// — mostly the camera's shadow: its floor and the wall beyond are no reading.
    Hairline,
    /// A forked crack ([`Section::Branched`]: two branches side by side, 6–20 mm over both)
    /// on dense-graded asphalt.
    Branched,
    /// A crack on tined concrete: grooves 2.5–3.5 mm wide, 1.5–4 mm deep, every 12–25 mm,
    /// within 30° of the crack's direction (a crack of a concrete road mostly runs with
    /// its tining: transverse cracks along transverse tining, longitudinal along
    /// longitudinal); the crack at least 4 mm wide and twice the grooves' depth.
    Tined,
    /// The same crossing the tining at 60–90° (a longitudinal crack through transverse
    /// tining): the scan line runs along the grooves, in one, beside one or across one.
    TinedAcross,
    /// No crack in view, on a texture.
    NoCrack(TextureKind),
    /// No crack in view, on the dense-graded texture of the crack families (correlation
    /// 2–8 mm: longer than `none-dense`'s 1–5 mm, so its valleys are wider).
    NoCrackDenseGraded,
    /// The same seen through a sensor effect: a bowed line ([`Effect::Bow`], the road's
    /// texture curved by the sensor), or each effect with probability ½
    /// ([`Effect::EachHalf`]: what the sensor's own faults read as), or one of them.
    NoCrackSensed(Effect),
    /// No crack; two adjacent outliers 4–6 mm down (a dirt speck, a multipath pair).
    TwoOutliers,
    /// A sealed crack: a smooth band flush with the road.
    Sealed,
    /// A crack sealed with an overband: sealant squeegeed 30–100 mm wide over it, its top
    /// 0.5–3 mm above the road's mean, feathered at the edges — no crack to follow, and
    /// road on both sides of a raised band (where the paint stripe has it on one).
    Overband,
    /// No crack; a raised smooth band — a paint stripe, or an overbanded seal — 0.5–3 mm
    /// proud of the road from 10–25 mm inside one end of the view to beyond the other (the
    /// road's own level only between its edge and that end).
    PaintStripe,
}

/// The sensor effect of a [`Kind::Dense`] family.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Effect {
    None,
    Noise,
    Quantum,
    Occlusion,
    Blur,
    DropoutRuns,
    Spikes,
    RollAndSlope,
    /// The sensor's line bowed 0.3–2 mm from its middle to its ends, either way.
    Bow,
    /// Each of the above with probability ½.
    EachHalf,
}

/// A named family.
#[derive(Clone, Copy, Debug)]
pub struct Family {
    pub name: &'static str,
    pub kind: Kind,
}

/// Every family, in the order of `docs/results.md`'s table.
pub const FAMILIES: &[Family] = &[
    Family {
        name: "v-flat",
        kind: Kind::Flat(Some(Section::V)),
    },
    Family {
        name: "u-flat",
        kind: Kind::Flat(Some(Section::U)),
    },
    Family {
        name: "box-flat",
        kind: Kind::Flat(Some(Section::Box)),
    },
    Family {
        name: "trapezoid-flat",
        kind: Kind::Flat(Some(Section::Trapezoid)),
    },
    Family {
        name: "spalled-flat",
        kind: Kind::Flat(Some(Section::Spalled)),
    },
    Family {
        name: "v-dense",
        kind: Kind::Dense(Some(Section::V), Effect::None),
    },
    Family {
        name: "u-dense",
        kind: Kind::Dense(Some(Section::U), Effect::None),
    },
    Family {
        name: "dense",
        kind: Kind::Dense(None, Effect::None),
    },
    Family {
        name: "branched",
        kind: Kind::Branched,
    },
    Family {
        name: "dense+noise",
        kind: Kind::Dense(None, Effect::Noise),
    },
    Family {
        name: "dense+quantum",
        kind: Kind::Dense(None, Effect::Quantum),
    },
    Family {
        name: "dense+occlusion",
        kind: Kind::Dense(None, Effect::Occlusion),
    },
    Family {
        name: "dense+blur",
        kind: Kind::Dense(None, Effect::Blur),
    },
    Family {
        name: "dense+dropout-runs",
        kind: Kind::Dense(None, Effect::DropoutRuns),
    },
    Family {
        name: "dense+spikes",
        kind: Kind::Dense(None, Effect::Spikes),
    },
    Family {
        name: "dense+roll-slope",
        kind: Kind::Dense(None, Effect::RollAndSlope),
    },
    Family {
        name: "dense+bow",
        kind: Kind::Dense(None, Effect::Bow),
    },
    Family {
        name: "dense+each-half",
        kind: Kind::Dense(None, Effect::EachHalf),
    },
    Family {
        name: "hairline",
        kind: Kind::Hairline,
    },
    Family {
        name: "second-crack",
        kind: Kind::SecondCrack,
    },
    Family {
        name: "pothole-step",
        kind: Kind::PotholeStep,
    },
    Family {
        name: "paint-edge",
        kind: Kind::PaintEdge,
    },
    Family {
        name: "cut-by-view",
        kind: Kind::CutByView,
    },
    Family {
        name: "open-graded",
        kind: Kind::Coarse(TextureKind::OpenGraded),
    },
    Family {
        name: "chip-seal",
        kind: Kind::Coarse(TextureKind::ChipSeal),
    },
    Family {
        name: "tined",
        kind: Kind::Tined,
    },
    Family {
        name: "tined-across",
        kind: Kind::TinedAcross,
    },
    Family {
        name: "none-value",
        kind: Kind::NoCrack(TextureKind::Value),
    },
    Family {
        name: "none-dense",
        kind: Kind::NoCrack(TextureKind::Dense),
    },
    Family {
        name: "none-dense-graded",
        kind: Kind::NoCrackDenseGraded,
    },
    Family {
        name: "none-bowed",
        kind: Kind::NoCrackSensed(Effect::Bow),
    },
    Family {
        name: "none-each-half",
        kind: Kind::NoCrackSensed(Effect::EachHalf),
    },
    Family {
        name: "none-open-graded",
        kind: Kind::NoCrack(TextureKind::OpenGraded),
    },
    Family {
        name: "none-chip-seal",
        kind: Kind::NoCrack(TextureKind::ChipSeal),
    },
    Family {
        name: "none-tined",
        kind: Kind::NoCrack(TextureKind::Tined),
    },
    Family {
        name: "two-outliers",
        kind: Kind::TwoOutliers,
    },
    Family {
        name: "sealed",
        kind: Kind::Sealed,
    },
    Family {
        name: "none-paint-stripe",
        kind: Kind::PaintStripe,
    },
    Family {
        name: "none-overband",
        kind: Kind::Overband,
    },
];

/// A sensor's sampling of the scan line: how many points over how wide a view (the MVS-30
/// of §3.2: 512 over 75 mm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sampling {
    pub points: usize,
    pub fov_mm: f64,
}

impl Default for Sampling {
    fn default() -> Self {
        Self {
            points: 512,
            fov_mm: 75.0,
        }
    }
}

/// The truth of a profile with a crack in view.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Truth {
    /// Where the centreline crosses the scan line (mm along n̂ from the sensor centre).
    pub offset_mm: f64,
    /// Width along the scan line (mm) and depth.
    pub width_mm: f64,
    pub depth_mm: f64,
    /// The texture's RMS (mm).
    pub roughness_mm: f64,
    /// The second crack's crossing, if there is one.
    pub second_mm: Option<f64>,
}

impl Truth {
    /// How far off a reading may be and still be this crack (the testers' rule).
    pub fn tolerance_mm(&self) -> f64 {
        (0.5 * self.width_mm).max(1.5)
    }
    /// Wall slope 2d/w across the crack.
    pub fn slope(&self) -> f64 {
        2.0 * self.depth_mm / self.width_mm
    }
}

/// One profile of a family.
#[derive(Clone, Debug)]
pub struct Case {
    pub heights_mm: Vec<f32>,
    pub spacing_mm: f64,
    /// None: no crack in view (any reading is a false crack).
    pub truth: Option<Truth>,
    pub scan: ScanConfig,
    /// `two-outliers`: the same profile before the pair of outliers was put in, to tell a
    /// false crack the pair makes from one the texture makes on its own.
    pub without_outliers: Option<Vec<f32>>,
}

fn between(rng: &mut Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * rng.uniform()
}

fn any_section(rng: &mut Rng) -> Section {
    [
        Section::Box,
        Section::V,
        Section::U,
        Section::Trapezoid,
        Section::Spalled,
    ][(rng.next_u64() % 5) as usize]
}

impl Family {
    pub fn by_name(name: &str) -> Option<&'static Family> {
        FAMILIES.iter().find(|f| f.name == name)
    }

    /// Whether its profiles have no crack in view (their rate is a false rate).
    pub fn crack_free(&self) -> bool {
        matches!(
            self.kind,
            Kind::NoCrack(_)
                | Kind::NoCrackDenseGraded
                | Kind::NoCrackSensed(_)
                | Kind::TwoOutliers
                | Kind::Sealed
                | Kind::Overband
                | Kind::PaintStripe
        )
    }

    /// The profile of this family for `seed`.
    pub fn case(&self, seed: u64) -> Case {
        self.case_sampled(seed, Sampling::default())
    }

    /// The profile of this family for `seed` on another sensor's sampling: the same road
    /// and crack draws, seen by `sampling.points` over `sampling.fov_mm`.
    pub fn case_sampled(&self, seed: u64, sampling: Sampling) -> Case {
        let mut rng = Rng::new(seed ^ hash(self.name));
        let mut scan = ScanConfig {
            dropout: 0.0,
            noise_mm: 0.02,
            roughness_mm: 0.02,
            correlation_mm: 3.0,
            wall_mm: 0.3,
            points: sampling.points,
            fov_mm: sampling.fov_mm,
            ..ScanConfig::default()
        };
        // The crack: width w (rim to rim) and depth d, defaults of a dense family.
        let (w, d);
        let mut in_view = true;
        match self.kind {
            Kind::Flat(section) => {
                scan.section = section.unwrap_or(Section::Box);
                w = between(&mut rng, 2.0, 25.0);
                d = between(&mut rng, 1.0, 12.0);
            }
            Kind::Dense(section, effect) => {
                dense(&mut scan, &mut rng);
                scan.section = section.unwrap_or_else(|| any_section(&mut rng));
                w = between(&mut rng, 3.0, 15.0);
                // Depth at least 3 RMS and a wall slope 2d/w of at least 0.2.
                d = between(&mut rng, (3.0 * scan.roughness_mm).max(0.1 * w), 10.0);
                apply(effect, &mut scan, &mut rng);
            }
            Kind::SecondCrack => {
                dense(&mut scan, &mut rng);
                scan.section = any_section(&mut rng);
                w = between(&mut rng, 4.0, 12.0);
                d = between(
                    &mut rng,
                    (3.0 * scan.roughness_mm).max(0.1 * w).max(2.0),
                    10.0,
                );
                scan.second_crack_scale = between(&mut rng, 0.3, 0.7);
            }
            Kind::Hairline => {
                dense(&mut scan, &mut rng);
                scan.section = Section::V;
                w = between(&mut rng, 1.0, 2.0);
                d = between(&mut rng, (3.0 * scan.roughness_mm).max(3.0), 10.0);
                apply(Effect::Occlusion, &mut scan, &mut rng);
            }
            Kind::PotholeStep | Kind::PaintEdge | Kind::CutByView => {
                dense(&mut scan, &mut rng);
                scan.section = any_section(&mut rng);
                w = between(&mut rng, 3.0, 12.0);
                d = between(&mut rng, (3.0 * scan.roughness_mm).max(0.1 * w), 10.0);
            }
            Kind::Coarse(texture) => {
                scan.texture = texture;
                scan.roughness_mm = between(&mut rng, 0.8, 1.5);
                scan.correlation_mm = if texture == TextureKind::ChipSeal {
                    between(&mut rng, 6.0, 10.0)
                } else {
                    between(&mut rng, 8.0, 14.0)
                };
                scan.section = any_section(&mut rng);
                w = between(&mut rng, 4.0, 20.0);
                d = between(&mut rng, (3.0 * scan.roughness_mm).max(0.1 * w), 12.0);
            }
            Kind::Branched => {
                dense(&mut scan, &mut rng);
                scan.section = Section::Branched;
                w = between(&mut rng, 6.0, 20.0);
                d = between(&mut rng, (3.0 * scan.roughness_mm).max(0.1 * w), 10.0);
            }
            Kind::Tined | Kind::TinedAcross => {
                tined(&mut scan, &mut rng);
                if self.kind == Kind::TinedAcross {
                    let a = between(&mut rng, 60.0, 90.0);
                    scan.tine_deg = if rng.uniform() < 0.5 { a } else { -a };
                }
                scan.section = any_section(&mut rng);
                w = between(&mut rng, 4.0, 15.0);
                d = between(&mut rng, 2.0 * scan.tine_depth_mm, 12.0);
            }
            Kind::NoCrack(texture) => {
                scan.texture = texture;
                match texture {
                    TextureKind::OpenGraded | TextureKind::ChipSeal => {
                        scan.roughness_mm = between(&mut rng, 0.8, 1.5);
                        scan.correlation_mm = between(&mut rng, 6.0, 14.0);
                    }
                    TextureKind::Tined => tined(&mut scan, &mut rng),
                    _ => {
                        scan.roughness_mm = between(&mut rng, 0.05, 0.4);
                        scan.correlation_mm = between(&mut rng, 1.0, 5.0);
                    }
                }
                scan.noise_mm = between(&mut rng, 0.02, 0.1);
                w = 6.0;
                d = 5.0;
                in_view = false;
            }
            Kind::PaintStripe => {
                dense(&mut scan, &mut rng);
                scan.paint_height_mm = between(&mut rng, 0.5, 3.0);
                w = 6.0;
                d = 5.0;
                in_view = false;
            }
            Kind::TwoOutliers | Kind::NoCrackDenseGraded => {
                dense(&mut scan, &mut rng);
                w = 6.0;
                d = 5.0;
                in_view = false;
            }
            Kind::NoCrackSensed(effect) => {
                dense(&mut scan, &mut rng);
                apply(effect, &mut scan, &mut rng);
                w = 6.0;
                d = 5.0;
                in_view = false;
            }
            Kind::Sealed => {
                dense(&mut scan, &mut rng);
                scan.sealed = true;
                w = between(&mut rng, 5.0, 30.0);
                d = 5.0;
            }
            Kind::Overband => {
                dense(&mut scan, &mut rng);
                scan.sealed = true;
                w = between(&mut rng, 3.0, 20.0);
                d = 5.0;
                scan.overband_mm = between(&mut rng, 30.0, 100.0);
                scan.overband_height_mm = between(&mut rng, 0.5, 3.0);
            }
        }
        let half = scan.fov_mm / 2.0;
        let angle = between(&mut rng, -25f64, 25.0).to_radians();
        let along = 1.0 / angle.cos();
        let room = half - 0.5 * w * along - 3.0;
        let mut offset = between(&mut rng, -room, room);
        // Distractors beside the crack: on the side with more room.
        let side = if offset < 0.0 { 1.0 } else { -1.0 };
        let mut second = None;
        match self.kind {
            Kind::SecondCrack => {
                let k = scan.second_crack_scale;
                // Both within view: centre the pair.
                let gap = between(
                    &mut rng,
                    0.5 * w * (1.0 + k) + 3.0,
                    0.5 * w * (1.0 + k) + 15.0,
                );
                offset = -side * 0.5 * gap * along + between(&mut rng, -3.0, 3.0);
                scan.second_crack_mm = side * gap;
                second = Some(offset + side * gap * along);
            }
            Kind::PotholeStep => {
                scan.step_at_mm = side * (0.5 * w + between(&mut rng, 2.0, 12.0));
                scan.step_mm = between(&mut rng, 5.0, 10.0);
            }
            Kind::PaintEdge => {
                scan.paint_mm = side * (0.5 * w + between(&mut rng, 2.0, 12.0));
            }
            Kind::CutByView => {
                // The part in view, from the inner rim to the end: a fraction of the width.
                let in_view = between(&mut rng, 0.3, 0.7);
                offset = -side * (half + (0.5 - in_view) * w * along);
            }
            _ => {}
        }
        if !in_view {
            // The crack lies well outside the field of view.
            offset = half + 200.0;
        }
        if self.kind == Kind::PaintStripe {
            // The crack out of view on either side; the stripe from 10–25 mm inside the
            // other end of the view (a signed distance from the crack, across it) on away.
            offset *= side;
            let edge = side * (half - between(&mut rng, 10.0, 25.0));
            scan.paint_mm = (edge - offset) * angle.cos();
        }
        // The tool at the origin heading +x: the scan line runs along +y at x = lookahead,
        // and the crack crosses it at `offset` at `angle` off the heading.
        let tool = Pose::new(0.0, 0.0, 0.0);
        let at = Point::new(scan.lookahead_mm, offset);
        let dir = Point::new(angle.cos(), angle.sin());
        let crack = Crack::from_vertices(&[at - dir * 400.0, at + dir * 400.0], w, d);
        let mut lss = LssEmulator::new(scan, seed);
        let mut heights_mm = vec![0f32; scan.points];
        lss.scan(&crack, &tool, &mut heights_mm);
        let mut without_outliers = None;
        if self.kind == Kind::TwoOutliers {
            without_outliers = Some(heights_mm.clone());
            let i = 40 + (rng.next_u64() % (scan.points as u64 - 80)) as usize;
            heights_mm[i] -= between(&mut rng, 4.0, 6.0) as f32;
            heights_mm[i + 1] -= between(&mut rng, 4.0, 6.0) as f32;
        }
        let truth = (in_view && !scan.sealed).then_some(Truth {
            offset_mm: offset,
            width_mm: w * along,
            depth_mm: d,
            roughness_mm: scan.roughness_mm,
            second_mm: second,
        });
        Case {
            heights_mm,
            spacing_mm: scan.spacing_mm(),
            truth,
            scan,
            without_outliers,
        }
    }
}

/// Dense-graded asphalt: RMS 0.2–0.4 mm, correlation 2–8 mm, 0.02–0.05 mm noise (the
/// texture of every crack family on dense asphalt and of `two-outliers`; `none-dense` draws
/// RMS 0.05–0.4 mm and correlation 1–5 mm).
fn dense(scan: &mut ScanConfig, rng: &mut Rng) {
    scan.texture = TextureKind::Dense;
    scan.roughness_mm = between(rng, 0.2, 0.4);
    scan.correlation_mm = between(rng, 2.0, 8.0);
    scan.noise_mm = between(rng, 0.02, 0.05);
}

/// Tined concrete: the mortar's drag texture RMS 0.05–0.2 mm (correlation 1–4 mm) and
/// grooves 2.5–3.5 mm wide, 1.5–4 mm deep (worn to new), every 12–25 mm, within 30° of the
/// x axis (the crack's direction, within 25°).
fn tined(scan: &mut ScanConfig, rng: &mut Rng) {
    scan.texture = TextureKind::Tined;
    scan.roughness_mm = between(rng, 0.05, 0.2);
    scan.correlation_mm = between(rng, 1.0, 4.0);
    scan.noise_mm = between(rng, 0.02, 0.05);
    scan.tine_spacing_mm = between(rng, 12.0, 25.0);
    scan.tine_width_mm = between(rng, 2.5, 3.5);
    scan.tine_depth_mm = between(rng, 1.5, 4.0);
    scan.tine_deg = between(rng, -30.0, 30.0);
}

/// A sensor effect at a strength drawn from the range of real triangulation sensors.
fn apply(effect: Effect, scan: &mut ScanConfig, rng: &mut Rng) {
    let all = [
        Effect::Noise,
        Effect::Quantum,
        Effect::Occlusion,
        Effect::Blur,
        Effect::DropoutRuns,
        Effect::Spikes,
        Effect::RollAndSlope,
        Effect::Bow,
    ];
    let one = |e: Effect, scan: &mut ScanConfig, rng: &mut Rng| match e {
        Effect::Noise => scan.noise_mm = between(rng, 0.02, 0.2),
        Effect::Quantum => scan.quantum_mm = between(rng, 0.1, 0.4),
        Effect::Occlusion => {
            let a = between(rng, 15.0, 35.0);
            scan.occlusion_deg = if rng.uniform() < 0.5 { a } else { -a };
        }
        Effect::Blur => scan.blur_mm = between(rng, 0.2, 1.0),
        Effect::DropoutRuns => {
            scan.dropout = between(rng, 0.03, 0.15);
            scan.dropout_run = between(rng, 2.0, 10.0);
        }
        Effect::Spikes => {
            scan.spikes = between(rng, 1.0, 4.0);
            scan.spike_points = 3;
            scan.spike_mm = between(rng, 2.0, 8.0);
        }
        Effect::RollAndSlope => {
            scan.roll_deg = between(rng, -5.0, 5.0);
            scan.cross_slope = between(rng, -0.03, 0.03);
            scan.range_offset_mm = between(rng, -5.0, 5.0);
        }
        Effect::Bow => {
            let b = between(rng, 0.3, 2.0);
            scan.bow_mm = if rng.uniform() < 0.5 { b } else { -b };
        }
        Effect::None | Effect::EachHalf => {}
    };
    match effect {
        Effect::EachHalf => {
            for e in all {
                if rng.uniform() < 0.5 {
                    one(e, scan, rng);
                }
            }
        }
        e => one(e, scan, rng),
    }
}

fn hash(name: &str) -> u64 {
    name.bytes().fold(0xCBF2_9CE4_8422_2325u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x100_0000_01B3)
    })
}

/// How a detector did on one profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Outcome {
    /// The crack, this far off (mm).
    Hit(f64),
    /// A reading, but not the crack (on the second crack if `second`).
    Wrong { second: bool },
    /// No reading of a crack that is there.
    Missed,
    /// A reading where there is no crack.
    False,
    /// No reading, no crack.
    Clear,
}

/// Scores one detection against the truth.
pub fn score(case: &Case, detection: &Detection) -> Outcome {
    match (case.truth, detection.crack()) {
        (Some(t), Some(c)) => {
            let err = (c.offset_mm - t.offset_mm).abs();
            if err <= t.tolerance_mm() {
                Outcome::Hit(err)
            } else {
                let second = t
                    .second_mm
                    .is_some_and(|s| (c.offset_mm - s).abs() <= t.tolerance_mm());
                Outcome::Wrong { second }
            }
        }
        (Some(_), None) => Outcome::Missed,
        (None, Some(_)) => Outcome::False,
        (None, None) => Outcome::Clear,
    }
}

/// A family's figures for one detector.
#[derive(Clone, Debug, Default)]
pub struct Figures {
    pub profiles: usize,
    pub hits: usize,
    pub wrong: usize,
    pub wrong_second: usize,
    pub missed: usize,
    pub false_cracks: usize,
    /// False cracks with confidence ≥ 0.5.
    pub confident_false: usize,
    /// `two-outliers`: false cracks the pair of outliers made — the profile without them
    /// reads none there (no crack, or one farther than max(w/2, 1.5 mm) away) — and those of
    /// them with confidence ≥ 0.5.
    pub outlier_false: usize,
    pub confident_outlier_false: usize,
    /// Offset errors of the hits (mm), sorted.
    pub errors_mm: Vec<f64>,
    /// (score, confidence, was the crack) of every reading.
    pub readings: Vec<(f64, f64, bool)>,
}

impl Figures {
    /// Share of the profiles with a crack that were hit (NaN without cracks).
    pub fn hit_rate(&self) -> f64 {
        let with = self.hits + self.wrong + self.missed;
        self.hits as f64 / with as f64
    }
    /// Share of the profiles without a crack that gave a reading.
    pub fn false_rate(&self) -> f64 {
        self.false_cracks as f64 / self.profiles as f64
    }
    pub fn error_quantile(&self, q: f64) -> f64 {
        if self.errors_mm.is_empty() {
            return f64::NAN;
        }
        let k = ((self.errors_mm.len() - 1) as f64 * q).round() as usize;
        self.errors_mm[k]
    }
}

/// Bands of score the groove detector's confidence is calibrated on
/// ([`acsm_core::detector::CALIBRATION`]): from the default `min_score` up.
pub const CALIBRATION_BANDS: [f64; 10] = [2.5, 2.75, 3.0, 3.5, 4.0, 5.0, 6.0, 8.0, 12.0, 20.0];

/// The calibration a set of readings (score, confidence, was the crack) gives: per band of
/// [`CALIBRATION_BANDS`], (the mean score of its readings — the band's start for the lowest
/// and the last, open-ended band —, the share that were the crack, readings), adjacent bands
/// pooled until the shares rise with the score; and, as (share, readings), those of the
/// readings under `min_score`: on a binder floor (under
/// [`acsm_core::detector::DEEP_SCORE_SHARE`] of it), then deep notches (up to it).
pub fn calibration(
    readings: &[(f64, f64, bool)],
    min_score: f64,
) -> (Vec<(f64, f64, usize)>, [(f64, usize); 2]) {
    let share =
        |r: &[&(f64, f64, bool)]| r.iter().filter(|x| x.2).count() as f64 / r.len().max(1) as f64;
    let mut bands: Vec<(Vec<f64>, usize, usize)> = Vec::new(); // (positions, hits, n)
    let last = CALIBRATION_BANDS.len() - 1;
    for (k, &lo) in CALIBRATION_BANDS.iter().enumerate() {
        let hi = CALIBRATION_BANDS
            .get(k + 1)
            .copied()
            .unwrap_or(f64::INFINITY);
        let inside: Vec<&(f64, f64, bool)> =
            readings.iter().filter(|r| r.0 >= lo && r.0 < hi).collect();
        let at = if k == 0 || k == last || inside.is_empty() {
            lo
        } else {
            inside.iter().map(|r| r.0).sum::<f64>() / inside.len() as f64
        };
        let hits = inside.iter().filter(|r| r.2).count();
        bands.push((vec![at], hits, inside.len()));
        // Pool adjacent violators.
        while bands.len() > 1 {
            let l = bands.len();
            let rate = |b: &(Vec<f64>, usize, usize)| b.1 as f64 / b.2.max(1) as f64;
            if rate(&bands[l - 2]) <= rate(&bands[l - 1]) {
                break;
            }
            let b = bands.pop().expect("two bands");
            let a = bands.last_mut().expect("two bands");
            a.0.extend(b.0);
            a.1 += b.1;
            a.2 += b.2;
        }
    }
    let knots = bands
        .iter()
        .flat_map(|(at, h, n)| {
            at.iter()
                .map(move |&x| (x, *h as f64 / (*n).max(1) as f64, *n))
        })
        .collect();
    let deep_from = acsm_core::detector::DEEP_SCORE_SHARE * min_score;
    let binder: Vec<_> = readings.iter().filter(|r| r.0 < deep_from).collect();
    let deep: Vec<_> = readings
        .iter()
        .filter(|r| r.0 >= deep_from && r.0 < min_score)
        .collect();
    (
        knots,
        [(share(&binder), binder.len()), (share(&deep), deep.len())],
    )
}

/// Per band of confidence `[lo, hi)` (the last closed), the readings' count, mean
/// confidence and share that were the crack: how well the confidence is calibrated.
pub fn reliability(
    readings: &[(f64, f64, bool)],
    edges: &[f64],
) -> Vec<(f64, f64, usize, f64, f64)> {
    edges
        .windows(2)
        .enumerate()
        .filter_map(|(k, w)| {
            let closed = k + 2 == edges.len();
            let inside: Vec<_> = readings
                .iter()
                .filter(|r| r.1 >= w[0] && (r.1 < w[1] || (closed && r.1 <= w[1])))
                .collect();
            (!inside.is_empty()).then(|| {
                let n = inside.len();
                let conf = inside.iter().map(|r| r.1).sum::<f64>() / n as f64;
                let share = inside.iter().filter(|r| r.2).count() as f64 / n as f64;
                (w[0], w[1], n, conf, share)
            })
        })
        .collect()
}

/// Runs `cfg`'s detector over `profiles` profiles of `family` from `first_seed`, keeping the
/// profiles that pass `keep` (e.g. a slope and depth filter).
pub fn evaluate(
    family: &Family,
    cfg: &DetectorConfig,
    first_seed: u64,
    profiles: usize,
    keep: impl Fn(&Case) -> bool,
) -> Figures {
    evaluate_sampled(family, cfg, first_seed, profiles, Sampling::default(), keep)
}

/// [`evaluate`] on another sensor's sampling ([`Family::case_sampled`]).
pub fn evaluate_sampled(
    family: &Family,
    cfg: &DetectorConfig,
    first_seed: u64,
    profiles: usize,
    sampling: Sampling,
    keep: impl Fn(&Case) -> bool,
) -> Figures {
    let mut f = Figures::default();
    for seed in first_seed..first_seed + profiles as u64 {
        let case = family.case_sampled(seed, sampling);
        if !keep(&case) {
            continue;
        }
        let d =
            detect(cfg, &case.heights_mm, case.spacing_mm).expect("families make valid profiles");
        f.profiles += 1;
        let outcome = score(&case, &d);
        if let Some(c) = d.crack() {
            f.readings
                .push((c.score, c.confidence, matches!(outcome, Outcome::Hit(_))));
        }
        match outcome {
            Outcome::Hit(e) => {
                f.hits += 1;
                f.errors_mm.push(e);
            }
            Outcome::Wrong { second } => {
                f.wrong += 1;
                f.wrong_second += second as usize;
            }
            Outcome::Missed => f.missed += 1,
            Outcome::False => {
                f.false_cracks += 1;
                let confident = d.crack().is_some_and(|c| c.confidence >= 0.5);
                f.confident_false += confident as usize;
                if let (Some(clean), Some(c)) = (&case.without_outliers, d.crack()) {
                    let alone =
                        detect(cfg, clean, case.spacing_mm).expect("families make valid profiles");
                    let same = alone.crack().is_some_and(|a| {
                        (a.offset_mm - c.offset_mm).abs() <= (0.5 * c.width_mm).max(1.5)
                    });
                    if !same {
                        f.outlier_false += 1;
                        f.confident_outlier_false += confident as usize;
                    }
                }
            }
            Outcome::Clear => {}
        }
    }
    f.errors_mm.sort_by(f64::total_cmp);
    f
}
