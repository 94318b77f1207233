//! The LSS crack-profile detector (§3.2, Fig 3.2, Fig 3.4): where, across the scan line, is
//! the crack?
//!
//! §3.2 finds a crack's edges where "the height difference between two consecutive points is
//! … greater than the average surface roughness". That works for the steep walls of a fresh
//! crack, but a per-point step cannot see a V groove's sloped walls (issue #16: a V 17 mm wide
//! and 8.8 mm deep was never found, and denser sampling made it worse). The default detector
//! here ([`Method::Groove`]) therefore looks at *shape over a scale*, with mathematical
//! morphology:
//!
//! 1. dropped points (NaN, ±inf, or heights beyond ±[`MAX_HEIGHT_MM`]) are bridged by linear
//!    interpolation (where that finds nothing, a run that may be a wall's shadow is held at
//!    its lower neighbour's level and the profile looked at again: a hairline crack is
//!    mostly shadow); a profile with fewer than half its points valid is "no crack"; another
//!    sensor's profile is looked at on the [`REFERENCE_POINTS`] its rules were set on
//!    (resampled over the same view, folded from twice them, or a half or a quarter of them
//!    taken as a fold of the reference);
//! 2. spikes — runs of up to `spike_points` points, up or down — are removed by an opening
//!    and a closing with a flat element just wider than the run (two adjacent outliers are no
//!    longer a confident crack);
//! 3. the **top-hat** T: the depression below the rims that bound it, from an opening of the
//!    depression with a flat element wider than `max_width_mm` (on a grid of 4-point blocks).
//!    It does not care how steep the walls are (V, U, trapezoid, spalled), and a range
//!    offset or a pothole step give no valley at all; a tilt is taken out first unless the
//!    road has a step;
//! 4. a **notch** at every width from 3 points (6 where the despiking takes runs of 3 or
//!    more: nothing is left that a 3-point notch sees better) doubling up to `max_width_mm` (every half
//!    block, from prefix sums): the mean of T over the notch less the mean over its *deeper*
//!    flank — the centre must lie below the road on both sides, so a notch beside a wall or
//!    a step answers nothing. Each width's best notch is scored against that width's own
//!    notches on this profile (their spread, away from what stands out, and the next best
//!    valley): texture is deep only over its correlation length, a crack over its whole
//!    width, so the averaging sets the two apart where a test of the deepest point cannot;
//! 5. the strongest notch scoring at least `min_score` (or 0.8 of it if its floor lies
//!    four times as far below the road's floor as the floor test below asks) is
//!    examined: its walls are where T crosses halfway down the notch's mean (walking
//!    out across floor bumps of 2 points), placed on the undespiked profile; its floor
//!    must lie `min_depth_rms` RMS heights of the road beside it (about a line on each
//!    side) and `min_depth_mm` below that road (a sealed crack's smooth band is level
//!    with the road; a hollow between stones is shallow), its deepest point below the
//!    road's floor — the level only the deepest 5 % of the rest of the profile reach —
//!    by `min_floor_margin` of the road's 5–95 % spread (a gap between two stones of a
//!    coarse texture reaches only the binder the texture shows elsewhere; a crack is
//!    cut below it: see `below_the_floor`), and its width at half depth within
//!    `min_width_mm..max_width_mm`;
//! 6. its centre is the midpoint of the two crossings, interpolated between points: exact for
//!    any symmetric cross-section, and on a vertical wall as sharp as the sampling.
//!
//! A crack the end of the view cuts (at a sharp turn, one wall in view) is no inner notch:
//! each width also scores a notch against each end with its one flank inside, which must
//! stand out `BORDER_PENALTY` times as much and be twice as deep; it reads the middle of
//! the part in view (see `cut_by_the_view`). Not read against an end: less of it in view
//! than a spike's run (`spike_points` + 1 points: a run of outliers touching the end is
//! beyond the despiking's reach), and a wall whose road is a coating — a paint stripe's or an
//! overbanded seal's edge: smooth to twice the sensor's noise, the pavement beyond it twice
//! as rough, the wall at most 3 mm high.
//!
//! Every loop runs over the points a fixed number of times: the work never depends on the
//! values (issue #16: a value-driven walk once hung on 1e37 and ±inf; the walks here are
//! bounded by the profile). Nothing allocates: the working arrays, six profiles of
//! [`MAX_POINTS`] `f32` and the coarse grid's (26 KiB, [`Scratch`]), are the caller's —
//! kept by the LSS pipeline from profile to profile, on the stack for [`detect`] — and a
//! few KiB more live on the stack (the floor test's histogram, the step test's block
//! means, the notches, the gradient method's fit points).
//!
//! The conventions, for every caller (the `.pyi` repeats them):
//! - heights in mm, **up positive** (a crack is lower than the road), NaN = dropped point;
//! - point `i` of `n` lies at `(i − (n−1)/2)·spacing` along the scan line from the sensor
//!   centre, i.e. the profile runs along n̂ (see [`crate::geometry`]): **offset > 0 = crack on
//!   the left** of the heading;
//! - `width_mm` is the width at half depth (for a V groove half its rim-to-rim width, for a
//!   vertical-walled crack the whole width); `depth_mm` is the floor's depth below the mean
//!   surface level; `roughness_mm` is the spread (standard deviation) of the top-hat outside
//!   the candidates, i.e. of the texture's own valleys; `confidence` is the calibrated
//!   probability that the reading is the crack (see [`confidence`]);
//! - `MIN_POINTS..=MAX_POINTS` points, `f32` heights (the sensor's own resolution is far
//!   coarser than `f32`'s), spacing within [`MIN_SPACING_MM`]..=[`MAX_SPACING_MM`] (a
//!   nanometre to a kilometre).
//!
//! [`Method::Gradient`] (today's detector until issue #16) and [`Method::Report`] (§3.2's
//! rule as written) are kept for comparison: `docs/results.md` measures all three.

use core::fmt;

/// Longest profile the detector takes (its working arrays, [`Scratch`], are sized for it).
pub const MAX_POINTS: usize = 1024;
/// Shortest profile worth analysing.
pub const MIN_POINTS: usize = 16;
/// The least point spacing a profile may have (a nanometre), and the most (a kilometre):
/// positive, finite and far from the subnormal numbers, where a spacing of 8e−323 mm kept
/// a few bits and a reading's width came out wider than the view (found by the detector's
/// fuzz target, session 28).
pub const MIN_SPACING_MM: f64 = 1e-6;
pub const MAX_SPACING_MM: f64 = 1e6;

/// Which detector runs (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Method {
    /// Morphological top-hat: shape over a scale (issue #16).
    #[default]
    Groove,
    /// Edges from per-point steps against the mean |Δh|, robust baseline (before issue #16).
    Gradient,
    /// §3.2 as written: the first fall and the next rise steeper than the mean |Δh|.
    Report,
}

/// Tuning of the detector; defaults suit the MVS-30 (75 mm, < 0.4 mm resolution, §3.2).
/// With the `serde` feature it is the `[detector]` section of a config file as it is.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct DetectorConfig {
    pub method: Method,
    /// Gradient and report methods: an edge step exceeds this many average roughnesses
    /// (mean |Δh|).
    pub edge_factor: f64,
    /// Gradient method: the crack floor lies at least this many RMS roughnesses below the
    /// surface.
    pub min_depth_sigma: f64,
    /// Groove method: the crack's floor (its mean between the walls) lies at least this many
    /// RMS heights of the road beside it below that road.
    pub min_depth_rms: f64,
    /// Groove method: a crack's notch stands this many spreads of this profile's valleys of
    /// its width above the next such valley (the reading's `score`).
    pub min_score: f64,
    /// ... and at least this deep in millimetres (the sensor's resolution).
    pub min_depth_mm: f64,
    /// Groove method: the crack's deepest point lies below the road's floor — the level
    /// only the deepest 5 % of the rest of the profile reach — by at least this share of the
    /// road's spread (its 5–95 % range). A gap between two stones of a coarse texture
    /// reaches down to the binder, which the texture shows elsewhere too; a crack is cut
    /// below it. 0 turns the test off.
    pub min_floor_margin: f64,
    /// Width at half depth, least and most (the most also sets the top-hat's element).
    pub min_width_mm: f64,
    pub max_width_mm: f64,
    /// Groove method: runs of up to this many points standing out of the profile (up or
    /// down) are spikes, not road (0..=8; 2 = a pair of outliers, issue #16). A crack must be
    /// wider than this to be seen: 2 points are 0.3 mm at 512 points over 75 mm.
    pub spike_points: u32,
    /// Groove method: the profile's points folded into one (their mean) before it looks —
    /// 1 (every point, the default), 2 or 4: a half or a quarter of the work for a coarser
    /// look (issue #15; what each costs and finds: `docs/results.md`, "The detector on a
    /// folded profile"). Its lengths in points are the same millimetres at any fold.
    pub fold: u32,
}

impl Default for DetectorConfig {
    fn default() -> Self {
        Self {
            method: Method::Groove,
            edge_factor: 4.0,
            min_depth_sigma: 3.0,
            min_depth_rms: 2.0,
            min_score: 2.5,
            min_depth_mm: 0.3,
            min_floor_margin: 0.2,
            min_width_mm: 0.25,
            max_width_mm: 40.0,
            spike_points: 4,
            fold: 1,
        }
    }
}

impl DetectorConfig {
    /// Every parameter in its range (NaN in none): a bad value is the caller's error, named.
    pub fn check(&self) -> Result<(), ProfileError> {
        let ranged = |key: &'static str, value: f64, lo: f64, hi: f64, expected: &'static str| {
            if value >= lo && value <= hi {
                Ok(())
            } else {
                Err(ProfileError::Config {
                    key,
                    value,
                    expected,
                })
            }
        };
        ranged("edge_factor", self.edge_factor, 0.1, 100.0, "0.1 to 100")?;
        ranged(
            "min_depth_sigma",
            self.min_depth_sigma,
            0.0,
            100.0,
            "0 to 100",
        )?;
        ranged("min_depth_rms", self.min_depth_rms, 0.0, 100.0, "0 to 100")?;
        ranged("min_score", self.min_score, 0.0, 1000.0, "0 to 1000")?;
        ranged("min_depth_mm", self.min_depth_mm, 0.0, 100.0, "0 to 100 mm")?;
        ranged(
            "min_floor_margin",
            self.min_floor_margin,
            0.0,
            10.0,
            "0 to 10",
        )?;
        ranged(
            "min_width_mm",
            self.min_width_mm,
            0.0,
            1000.0,
            "0 to 1000 mm",
        )?;
        ranged(
            "max_width_mm",
            self.max_width_mm,
            self.min_width_mm.max(0.01),
            1000.0,
            "above min_width_mm, at most 1000 mm",
        )?;
        ranged("spike_points", self.spike_points as f64, 0.0, 8.0, "0 to 8")?;
        if !matches!(self.fold, 1 | 2 | 4) {
            return Err(ProfileError::Config {
                key: "fold",
                value: self.fold as f64,
                expected: "1, 2 or 4",
            });
        }
        Ok(())
    }
}

/// A found crack.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CrackReading {
    /// Crack centre along the scan line from the sensor centre (mm, + = left, along n̂).
    pub offset_mm: f64,
    pub width_mm: f64,
    /// Floor depth below the fitted surface (mm).
    pub depth_mm: f64,
    /// 0..1: the calibrated probability that this is the crack ([`confidence`]; the
    /// gradient and report methods keep their old ramp of depth over roughness).
    pub confidence: f64,
    /// The detection statistic: how many spreads of this profile's own valleys of its width
    /// the crack stands out (groove; gradient: depth over RMS roughness). `confidence` is
    /// its calibrated probability.
    pub score: f64,
    /// The spread (mm) of the surface's own valleys the decision was made against.
    pub roughness_mm: f64,
}

/// Why there is no crack in a profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum NoCrack {
    TooFewValidPoints {
        valid: usize,
        needed: usize,
    },
    /// No falling edge followed by a rising edge passed the width and depth tests.
    NoEdgePair,
    /// Two like grooves and nothing else as deep: as wide and as deep as each other, far
    /// apart, standing far out of the land between them — two tines of a concrete road's
    /// tining in a view that holds only two, or a crack and a tine as alike. No one profile
    /// tells which, if either, is a crack (issue #16). `reading` is the groove the detector
    /// would have read, `twin` the other, measured at its half depth. (Taking the one
    /// nearer the crack last read was tried in the LSS pipeline and not kept: on the tined
    /// closed loop it lost more than it kept, `docs/results.md`.)
    Twins {
        reading: CrackReading,
        twin: CrackReading,
    },
}

/// The detector's answer for one profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Detection {
    Crack(CrackReading),
    NoCrack(NoCrack),
}

impl Detection {
    pub fn crack(&self) -> Option<&CrackReading> {
        match self {
            Self::Crack(c) => Some(c),
            Self::NoCrack(_) => None,
        }
    }
}

/// A profile the detector cannot take at all (a caller's bug, not a road condition).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ProfileError {
    Length {
        len: usize,
        min: usize,
        max: usize,
    },
    Spacing(f64),
    /// A [`DetectorConfig`] value out of its range.
    Config {
        key: &'static str,
        value: f64,
        expected: &'static str,
    },
}

impl fmt::Display for ProfileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::Length { len, min, max } => write!(
                f,
                "profile has {len} points; the detector takes {min}..={max}"
            ),
            Self::Spacing(s) => write!(
                f,
                "point spacing {s} mm must lie in {MIN_SPACING_MM:e}..={MAX_SPACING_MM:e} mm"
            ),
            Self::Config {
                key,
                value,
                expected,
            } => write!(f, "detector.{key} = {value}: expected {expected}"),
        }
    }
}

impl core::error::Error for ProfileError {}

/// A groove reading scoring under this is checked against the gradient method's.
const SECOND_OPINION: f64 = 4.0;

/// Heights beyond ±this (mm) are not road but a broken reading, treated as dropped: a
/// triangulation sensor's range is tens of millimetres, and the bound keeps every difference
/// of two heights finite in `f32` (issue #16: 1e37 beside ±inf hung the old edge walk).
pub const MAX_HEIGHT_MM: f32 = 1.0e4;

/// The detector's working arrays, sized for [`MAX_POINTS`] (about 26 KiB), kept by a caller
/// that runs it every cycle ([`crate::pipeline::LssPipeline`]) and passed to
/// [`detect_with`]. On the stack they were zeroed on every call — arrays twice the length of
/// a 512-point profile, 7 % of the detector's instructions on the Cortex-M4F (issue #15) —
/// and what the detector writes before it reads does not need it: no value is carried from
/// one profile to the next (a test runs it on a scratch full of NaN and of another
/// profile's values).
#[derive(Clone)]
pub struct Scratch {
    /// The bridged heights, then the groove method's depression.
    h: [f32; MAX_POINTS],
    work: Work,
}

/// The groove method's arrays besides the depression (see [`Scratch`]).
#[derive(Clone)]
struct Work {
    orig: [f32; MAX_POINTS],
    a: [f32; MAX_POINTS],
    o: [f32; MAX_POINTS],
    cum: [f32; MAX_POINTS + 1],
    dec: [f32; MAX_POINTS + 1],
    every4: [f32; MAX_POINTS / 4],
    coarse: Coarse,
}

/// The opening's arrays on its grid of blocks ([`opening`]).
type Coarse = [[f32; COARSE]; 4];
const COARSE: usize = MAX_POINTS.div_ceil(BLOCK);

impl Scratch {
    pub const fn new() -> Self {
        Self {
            h: [0.0; MAX_POINTS],
            work: Work {
                orig: [0.0; MAX_POINTS],
                a: [0.0; MAX_POINTS],
                o: [0.0; MAX_POINTS],
                cum: [0.0; MAX_POINTS + 1],
                dec: [0.0; MAX_POINTS + 1],
                every4: [0.0; MAX_POINTS / 4],
                coarse: [[0.0; COARSE]; 4],
            },
        }
    }
}

impl Default for Scratch {
    fn default() -> Self {
        Self::new()
    }
}

impl fmt::Debug for Scratch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Scratch")
    }
}

/// Analyses one height profile (`heights_mm[i]` in mm, up positive, NaN = dropped point)
/// sampled every `spacing_mm` along the scan line, with the method `cfg.method`. Its
/// working arrays are on the stack; [`detect_with`] takes them from the caller.
pub fn detect(
    cfg: &DetectorConfig,
    heights_mm: &[f32],
    spacing_mm: f64,
) -> Result<Detection, ProfileError> {
    detect_with(&mut Scratch::new(), cfg, heights_mm, spacing_mm)
}

/// [`detect`] in the caller's working arrays: the same answer whatever they hold.
pub fn detect_with(
    scratch: &mut Scratch,
    cfg: &DetectorConfig,
    heights_mm: &[f32],
    spacing_mm: f64,
) -> Result<Detection, ProfileError> {
    let n = heights_mm.len();
    if !(MIN_POINTS..=MAX_POINTS).contains(&n) {
        return Err(ProfileError::Length {
            len: n,
            min: MIN_POINTS,
            max: MAX_POINTS,
        });
    }
    if !(MIN_SPACING_MM..=MAX_SPACING_MM).contains(&spacing_mm) {
        return Err(ProfileError::Spacing(spacing_mm));
    }
    cfg.check()?;
    let Scratch { h: h_all, work } = scratch;
    let h = &mut h_all[..n];
    let rise = shadow_rise(spacing_mm);
    let (valid, shadows) = bridge(heights_mm, h, Bridge::Line, rise);
    let needed = n.div_ceil(2);
    if valid < needed {
        return Ok(Detection::NoCrack(NoCrack::TooFewValidPoints {
            valid,
            needed,
        }));
    }
    Ok(match cfg.method {
        Method::Groove => {
            let found = groove_method(h_all, work, cfg, heights_mm, spacing_mm, Bridge::Line);
            // A second look where nothing was found and points were dropped between read
            // ones: a run the camera did not see may be a narrow crack's floor in its wall's
            // shadow. A shadowed point lies below the camera's ray past the rim that hides it
            // — below the line between the run's neighbours, which the first look bridged
            // (the shallowest surface the shadow allows, and a hairline crack's depth cut to
            // the little of its wall in sight). The second look holds the run at its lower
            // neighbour's level: the floor seen last runs on under the shadow (issue #16,
            // session 28: the independent generator's hairline cracks, 1–2 mm wide and
            // mostly hidden, 51.0 → 75.0 % on seeds 1–200 and 49.5 → 71.0 % on 5001–5200).
            // Only where the first found no groove at all: as the one look (session 20) it
            // lost tined concrete's cracks among its tines, seen whole, and made wrong picks
            // beside dark runs; and two like grooves (twins) are a judgement on grooves seen.
            match found {
                Detection::NoCrack(NoCrack::NoEdgePair) if shadows > 0 => {
                    bridge(heights_mm, &mut h_all[..n], Bridge::Floor, rise);
                    // And what it reads is the shadow: a reading clear of every shadow is the
                    // first look's road seen with other statistics, no new evidence (seed set
                    // 1 of 1 000: 3 of the 4 false readings the second look made on
                    // `none-each-half`, 2 wrong picks of 171 hairline cracks gained).
                    match groove_method(h_all, work, cfg, heights_mm, spacing_mm, Bridge::Floor) {
                        Detection::Crack(c) if on_a_shadow(heights_mm, spacing_mm, rise, &c) => {
                            Detection::Crack(c)
                        }
                        _ => found,
                    }
                }
                _ => found,
            }
        }
        Method::Gradient => gradient::detect(cfg, h, &mut work.o, spacing_mm),
        Method::Report => report::detect(cfg, h, spacing_mm),
    })
}

/// The groove method, then the gradient method's second opinion, on the profile `h_all`
/// holds bridged (`heights_mm` bridged the same way, `how`, for the second opinion).
fn groove_method(
    h_all: &mut [f32],
    work: &mut Work,
    cfg: &DetectorConfig,
    heights_mm: &[f32],
    spacing_mm: f64,
    how: Bridge,
) -> Detection {
    let n = heights_mm.len();
    // The groove method needs road beside a crack (its notch's flank); a crack whose
    // wall is within a few millimetres of the end of the field of view — as at a
    // sharp turn, just before the tracker turns with it — and a steep-walled crack
    // on a texture rough at every scale are what the gradient method's per-point
    // edges still see. So when the groove method finds nothing, the gradient method
    // looks at the same profile, despiked the same way (its own median takes only
    // single points).
    // Folded (`fold`): the groove method looks at the means of `fold` points, a
    // profile of n / fold at fold × the spacing (a profile too short to fold is
    // taken whole), its spikes counted on it. The last n mod fold points are left
    // out, so the folded profile's centre lies `shift` before the view's: its
    // offsets are moved back by it.
    // At the reference spacing (a sensor of other points or view: its profile
    // resampled first, see [`resampled_points`]), then folded.
    let rn = resampled_points(n);
    let r_spacing = if rn == n {
        spacing_mm
    } else {
        (n - 1) as f64 * spacing_mm / (rn - 1) as f64
    };
    let spike_points = if rn != n {
        let src = &mut work.orig[..n];
        src.copy_from_slice(&h_all[..n]);
        resample(src, &mut h_all[..rn]);
        // The same millimetres of spike (at least a point where there were any).
        libm::ceil(cfg.spike_points as f64 * spacing_mm / r_spacing - 1e-6) as u32
    } else {
        cfg.spike_points
    };
    let h = &mut h_all[..rn];
    let (fold, lengths) = look(rn, cfg.fold);
    let (qn, qs, shift) = if fold > 1 {
        let qn = rn / fold;
        (
            qn,
            r_spacing * fold as f64,
            (rn - fold * qn) as f64 * 0.5 * r_spacing,
        )
    } else {
        (rn, r_spacing, 0.0)
    };
    let found = if fold > 1 {
        for k in 0..qn {
            h[k] = h[fold * k..fold * k + fold].iter().sum::<f32>() / fold as f32;
        }
        let folded_cfg = DetectorConfig {
            spike_points: spike_points.div_ceil(fold as u32),
            fold: lengths as u32,
            ..*cfg
        };
        let moved = |c: CrackReading| CrackReading {
            offset_mm: c.offset_mm - shift,
            ..c
        };
        match groove(&folded_cfg, &mut h[..qn], work, qs, heights_mm) {
            Detection::Crack(c) => Detection::Crack(moved(c)),
            Detection::NoCrack(NoCrack::Twins { reading, twin }) => {
                Detection::NoCrack(NoCrack::Twins {
                    reading: moved(reading),
                    twin: moved(twin),
                })
            }
            d => d,
        }
    } else {
        groove(
            &DetectorConfig {
                fold: lengths as u32,
                spike_points,
                ..*cfg
            },
            h,
            work,
            qs,
            heights_mm,
        )
    };
    // A weak reading (a score under SECOND_OPINION, a confidence under 0.85) gets a
    // second opinion too: a texture valley that just passes can stand beside a real
    // crack too near the end for a notch (seen over the serial rig at a 45° turn: a
    // reading at −5 mm, score 2.9, while the crack lay at +33 mm).
    if found.crack().is_some_and(|c| c.score >= SECOND_OPINION) {
        return found;
    }
    // The profile again as the groove method was given it (it worked in place):
    // bridged afresh only when a second opinion is wanted, not copied every time
    // (into the groove method's arrays: it is done with them).
    let copy = &mut work.orig[..n];
    bridge(heights_mm, copy, how, shadow_rise(spacing_mm));
    // Spikes out as the groove method takes them — runs of up to `spike_points`
    // (at least pairs: its own median takes single points) — by an opening and a
    // closing of that element: a run of 3 or 4 outliers near an end of the view had
    // read as a crack there at confidence 1.0 (issue #16's convention, broken; found
    // by the independent profiles of `tests/python/profile_physics.py`: 21 of 300
    // crack-free spectral profiles with specular spikes read one).
    let rs = cfg.spike_points.div_ceil(2).max(1) as usize;
    let (a, o) = (&mut work.a[..n], &mut work.o[..n]);
    extreme::<false>(copy, rs, a);
    extreme::<true>(a, 2 * rs, o);
    extreme::<false>(o, rs, copy);
    let other = gradient::detect(cfg, copy, &mut work.o, spacing_mm);
    let half_fov = 0.5 * (n - 1) as f64 * spacing_mm;
    // Not where the groove method's depression (the top-hat, road at 0) has a row
    // of like notches: the tining of a concrete road, one of whose grooves the
    // view cuts.
    let q = &h[..qn];
    let in_a_row = |e: &CrackReading| {
        let at = |mm: f64| {
            libm::round((mm + shift) / qs + 0.5 * (qn - 1) as f64).clamp(0.0, (qn - 1) as f64)
                as usize
        };
        let (lo, hi) = (
            at(e.offset_mm - 0.5 * e.width_mm),
            at(e.offset_mm + 0.5 * e.width_mm),
        );
        let peak = q[lo..=hi].iter().fold(0f32, |a, &v| pick::<true>(a, v));
        matches!(
            row_or_twin(q, lo, hi, 0.0, peak, e.width_mm / qs),
            Some(Kinship::Row)
        )
    };
    // No narrower than a spike either: a run that touches an end of the view is
    // beyond any opening's reach (its clipped window holds nothing but the run).
    let spike_mm = (cfg.spike_points as f64 + 1.0) * spacing_mm;
    let near_end = |e: &CrackReading| {
        e.confidence >= 0.5
            && e.width_mm >= spike_mm
            && e.offset_mm.abs() + 1.5 * e.width_mm + 2.0 >= half_fov
            && !in_a_row(e)
    };
    match (found.crack(), other.crack()) {
        (None, Some(e)) if near_end(e) => other,
        (None, _) => found,
        // Its own, confident reading elsewhere, of a crack too near the end of the
        // field of view for a notch (less than its width and 2 mm of road beside
        // it): the gradient method's. Elsewhere the weak groove reading stands —
        // on sloped walls the gradient method's confident readings are often texture.
        (Some(g), Some(e))
            if near_end(e)
                && (e.offset_mm - g.offset_mm).abs() > g.width_mm.max(e.width_mm).max(1.5) =>
        {
            other
        }
        _ => found,
    }
}

#[inline]
fn usable(v: f32) -> bool {
    // |v| ≤ MAX_HEIGHT_MM on the bits: non-negative floats order as their bit patterns, and
    // NaN and ±inf lie above every finite value — the same answer as the comparison, in
    // integer instructions (on the Cortex-M4F a float comparison is three, with the flag
    // transfer; issue #15).
    v.to_bits() & 0x7FFF_FFFF <= MAX_HEIGHT_MM.to_bits()
}

/// How [`bridge`] fills a run of dropped points between two read ones.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Bridge {
    /// The line between the neighbours.
    Line,
    /// The lower neighbour's level where the run may be a wall's shadow — its neighbours
    /// differ by at least the `rise` given a point between them, as the camera's ray past
    /// the rim that hides it falls ([`shadow_rise`], [`detect_with`]) — and the line
    /// elsewhere.
    Floor,
}

/// How far apart, at least, a shadow's neighbours lie in height a point between them: a
/// camera's ray past the rim that hides a run falls `cot θ` (θ its angle off the laser) along
/// the line — 1.7 at 30° — but the spot's blur and a grid coarser than the surface take up to
/// half of that from the points beside the run (the independent generator's 30° camera:
/// over hairline cracks its shadows' neighbours rise 0.4–1.0 a point; a dark run on a road
/// rises by the texture's few tenths whatever its length).
fn shadow_rise(spacing_mm: f64) -> f32 {
    SHADOW_SLOPE * spacing_mm as f32
}

/// The least slope between a shadow's neighbours (see [`shadow_rise`]): 0.5 (measured,
/// session 28: at 1, the slope of a 45° camera's ray, the independent hairline cracks read
/// 64.5 % against 71–75 %, with no false reading fewer; at 0.3 a crack-free road's dark runs
/// read more).
const SHADOW_SLOPE: f32 = 0.5;

/// Whether the dropped points between read neighbours `a` and `b`, `apart` points from each
/// other, may be a wall's shadow: [`SHADOW_POINTS`] or more of them, and the neighbours
/// `rise` a point apart in height at least ([`shadow_rise`]).
fn may_be_shadow(a: f32, b: f32, apart: usize, rise: f32) -> bool {
    apart > SHADOW_POINTS && (a - b).abs() >= rise * apart as f32
}

/// How far beside a second look's reading its shadow may end: half a millimetre (a crack's
/// walls are placed where the floor held at its level meets the road: at the shadow's
/// ends, within the despiking's rounding).
const SHADOW_REACH_MM: f64 = 0.5;

/// Whether `c`'s span, and [`SHADOW_REACH_MM`] beside it, holds a run of dropped points that
/// may be a shadow (as [`bridge`] counts them).
fn on_a_shadow(heights: &[f32], spacing_mm: f64, rise: f32, c: &CrackReading) -> bool {
    let n = heights.len();
    let at = |mm: f64| mm / spacing_mm + 0.5 * (n - 1) as f64;
    let reach = 0.5 * c.width_mm + SHADOW_REACH_MM;
    let (lo, hi) = (at(c.offset_mm - reach), at(c.offset_mm + reach));
    let mut last_valid: Option<usize> = None;
    for (i, &v) in heights.iter().enumerate() {
        if !usable(v) {
            continue;
        }
        if let Some(j) = last_valid {
            // The run j+1..i lies within the span if it overlaps it.
            if may_be_shadow(heights[j], v, i - j, rise)
                && ((j + 1) as f64) <= hi
                && ((i - 1) as f64) >= lo
            {
                return true;
            }
        }
        last_valid = Some(i);
    }
    false
}

/// How many of the sensor's height quanta ([`quantum_of`]) a crack's floor lies below its
/// road, at least: 2 (at 1.5, 24 of the 58 false readings 2 takes out stay; at 2.5, 20 more
/// go for 6 crack profiles more lost).
const QUANTUM_DEPTH: f64 = 2.0;

/// The sensor's height quantum, if its heights lie on one: the least step between read
/// neighbours, where nine in ten of the steps are whole multiples of it (to 5 %); else 0.
fn quantum_of(heights: &[f32]) -> f32 {
    let least = least_step(heights, usize::MAX);
    if !least.is_finite() {
        return 0.0;
    }
    let inv = 1.0 / least;
    let (mut steps, mut whole) = (0usize, 0usize);
    for d in steps_of(heights) {
        steps += 1;
        // d ≥ least > 0: the nearest whole multiple by truncation of d/least + ½.
        let k = (d * inv + 0.5) as u32 as f32;
        whole += ((d - k * least).abs() <= 0.05 * least) as usize;
    }
    if steps >= 16 && whole * 10 >= steps * 9 {
        least
    } else {
        0.0
    }
}

/// The steps between read neighbours of more than 10⁻⁴ mm.
fn steps_of(heights: &[f32]) -> impl Iterator<Item = f32> + '_ {
    heights.windows(2).filter_map(|w| {
        let d = (w[1] - w[0]).abs();
        (usable(w[0]) && usable(w[1]) && d > 1e-4).then_some(d)
    })
}

/// The least of the first `count` [`steps_of`] (∞ if none): at least the quantum of heights
/// that lie on one, each step being a whole number of quanta — so a floor two of these deep
/// is two quanta deep, and [`quantum_of`] need not be found (on the M4F its pass over the
/// profile was a fifth of the detector's work, issue #15).
fn least_step(heights: &[f32], count: usize) -> f32 {
    steps_of(heights)
        .take(count)
        .fold(f32::INFINITY, |m, d| if d < m { d } else { m })
}

/// How many steps [`least_step`] bounds the quantum by before a candidate's depth is
/// weighed against it.
const QUANTUM_BOUND_STEPS: usize = 32;

/// The fewest dropped points a shadow is looked for in: a single one's floor and line differ
/// by half its neighbours' difference, nothing a crack's depth turns on — but a groove's
/// reading can (a tine's twin, session 28: one dropped point on a tine's wall made a tined
/// road's twins a crack 20 mm off).
const SHADOW_POINTS: usize = 2;

/// Copies `heights` into `h`, bridging every dropped or unusable point between its usable
/// neighbours as `how` says (and holding the end values beyond the first and last); returns
/// how many points were usable and how many runs of dropped points between usable ones may
/// be a shadow (their neighbours differ by at least `rise` a point between them,
/// [`shadow_rise`]).
fn bridge(heights: &[f32], h: &mut [f32], how: Bridge, rise: f32) -> (usize, usize) {
    let n = heights.len();
    let mut valid = 0usize;
    let mut runs = 0usize;
    let mut last_valid: Option<usize> = None;
    let mut i = 0;
    while i < n {
        // Most points are valid: eight at a time while they all are and nothing waits to
        // be bridged (a check of the bits vectorises; the general case below does not).
        if i + LANES <= n && last_valid.is_some_and(|j| j + 1 == i) {
            let chunk = &heights[i..i + LANES];
            if chunk.iter().fold(true, |ok, &v| ok & usable(v)) {
                h[i..i + LANES].copy_from_slice(chunk);
                valid += LANES;
                last_valid = Some(i + LANES - 1);
                i += LANES;
                continue;
            }
        }
        let v = heights[i];
        if usable(v) {
            match last_valid {
                Some(j) if j + 1 < i => {
                    let (a, b) = (h[j], v);
                    let shadow = may_be_shadow(a, b, i - j, rise);
                    runs += shadow as usize;
                    if shadow && how == Bridge::Floor {
                        h[j + 1..i].fill(pick::<false>(a, b));
                    } else {
                        let span = (i - j) as f32;
                        for (k, slot) in h[j + 1..i].iter_mut().enumerate() {
                            *slot = a + (b - a) * (k + 1) as f32 / span;
                        }
                    }
                }
                None => h[..i].fill(v),
                _ => {}
            }
            h[i] = v;
            last_valid = Some(i);
            valid += 1;
        }
        i += 1;
    }
    match last_valid {
        Some(j) => {
            let v = h[j];
            h[j + 1..].fill(v);
        }
        None => h.fill(0.0),
    }
    (valid, runs)
}

/// Lanes of the bridging check.
const LANES: usize = 8;

/// Calibration of [`confidence`]: (score, share of readings at that score that were the
/// crack), measured by `cargo run --release -p acsm-lss --example detector_families -- 1000 1
/// --calibrate` over every family of `acsm_lss::families` (seeds 1–1000, 26 642 readings,
/// session 31): each band's share placed at its readings' mean score (a band's share is its
/// middle's, not its start's: placed at the start, linear interpolation read a band's
/// readings above their share), the lowest band's held from `min_score`'s 2.5, pooled to be
/// monotone. Session 16's knots, taken before the floor, coating, bow, shadow and quantum
/// rules, had drifted: on the held-out seed sets 1001–2000 and 3001–4000 readings of
/// confidence 0.94 were the crack 87–88 % of the time and of 0.977 94–95 %; with these every
/// band is within 1.5 points (`docs/results.md`, "The confidence taken again").
pub const CALIBRATION: [(f64, f64); 10] = [
    (2.5, 0.900),
    (2.87, 0.900),
    (3.25, 0.955),
    (3.75, 0.965),
    (4.5, 0.988),
    (5.5, 0.988),
    (7.0, 0.990),
    (9.9, 0.994),
    (15.8, 0.994),
    (20.0, 0.996),
];

/// The probability that a reading of this `score` is the crack: [`CALIBRATION`]
/// interpolated linearly (from 0 at score 0 to its first knot; its last beyond the last).
pub fn confidence(score: f64) -> f64 {
    if !(score > 0.0) {
        return 0.0;
    }
    let mut prev = (0.0, 0.0);
    for &(s, p) in &CALIBRATION {
        if score < s {
            return prev.1 + (p - prev.1) * (score - prev.0) / (s - prev.0);
        }
        prev = (s, p);
    }
    prev.1
}

/// Levels of the pyramid: blocks of 1, 2, 4, … points (a notch of 3·2⁹ points exceeds any
/// profile's widest crack).
const LEVELS: usize = 10;
/// The notch at every level, in blocks: a centre of [`NOTCH`] blocks between two flanks of
/// [`FLANK`].
const NOTCH: usize = 3;
const FLANK: usize = 2;
/// A region of the top-hat this many background spreads above its mean is kept out of
/// every level's spread (a valley of texture rarely is; a crack on a smooth road always).
const STANDS_OUT: f32 = 5.0;
/// The fewest points of the background's sample (every 4th point, below its clipping level)
/// that can say what stands out of it: 12, 48 points of road, 7 mm at the LSS's spacing.
/// Fewer are a strip of pavement beside a coating over the rest of the view, whose own
/// valleys are most of the sample: the strip stood out whole of its few calm points, was
/// kept out of every level's spread, and its valleys read as cracks against what was left
/// (issue #16, session 26: 38 of the 54 false readings beside a paint stripe on seeds
/// 1–600 had a region standing out; the backgrounds looked at kept 6 or 7 points of
/// 24–40). Then no region stands out — but on a quantised road, whose background has no
/// spread at all, everything above its level still does.
const BACKGROUND_KEPT: f32 = 12.0;

/// Blocks of the test for smooth stretches ([`sample_off_smooth`]): 32 points, 4.7 mm of a
/// 75 mm view — narrower than most bands of sealant (5–30 mm) and about as long as the
/// dense texture's correlation length (2–8 mm), over which its spread shows.
const SMOOTH_BLOCK: usize = 32;
/// A block whose spread is under this share of the median block's is smooth: a sealant band
/// (a tenth of the texture's relief and the sensor's noise) lies well under it, the texture
/// well over (0.2–0.5 read 32–21 false `sealed` cracks of 400 against 41, the crack families
/// within a profile or two either way; dev seeds 1–400).
const SMOOTH: f32 = 0.3;

/// Notches a level needs, away from its best, to measure its own spread.
const RELIABLE: usize = 16;
/// ... and to raise the spread it takes from the level below (a long-waved texture's wider
/// notches vary more than its narrower ones).
const FEW: usize = 3;
/// A level whose notch spans more than 1/FEW_INDEPENDENT of the profile has no two notches
/// clear of each other: its spread is extrapolated from the level below as well as
/// measured. Spans double from level to level, so that is at most one level, the widest:
/// at the LSS's 512 points a span of 448 points, a centre of 28 mm.
const FEW_INDEPENDENT: usize = 2;

/// A crack's floor lies below the lower of the roads at its two rims by `min_depth_mm` and
/// this share of `min_depth_rms` RMS heights (below the road between them by all of it).
const RIM_DEPTH_SHARE: f64 = 0.5;

/// A crack has two walls: its floor lies below the road on its lower side by at least this
/// share of its depth below the road on the higher. A valley at the foot of a slope — the
/// pavement's beside a paint stripe's edge, the texture's own where its long waves fall
/// away — has one wall and a floor that runs out into the lower road; a faulted crack's
/// lower side is at most half its depth down (session 27, on the seed sets 1, 1001 and
/// 3001 of 1 000: `none-paint-stripe` 6.8 / 7.2 / 6.1 → 5.4 / 5.5 / 4.9 % false,
/// `none-overband` −0.1 to −0.3 points, 5 crack profiles of 78 000 fewer; at 0.5 and 0.6
/// another 30 and 86 false readings fewer for 25 and 92 cracks fewer, one for one; the
/// independent generator's `overband` 5.0 / 6.0 → 4.5 / 5.0 %, no crack profile of its
/// families lost).
const LOW_WALL_SHARE: f64 = 0.4;

/// Where a notch lies: between two flanks, or against an end of the field of view with its
/// one flank inside (a crack the view cuts: its far wall is out of sight).
#[derive(Clone, Copy, Default, PartialEq, Eq, Debug)]
enum Side {
    #[default]
    Inner,
    /// The centre window starts at the first point.
    First,
    /// The centre window ends at the last point.
    Last,
}

/// The strongest notch of one level.
#[derive(Clone, Copy, Default)]
struct Notch {
    /// Block size (points) and the first point of the notch's centre window.
    block: usize,
    centre: usize,
    /// Its response over the level's spread of responses.
    z: f32,
    side: Side,
}

/// A notch against an end of the view answers its centre less its one flank, where an inner
/// notch answers less the deeper of two: on texture alone the one-flank answer runs higher,
/// so it must stand out this much more: at 2, no crack-free family of dev seeds 1–200 reads
/// more than one false crack more in 200 than without, and 90.5 % of `cut-by-view` are read
/// (1.5: 93 %, but open-graded 6 → 7 % false; 3: 83 %).
const BORDER_PENALTY: f32 = 2.0;

/// The groove detector, steps 2–6 of the module docs, on a bridged profile `h`
/// (`sensor_heights`: the profile as the sensor gave it, for its height quantum).
fn groove(
    cfg: &DetectorConfig,
    h: &mut [f32],
    work: &mut Work,
    spacing_mm: f64,
    sensor_heights: &[f32],
) -> Detection {
    let n = h.len();
    let Work {
        orig,
        a,
        o,
        cum,
        dec,
        every4,
        coarse,
    } = work;
    // The depression q = −h (a crack is positive). No baseline is taken out: the top-hat
    // below ignores a tilt, a roll, a range offset and a step as they are, where a fitted
    // polynomial cannot follow a step and bends the road beside it into valleys.
    for v in h.iter_mut() {
        *v = -*v;
    }
    let q = h;
    // The depression before despiking: the walls are placed on it (the despiking's element
    // rounds a wall's corner where the texture beside it has a bump).
    let orig = &mut orig[..n];
    orig.copy_from_slice(q);

    // Spikes: an opening removes runs narrower than its element standing up, a closing those
    // standing down. The element is 2r+1 points, so runs of up to 2r points go.
    let a = &mut a[..n];
    let rs = cfg.spike_points.div_ceil(2) as usize;
    if rs > 0 {
        // The opening's dilation and the closing's follow each other: together they are one
        // dilation over twice the reach (windows of windows, each clipped to the profile,
        // are the wider window clipped), a pass fewer (issue #15). The same values: the
        // extreme of a set does not depend on how it is grouped. (`o`, the top-hat's
        // opening below, is free until then.)
        let o = &mut o[..n];
        extreme::<false>(q, rs, a);
        extreme::<true>(a, 2 * rs, o);
        extreme::<false>(o, rs, q);
    }

    // 3. The top-hat: q less its opening with an element wider than the widest crack — the
    // depression below the rims that bound it, so the road's level follows the texture's
    // tops and a tilt or a step is no valley. (T ≥ 0 exactly: see [`opening`].)
    // The opening stays: q + opening is the depression itself, for the crack's depth below
    // the road beside it.
    let o = &mut o[..n];
    let r = libm::ceil(cfg.max_width_mm / (2.0 * spacing_mm)).min(n as f64) as usize + 1;
    // A flat element is not tilt-blind: on a road tilted by more than a crack's depth across
    // its width the fill stops at the lower rim and misses the uphill floor. So a tilt goes
    // first — the least-squares slope of the opening itself (the road with its cracks
    // filled: no crack bends it) — and the opening is taken again; but not across a step (a
    // pothole's edge, a paint stripe): a line through a step bends the road beside it into
    // valleys. A step is a jump of the opening between blocks of 16 points of more than 1 mm
    // and 6 times the mean jump.
    opening(q, r, o, coarse);
    // A step for the floor test is a change of level that persists: the road's mean on
    // either side of it differs by half the jump (a coarse texture's stone has a jump as
    // sharp at its edge, but the binder again beyond it) — the profile's own level, the
    // median of its blocks' means on each side: the opening bridges two stones nearer than
    // its element and reads them as a raised road (see [`level_persists`]).
    let fold = cfg.fold as usize;
    // A jump of the opening on a road a line fits better than two levels is a steep roll's
    // (the flat element's opening of a tilted road steps where the tops it hangs from
    // change), not a step: the tilt is then taken out as on any road (issue #16: a 6° roll
    // read 84 of 100 cracks of the independent profiles, 100 level).
    let mut jump = step_in(o, fold).filter(|&(s, _)| !a_line_fits_better(o, s, fold));
    let mut step = jump.filter(|&(s, top)| level_persists(q, s, top, fold));
    let mut tilt = 0f32;
    // Nor is one the road's own points do not make: where one line fits them as well as two
    // parallel lines split at the jump, the opening hung from one level at the low end of a
    // steeply rolled view and jumped where that met the road past a crack (session 22: the
    // independent generator's 4–10° rolls, `any-spectral-rolled` 86.5–87 → 90.5–91 %). The
    // roll is taken out and the step looked for again on the levelled road.
    let roll = jump.and_then(|(at, _)| roll_not_step(q, at, fold, dec));
    let slope = roll.or_else(|| tilt_without_step(o, jump.is_some(), fold));
    // Nor does it follow a bowed line (a lens's, a laser fan's): a clean parabola through
    // the road's tops, held to both ends, comes out with the tilt (issue #16, session 23:
    // the independent generator's bowed sensor 10–12.5 → 2.5–3.5 % false, our own
    // `none-bowed` 13.5–14.3 → 5.0–5.6 %; see [`bow_of`]). Not across a step: a parabola
    // through a step bends the road beside it as a line does.
    let bow = if jump.is_none() {
        bow_of(q, fold)
    } else {
        None
    };
    if slope.is_some() || bow.is_some() {
        let slope = slope.unwrap_or(0.0);
        tilt = slope;
        let mid = (n - 1) as f32 * 0.5;
        if let Some(bow) = bow {
            // u² has the mean (n + 1) / (3(n − 1)) over the points: the bow's term is taken
            // out about it, as the tilt's about the middle.
            let (inv_mid, u2_mean) = (1.0 / mid, (n + 1) as f32 / (3 * (n - 1)) as f32);
            for (i, (v, w)) in q.iter_mut().zip(orig.iter_mut()).enumerate() {
                let x = i as f32 - mid;
                let uu = x * inv_mid;
                let t = slope * x + bow * (uu * uu - u2_mean);
                *v -= t;
                *w -= t;
            }
        } else {
            for (i, (v, w)) in q.iter_mut().zip(orig.iter_mut()).enumerate() {
                let t = slope * (i as f32 - mid);
                *v -= t;
                *w -= t;
            }
        }
        opening(q, r, o, coarse);
        if roll.is_some() {
            jump = step_in(o, fold).filter(|&(s, _)| !a_line_fits_better(o, s, fold));
            step = jump.filter(|&(s, top)| level_persists(q, s, top, fold));
        }
    }
    for (v, &ov) in q.iter_mut().zip(o.iter()) {
        *v -= ov;
    }
    let q = &*q;
    let o = &*o;
    let orig = &*orig;

    // 4. The notch at every scale, on a pyramid of block means (level k: blocks of 2^k
    // points, built from level k−1 by pairs), so that all scales together cost two passes
    // over the profile. The notch answers the mean depression of its centre less that of
    // its *deeper* flank: the centre must lie below the road on both sides. Beside a wall one
    // flank is on the crack's floor, and at a pothole step or a paint edge one flank is low:
    // neither is a notch (a symmetric notch answers half the depth there). Each level's
    // best response is measured in that level's own spread of responses, away from the best:
    // z says how unusual a valley is among this profile's valleys of that width. Texture is
    // deep only over its correlation length, a crack over its whole width: the averaging is
    // what sets the two apart (a test of the deepest point cannot).
    // What stands out of the top-hat: the one or two regions around its highest points,
    // out to where it falls to the background's mean plus one spread (the background's mean
    // and spread from the points below the mean — a wide crack may be a third of the profile
    // — then clipped at 3σ three times). No level measures its spread on
    // them: a crack answers strongly wherever a notch or a flank lies on it, and on a smooth
    // road those answers would swamp the texture's.
    // (On every 4th point: the background's mean and spread need no more, and the five
    // passes cost a quarter.)
    // Stretches smoother than the texture are left out (a sealed crack's band, §2.1's
    // look-alike): the spread is the texture's, and a band of sealant, flat in the top-hat,
    // would shrink it until the texture's own deepest valley stood out of it (issue #16:
    // on the development seeds 1–400 the `sealed` family read 41 false cracks, 12 with no
    // region let stand out, 23 with the band's own points — known from the emulator — left
    // out here, and 25 with the smooth blocks this finds; held out 1001–1200 16 → 7).
    let (m4, coated, not_road) = sample_off_smooth(q, o, orig, every4, fold, cfg.min_depth_mm);
    let smooth_block = SMOOTH_BLOCK / fold;
    let coating = Coating {
        mask: not_road,
        block: smooth_block,
    };
    let sample = &every4[..m4];
    let (mean, _, _) = clipped(sample, f32::INFINITY);
    let (mut mu, mut sd, mut kept) = clipped(sample, mean);
    for _ in 0..3 {
        let (m, s, k) = clipped(sample, mu + 3.0 * sd);
        // The sets below a level are nested: as many below the new level as below the old
        // are the same values, whose mean and spread the same sums give again (a fixed
        // point: the clipping is done, issue #15).
        if k == kept {
            break;
        }
        (mu, sd, kept) = (m, s, k);
    }
    let mut standing = [(usize::MAX, 0usize); 2];
    // (`none-paint-stripe` 10.4 / 9.7 / 9.3 → 6.6 / 7.2 / 6.1 % false and `none-overband`
    // 9.1 / 8.9 / 7.8 → 8.5 / 8.5 / 7.2 % on the seed sets 1, 1001, 3001 of 1 000 with
    // [`BACKGROUND_KEPT`]; 3 of the 78 000 crack profiles lost — two cracks that fill the
    // strip beside a stripe, one on a flat road taken for a coating — and none gained; at 8
    // points 86 false readings fewer and 1 crack lost, at 16 128 and 5. The independent
    // generator's families the same to the profile.)
    let regions = if sd > 0.0 && kept < BACKGROUND_KEPT {
        0
    } else {
        standing.len()
    };
    for k in 0..regions {
        let (top, at) = if k == 0 {
            arg_max(q)
        } else {
            let (lo, hi) = standing[0];
            let (l, li) = arg_max(&q[..lo]);
            let (r, ri) = arg_max(&q[hi + 1..]);
            if r > l { (r, hi + 1 + ri) } else { (l, li) }
        };
        if top < mu + STANDS_OUT * sd {
            break;
        }
        let edge = mu + sd;
        let (mut lo, mut hi) = (at, at);
        while lo > 0 && q[lo - 1] > edge {
            lo -= 1;
        }
        while hi + 1 < n && q[hi + 1] > edge {
            hi += 1;
        }
        standing[k] = (lo, hi);
    }

    // Prefix sums of q (f32: q is small, a crack's area at most 10⁴ mm·points, so a window's
    // mean is good to 10⁻³ mm), in `a`, one longer than the profile.
    let cum = &mut cum[..n + 1];
    // Over pairs first (half the chain of dependent additions), then the odd entries.
    let mut acc = 0f32;
    for k in 0..n / 2 {
        cum[2 * k] = acc;
        acc += q[2 * k] + q[2 * k + 1];
    }
    cum[n & !1] = acc;
    for k in 0..n / 2 {
        cum[2 * k + 1] = cum[2 * k] + q[2 * k];
    }
    if n % 2 == 1 {
        cum[n] = cum[n - 1] + q[n - 1];
    }
    let max_pts = (cfg.max_width_mm / spacing_mm).min(n as f64) as usize;
    let mut notches = [Notch::default(); 3 * LEVELS];
    let mut count = 0;
    let mut spread_before = 0f32;
    let mut mean_before = 0f32;
    let mut block = 1usize;
    // `dec`: every stride-th prefix sum of a level (see below).
    // Each level's responses, notch k starting at point k·stride, in the despiking's scratch
    // (a plain array, so that the passes over it run in lanes).
    let resp = a;
    for _ in 0..LEVELS {
        // The 3-point notch only where the despiking leaves runs of 3 points: with
        // `spike_points` 3 or more every run up or down that narrow is gone, and what is
        // left of a crack the 6-point notch sees as well (measured, session 19, `readings_csv`:
        // of the 13 200 readings of each of the seed sets 1–400, 1001–1400 and 7001–7400, 5,
        // 8 and 6 change, every one against an end of the view — by 0.02–0.04 mm, and one
        // crack the view cuts to a few points lost on two of the sets; the detector's cost
        // −8 % on the host, −9 % on the M4F, issue #15).
        if block == 1 && cfg.spike_points >= 3 {
            block = 2;
            continue;
        }
        let (w, f) = (NOTCH * block, FLANK * block);
        if w + 2 * f + 8 > n || w > max_pts.max(NOTCH) {
            break;
        }
        let (inv_w, inv_f) = (1.0 / w as f32, 1.0 / f as f32);
        // Notch starts every half block (the crack is never more than a quarter block off
        // the grid), first flank point s.
        let stride = (block / 2).max(1);
        let span = w + 2 * f;
        let last = n - span;
        let len = last / stride + 1;
        let rs = &mut resp[..len];
        let (c0, c1) = (&cum[..], &cum[f..]);
        let (c2, c3) = (&cum[f + w..], &cum[span..]);
        // The deeper flank's sum, then its mean: a product by a positive number rounds
        // monotonically, so the mean of the larger sum is the larger mean, to the bit (one
        // multiplication a notch fewer than comparing the means, issue #15).
        let notch =
            |a: f32, b: f32, c: f32, d: f32| (c - b) * inv_w - pick::<true>(b - a, d - c) * inv_f;
        if stride == 1 {
            // Contiguous: in lanes.
            for (r, (((&a, &b), &c), &d)) in rs.iter_mut().zip(c0.iter().zip(c1).zip(c2).zip(c3)) {
                *r = notch(a, b, c, d);
            }
        } else {
            // Every stride-th prefix sum, then the notch's four corners lie 0, f, f + w and
            // 2f + w entries apart (in half blocks): contiguous again, in lanes.
            let m = n / stride + 1;
            for (k, d) in dec[..m].iter_mut().enumerate() {
                *d = cum[k * stride];
            }
            let d = &dec[..m];
            for (r, (((&a, &b), &c), &e)) in rs.iter_mut().zip(
                d.iter()
                    .zip(&d[f / stride..])
                    .zip(&d[(f + w) / stride..])
                    .zip(&d[span / stride..]),
            ) {
                *r = notch(a, b, c, e);
            }
        }
        let rs = &*rs;
        let (mut s1, mut s2) = lane_sums(rs);
        let mut m = len;
        // Take out the notches that overlap what stands out (the union of their index
        // ranges: the two regions may share notches).
        let mut ranges = [(0usize, 0usize); 2];
        let mut nr = 0;
        for &(lo, hi) in &standing {
            if lo == usize::MAX {
                continue;
            }
            // s + span > lo and s ≤ hi.
            let k0 = (lo + 1).saturating_sub(span).div_ceil(stride);
            let k1 = (hi / stride + 1).min(len);
            if k0 < k1 {
                ranges[nr] = (k0, k1);
                nr += 1;
            }
        }
        if nr == 2 && ranges[1].0 < ranges[0].1 && ranges[0].0 < ranges[1].1 {
            ranges[0] = (ranges[0].0.min(ranges[1].0), ranges[0].1.max(ranges[1].1));
            nr = 1;
        }
        for &(k0, k1) in &ranges[..nr] {
            let (a1, a2) = lane_sums(&rs[k0..k1]);
            s1 -= a1;
            s2 -= a2;
            m -= k1 - k0;
        }
        // And the notches wholly on a coating, but for those already taken out.
        let mut runs = coated;
        while runs != 0 {
            let b0 = runs.trailing_zeros() as usize;
            let len_b = (!(runs >> b0)).trailing_zeros() as usize;
            runs &= !((((1u64 << len_b) - 1) as u32) << b0);
            let (p0, p1) = (b0 * smooth_block, (b0 + len_b) * smooth_block);
            if p1 < p0 + span {
                continue;
            }
            let (mut k0, k1) = (
                p0.div_ceil(stride).min(len),
                ((p1 - span) / stride + 1).min(len),
            );
            // The standing ranges are disjoint: at most two cuts, in order.
            let mut cuts = ranges;
            if nr == 2 && cuts[1].0 < cuts[0].0 {
                cuts.swap(0, 1);
            }
            for &(c0, c1) in cuts[..nr].iter().chain(core::iter::once(&(k1, k1))) {
                let end = c0.min(k1);
                if k0 < end {
                    let (a1, a2) = lane_sums(&rs[k0..end]);
                    s1 -= a1;
                    s2 -= a2;
                    m -= end - k0;
                }
                k0 = k0.max(c1);
            }
        }
        let (best, at_k) = arg_max(rs);
        let at = at_k * stride + f;

        // A measured spread is never less than the level below's shrunk as averaging twice
        // the points shrinks independent texture (by √2): the least a wider notch can vary.
        // A level with fewer than RELIABLE notches clear of what stands out — the widest,
        // where a 75 mm profile holds only a few — takes the spread of the one below it as it
        // is: pavement texture is self-affine below its aggregate size (the dense-graded
        // fractal's Hurst exponent 0.8), so a wider notch's spread does not shrink as white
        // texture's would, and the √2 shrink it took until session 16 read the widest
        // notches' texture as cracks (development seeds 1–400: `none-dense-graded` 2.2 → 1.0 %
        // false, `two-outliers` 2.2 → 0.5 %, `sealed` 5.8 → 4.8 %, 7 crack profiles of
        // 10 000 fewer read; `docs/results.md`) — or, if it has FEW or more, its own spread
        // where that is the larger: a long-waved texture's wide notches vary more than its
        // narrow ones, and the pavement's strip beside a coating holds only a few of them
        // (session 22, `none-paint-stripe` −1 to −1.5 % false on each seed set of 1 000).
        // (Never below 10⁻⁴ mm, a tenth of any sensor's resolution: a quantised flat profile
        // has no spread at all.)
        let shrunk = (spread_before * core::f32::consts::FRAC_1_SQRT_2).max(1e-4);
        let (mean, spread) = if m >= RELIABLE || count == 0 {
            let k = m.max(1) as f32;
            let mean = s1 / k;
            (
                mean,
                libm::sqrtf((s2 / k - mean * mean).max(0.0)).max(shrunk),
            )
        } else if m >= FEW {
            let k = m as f32;
            let mean = s1 / k;
            (
                mean_before,
                libm::sqrtf((s2 / k - mean * mean).max(0.0)).max(spread_before.max(1e-4)),
            )
        } else {
            (mean_before, spread_before.max(1e-4))
        };
        // A level none of whose notches lies clear of another (FEW_INDEPENDENT) measures its
        // spread on a few overlapping notches, all of them most of the view: it says little
        // of how much a notch that wide varies on this road. The spread is never less than
        // the level below's grown by √2: past the aggregate's size a road's relief grows as
        // its unevenness does (ISO 8608: a displacement PSD falling as n⁻², a Brownian
        // profile, whose means over windows of a width differ by ∝ √width), so a notch twice
        // as wide varies √2 times as much. Taking the level below's as it is read a bowed or
        // long-waved road's widest notch as a crack (issue #16, session 30, seed sets 1 /
        // 1001 / 3001 of 1 000: `none-bowed` 49 / 49 / 58 → 36 / 39 / 45 false,
        // `none-each-half` 36 / 41 / 60 → 32 / 38 / 55; 69 of 989 false readings fewer, one
        // crack reading of 78 969 more; `docs/results.md`). Growing the next level's too
        // (a 14 mm centre) took 166 false readings for 98 crack readings, and 16 of the
        // independent generator's 7 200 cracks for 12 of its 4 400 crack-free profiles.
        let spread = if count > 0 && n < FEW_INDEPENDENT * span {
            spread.max(spread_before * core::f32::consts::SQRT_2)
        } else {
            spread
        };
        mean_before = mean;
        // The next valley of this width, clear of the best: a crack stands out of the
        // texture's valleys, the deepest void of a coarse texture only a little out of the
        // next one (the spread alone cannot tell: a void-riddled surface has a long tail).
        // Only where it can matter: the next valley only lowers the score.
        let mut z = (best - mean) / spread;
        if z as f64 >= cfg.min_score {
            // Notch starts s (= centre − f) whose span overlaps the best's.
            let first = at.saturating_sub(f);
            let k0 = (first + 1).saturating_sub(span).div_ceil(stride).min(len);
            let k1 = ((first + span - 1) / stride + 1).min(len);
            let next = rs[..k0]
                .iter()
                .chain(&rs[k1..])
                .fold(mean, |a, &v| pick::<true>(a, v));
            z = (best - next) / spread;
        }
        notches[count] = Notch {
            block,
            centre: at,
            z,
            side: Side::Inner,
        };
        count += 1;
        // The notches against the ends: the centre window the last w points on that side,
        // its flank the f inside it (a crack the view cuts at a sharp turn, whose far wall is
        // out of sight, is no inner notch: one of its flanks lies on its own floor). Measured
        // against the same spread, less the next valley clear of it, and a penalty.
        let mean_of = |a: usize, b: usize| (cum[b] - cum[a]) / (b - a) as f32;
        for side in [Side::First, Side::Last] {
            let (centre, response, k0, k1) = match side {
                Side::First => (
                    0,
                    mean_of(0, w) - mean_of(w, w + f),
                    0,
                    (w + f).div_ceil(stride).min(len),
                ),
                _ => (
                    n - w,
                    mean_of(n - w, n) - mean_of(n - w - f, n - w),
                    (n - w - f + 1)
                        .saturating_sub(span)
                        .div_ceil(stride)
                        .min(len),
                    len,
                ),
            };
            if !((response - mean) / spread >= BORDER_PENALTY * cfg.min_score as f32) {
                continue;
            }
            let next = rs[..k0]
                .iter()
                .chain(&rs[k1..])
                .fold(mean, |a, &v| pick::<true>(a, v));
            notches[count] = Notch {
                block,
                centre,
                z: (response - next) / spread / BORDER_PENALTY,
                side,
            };
            count += 1;
        }
        spread_before = spread;
        block *= 2;
    }
    let notches = &mut notches[..count];
    // Strongest first (at most ten: insertion sort).
    for k in 1..notches.len() {
        let mut j = k;
        while j > 0 && notches[j - 1].z < notches[j].z {
            notches.swap(j - 1, j);
            j -= 1;
        }
    }

    // 5–6. The strongest notch that is a crack: the road's level from its deeper flank, the
    // floor's from its centre, and the crack's walls where the depression crosses halfway
    // between them, found at full resolution outward from the deepest point of the centre.
    // Two cracks in view (issue #16: "picks the larger of two cracks"): the strongest notch
    // is not always the larger crack — a narrow crack's sharp core can score higher at the
    // narrowest widths than a wider, spalled one's with its shoulders (`second-crack`, 10 of
    // 400 development profiles read the second). So after the first reading that passes, the
    // strong notches clear of it are examined too, and of two cracks the deeper is read
    // (development, held out, 7001–7400: `second-crack` 96.8 / 97.5 / 97.8 → 99.2 / 99.5 /
    // 99.5 %, no second crack read; no other family changed but pothole-step, one profile of
    // 400). Notches on the first reading are that crack again and are skipped before any
    // work (the median M4F cycle +720 instructions). The first reading that passes, and its
    // walls' span:
    let mut first: Option<(CrackReading, usize, usize)> = None;
    // A bound on the sensor's height quantum and the quantum itself, each found when a
    // candidate first needs it.
    let (mut least, mut quantum): (Option<f32>, Option<f32>) = (None, None);
    // Two grooves found to be twins are that at every width: their spans (none: empty).
    let mut twin_spans = [(1usize, 0usize); 2];
    // The first groove found to be one of twins, and its twin.
    let mut twins: Option<(CrackReading, CrackReading)> = None;
    // Beside a coating, pavement narrower than the top-hat's element (`max_width_mm`) lies
    // under an opening that hangs from the coating's top: the strip stands out of the
    // background as a whole and its notches are left out of every spread, so a score there
    // says nothing of the strip's own texture (a 0.7 mm valley scored 18.6 against the
    // 0.024 mm the few notches left measured, `none-overband` seed 63). A reading on so little
    // road is read as a deep notch is — its floor [`DEEP_FLOOR`] margins below the road's,
    // never against an end of the view — or not at all (issue #16, session 31: seed sets 1,
    // 1001, 3001 of 1 000 `none-overband` 86 / 81 / 74 → 80 / 77 / 70 false,
    // `none-paint-stripe` 54 / 55 / 49 → 45 / 53 / 41, 3 of 81 000 crack profiles lost; at a
    // bound of 30 / 50 mm −26 / −42 false readings for −1 / −12).
    let short_road = coated != 0
        && cfg.min_floor_margin > 0.0
        && ((n - coated.count_ones() as usize * smooth_block) as f64 * spacing_mm)
            < cfg.max_width_mm;
    for nt in notches.iter() {
        if !(nt.z as f64 >= BINDER_SCORE_SHARE * cfg.min_score) {
            break;
        }
        if first.is_some() && !(nt.z as f64 >= cfg.min_score) {
            break;
        }
        // Under `min_score` (down to DEEP_SCORE_SHARE of it) a notch is read only if its
        // floor lies deep below the road's, and never against an end of the view; under
        // that (down to BINDER_SCORE_SHARE) only on a binder floor, cut below it.
        // (Without the floor test, `min_floor_margin = 0`, there is no such evidence.)
        let on_binder = !(nt.z as f64 >= DEEP_SCORE_SHARE * cfg.min_score);
        let weak = !(nt.z as f64 >= cfg.min_score) || short_road;
        if weak && !(cfg.min_floor_margin > 0.0) {
            break;
        }
        if nt.side != Side::Inner {
            if weak {
                continue;
            }
            if first.is_some() {
                continue;
            }
            match cut_by_the_view(cfg, q, o, orig, nt, spacing_mm, step, tilt, coating, dec) {
                Some(c) => return Detection::Crack(c),
                None => continue,
            }
        }
        let b = nt.block;
        let (c_lo, c_hi) = (nt.centre, nt.centre + NOTCH * b);
        // After a first reading, only a notch clear of it can be a second crack (the other
        // widths' notches on the same crack are that crack again).
        if first.is_some_and(|(_, flo, fhi)| c_lo <= fhi && flo < c_hi) {
            continue;
        }
        let (deepest_at, _) = deepest_in(q, c_lo, c_hi);
        if twin_spans
            .iter()
            .any(|&(rlo, rhi)| (rlo..=rhi).contains(&deepest_at))
        {
            continue;
        }
        let road = window_mean(&q[c_lo.saturating_sub(FLANK * b)..c_lo])
            .max(window_mean(&q[c_hi..(c_hi + FLANK * b).min(n)]));
        let floor = window_mean(&q[c_lo..c_hi]);
        let level = (road + 0.5 * (floor - road)) as f32;
        let (start, peak) = deepest_in(q, c_lo, c_hi);
        if q[start] <= level {
            continue;
        }
        let (lo, hi) = crossings(q, start, level, 2);
        // A wall outside the field of view: the crack's centre is not known.
        if lo == 0 || hi == n - 1 {
            continue;
        }
        // Each wall where the undespiked top-hat crosses the level nearest the despiked
        // one's crossing (within 3 points), interpolated between points.
        let t = |i: usize| orig[i] - o[i];
        let rise = |i: usize| t(i - 1) <= level && t(i) > level;
        let fall = |i: usize| t(i) > level && t(i + 1) <= level;
        let near = |at: usize, ok: &dyn Fn(usize) -> bool, lo_i: usize, hi_i: usize| {
            (0..=3usize)
                .flat_map(|d| [at.checked_sub(d), at.checked_add(d)])
                .flatten()
                .find(|&i| i >= lo_i && i <= hi_i && ok(i))
        };
        let left = match near(lo, &rise, 1, n - 1) {
            Some(i) => (i - 1) as f64 + ((level - t(i - 1)) / (t(i) - t(i - 1))) as f64,
            None => (lo - 1) as f64 + ((level - q[lo - 1]) / (q[lo] - q[lo - 1])) as f64,
        };
        let right = match near(hi, &fall, 0, n - 2) {
            Some(i) => i as f64 + ((t(i) - level) / (t(i) - t(i + 1))) as f64,
            None => hi as f64 + ((q[hi] - level) / (q[hi] - q[hi + 1])) as f64,
        };
        // The centre is the midpoint of those crossings (halfway down the notch's mean, where
        // the floor's texture cannot cut the floor short); the width is measured at half the
        // deepest point's depth, what "width at half depth" says (a V is as wide there as
        // half its rims' distance, whatever its notch).
        let half = (road + 0.5 * (peak as f64 - road)) as f32;
        let width_mm = if half > level && q[start] > half {
            let (a, z) = crossings(q, start, half, 2);
            let l = if a > 0 {
                (a - 1) as f64 + ((half - q[a - 1]) / (q[a] - q[a - 1])) as f64
            } else {
                a as f64
            };
            let r = if z + 1 < n {
                z as f64 + ((q[z] - half) / (q[z] - q[z + 1])) as f64
            } else {
                z as f64
            };
            (r - l) * spacing_mm
        } else {
            (right - left) * spacing_mm
        };
        if width_mm < cfg.min_width_mm || width_mm > cfg.max_width_mm {
            continue;
        }
        // The road's level in the top-hat (the flank's mean): `road` is taken again below
        // in heights, and the fork's and the row's tests compare with the top-hat.
        let road_top_hat = road;
        // Depth below the road beside it, in heights (the top-hat measures from the tops of
        // the texture): the floor's mean between the half-depth crossings against the mean
        // of the deeper flank, at least `min_depth_rms` RMS heights of the road and
        // `min_depth_mm`. A sealed crack's smooth band lies level with the road's mean, and
        // a hollow between stones only a little below it: both are notches, neither deep.
        let raw = |r: core::ops::Range<usize>| {
            let len = r.len().max(1) as f32;
            (r.map(|i| q[i] + o[i]).sum::<f32>() / len) as f64
        };
        // The road beside it begins at the rims: where the top-hat falls to a tenth of the
        // depth (a V's walls reach out past the crossings), at most the crack's width out.
        let rim_level = (road + 0.1 * (peak as f64 - road)) as f32;
        // (At least a point of road on each side: a rim that reaches an end of the view
        // leaves that side's road its last point — found by fuzzing, `crates/acsm-core/fuzz`:
        // the left flank's range began a point before the view, which wrapped in a release
        // build and gave that road the level 0.)
        let (rl, rh) = if rim_level < level {
            let (a, z) = crossings(q, start, rim_level, 2);
            (
                a.max(lo.saturating_sub(hi - lo)).max(1),
                z.min(hi + (hi - lo)).min(n - 2),
            )
        } else {
            (lo, hi)
        };
        let fl = (FLANK * b).min(rl).min(n - 1 - rh).max(1);
        // The road under the crack: between the flanks' means, interpolated to the floor's
        // middle (a tilted road is deeper on one side).
        // Each on the crack's side of a step, as the roughness below (a flank across a
        // pothole's edge is the other level: session 27, `pothole-step` 96.3 / 96.1 / 96.9 →
        // 98.0 / 97.5 / 97.5 % on the seed sets 1, 1001 and 3001 of 1 000), but a point.
        let (mut l0, mut r1) = (rl - fl, rh + 1 + fl);
        if let Some((s, _)) = step {
            let guard = folded(STEP_BLOCK, fold) / 2;
            if s <= rl {
                l0 = l0.max((s + guard).min(rl - 1));
            } else if s > rh {
                r1 = r1.min(s.saturating_sub(guard).max(rh + 2));
            }
        }
        let (left_road, right_road) = (raw(l0..rl), raw(rh + 1..r1));
        let (xl, xr, xc) = (
            0.5 * (l0 + rl - 1) as f64,
            0.5 * (rh + r1) as f64,
            0.5 * (lo + hi) as f64,
        );
        let road = left_road + (right_road - left_road) * (xc - xl) / (xr - xl);
        let floor = raw(lo..hi + 1);
        // The deepest point on the undespiked depression (the despiking's element cuts a V's
        // tip), of three neighbours' median (a spike on the floor is not its depth).
        let deepest = (lo.max(1)..=hi.min(n - 2))
            .map(|i| median3(orig[i - 1], orig[i], orig[i + 1]))
            .fold(f32::NEG_INFINITY, f32::max);
        // The road's RMS height beside the crack, as far again as the notch on each side,
        // about a straight line on each side (a tilt, a roll or a step is not roughness) —
        // and on the crack's side of a step: a line through a pothole's edge measures the
        // edge (session 27: beside a 5–10 mm step the roughness read 3–8 times the
        // texture's RMS, and `pothole-step` cracks fell to `min_depth_rms`; 94.5 / 94.3 /
        // 94.7 → 96.3 / 96.1 / 96.9 % read on the seed sets 1, 1001 and 3001 of 1 000). The
        // step lies within half a block of `s` (see [`step_in`]).
        let rms = {
            let reach = NOTCH * b;
            let (mut r_lo, mut r_hi) = (rl.saturating_sub(reach), (rh + reach).min(n - 1));
            if let Some((s, _)) = step {
                let guard = folded(STEP_BLOCK, fold) / 2;
                if s <= rl {
                    r_lo = r_lo.max((s + guard).min(rl));
                } else if s > rh {
                    r_hi = r_hi.min(s.saturating_sub(guard + 1).max(rh));
                }
            }
            let (sl, kl) = line_sse(q, o, r_lo.min(rl)..rl);
            let (sr, kr) = line_sse(q, o, rh + 1..r_hi.max(rh + 1) + 1);
            libm::sqrt((sl + sr) / (kl + kr).saturating_sub(4).max(1) as f64)
        };
        if !(floor - road >= cfg.min_depth_mm && floor - road >= cfg.min_depth_rms * rms) {
            continue;
        }
        // And two of the sensor's height quanta: on a quantised profile any dip that crosses
        // a rounding boundary shows a whole quantum deep, so a valley one quantum down may
        // be none (session 28: the crack-free dense-graded road quantised at 0.1–0.4 mm read
        // 3.1 / 3.5 / 4.3 % false on the seed sets 1 / 1001 / 3001 of 1 000, 1.4 / 1.5 / 2.2 %
        // with this; `none-each-half` 4.6 / 4.3 / 7.1 → 3.6 / 4.1 / 6.0 %; 0 / 2 / 1 crack
        // profiles of the 27 000 of each set lost).
        if !(floor - road
            >= QUANTUM_DEPTH
                * *least.get_or_insert_with(|| least_step(sensor_heights, QUANTUM_BOUND_STEPS))
                    as f64)
            && !(floor - road
                >= QUANTUM_DEPTH
                    * *quantum.get_or_insert_with(|| quantum_of(sensor_heights)) as f64)
        {
            continue;
        }
        // And below the lower of the two roads: a notch at the foot of a raised edge (a paint
        // stripe's, an overband's, a step's) takes its depth from halfway up the edge, which
        // is no road; the road it lies in must see it too (issue #16: `none-paint-stripe`,
        // seed sets 1, 1001 and 3001 of 1 000: 28.4/27.1/26.5 → 24.0/24.2/22.5 % false,
        // `sealed` −0.3 to −0.5 %, no crack family more than 0.1 % either way).
        let shallow = floor - left_road.max(right_road);
        if !(shallow >= cfg.min_depth_mm && shallow >= RIM_DEPTH_SHARE * cfg.min_depth_rms * rms) {
            continue;
        }
        // And a wall on each side: the floor below the lower road by at least
        // [`LOW_WALL_SHARE`] of its depth below the higher.
        if !(shallow >= LOW_WALL_SHARE * (floor - left_road.min(right_road))) {
            continue;
        }
        let times = if on_binder {
            BINDER_FLOOR
        } else if weak {
            DEEP_FLOOR
        } else {
            1.0
        };
        if !below_the_floor(
            cfg,
            q,
            o,
            lo,
            hi,
            (lo, hi + 1),
            step,
            tilt,
            times,
            false,
            coating,
            dec,
        ) && (weak
            || !fork_below_the_floor(
                cfg,
                q,
                o,
                lo,
                hi,
                road_top_hat,
                peak,
                step,
                tilt,
                coating,
                dec,
            ))
        {
            continue;
        }
        // The binder in either frame: levelled, or as the road lay (a tilt fitted to the
        // stones' tops is not the binder's).
        if on_binder
            && !binder_beside(q, o, lo, hi, 0.0, dec, fold)
            && !(tilt != 0.0 && binder_beside(q, o, lo, hi, tilt, dec, fold))
            && !below_a_row(q, lo, hi, road_top_hat, peak)
        {
            continue;
        }
        let depth = deepest as f64 - road;
        let centre = 0.5 * (left + right);
        let reading = CrackReading {
            offset_mm: (centre - (n - 1) as f64 * 0.5) * spacing_mm,
            width_mm,
            depth_mm: depth,
            confidence: if on_binder {
                BINDER_CONFIDENCE
            } else if weak {
                DEEP_CONFIDENCE
            } else {
                confidence(nt.z as f64)
            },
            score: nt.z as f64,
            roughness_mm: rms,
        };
        // Last, being one of a row (a pass over the profile; the order of the tests does not
        // change which notch is read).
        match row_or_twin(q, lo, hi, road_top_hat, peak, width_mm / spacing_mm) {
            Some(Kinship::Row) => continue,
            Some(Kinship::Twin(start, end)) => {
                // The same grooves at every other width are twins too (the top-hat's road
                // beside the other may lie higher, and its notch then look unlike).
                twin_spans = [(lo, hi), (start, end - 1)];
                if twins.is_none() {
                    let twin = CrackReading {
                        offset_mm: (0.5 * (start + end - 1) as f64 - (n - 1) as f64 * 0.5)
                            * spacing_mm,
                        width_mm: (end - start) as f64 * spacing_mm,
                        depth_mm: depth
                            * (q[start..end].iter().fold(0f32, |a, &v| pick::<true>(a, v)) as f64
                                - road_top_hat)
                            / (peak as f64 - road_top_hat),
                        ..reading
                    };
                    twins = Some((reading, twin));
                }
                continue;
            }
            None => {}
        }
        match first {
            None => first = Some((reading, lo, hi)),
            Some((f, flo, fhi)) => {
                if hi < flo || lo > fhi {
                    // Two cracks: the deeper.
                    return Detection::Crack(if reading.depth_mm > f.depth_mm {
                        reading
                    } else {
                        f
                    });
                }
            }
        }
    }
    match (first, twins) {
        (Some((f, _, _)), _) => Detection::Crack(f),
        (None, Some((reading, twin))) => Detection::NoCrack(NoCrack::Twins { reading, twin }),
        (None, None) => Detection::NoCrack(NoCrack::NoEdgePair),
    }
}

/// A notch scoring less than `min_score` but at least this share of it is still read when
/// its floor lies [`DEEP_FLOOR`] times `min_floor_margin` below the road's floor: evidence
/// of its own, which a texture's valley seldom gives (issue #16: shallow V grooves on dense
/// texture score 1–2.5, their notch's mean shared with the texture's valleys of that width).
/// Chosen on development seeds 1–400 among 0.7–0.9 and 2–5 (`docs/results.md`).
pub const DEEP_SCORE_SHARE: f64 = 0.8;
const DEEP_FLOOR: f32 = 4.0;
/// The confidence of such a reading (and of one read so on the short road beside a
/// coating), and of a reading on a binder floor ([`BINDER_SCORE_SHARE`]): the shares of them
/// that were the crack, measured as [`CALIBRATION`] is (seeds 1–1000: 586 deep readings,
/// 87.2 % the crack, or 653 and 87.0 % with the short road's; 192 on a binder, 92.2 %).
/// Session 11's 0.94 (150 of 160 on seeds 1–400) had become 87–88 % on the held-out seed
/// sets, most of the difference the crack-free look-alikes' valleys that the coating and
/// sealed-band families added since.
const DEEP_CONFIDENCE: f64 = 0.87;
const BINDER_CONFIDENCE: f64 = 0.92;
/// On a road with a binder floor ([`binder_floor`]) a notch scoring less still — down to
/// this share of `min_score` — is read when its floor lies [`BINDER_FLOOR`] times
/// `min_floor_margin` below the binder's: stones on a binder (open-graded, chip seal) give
/// every gap between two stones a notch as deep as a crack's, which scores a V groove of
/// their width at 0.5–2, but the gaps' floors are the binder and a crack is cut below it
/// (issue #16). Dense textures have no such floor (below). On the development seeds 1–400,
/// 38 of the 38 readings this adds were the crack (they took the deep notch's confidence
/// until session 31 measured their own, [`BINDER_CONFIDENCE`]); open-graded 93.2 → 97.2 %,
/// chip seal 93.2 → 96.5 %, no false reading more.
pub const BINDER_SCORE_SHARE: f64 = 0.2;
const BINDER_FLOOR: f32 = 3.0;
/// A binder floor: at least [`BINDER_GAPS`] runs of [`BINDER_RUN`] points or more of the
/// road below its [`BINDER_LEVEL`] quantile of depression (the gaps), whose deepest points
/// lie within [`BINDER_FLAT`] of the road's 5–95 % spread of each other (the binder, one
/// level across them). Measured on the crack-free families of the development seeds
/// (whole profiles): 80–93 % of the open-graded and chip-seal profiles have one, 0.2–1.0 %
/// of the dense ones (value noise, dense and dense-graded texture, a sealed band), whose
/// valleys' bottoms lie at random depths.
const BINDER_LEVEL: f32 = 0.8;
const BINDER_RUN: usize = 4;
const BINDER_GAPS: usize = 4;
const BINDER_FLAT: f32 = 0.1;
/// A coarse texture with no one binder level — voids bottoming out at their own depths, a
/// binder of its own relief — is as much evidence: the middle half of the levelled road's
/// depression spreads over this much (mm). A crack on it shares its notch's width with the
/// voids' and scores low, and its floor below theirs is what tells it (issue #16: the
/// independent generator's open-graded cracks 80.5 → 86 % on seeds 1–200, 83 → 86 % on
/// 5001–5200, no crack-free family of it reading more; dense and spectral textures spread
/// 0.3–0.6 mm there, a tined road's flat tops less, aggregate 1–3 mm). In the levelled
/// frame only: a roll put back spreads any road.
const COARSE_SPREAD_MM: f32 = 1.0;

/// Does the road beside the crack between `lo` and `hi` (the profile without the crack's
/// centre ± its width, as the floor test takes it) lie on a binder floor ([`BINDER_FLAT`]),
/// in the frame `tilt` (per point, put back about the middle) gives? `scratch` holds the
/// road's values.
fn binder_beside(
    q: &[f32],
    o: &[f32],
    lo: usize,
    hi: usize,
    tilt: f32,
    scratch: &mut [f32],
    fold: usize,
) -> bool {
    let n = q.len();
    let half = (hi - lo) / 2 + 1;
    let (ex_lo, ex_hi) = (lo.saturating_sub(half), (hi + half + 1).min(n));
    ex_lo + (n - ex_hi) >= folded(FLOOR_ROAD, fold)
        && binder_floor(q, o, [0..ex_lo, ex_hi..n], tilt, scratch, fold)
}

/// Is the depression q + o over `road` (in the frame of `tilt`) a binder floor: at least
/// [`BINDER_GAPS`] gaps whose deepest points lie within [`BINDER_FLAT`] of the spread of
/// each other — or, levelled (`tilt` 0), a coarse texture's ([`COARSE_SPREAD_MM`])?
fn binder_floor(
    q: &[f32],
    o: &[f32],
    road: [core::ops::Range<usize>; 2],
    tilt: f32,
    scratch: &mut [f32],
    fold: usize,
) -> bool {
    let (m, min, max) = road_values(q, o, road.clone(), tilt, Coating::NONE, scratch);
    let [tops, gaps, floor, q1, q3] = quantiles_at(
        &scratch[..m],
        min,
        max,
        [FLOOR_SHARE, BINDER_LEVEL, 1.0 - FLOOR_SHARE, 0.25, 0.75],
    );
    // Each gap's deepest point; the shallowest and the deepest of them.
    let mid = (q.len() - 1) as f32 * 0.5;
    let binder_run = folded(BINDER_RUN, fold);
    let (mut runs, mut lowest, mut highest) = (0, f32::INFINITY, f32::NEG_INFINITY);
    for r in road {
        let (mut len, mut deepest) = (0, f32::NEG_INFINITY);
        // One past the road's end closes its last run.
        for i in r.start..=r.end {
            let x = if i < r.end {
                q[i] + o[i] + tilt * (i as f32 - mid)
            } else {
                f32::NEG_INFINITY
            };
            if x >= gaps {
                len += 1;
                deepest = deepest.max(x);
                continue;
            }
            if len >= binder_run {
                runs += 1;
                lowest = lowest.min(deepest);
                highest = highest.max(deepest);
            }
            len = 0;
            deepest = f32::NEG_INFINITY;
        }
    }
    if runs >= BINDER_GAPS && highest - lowest < BINDER_FLAT * (floor - tops) {
        return true;
    }
    tilt == 0.0 && q3 - q1 >= COARSE_SPREAD_MM
}

/// How deep (a share of the crack's deepest point below the road) a fork's other branch
/// goes, beside the walls found, for the floor test to count it crack, not road.
const FORK_DEPTH: f64 = 0.7;
/// ... and how many times `min_floor_margin` the fork then clears the rest of the road by:
/// the branches of a fork lie far below a texture's floor, a coarse texture's neighbouring
/// gaps only about at it.
const FORK_FLOOR: f32 = 5.0;

/// The floor test of a forked crack (`Section::Branched`): the branch beside the one whose
/// walls `lo..=hi` are is as deep, so the road's floor taken with it in the road is the
/// crack's own (without this `branched` read 86.5 % on the development seeds 1–400). Beside
/// each wall, within twice the crack's width, the points nearly as deep as its deepest
/// ([`FORK_DEPTH`]), if they are at least half as many as the crack's, are crack too; the
/// whole fork must then clear the rest of the road by [`FORK_FLOOR`] margins. False when
/// there is no such branch.
#[allow(clippy::too_many_arguments)]
fn fork_below_the_floor(
    cfg: &DetectorConfig,
    q: &[f32],
    o: &[f32],
    lo: usize,
    hi: usize,
    road: f64,
    peak: f32,
    step: Option<(usize, f32)>,
    tilt: f32,
    coating: Coating,
    scratch: &mut [f32],
) -> bool {
    let n = q.len();
    let branch = (road + FORK_DEPTH * (peak as f64 - road)) as f32;
    let reach = 2 * (hi - lo + 1);
    let beside = [
        lo.saturating_sub(reach)..lo,
        hi + 1..(hi + 1 + reach).min(n),
    ];
    let deep = |i: &usize| q[*i] > branch;
    let wide = |r: &core::ops::Range<usize>| 2 * r.clone().filter(deep).count() > hi - lo;
    let mut fork = (lo, hi + 1);
    if wide(&beside[0]) {
        fork.0 = beside[0].clone().find(deep).unwrap_or(lo);
    }
    if wide(&beside[1]) {
        fork.1 = beside[1].clone().rev().find(deep).map_or(hi + 1, |i| i + 1);
    }
    // Judged against at least half the profile: a fork that leaves less road is no test.
    let width = fork.1 - fork.0 + (hi - lo + 1);
    fork != (lo, hi + 1)
        && 2 * width <= n
        && below_the_floor(
            cfg, q, o, lo, hi, fork, step, tilt, FORK_FLOOR, false, coating, scratch,
        )
}

/// The runs of `q` above `level`, left to right: each one's first index, one past its last,
/// and its highest value (one pass, fixed work).
fn runs_above(q: &[f32], level: f32) -> impl Iterator<Item = (usize, usize, f32)> + '_ {
    let n = q.len();
    let mut i = 0;
    core::iter::from_fn(move || {
        while i < n && !(q[i] > level) {
            i += 1;
        }
        if i == n {
            return None;
        }
        let (start, mut top) = (i, q[i]);
        i += 1;
        while i < n && q[i] > level {
            top = pick::<true>(top, q[i]);
            i += 1;
        }
        Some((start, i, top))
    })
}

/// The runs of the depression [`below_a_row`] looks at: past this share of the reading's
/// depth below the road.
const BELOW_ROW_LEVEL: f64 = 0.25;
/// Like runs: their deepest points within this share of the median run's depth of it.
const BELOW_ROW_LIKE: f32 = 0.35;
/// The row's median run at most this share of the reading's depth: the crack is cut below
/// the row, not one of it (a tine's depth varies by a quarter either way).
const BELOW_ROW_SHARE: f64 = 0.6;
/// ... and standing this many RMS heights of the land between the runs out of it: grooves
/// raked into a surface stand out of its texture (3–24 on the tined families), a dense
/// texture's valleys that happen to lie in a line 1.3–2.2.
const BELOW_ROW_RELIEF: f64 = 3.0;
/// ... and widths within this share of the median run's width.
const BELOW_ROW_WIDTH: f32 = 0.4;
/// ... and spaced evenly: every spacing of like runs on one side of the crack within this
/// share of their median.
const BELOW_ROW_PITCH: f32 = 0.4;
/// Like runs that make a row.
const BELOW_ROW_RUNS: usize = 3;
/// Runs examined at most (a 75 mm view of tines 12 mm apart holds 6).
const BELOW_ROW_MAX: usize = 32;

/// Does the crack between `lo` and `hi` (depth `peak` below the road's `road`, top-hat
/// units) lie below a row of like grooves — the tining of a concrete road? The other runs
/// of the depression past [`BELOW_ROW_LEVEL`] of its depth (cut by neither the view nor the
/// crack): [`BELOW_ROW_RUNS`] at least, two thirds of them alike (deepest points within
/// [`BELOW_ROW_LIKE`] of the median run's depth, half to twice its width), and the median
/// no deeper than [`BELOW_ROW_SHARE`] of the crack's. Tines raked into concrete are such a
/// row, a texture's valleys are not (their depths are spread, their widths too). What it
/// is for: on tined concrete every groove is a notch as deep as a fine crack, so a V
/// groove cut twice as deep among them scores only 0.5–2.5 against the level's spread —
/// as a V on stones does — and was missed (development seeds 1–400: tined V grooves 89 %);
/// below a row, as below a binder floor, a weak notch is read if it clears the road's
/// floor by [`BINDER_FLOOR`] margins. A tine is as deep as its row: never below it.
fn below_a_row(q: &[f32], lo: usize, hi: usize, road: f64, peak: f32) -> bool {
    let depth = peak as f64 - road;
    let level = (road + BELOW_ROW_LEVEL * depth) as f32;
    let n = q.len();
    let (mut tops, mut lens) = ([0f32; BELOW_ROW_MAX], [0usize; BELOW_ROW_MAX]);
    let mut starts = [0usize; BELOW_ROW_MAX];
    let mut runs = 0;
    for (start, i, top) in runs_above(q, level) {
        if (start <= hi && lo < i) || start == 0 || i == n {
            continue;
        }
        if runs == BELOW_ROW_MAX {
            return false;
        }
        (tops[runs], lens[runs], starts[runs]) = (top, i - start, start);
        runs += 1;
    }
    if runs < BELOW_ROW_RUNS {
        return false;
    }
    let median = |v: &mut [f32]| {
        v.sort_unstable_by(f32::total_cmp);
        v[v.len() / 2]
    };
    let mut sorted = tops;
    let top = median(&mut sorted[..runs]);
    let mut widths = [0f32; BELOW_ROW_MAX];
    for (w, &l) in widths.iter_mut().zip(&lens[..runs]) {
        *w = l as f32;
    }
    let width = median(&mut widths[..runs]);
    let row = top as f64 - road;
    // The land between the grooves: the road below the level, its RMS about its mean (in
    // lanes of f32 sums: the values are small).
    let (mut s1, mut s2, mut k) = (0f32, 0f32, 0f32);
    for (i, &v) in q.iter().enumerate() {
        let one = (!(lo..=hi).contains(&i) && v <= level) as u32 as f32;
        s1 += one * v;
        s2 += one * v * v;
        k += one;
    }
    let k = k.max(1.0);
    let land = libm::sqrtf((s2 / k - (s1 / k) * (s1 / k)).max(0.0)) as f64;
    if !(row <= BELOW_ROW_SHARE * depth && row >= BELOW_ROW_RELIEF * land) {
        return false;
    }
    let is_like = |k: usize| {
        libm::fabsf(tops[k] - top) <= BELOW_ROW_LIKE * row as f32
            && libm::fabsf(lens[k] as f32 - width) <= BELOW_ROW_WIDTH * width
    };
    let like = (0..runs).filter(|&k| is_like(k)).count();
    if !(like >= BELOW_ROW_RUNS && 3 * like >= 2 * runs) {
        return false;
    }
    // Raked at a pitch: the like runs on each side of the crack evenly spaced (a texture's
    // valleys are not).
    let (mut gaps, mut prev) = ([0f32; BELOW_ROW_MAX], None::<(f32, bool)>);
    let mut m = 0;
    for k in (0..runs).filter(|&k| is_like(k)) {
        let (c, left) = (starts[k] as f32 + 0.5 * lens[k] as f32, starts[k] < lo);
        if let Some((p, side)) = prev
            && side == left
        {
            gaps[m] = c - p;
            m += 1;
        }
        prev = Some((c, left));
    }
    if m == 0 {
        return false;
    }
    let mut sorted = gaps;
    let pitch = median(&mut sorted[..m]);
    gaps[..m]
        .iter()
        .all(|&g| libm::fabsf(g - pitch) <= BELOW_ROW_PITCH * pitch)
}

/// How deep (a share of the crack's depth) another notch of the profile goes to be like it.
const ROW_DEPTH: f64 = 0.6;
/// How many like notches besides the crack make a row.
const ROW_OTHERS: usize = 2;

/// Is the crack between `lo` and `hi` (depth `peak` below the road's `road`, in the
/// top-hat's units; `width` points wide at half depth) one of a row of like notches — the
/// grooves raked into concrete (tining, `texture = "tined"`), which a scan line across them
/// sees as notches as narrow and as deep as a fine crack, every 12–25 mm? Like: another
/// run of the depression past the crack's half depth, half to twice its width, as deep as
/// [`ROW_DEPTH`] of it; a row: [`ROW_OTHERS`] of them, and two thirds at least of all the
/// other runs that deep (a coarse texture's gaps are many and unlike: no row). A second
/// crack, or a fork's other branch, is one. Runs cut by the view count at the width in
/// view, and as like for the share however narrow; a crack the view cuts (within 2 points
/// of an end) has no widest like notch. One pass, fixed work. Development seeds 1–400:
/// `none-tined` 17.0 → 3.5 % false, and texture valleys of the dense families a few fewer;
/// `docs/results.md`. What was left, views of only two grooves, are twins
/// ([`row_or_twin`]).
fn one_of_a_row(q: &[f32], lo: usize, hi: usize, road: f64, peak: f32, width: f64) -> bool {
    row_or_twin(q, lo, hi, road, peak, width).is_some()
}

/// [`one_of_a_row`], and which: `Some(Kinship::Twin(start, end))` for one of two like
/// grooves, the other's run past half depth `start..end` — the only other run past the
/// crack's half depth (a groove the view cuts aside, if no deeper than a twin), its depth
/// below the road beside it within [`TWIN_DEPTH`] of the crack's either way, its width
/// within [`TWIN_WIDTH`], [`TWIN_APART`] widths from it, and the crack [`TWIN_RELIEF`] RMS
/// heights of the land out of it. Two tines in a view that holds only two (a wide pitch,
/// or a scan line across the tining at an angle) are twins, and so is a crack beside a
/// tine as wide and as deep: no one profile tells which, so the detector reads neither
/// and says so ([`NoCrack::Twins`]; issue #16: development seeds 1–400 `none-tined` 3.0 →
/// 0.8 % false, no other family's reading changed; `docs/results.md`).
fn row_or_twin(
    q: &[f32],
    lo: usize,
    hi: usize,
    road: f64,
    peak: f32,
    width: f64,
) -> Option<Kinship> {
    // A groove's depth below the road beside it for the row and twin tests, the crack's and
    // the others' measured alike: the deeper of its flanks, each as wide as the run — the
    // top-hat's road lies higher where its element cannot fit between two grooves and the
    // view's end, and a wide notch's flank may take in the walls.
    let beside = |start: usize, end: usize| {
        let l = end - start;
        window_mean(&q[start.saturating_sub(l)..start])
            .max(window_mean(&q[end..(end + l).min(q.len())]))
    };
    // The reading's own road no higher than its flanks (a notch whose flank took in a wall
    // had it half way up the groove: the other groove then fell short of its levels —
    // crack-free tined concrete, held-out seed 1309).
    let road = road.min(beside(lo, hi + 1));
    let depth = peak as f64 - road;
    let half = (road + 0.5 * depth) as f32;
    let deep = (road + ROW_DEPTH * depth) as f32;
    // A crack the view cuts is as wide as it is in view or wider.
    let cut = lo <= 2 || hi + 3 >= q.len();
    let (narrow, wide) = (0.5 * width, if cut { f64::INFINITY } else { 2.0 * width });
    // Each like run has a point as deep as `deep`: without one besides the crack's there is
    // neither row nor twin (a count, in lanes: most readings stop here).
    let as_deep = |v: &[f32]| v.iter().map(|&x| (x >= deep) as u32).sum::<u32>();
    if as_deep(q) == as_deep(&q[lo..=hi]) {
        return None;
    }
    let (mut others, mut runs, mut twins, mut unlike) = (0, 0, 0, 0);
    let mut twin = (0, 0);
    // Like runs at least half as wide as the crack.
    let mut like = 0;
    let twin_over = (road + depth / TWIN_DEPTH) as f32;
    let own_depth = peak as f64 - beside(lo, hi + 1);
    // Each run past half depth: its extent and deepest value.
    for (start, i, top) in runs_above(q, half) {
        let len = (i - start) as f64;
        if start <= hi && lo < i {
            continue;
        }
        runs += 1;
        // A groove the view cuts is as wide as it is in view or wider.
        let cut_here = start <= 2 || i + 3 >= q.len();
        if top >= deep && len <= wide {
            if len >= narrow {
                like += 1;
            }
            // ... and counts among the like for the share of them, however narrow.
            if len >= narrow || cut_here {
                others += 1;
            }
        }
        let apart = if i <= lo { lo - i } else { start - hi } as f64;
        if cut_here {
            // A groove the view cuts: as deep as a twin at most, it may be one.
            if top > twin_over {
                unlike += 1;
            }
        } else if len >= TWIN_WIDTH * width
            && len * TWIN_WIDTH <= width
            && apart >= TWIN_APART * width
            && !cut
            && {
                // Its depth below the road beside it (its deeper flank, as the crack's): the
                // top-hat's road lies higher where its element cannot fit between two
                // grooves and the view's end.
                let d = top as f64 - beside(start, i);
                d >= TWIN_DEPTH * own_depth && d * TWIN_DEPTH <= own_depth
            }
        {
            twins += 1;
            twin = (start, i);
        } else {
            unlike += 1;
        }
    }
    let row = like >= ROW_OTHERS && 3 * others >= 2 * runs;
    if !(twins == 1 && unlike == 0) {
        return row.then_some(Kinship::Row);
    }
    // Grooves raked into a surface stand far out of the land between them; two like
    // valleys of a texture do not.
    let (mut s1, mut s2, mut k) = (0f32, 0f32, 0f32);
    for &v in q {
        let one = (v <= half) as u32 as f32;
        s1 += one * v;
        s2 += one * v * v;
        k += one;
    }
    let k = k.max(1.0);
    let land = libm::sqrtf((s2 / k - (s1 / k) * (s1 / k)).max(0.0)) as f64;
    if depth >= TWIN_RELIEF * land {
        Some(Kinship::Twin(twin.0, twin.1))
    } else {
        row.then_some(Kinship::Row)
    }
}

/// What makes a groove one of many.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kinship {
    Row,
    Twin(usize, usize),
}

/// A twin ([`row_or_twin`]): the one other run of the profile past the reading's half
/// depth, as deep within this ratio either way (a tine's depth varies by a quarter) ...
const TWIN_DEPTH: f64 = 0.67;
/// ... as wide (at half depth) within this ratio either way ...
const TWIN_WIDTH: f64 = 0.75;
/// ... and this many of the reading's widths from it (a fork's branches are beside each
/// other).
const TWIN_APART: f64 = 3.0;
/// ... and the crack standing this many RMS heights of the land between the grooves out
/// of it: tines raked into mortar stand 12–80 out, a dense texture's valleys 3–6.
const TWIN_RELIEF: f64 = 8.0;

/// Points of road the floor test needs on a side to judge from it.
const FLOOR_ROAD: usize = 32;
/// Bins of the floor test's histograms (their quantiles are good to a 128th of the range).
const FLOOR_BINS: usize = 128;
/// The floor's quantile: the depression only the deepest 5 % of the road reach.
const FLOOR_SHARE: f32 = 0.05;

/// The floor test of `min_floor_margin` ([`DetectorConfig`]): is the deepest point of the
/// crack between `lo` and `hi` (on the despiked depression q + o) below the floor of the
/// road beside it — the level only the road's deepest 5 % reach — by that share of the
/// road's 5–95 % spread? The road is the profile without the crack's centre ± its width
/// and without `notch` (a fork's other branch, [`fork_below_the_floor`]; `lo..hi + 1`
/// otherwise), on the crack's side of a `step` (a pothole's edge). A coarse texture (open-graded, chip
/// seal) is stones on a binder floor: a gap between two stones is a notch as deep as a
/// crack's walls are high, but its floor is the binder that the texture shows on either
/// side of it; a crack is cut below it (issue #16). On a dense texture the deepest 5 % lie
/// about 1.6 RMS below the mean, and a crack 3 RMS deep clears them by 1.4 RMS, 0.4 of the
/// 5–95 % spread.
///
/// A step counts only if it stands twice the relief of the road on either side (a stone's
/// edge is as sharp). Where `tilt` (per point) levelled the profile, the test takes the
/// frame — levelled, or as it lay — whose floor is the more level from one side of the
/// crack to the other (with road on one side only: levelled if the tilt across the profile
/// exceeds the road's 5–95 % spread): a roll tilts the binder as much as the tops, but the
/// tilt fitted to a coarse texture's tops is often only its stones' heights, and levelling
/// by it would lift a gap's floor off the binder beside it. `scratch` holds the road's
/// values. Fixed work: a few passes over at most the profile, no sort. The reasons and
/// figures: `docs/design.md`, "Below the road's floor".
///
/// With too little road on the crack's side of a step to judge from, an inner crack
/// passes and a `one_walled` one (cut by the view) does not. A `coating`'s points are no
/// road (a paint stripe over most of the view put the road's floor at its own level, which
/// any valley of the pavement beside it clears).
#[allow(clippy::too_many_arguments)]
fn below_the_floor(
    cfg: &DetectorConfig,
    q: &[f32],
    o: &[f32],
    lo: usize,
    hi: usize,
    notch: (usize, usize),
    step: Option<(usize, f32)>,
    tilt: f32,
    times: f32,
    one_walled: bool,
    coating: Coating,
    scratch: &mut [f32],
) -> bool {
    let margin = cfg.min_floor_margin as f32 * times;
    if !(margin > 0.0) {
        return true;
    }
    let n = q.len();
    let fold = cfg.fold as usize;
    let (floor_road, step_block) = (folded(FLOOR_ROAD, fold), folded(STEP_BLOCK, fold));
    let half = (hi - lo) / 2 + 1;
    // Not road: the crack ± half its width, and `notch` (a forked crack's other branch).
    let (ex_lo, ex_hi) = (
        lo.saturating_sub(half).min(notch.0),
        (hi + half + 1).max(notch.1).min(n),
    );
    let (mut a, mut b) = (0, n);
    if let Some((s, jump)) = step {
        // The step lies within a block of `s`: a block's guard keeps the other level out.
        let (own, other) = if lo + hi < 2 * s {
            (
                (0, s.saturating_sub(step_block)),
                ((s + step_block).min(n), n),
            )
        } else {
            (
                ((s + step_block).min(n), n),
                (0, s.saturating_sub(step_block)),
            )
        };
        let own_road = [
            own.0..ex_lo.clamp(own.0, own.1),
            ex_hi.clamp(own.0, own.1)..own.1,
        ];
        let kept = coating.bare(own_road[0].clone()) + coating.bare(own_road[1].clone());
        // A road's step (a pothole's edge) stands far above the relief of the road on
        // either side of it; a coarse texture's stone has an edge as sharp, but is no
        // higher than the texture's relief, and the whole road judges.
        let mut relief = 0f32;
        for part in [own_road, [other.0..other.1, 0..0]] {
            if coating.bare(part[0].clone()) + coating.bare(part[1].clone()) >= floor_road {
                let (m, min, max) = road_values(q, o, part, 0.0, coating, scratch);
                let (tops, floor) = quantiles(&scratch[..m], min, max);
                relief = relief.max(floor - tops);
            }
        }
        if jump > 2.0 * relief {
            if kept < floor_road {
                // The crack's own level is too short to judge from (between a pothole's
                // edge and the end of the view): no judgement — which lets an inner crack
                // pass (its two walls are evidence of their own), but not one the view
                // cuts (see [`cut_by_the_view`]).
                return !one_walled;
            }
            (a, b) = own;
        }
    }
    let road = [a..ex_lo.clamp(a, b), ex_hi.clamp(a, b)..b];
    let bare = [coating.bare(road[0].clone()), coating.bare(road[1].clone())];
    if bare[0] + bare[1] < floor_road {
        // Too little road to judge from.
        return true;
    }
    // The crack's floor as the road's is taken: the level only its deepest 5 % reach (at
    // least its deepest point) — the deepest of a wide gap's hundred points lies above the
    // road's floor by chance alone where the road is as flat as the gap (session 19:
    // crack-free false on the seed sets 1–400, 1001–1400, 1001–2000, 3001–4000 down by
    // 1–2 profiles of 400 or 1 000 on dense-graded or chip seal, no crack family's reading
    // lost).
    let reach = ((hi - lo + 1) as f32 * FLOOR_SHARE) as usize;
    let deepest_levelled = kth_deepest((lo..=hi).map(|i| q[i] + o[i]), reach);
    // Without a tilt the levelled frame is the only one and its spread is not needed.
    let (clears, spread) = clears_the_floor(
        q,
        o,
        road.clone(),
        0.0,
        deepest_levelled,
        margin,
        tilt == 0.0,
        coating,
        scratch,
    );
    if tilt == 0.0 {
        return clears;
    }
    // With road on both sides of the crack, the frame whose floor is the more level from one
    // side to the other: a roll tilts the binder as much as the tops, a coarse texture's
    // stones tilt only the tops. With one side only, the tilt levels the floor if it exceeds
    // the road's own relief.
    let levelled_frame = if bare[0] >= floor_road && bare[1] >= floor_road {
        let side_floor = |r: core::ops::Range<usize>, t: f32, scratch: &mut [f32]| {
            let (m, min, max) = road_values(q, o, [r, 0..0], t, coating, scratch);
            quantiles(&scratch[..m], min, max).1
        };
        let level = |t: f32, scratch: &mut [f32]| {
            libm::fabsf(
                side_floor(road[0].clone(), t, scratch) - side_floor(road[1].clone(), t, scratch),
            )
        };
        level(0.0, scratch) < level(tilt, scratch)
    } else {
        libm::fabsf(tilt) * n as f32 > spread
    };
    if levelled_frame {
        return clears;
    }
    let mid = (n - 1) as f32 * 0.5;
    let deepest = kth_deepest(
        (lo..=hi).map(|i| q[i] + o[i] + tilt * (i as f32 - mid)),
        reach,
    );
    clears_the_floor(q, o, road, tilt, deepest, margin, true, coating, scratch).0
}

/// The blocks of a coating ([`coatings`]) or of a flush seal's band ([`flush_seal`]): bit b
/// of `mask` covers points `b·block .. (b + 1)·block`. Neither is road: the floor test leaves
/// them out of the road's values.
#[derive(Clone, Copy)]
struct Coating {
    mask: u32,
    block: usize,
}

impl Coating {
    const NONE: Self = Self { mask: 0, block: 1 };

    fn covers(self, i: usize) -> bool {
        let b = i / self.block;
        b < 32 && self.mask & (1 << b) != 0
    }

    /// How many blocks long the run of coated blocks holding point `i` is (0: none).
    fn run_at(self, i: usize) -> u32 {
        let b = i / self.block;
        if b >= 32 || self.mask & (1 << b) == 0 {
            return 0;
        }
        // The set bits from b up, and from b down.
        let up = (!(self.mask >> b)).trailing_zeros();
        let down = (!(self.mask << (31 - b))).leading_zeros();
        up + down - 1
    }

    /// Points of `r` it does not cover.
    fn bare(self, r: core::ops::Range<usize>) -> usize {
        if self.mask == 0 {
            r.len()
        } else {
            r.filter(|&i| !self.covers(i)).count()
        }
    }
}

/// The `k`-th largest of `v` (k from 1, at most 16; the largest for 0), by insertion into a
/// short sorted list: at most 16 comparisons a value.
fn kth_deepest(v: impl Iterator<Item = f32>, k: usize) -> f32 {
    let k = k.clamp(1, 16);
    let mut top = [f32::NEG_INFINITY; 16];
    for x in v {
        if x > top[k - 1] {
            let mut i = k - 1;
            while i > 0 && top[i - 1] < x {
                top[i] = top[i - 1];
                i -= 1;
            }
            top[i] = x;
        }
    }
    top[k - 1]
}

/// The depression q + o over the two ranges of `road` (with `tilt` per point put back about
/// the middle), every point or every second one when there are more than 256, copied into
/// `scratch`: how many, their least and their greatest.
fn road_values(
    q: &[f32],
    o: &[f32],
    road: [core::ops::Range<usize>; 2],
    tilt: f32,
    coating: Coating,
    scratch: &mut [f32],
) -> (usize, f32, f32) {
    let total = road[0].len() + road[1].len();
    let stride = if total > 256 { 2 } else { 1 };
    let mid = (q.len() - 1) as f32 * 0.5;
    let (mut m, mut min, mut max) = (0, f32::INFINITY, f32::NEG_INFINITY);
    for r in road {
        for i in r.step_by(stride) {
            if coating.mask != 0 && coating.covers(i) {
                continue;
            }
            let x = q[i] + o[i] + tilt * (i as f32 - mid);
            scratch[m] = x;
            m += 1;
            min = if x < min { x } else { min };
            max = if x > max { x } else { max };
        }
    }
    (m, min, max)
}

/// The [`FLOOR_SHARE`] and 1 − [`FLOOR_SHARE`] quantiles of `v` (within `min..=max`).
fn quantiles(v: &[f32], min: f32, max: f32) -> (f32, f32) {
    let [tops, floor] = quantiles_at(v, min, max, [FLOOR_SHARE, 1.0 - FLOOR_SHARE]);
    (tops, floor)
}

/// The quantiles `shares` of `v` (within `min..=max`), from a histogram of [`FLOOR_BINS`]
/// over that range, interpolated in the bin.
fn quantiles_at<const K: usize>(v: &[f32], min: f32, max: f32, shares: [f32; K]) -> [f32; K] {
    if !(max > min) {
        return shares.map(|s| if s < 0.5 { min } else { max });
    }
    let mut bins = [0u16; FLOOR_BINS];
    let scale = FLOOR_BINS as f32 / (max - min);
    for &x in v {
        let k = ((x - min) * scale) as usize;
        bins[k.min(FLOOR_BINS - 1)] += 1;
    }
    shares.map(|share| {
        let target = share * v.len() as f32;
        let mut below = 0f32;
        for (k, &c) in bins.iter().enumerate() {
            let c = c as f32;
            if below + c >= target && c > 0.0 {
                return min + (k as f32 + (target - below) / c) / scale;
            }
            below += c;
        }
        max
    })
}

/// The floor test in one frame: the crack's `deepest` point against the road's values, and
/// the road's 5–95 % spread. With `quick`, a crack below the road's deepest point by the
/// margin of its whole range passes without the histogram (the floor lies above that point
/// and the spread within the range: the same answer, and the common case's cost one pass;
/// the spread is then not known and given as 0).
#[allow(clippy::too_many_arguments)]
fn clears_the_floor(
    q: &[f32],
    o: &[f32],
    road: [core::ops::Range<usize>; 2],
    tilt: f32,
    deepest: f32,
    margin: f32,
    quick: bool,
    coating: Coating,
    scratch: &mut [f32],
) -> (bool, f32) {
    let (m, min, max) = road_values(q, o, road, tilt, coating, scratch);
    if quick && deepest - max >= margin * (max - min) {
        return (true, 0.0);
    }
    let (tops, floor) = quantiles(&scratch[..m], min, max);
    (deepest - floor >= margin * (floor - tops), floor - tops)
}

/// How much rougher than the sensor's noise a road must be not to be a coating, and how much
/// rougher than a coating its pavement is ([`cut_by_the_view`]).
const COATING_NOISE: f64 = 2.0;

/// The thickest coating (mm): a thermoplastic marking or an overbanded seal stands at most
/// about 3 mm proud of the road ([`cut_by_the_view`]).
const COATING_MM: f64 = 3.0;

/// The deepest any block of the pavement beside a coating lies below the coating's level
/// ([`coatings`]): [`COATING_MM`] and half a millimetre of the pavement's own long waves. A
/// crack's floor beside a stripe lies deeper, and the pavement it was counted in is no
/// pavement (issue #16, session 25: asked of the blocks' mean, 3 mm, an overband 3 mm
/// thick over a texture's trough was no coating; asked of each block, 3.5 mm, `paint-edge`
/// +10 and −7 cracks of 3 000, `none-paint-stripe` and `none-overband` −26 and −21 false
/// readings; the mean at 3.5 mm lost 24 `paint-edge` cracks).
const COATING_BLOCK_MM: f64 = 3.5;

/// The fewest blocks of the smoothness test ([`SMOOTH_BLOCK`] points, about 4.7 mm at the
/// LSS's spacing) a coating found by [`coatings`] must run over for the road beside a cut
/// crack's wall to be a coating's edge ([`cut_by_the_view`]): about 19 mm, shorter than an
/// overband (30 mm or more) or a stripe, longer than a texture's calm patches.
const COATING_BLOCKS: u32 = 4;

/// The fewest points of road beyond a cut crack's wall over which its roughness is weighed
/// against the floor's as a coating's ([`cut_by_the_view`]): about 9 mm at the LSS's
/// spacing, longer than a texture's correlation.
const COATING_ROAD: usize = 64;

/// The sensor's noise in the profile `v`: the mean |second difference| taken to a standard
/// deviation (a white noise σ's second differences have σ√6, their mean |·| √(2/π) of it);
/// a texture correlated over millimetres adds little at one point's spacing.
fn noise_floor(v: &[f32]) -> f64 {
    let n = v.len();
    if n < 3 {
        return 0.0;
    }
    let sum = v
        .windows(3)
        .map(|w| libm::fabsf(w[0] - 2.0 * w[1] + w[2]))
        .sum::<f32>();
    (sum / (n - 2) as f32) as f64 * 1.2533 / 2.4495
}

/// The mean of a window (in f32: no f64 unit on the target, issue #15).
fn window_mean(v: &[f32]) -> f64 {
    (v.iter().sum::<f32>() / v.len().max(1) as f32) as f64
}

/// The deepest point of a notch's centre `c_lo..c_hi` by the mean of three neighbours (a
/// spike on the floor is not its depth), and that mean.
fn deepest_in(q: &[f32], c_lo: usize, c_hi: usize) -> (usize, f32) {
    let n = q.len();
    let (mut start, mut peak) = (c_lo, f32::NEG_INFINITY);
    for i in c_lo.max(1)..c_hi.min(n - 1) {
        let v = (q[i - 1] + q[i] + q[i + 1]) * (1.0 / 3.0);
        if v > peak {
            (start, peak) = (i, v);
        }
    }
    (start, peak)
}

/// A crack against an end of the field of view (a notch with [`Side::First`] or
/// [`Side::Last`]): its inner wall where the depression crosses halfway between the flank
/// and the floor, the same tests of width and depth as an inner crack's on what is in view,
/// and its offset the middle of the part in view. That is at most half a width short of the
/// crack's centre, and on the right side: at a sharp turn the tracker turns towards it
/// instead of losing the crack (§4.7.4) or taking a texture valley elsewhere for it.
#[allow(clippy::too_many_arguments)]
fn cut_by_the_view(
    cfg: &DetectorConfig,
    q: &[f32],
    o: &[f32],
    orig: &[f32],
    nt: &Notch,
    spacing_mm: f64,
    step: Option<(usize, f32)>,
    tilt: f32,
    coating: Coating,
    scratch: &mut [f32],
) -> Option<CrackReading> {
    let n = q.len();
    let first = nt.side == Side::First;
    let b = nt.block;
    let (w, f) = (NOTCH * b, FLANK * b);
    let (c_lo, c_hi) = (nt.centre, nt.centre + w);
    let road = if first {
        window_mean(&q[c_hi..c_hi + f])
    } else {
        window_mean(&q[c_lo - f..c_lo])
    };
    let floor = window_mean(&q[c_lo..c_hi]);
    let level = (road + 0.5 * (floor - road)) as f32;
    let (start, peak) = deepest_in(q, c_lo, c_hi);
    if q[start] <= level {
        return None;
    }
    let (lo, hi) = crossings(q, start, level, 2);
    // It runs out of the view on its own side and has its inner wall in view; a crack with
    // both walls in view is an inner notch's.
    let cut = if first {
        lo == 0 && hi < n - 1
    } else {
        hi == n - 1 && lo > 0
    };
    if !cut {
        return None;
    }
    // The inner wall on the undespiked top-hat, as for an inner crack.
    let t = |i: usize| orig[i] - o[i];
    let wall = if first {
        (0..=3usize)
            .flat_map(|d| [hi.checked_sub(d), hi.checked_add(d)])
            .flatten()
            .find(|&i| i + 1 < n && t(i) > level && t(i + 1) <= level)
            .map_or_else(
                || hi as f64 + ((q[hi] - level) / (q[hi] - q[hi + 1])) as f64,
                |i| i as f64 + ((t(i) - level) / (t(i) - t(i + 1))) as f64,
            )
    } else {
        (0..=3usize)
            .flat_map(|d| [lo.checked_sub(d), lo.checked_add(d)])
            .flatten()
            .find(|&i| i >= 1 && i < n && t(i - 1) <= level && t(i) > level)
            .map_or_else(
                || (lo - 1) as f64 + ((level - q[lo - 1]) / (q[lo] - q[lo - 1])) as f64,
                |i| (i - 1) as f64 + ((level - t(i - 1)) / (t(i) - t(i - 1))) as f64,
            )
    };
    let (left, right) = if first {
        (0.0, wall)
    } else {
        (wall, (n - 1) as f64)
    };
    // What is in view of its width: a wider crack reaches further out of view. No more of
    // it in view than a spike's run is a spike: a run that touches the end is beyond the
    // despiking's reach (its clipped window holds only the run).
    let width_mm = (right - left) * spacing_mm;
    let spike_mm = (cfg.spike_points as f64 + 1.0) * spacing_mm;
    if width_mm < cfg.min_width_mm.max(spike_mm) || width_mm > cfg.max_width_mm {
        return None;
    }
    let raw = |r: core::ops::Range<usize>| {
        let len = r.len().max(1) as f32;
        (r.map(|i| q[i] + o[i]).sum::<f32>() / len) as f64
    };
    // The road beside its inner wall, from its rim (a tenth of the depth) out.
    let rim_level = (road + 0.1 * (peak as f64 - road)) as f32;
    let (rl, rh) = if rim_level < level {
        let (a, z) = crossings(q, start, rim_level, 2);
        (a.max(1), z.min(n - 2))
    } else {
        (lo.max(1), hi.min(n - 2))
    };
    // The roughness over at least 32 points (about 5 mm at the LSS's spacing): one short
    // side alone reads a coarse texture smooth between two stones.
    let reach = (3 * w).max(32);
    let (side_road, rms) = if first {
        let fl = f.min(n - 1 - rh).max(1);
        let reach = reach.min(n - 1 - rh).max(fl);
        let (sse, k) = line_sse(q, o, rh + 1..rh + 1 + reach);
        (
            raw(rh + 1..rh + 1 + fl),
            libm::sqrt(sse / k.saturating_sub(2).max(1) as f64),
        )
    } else {
        let fl = f.min(rl).max(1);
        let reach = reach.min(rl).max(fl);
        let (sse, k) = line_sse(q, o, rl - reach..rl);
        (
            raw(rl - fl..rl),
            libm::sqrt(sse / k.saturating_sub(2).max(1) as f64),
        )
    };
    // One side's road is half the evidence of two: twice the depth is asked.
    let floor = raw(lo..hi + 1);
    let depth = floor - side_road;
    if !(depth >= 2.0 * cfg.min_depth_mm && depth >= 2.0 * cfg.min_depth_rms * rms) {
        return None;
    }
    // Where the road beside the wall lies on a coating the block test found ([`coatings`])
    // at least [`COATING_BLOCKS`] long, the wall is the coating's edge, not a crack's: that
    // edge is often where the texture shows through or the sealant's feathering ramps,
    // rougher than the noise over the few millimetres the test below weighs, and the
    // pavement strip at the end of the view, a coating's thickness lower, was read as a cut
    // crack (issue #16, session 25: 60 % of `none-overband`'s false readings; 16.8 / 16.7 /
    // 16.2 → 11.6 / 12.1 / 11.7 % false, `none-paint-stripe` −0.2 to −0.5 points, no crack
    // lost on the seed sets 1, 1001 and 3001 of 1 000; the independent generator's
    // `overband` 10.0 → 6.0 % and 14.0 → 7.5 % on its seeds 1 and 5001, no other family
    // changed). A shorter still stretch is a calm patch of texture as often as a coating:
    // any coating beside a cut crack took 3 of its 3 000.
    if depth <= COATING_MM {
        let beside = if first {
            rh + 1..(rh + 1 + reach).min(n)
        } else {
            rl.saturating_sub(reach)..rl
        };
        if beside
            .into_iter()
            .any(|i| coating.run_at(i) >= COATING_BLOCKS)
        {
            return None;
        }
    }
    // The road beside the wall a coating — a paint stripe, an overbanded seal: no rougher
    // than twice the sensor's noise, the floor at least twice as rough as it, and the wall
    // no higher than a coating is thick — is the raised band, and the "floor" the pavement
    // beside it: a band's edge, not a crack's wall (issue #16: `none-paint-stripe` on the
    // development seeds 1–400 346 → 224 false, `cut-by-view` 1 of 362 lost, `paint-edge` 2
    // wrong picks now hits; held out 1001–1400 and 7001–7400 −117 and −131 false, −2 and −1
    // cut; see [`noise_floor`]).
    if depth <= COATING_MM && rms <= COATING_NOISE * noise_floor(orig) {
        let span = hi - lo + 1;
        let keep = (span * 3 / 4).max(8).min(span);
        let part = if first {
            lo..lo + keep
        } else {
            hi + 1 - keep..hi + 1
        };
        let (sse, k) = line_sse(q, o, part);
        let floor_rms = libm::sqrt(sse / k.saturating_sub(2).max(1) as f64);
        if floor_rms >= COATING_NOISE * rms {
            return None;
        }
        // Nor where the road beyond the wall, over its whole length, is no rougher than the
        // "floor": a texture whose relief is long-waved is as smooth as a thin coating over
        // a few millimetres beside the wall and over a strip 10–25 mm long, but not over
        // the 50–65 mm of a stripe that keeps a tenth of it (issue #16, session 23:
        // `none-paint-stripe` 19.3 / 18.7 / 17.9 → 16.9 / 15.8 / 15.6 % false on the seed
        // sets 1, 1001 and 3001 of 1 000, no other family of ours or of the independent
        // generator changed).
        let beyond = if first { rh + 1..n } else { 0..rl };
        let (sse, k) = line_sse(q, o, beyond);
        let road_rms = libm::sqrt(sse / k.saturating_sub(2).max(1) as f64);
        if k >= COATING_ROAD && road_rms <= floor_rms {
            return None;
        }
    }
    // A one-walled crack whose own level, between a step of the road and the end of the
    // view, is too short to judge from is not read: an inner crack's second wall is evidence
    // this one lacks (1 false crack of 1 000 fewer on crack-free open-graded asphalt in each
    // of the seed sets 1, 1001 and 3001, no other reading changed).
    if !below_the_floor(
        cfg,
        q,
        o,
        lo,
        hi,
        (lo, hi + 1),
        step,
        tilt,
        1.0,
        true,
        coating,
        scratch,
    ) {
        return None;
    }
    if one_of_a_row(q, lo, hi, road, peak, width_mm / spacing_mm) {
        return None;
    }
    let deepest = (lo.max(1)..=hi.min(n - 2))
        .map(|i| median3(orig[i - 1], orig[i], orig[i + 1]))
        .fold(f32::NEG_INFINITY, f32::max);
    let centre = 0.5 * (left + right);
    Some(CrackReading {
        offset_mm: (centre - (n - 1) as f64 * 0.5) * spacing_mm,
        width_mm,
        depth_mm: deepest as f64 - side_road,
        confidence: confidence(nt.z as f64),
        score: nt.z as f64,
        roughness_mm: rms,
    })
}

/// The greatest value of `v` and its first index, in eight lanes.
fn arg_max(v: &[f32]) -> (f32, usize) {
    const L: usize = 8;
    // The chunk's index as an f32 (exact: at most 128 chunks), so that the index lanes are
    // as wide as the value lanes and the comparison's mask selects both (as u32 the host's
    // compiler took each lane's flag through memory into a scalar cmov).
    let (mut mv, mut mi) = ([f32::NEG_INFINITY; L], [0f32; L]);
    let chunks = v.chunks_exact(L);
    let rest = chunks.remainder();
    let mut c = 0f32;
    for chunk in chunks {
        for j in 0..L {
            let better = chunk[j] > mv[j];
            mv[j] = if better { chunk[j] } else { mv[j] };
            mi[j] = if better { c } else { mi[j] };
        }
        c += 1.0;
    }
    let (mut best, mut at) = (f32::NEG_INFINITY, 0usize);
    for j in 0..L {
        let i = mi[j] as usize * L + j;
        if mv[j] > best || (mv[j] == best && i < at) {
            (best, at) = (mv[j], i);
        }
    }
    let base = v.len() - rest.len();
    for (k, &x) in rest.iter().enumerate() {
        if x > best {
            (best, at) = (x, base + k);
        }
    }
    (best, at)
}

/// Blocks of the step test ([`step_in`]).
const STEP_BLOCK: usize = 16;

/// Where the road `v` (an opening) steps — a pothole's edge, a paint stripe: a jump of its
/// mean between two blocks of [`STEP_BLOCK`] points (or over three, where the middle one
/// holds the edge) of more than 1 mm and 6 times the mean jump — as the first point after
/// the step (the middle block's centre) and the jump, else None.
fn step_in(v: &[f32], fold: usize) -> Option<(usize, f32)> {
    // The block's length a constant for each fold (its sum unrolled, its mean a product).
    match fold {
        1 => step_in_blocks::<STEP_BLOCK>(v),
        2 => step_in_blocks::<{ STEP_BLOCK / 2 }>(v),
        _ => step_in_blocks::<{ STEP_BLOCK / 4 }>(v),
    }
}

/// [`step_in`] on blocks of `B` points.
fn step_in_blocks<const B: usize>(v: &[f32]) -> Option<(usize, f32)> {
    let nb = v.len() / B;
    if nb < 3 {
        return None;
    }
    // n / fold points in blocks of STEP_BLOCK / fold: at most MAX_POINTS / STEP_BLOCK.
    let mut means = [0f32; MAX_POINTS / STEP_BLOCK];
    for (m, c) in means.iter_mut().zip(v.chunks_exact(B)) {
        *m = c.iter().sum::<f32>() * (1.0 / B as f32);
    }
    let (mut sum, mut top, mut at) = (0f32, 0f32, 0usize);
    for k in 0..nb - 1 {
        let jump = (means[k + 1] - means[k]).abs();
        sum += jump;
        if jump > top {
            (top, at) = (jump, k);
        }
    }
    let mut edge = (at + 1) * B;
    // An edge inside a block splits its jump between that block's two sides: the jump over
    // two blocks, where both go the same way (session 22: a paint stripe's 1–2 mm edge
    // split in two was no step, the tilt was fitted across the stripe and tilted the
    // pavement beside it; `paint-edge` +0.2 to +0.4 % read, `pothole-step` +0.1 to +0.2,
    // `none-paint-stripe` −0.1 to −0.9 % false on the seed sets 1, 1001 and 3001 of 1 000).
    for k in 0..nb - 2 {
        let (a, b) = (means[k + 1] - means[k], means[k + 2] - means[k + 1]);
        let jump = libm::fabsf(a + b);
        if a * b > 0.0 && jump > top {
            (top, edge) = (jump, (k + 1) * B + B / 2);
        }
    }
    (top > 1.0 && top > 6.0 * sum / (nb - 1) as f32).then_some((edge, top))
}

/// Does a straight line fit the blocks' means of the opening `v` better than two levels split
/// at its jump `s` — a steep roll rather than a step? Least squares on the
/// [`STEP_BLOCK`]-point blocks (a line's residual against the two levels' about their means).
fn a_line_fits_better(v: &[f32], s: usize, fold: usize) -> bool {
    let b = folded(STEP_BLOCK, fold);
    let nb = v.len() / b;
    let split = s / b;
    if nb < 3 || split == 0 || split >= nb {
        return false;
    }
    let mut means = [0f32; MAX_POINTS / STEP_BLOCK];
    for (m, c) in means.iter_mut().zip(v.chunks_exact(b)) {
        *m = c.iter().sum::<f32>() / b as f32;
    }
    let m = &means[..nb];
    let sse_about_mean = |seg: &[f32]| {
        let mean = seg.iter().sum::<f32>() / seg.len() as f32;
        seg.iter().map(|&y| (y - mean) * (y - mean)).sum::<f32>()
    };
    let two_levels = sse_about_mean(&m[..split]) + sse_about_mean(&m[split..]);
    let x_mean = (nb - 1) as f32 * 0.5;
    let y_mean = m.iter().sum::<f32>() / nb as f32;
    let (mut sxy, mut sxx, mut syy) = (0f32, 0f32, 0f32);
    for (i, &y) in m.iter().enumerate() {
        let (x, y) = (i as f32 - x_mean, y - y_mean);
        sxy += x * y;
        sxx += x * x;
        syy += y * y;
    }
    let line = syy - sxy * sxy / sxx;
    line < two_levels
}

/// Does the depression `q` change level at the step `s` of the opening (its jump `top`, from
/// [`step_in`]) for good: the medians of its [`STEP_BLOCK`]-point blocks' means on either
/// side differ by half the jump? A pothole's edge or a paint stripe moves the whole road; a
/// coarse texture's stone, or two of them, leave the binder between and beyond them, the
/// level of most of either side (issue #16, held-out crack-free open-graded seeds 1333 and
/// 1965: two stones under 40 mm apart, which the opening bridged and whose means differed,
/// read the binder between them as a crack below a raised road, with no floor to judge it
/// from). At most 32 blocks a side (longer sides in blocks of twice the points), so the
/// medians by rank cost at most 2 × 32² comparisons, and only where the opening has a jump.
fn level_persists(q: &[f32], s: usize, top: f32, fold: usize) -> bool {
    let b = folded(STEP_BLOCK, fold);
    let level = |v: &[f32]| {
        let mut block = b;
        while v.len() / block > 32 {
            block *= 2;
        }
        let mut means = [0f32; 32];
        let k = v.len() / block;
        if k == 0 {
            return window_mean(v) as f32;
        }
        for (m, c) in means.iter_mut().zip(v.chunks_exact(block)) {
            *m = c.iter().sum::<f32>() / block as f32;
        }
        median_of(&means[..k])
    };
    libm::fabsf(level(&q[..s]) - level(&q[s..])) > 0.5 * top
}

/// The least-squares slope (per point) of `v` when it tilts by more than 1 mm over the
/// profile (below that no crack's fill is short by more than half a millimetre) and has no
/// step (see `groove`), else None.
fn tilt_without_step(v: &[f32], step: bool, fold: usize) -> Option<f32> {
    let n = v.len();
    if n / folded(STEP_BLOCK, fold) < 3 || step {
        return None;
    }
    let mid = (n - 1) as f32 * 0.5;
    // In f32 lanes (no f64 unit on the target, issue #15): Σ|xy| over 1 024 points of up to
    // 10⁴ mm keeps the slope good to 10⁻⁸.
    const L: usize = 8;
    let mut lanes = [0f32; L];
    // x = i − mid, stepped by L a chunk: every x is a multiple of ½ under 2¹¹, so the sums
    // are exact and equal the conversion of each index.
    let mut x: [f32; L] = core::array::from_fn(|j| j as f32 - mid);
    for chunk in v.chunks(L) {
        for (j, &y) in chunk.iter().enumerate() {
            lanes[j] += x[j] * y;
        }
        for xj in x.iter_mut() {
            *xj += L as f32;
        }
    }
    let sxy =
        (lanes[0] + lanes[1] + lanes[2] + lanes[3]) + (lanes[4] + lanes[5] + lanes[6] + lanes[7]);
    // Σx² of x = i − (n−1)/2 over i < n: n(n²−1)/12.
    let sxx = n as f32 * ((n * n) as f32 - 1.0) / 12.0;
    let slope = sxy / sxx;
    (slope.abs() * n as f32 > 1.0).then_some(slope)
}

/// The least bow worth taking out (mm, from the view's middle to its ends).
const BOW_MM: f32 = 0.3;

/// The largest bow a sensor's line has (mm): an uncalibrated lens's or a laser fan's; more
/// is the road's own shape.
const BOW_MAX_MM: f32 = 3.0;

/// A bow stands out of the road's tops: at least this many times their RMS about it (the
/// curvature of a texture's long waves, which the families' dense asphalt has as much of,
/// is mostly not so clean — and taken out where it is no bow, it bent the view's ends into
/// cracks the view cuts).
const BOW_SHARP: f32 = 6.0;

/// How much closer than a line a parabola must fit the road's tops to be a bow: its RMS
/// residual at most this share of the line's.
const BOW_FIT: f32 = 0.8;

/// An edge in view — a band's, a stripe's, a step's — is no bow: no jump between two
/// blocks' tops more than this many times their mean jump (and 0.5 mm). A texture's
/// largest is 2.4–3.9 times its mean (10th–90th percentile, the independent generator's
/// bowed profiles), an overband's feathered edge 5–11.
const BOW_EDGE: f32 = 5.0;

/// The blocks kept in the bow's fit after the first: those within twice the RMS of the fit
/// — and at least this (mm) — of it on the deep side (a crack's floor lies deeper).
const BOW_TRIM_MM: f32 = 0.4;

/// The bow of the sensor's line in the depression `q` (despiked, crack and all; q = −h):
/// the curvature `c` of the parabola `a + b·u + c·u²` (u from −1 at the first point to 1
/// at the last) through the road's tops — each block of [`STEP_BLOCK`] points' least
/// depression — fitted first to the shallower half of them (a crack is never on the road's
/// side of the fit), then twice to those within twice the fit's RMS and at least
/// [`BOW_TRIM_MM`] of it on the deep side (a curvature under half of [`BOW_MM`] after the
/// first of these ends it), when it is a bow:
/// no edge in view ([`BOW_EDGE`]), between [`BOW_MM`] and [`BOW_MAX_MM`], [`BOW_SHARP`]
/// times the tops' RMS about it, a clearly better fit than a line ([`BOW_FIT`]), and held
/// out to both ends (2 or more of the blocks in each outer eighth of the view kept: the
/// bow is taken out there most). Else None.
///
/// Why: a flat element does not follow a curved road, and the detector's lines beside a
/// crack are straight. The independent generator's bowed sensor line (0.5–2 mm from the
/// middle to the ends, issue #16) read 10–12.5 % false cracks on crack-free roads — wide
/// valleys in the middle of a sag, cracks the view cuts at the ends of a droop — where the
/// same roads unbowed read 1–1.5 %.
#[inline(never)]
fn bow_of(q: &[f32], fold: usize) -> Option<f32> {
    const MAX_BLOCKS: usize = MAX_POINTS / STEP_BLOCK;
    let b = folded(STEP_BLOCK, fold);
    let n = q.len();
    let nb = (n / b).min(MAX_BLOCKS);
    if nb < 8 {
        return None;
    }
    let mid = (n - 1) as f32 * 0.5;
    let (mut u, mut top) = ([0f32; MAX_BLOCKS], [0f32; MAX_BLOCKS]);
    for (k, c) in q.chunks_exact(b).take(nb).enumerate() {
        top[k] = c.iter().fold(f32::INFINITY, |m, &v| pick::<false>(m, v));
        u[k] = ((k * b) as f32 + 0.5 * (b - 1) as f32 - mid) / mid;
    }
    let (u, top) = (&u[..nb], &top[..nb]);
    let (mut sum, mut most) = (0f32, 0f32);
    for w in top.windows(2) {
        let d = libm::fabsf(w[1] - w[0]);
        sum += d;
        most = pick::<true>(most, d);
    }
    if most > (0.5f32).max(BOW_EDGE * sum / (nb - 1) as f32) {
        return None;
    }
    // Least squares over the kept blocks (bit k: block k), as a parabola or, with `line`,
    // a line (in f32: u within ±1, at most 64 blocks): the coefficients and the RMS
    // residual.
    let fit = |keep: u64, line: bool| -> Option<([f32; 3], f32)> {
        let mut s = [0f32; 8]; // Σ1, Σu, Σu², Σu³, Σu⁴, Σy, Σuy, Σu²y
        for k in (0..nb).filter(|&k| keep & (1 << k) != 0) {
            let (x, y) = (u[k], top[k]);
            let x2 = x * x;
            for (a, v) in s
                .iter_mut()
                .zip([1.0, x, x2, x2 * x, x2 * x2, y, x * y, x2 * y])
            {
                *a += v;
            }
        }
        if s[0] < 6.0 {
            return None;
        }
        let c = if line {
            let d = s[0] * s[2] - s[1] * s[1];
            if !(d > 0.0) {
                return None;
            }
            [
                (s[5] * s[2] - s[1] * s[6]) / d,
                (s[0] * s[6] - s[1] * s[5]) / d,
                0.0,
            ]
        } else {
            // Cramer's rule on the normal equations.
            let det3 = |m: [[f32; 3]; 3]| {
                m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                    - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                    + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
            };
            let a = [[s[0], s[1], s[2]], [s[1], s[2], s[3]], [s[2], s[3], s[4]]];
            let d = det3(a);
            if !(d.abs() > 1e-6) {
                return None;
            }
            let r = [s[5], s[6], s[7]];
            let mut c = [0f32; 3];
            for (j, cj) in c.iter_mut().enumerate() {
                let mut m = a;
                for (row, &rv) in m.iter_mut().zip(&r) {
                    row[j] = rv;
                }
                *cj = det3(m) / d;
            }
            c
        };
        let (mut sse, mut k) = (0f32, 0f32);
        for i in (0..nb).filter(|&i| keep & (1 << i) != 0) {
            let e = top[i] - (c[0] + c[1] * u[i] + c[2] * u[i] * u[i]);
            sse += e * e;
            k += 1.0;
        }
        Some((c, libm::sqrtf(sse / k)))
    };
    let mut keep = if nb >= 64 { u64::MAX } else { (1u64 << nb) - 1 };
    let mut res = [0f32; MAX_BLOCKS];
    for round in 0..3 {
        let (c, rms) = fit(keep, false)?;
        // Most roads have no bow worth the rounds after the first trimmed fit (issue #15).
        if round == 1 && libm::fabsf(c[2]) < 0.5 * BOW_MM {
            return None;
        }
        for (k, r) in res[..nb].iter_mut().enumerate() {
            *r = top[k] - (c[0] + c[1] * u[k] + c[2] * u[k] * u[k]);
        }
        let limit = if round == 0 {
            median_of(&res[..nb])
        } else {
            (2.0 * rms).max(BOW_TRIM_MM)
        };
        keep = 0;
        for (k, &r) in res[..nb].iter().enumerate() {
            if r <= limit {
                keep |= 1 << k;
            }
        }
    }
    let (c, rms) = fit(keep, false)?;
    let (_, rms_line) = fit(keep, true)?;
    let held = |outer: fn(f32) -> bool| {
        (0..nb)
            .filter(|&k| outer(u[k]) && keep & (1 << k) != 0)
            .count()
            >= 2
    };
    let bow = libm::fabsf(c[2]);
    (bow >= BOW_MM.max(BOW_SHARP * rms)
        && bow <= BOW_MAX_MM
        && rms <= BOW_FIT * rms_line
        && held(|u| u < -0.75)
        && held(|u| u > 0.75))
    .then_some(c[2])
}

/// A robust fit of the road `v` (the depression, crack and all) as one line (`at` = 0) or
/// as two parallel lines either side of `at` (a block's guard either side left out): the
/// common slope and each side's (x mean, y mean), fitted again twice without the points
/// more than twice the residuals' RMS below the lines (a crack's).
fn robust_lines(v: &[f32], at: usize, fold: usize) -> Option<(f32, [(f32, f32); 2])> {
    let n = v.len();
    let guard = if at == 0 { 0 } else { folded(STEP_BLOCK, fold) };
    let sides = [0..at.saturating_sub(guard), (at + guard).min(n)..n];
    let fit = |keep: &dyn Fn(usize, f32) -> bool| {
        let mut means = [(0f32, 0f32); 2];
        let (mut sxy, mut sxx) = (0f32, 0f32);
        for (m, r) in means.iter_mut().zip(sides.clone()) {
            let (mut k, mut sx, mut sy) = (0usize, 0f32, 0f32);
            for i in r.clone() {
                if keep(i, v[i]) {
                    k += 1;
                    sx += i as f32;
                    sy += v[i];
                }
            }
            if k < 8 {
                continue;
            }
            *m = (sx / k as f32, sy / k as f32);
            for i in r {
                if keep(i, v[i]) {
                    let x = i as f32 - m.0;
                    sxy += x * (v[i] - m.1);
                    sxx += x * x;
                }
            }
        }
        (means, if sxx > 0.0 { sxy / sxx } else { f32::NAN })
    };
    let (mut means, mut slope) = fit(&|_, _| true);
    for _ in 0..2 {
        if !slope.is_finite() {
            return None;
        }
        let line = lines_at(slope, means, at);
        let (mut e2, mut k) = (0f32, 0usize);
        for r in sides.clone() {
            for i in r {
                let e = v[i] - line(i);
                e2 += e * e;
                k += 1;
            }
        }
        let limit = 2.0 * libm::sqrtf(e2 / k.max(1) as f32);
        (means, slope) = fit(&|i, y| y - line(i) <= limit);
    }
    slope.is_finite().then_some((slope, means))
}

/// The height at point i of [`robust_lines`]' fit.
fn lines_at(slope: f32, means: [(f32, f32); 2], at: usize) -> impl Fn(usize) -> f32 {
    move |i| {
        let m = if i < at { means[0] } else { means[1] };
        m.1 + slope * (i as f32 - m.0)
    }
}

/// How much worse one line may fit the road than two parallel lines split at a jump
/// ([`roll_not_step`]; their median |residuals|): a roll's 0.8 against 1.0 mm, a pothole
/// step's 1.1–1.8 against 0.14–0.42 (`pothole-step` seeds 5–26).
const ROLL_FIT: f32 = 1.5;
/// The least tilt over the view (mm) [`roll_not_step`] takes for a roll: a 3° roll's. A
/// coarse texture's stones make jumps too, and its robust line tilts by a millimetre or
/// two (1 mm: crack-free chip seal 0.6/1.0/1.0 → 0.8/1.3/1.2 % false on the seed sets 1,
/// 1001 and 3001 of 1 000; 4 mm: the same).
const ROLL_MM: f32 = 4.0;

/// Is the jump of the opening at `at` a steep roll's, not a step's: does one line fit the
/// road `v` within [`ROLL_FIT`] of two parallel lines split there (by their median
/// |residual|, a crack's points among them)? A flat element's opening cannot follow a road
/// that tilts by many millimetres to the view's end: it hangs from one level there, and
/// where that meets the road past a crack it jumps. Returns the roll's slope (per point) if
/// it tilts by more than [`ROLL_MM`] over the view. Fixed work: six passes of the two fits
/// and two histograms, and only on a profile whose opening jumps.
fn roll_not_step(v: &[f32], at: usize, fold: usize, scratch: &mut [f32]) -> Option<f32> {
    let n = v.len();
    let (slope, one) = robust_lines(v, 0, fold)?;
    let (two_slope, two) = robust_lines(v, at, fold)?;
    let mad = |line: &dyn Fn(usize) -> f32, scratch: &mut [f32]| {
        let mut max = 0f32;
        for (i, s) in scratch[..n].iter_mut().enumerate() {
            *s = libm::fabsf(v[i] - line(i));
            max = max.max(*s);
        }
        quantiles_at(&scratch[..n], 0.0, max, [0.5])[0]
    };
    let a = mad(&lines_at(slope, one, 0), scratch);
    let b = mad(&lines_at(two_slope, two, at), scratch);
    (a <= ROLL_FIT * b && libm::fabsf(slope) * n as f32 > ROLL_MM).then_some(slope)
}

#[inline]
fn median3(a: f32, b: f32, c: f32) -> f32 {
    // Plain comparisons (the inputs are finite): they compile to minss/maxss, where
    // f32::min/max must also order NaNs.
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    let c = if c < hi { c } else { hi };
    if lo > c { lo } else { c }
}

/// Σv and Σv² in eight f32 lanes (a single running sum is bound by the adder's latency),
/// returned in f64.
fn lane_sums(v: &[f32]) -> (f32, f32) {
    // In f32 to the end: the Cortex-M4F has no f64 unit (issue #15), and the sums of a few
    // hundred notch responses need no more (their spread is taken from them to 10⁻⁴).
    const L: usize = 8;
    let (mut s1, mut s2) = ([0f32; L], [0f32; L]);
    let chunks = v.chunks_exact(L);
    let rest = chunks.remainder();
    // The two sums in loops of their own: together the host's compiler interleaved them
    // into scalar products and shuffles (the same sums in the same order either way).
    for c in v.chunks_exact(L) {
        for j in 0..L {
            s1[j] += c[j];
        }
    }
    for c in chunks {
        for j in 0..L {
            s2[j] += c[j] * c[j];
        }
    }
    let mut a = (s1[0] + s1[1] + s1[2] + s1[3]) + (s1[4] + s1[5] + s1[6] + s1[7]);
    let mut b = (s2[0] + s2[1] + s2[2] + s2[3]) + (s2[4] + s2[5] + s2[6] + s2[7]);
    for &x in rest {
        a += x;
        b += x * x;
    }
    (a, b)
}

/// Residual sum of squares of the least-squares line through the depression q + o over
/// `range`, and the number of points.
fn line_sse(q: &[f32], o: &[f32], range: core::ops::Range<usize>) -> (f64, usize) {
    let k = range.len();
    if k < 3 {
        return (0.0, 0);
    }
    // Two passes in f32 (no f64 unit on the target, issue #15): the means, then the sums of
    // products about them, which have no cancellation to lose precision in.
    let kf = k as f32;
    let x_mean = 0.5 * (k - 1) as f32;
    let y_mean = range.clone().map(|i| q[i] + o[i]).sum::<f32>() / kf;
    let (mut sxx, mut sxy, mut syy) = (0f32, 0f32, 0f32);
    for (j, i) in range.enumerate() {
        let (x, y) = (j as f32 - x_mean, q[i] + o[i] - y_mean);
        sxx += x * x;
        sxy += x * y;
        syy += y * y;
    }
    let sse = if sxx > 0.0 {
        syy - sxy * sxy / sxx
    } else {
        syy
    };
    (sse.max(0.0) as f64, k)
}

/// Every 4th point of the top-hat `q` into `out`, but for those in blocks of
/// [`SMOOTH_BLOCK`] points whose spread is under [`SMOOTH`] of the median block's; returns
/// how many were taken. A profile of fewer than three blocks is taken whole, and so is one
/// whose median block is flat (a quantised smooth road: nothing is smoother than it). The
/// blocks of a coating ([`coatings`]) are left out too, and returned as a mask (bit b: block
/// b of `SMOOTH_BLOCK / fold` points) for the levels' spreads to leave out; and beside it the
/// blocks that are no road — the coating's and a flush seal's ([`flush_seal`]) — for the
/// floor test to leave out.
fn sample_off_smooth(
    q: &[f32],
    o: &[f32],
    orig: &[f32],
    out: &mut [f32],
    fold: usize,
    min_depth_mm: f64,
) -> (usize, u32, u32) {
    // The same millimetres at each fold, as constants (the loops as the unfolded one's).
    match fold {
        1 => sample_blocks::<SMOOTH_BLOCK, 4>(q, o, orig, out, min_depth_mm),
        2 => sample_blocks::<{ SMOOTH_BLOCK / 2 }, 2>(q, o, orig, out, min_depth_mm),
        _ => sample_blocks::<{ SMOOTH_BLOCK / 4 }, 1>(q, o, orig, out, min_depth_mm),
    }
}

/// [`sample_off_smooth`] with blocks of `SB` points, every `EVERY`-th point taken.
fn sample_blocks<const SB: usize, const EVERY: usize>(
    q: &[f32],
    o: &[f32],
    orig: &[f32],
    out: &mut [f32],
    min_depth_mm: f64,
) -> (usize, u32, u32) {
    // n / fold points in blocks of SMOOTH_BLOCK / fold: at most MAX_POINTS / SMOOTH_BLOCK.
    const MAX_BLOCKS: usize = MAX_POINTS / SMOOTH_BLOCK;
    let blocks = q.len() / SB;
    let mut variance = [0f32; MAX_BLOCKS];
    let mut mean = [0f32; MAX_BLOCKS];
    for ((v, m), c) in variance.iter_mut().zip(&mut mean).zip(q.chunks_exact(SB)) {
        let (s1, s2) = lane_sums(c);
        *m = s1 / SB as f32;
        *v = (s2 / SB as f32 - *m * *m).max(0.0);
    }
    // The median of at most 32 values. A flat median (a quantised smooth road) leaves
    // nothing smoother than it.
    let smooth_below = if blocks >= 3 {
        SMOOTH * SMOOTH * median_of(&variance[..blocks])
    } else {
        0.0
    };
    let (coated, still) = coatings::<SB>(
        orig,
        o,
        &variance[..blocks],
        &mut mean[..blocks],
        min_depth_mm,
    );
    let mut smooth = 0u32;
    for (b, &v) in variance[..blocks].iter().enumerate() {
        if v < smooth_below {
            smooth |= 1 << b;
        }
    }
    let left_out = coated | smooth;
    let mut m = 0;
    for (k, c) in q.chunks_exact(EVERY).enumerate() {
        let b = k * EVERY / SB;
        if b >= blocks || left_out & (1 << b) == 0 {
            out[m] = c[0];
            m += 1;
        }
    }
    (
        m,
        coated,
        coated | flush_seal(&variance[..blocks], &mean[..blocks], smooth, still),
    )
}

/// The blocks of a sealed crack's band of sealant levelled flush with the road (§2.1's
/// look-alike): smooth against the texture (`smooth`: [`SMOOTH`] of the median block's
/// spread) and as still as the sensor's noise (`still`: [`coatings`]' test), two or more
/// in a row. Such a band lies at the road's mean, not under its tops: it is no road, and
/// the floor test leaves it out as it does a coating — counted as road, its points at the
/// mean thinned the road's deepest 5 % and narrowed its spread until a valley of the
/// texture beside it cleared the road's floor (issue #16, session 26: the same textures
/// with the band's points left as texture read 13 false cracks of 1 000 where the band
/// made 45; `sealed` 4.5 / 5.2 / 5.6 → 4.0 / 4.6 / 5.2 % false on the seed sets 1, 1001,
/// 3001 of 1 000, 3 crack profiles of 78 000 gained and 3 lost). A smooth block alone, or
/// one rougher than the noise, is as often a calm patch of texture or a tined road's
/// mortar (all smooth blocks left out cost `tined` 0.4–0.9 points). And the band lies at
/// the texture's mean level: no deeper below it than the texture's RMS (the rough blocks'
/// mean level and within-block spread) — a flat binder beside coarse stones is as smooth
/// and still, but it is the road's floor, which the floor test is there to see (without
/// the level, 19 of 50 gaps between rounded stones on a binder read as cracks).
///
/// `level` is the blocks' level in the depression (deeper is larger), as [`coatings`] leaves
/// it whenever two still blocks lie in a row — the least a flush seal needs.
fn flush_seal(variance: &[f32], level: &[f32], smooth: u32, still: u32) -> u32 {
    let two_in_a_row = |m: u32| m & ((m >> 1) | (m << 1));
    let candidates = two_in_a_row(smooth & still);
    if candidates == 0 {
        return 0;
    }
    let (mut sum, mut var, mut k) = (0f32, 0f32, 0usize);
    for (b, &v) in variance.iter().enumerate() {
        if smooth & (1 << b) == 0 {
            sum += level[b];
            var += v;
            k += 1;
        }
    }
    if k == 0 {
        return 0;
    }
    let (mean, rms) = (sum / k as f32, libm::sqrtf(var / k as f32));
    let mut flush = 0u32;
    for b in 0..variance.len() {
        if candidates & (1 << b) != 0 && level[b] - mean <= rms {
            flush |= 1 << b;
        }
    }
    two_in_a_row(flush)
}

/// The blocks of `SB` points that are a coating — a paint stripe, a thermoplastic marking,
/// an overbanded seal: two or more in a row (a calm block between two at their level among
/// them) whose top-hat varies no more than 1.5 times the sensor's noise (its σ from the mean
/// |second difference| of the undespiked depression `orig`, pooled over the blocks under a
/// quarter of the most variable one's variance: a texture's relief, correlated over
/// millimetres, varies far more than its second differences say; one block's 15 give the σ
/// only to a factor of two), standing above the pavement beside them — every block from the run to the end of the view but the
/// one holding the coating's edge, at least twice as rough (by σ), hardly one in four of
/// its blocks as still as the coating at its level, its blocks' levels spread no more than
/// twice its roughness (a crack's blocks lie at its walls' and floor's levels) — by at least
/// `min_depth_mm` and twice the pavement's roughness, and none of its blocks lower than a
/// coating is thick and a little more ([`COATING_BLOCK_MM`]).
/// `variance` and `mean` are the blocks' top-hat variance and mean (the mean becomes the
/// block's level in the depression). A coating has no texture: no level's spread of notch
/// responses is measured on it, nor the background (issue #16: a stripe over most of the
/// view shrank every level's spread until the pavement's valleys beside it read as cracks).
/// Returns the coating's blocks, and the blocks as still as the noise (for [`flush_seal`]).
fn coatings<const SB: usize>(
    orig: &[f32],
    o: &[f32],
    variance: &[f32],
    mean: &mut [f32],
    min_depth_mm: f64,
) -> (u32, u32) {
    let blocks = variance.len();
    if blocks < 3 {
        return (0, 0);
    }
    // A coating is at most a quarter as variable as the pavement, whose mean is at most the
    // most variable block's: only blocks under a quarter of that are looked at closer.
    let most = variance.iter().fold(0f32, |a, &v| a.max(v));
    // The sensor's noise, pooled over those blocks: one block's 15 second differences say
    // it only to a factor of two.
    let (mut calm, mut noise2, mut k) = (0u32, 0f32, 0usize);
    for (b, &v) in variance.iter().enumerate() {
        if !(v <= 0.25 * most) {
            continue;
        }
        calm |= 1 << b;
        let c = &orig[b * SB..(b + 1) * SB];
        // Every other triple: half the work, and as good a mean over a block of noise.
        let d2 = c
            .windows(3)
            .step_by(2)
            .map(|w| libm::fabsf(w[0] - 2.0 * w[1] + w[2]))
            .sum::<f32>()
            / (SB - 1).div_ceil(2) as f32;
        // σ of white noise from its mean |second difference| (σ√6 · √(2/π)).
        let noise = d2 * (1.2533 / 2.4495);
        noise2 += noise * noise;
        k += 1;
    }
    let noise2 = noise2 / k.max(1) as f32;
    let mut still = 0u32;
    for (b, &v) in variance.iter().enumerate() {
        if calm & (1 << b) != 0 && v <= 2.25 * noise2 {
            still |= 1 << b;
        }
    }
    // Two in a row, or nothing to look at.
    if still & (still >> 1) == 0 {
        return (0, still);
    }
    let as_still_as_noise = still;
    // The blocks' levels in the depression (q + o; q is what the opening leaves).
    for (b, m) in mean.iter_mut().enumerate() {
        *m += o[b * SB..(b + 1) * SB].iter().sum::<f32>() / SB as f32;
    }
    // A calm block between two still ones and at their level is the coating too: a stone
    // that stands above its top and shows through, or a dip of its own. (It broke the run
    // in two, each too short or with the other as its "pavement": issue #16, session 25,
    // −2.0 to −2.6 points false on `none-paint-stripe` and −1.4 to −1.6 on `none-overband`
    // on the seed sets 1, 1001, 3001 of 1 000 — once no block of a coating's pavement may
    // lie deeper than [`COATING_BLOCK_MM`] below it: without that, 7 cracks beside a stripe
    // or cut by the view were lost, the pavement the coating was judged against the crack.)
    let mut gaps = 0u32;
    for b in 1..blocks - 1 {
        let level = 0.5 * (mean[b - 1] + mean[b + 1]);
        if still & (1 << (b - 1)) != 0
            && still & (1 << (b + 1)) != 0
            && calm & (1 << b) != 0
            && ((mean[b] - level).abs() as f64) <= 0.5 * min_depth_mm
        {
            gaps |= 1 << b;
        }
    }
    still |= gaps;
    let is_still = |b: usize| still & (1 << b) != 0;
    let mut mask = 0u32;
    let mut b = 0;
    while b < blocks {
        if !is_still(b) {
            b += 1;
            continue;
        }
        let s0 = b;
        while b < blocks && is_still(b) {
            b += 1;
        }
        let s1 = b;
        if s1 - s0 < 2 {
            continue;
        }
        let k = (s1 - s0) as f32;
        let coat = mean[s0..s1].iter().sum::<f32>() / k;
        let coat_var = variance[s0..s1].iter().sum::<f32>() / k;
        let coated = [0..s0.saturating_sub(1), (s1 + 1).min(blocks)..blocks]
            .into_iter()
            .any(|range| {
                let k = range.len();
                if k == 0 {
                    return false;
                }
                let kf = k as f32;
                let levels = range.clone();
                let pave = range.clone().map(|b| mean[b]).sum::<f32>() / kf;
                let drop = pave - coat;
                // As still as the coating — within twice its σ — and at its level, within
                // half the drop: more of the coating, not pavement. (Measured against the
                // pooled noise, a long-waved pavement's calm blocks lowered the bar until its
                // own blocks were "still" and an overband beside it no coating: issue #16,
                // session 25, `none-overband` 18.9 / 18.4 / 18.0 → 16.8 / 16.7 / 16.2 % false,
                // `none-paint-stripe` 16.9 / 15.8 / 15.6 → 15.6 / 14.0 / 13.0 % on the seed
                // sets 1, 1001, 3001 of 1 000, 4 of the 78 000 crack profiles lost; a calm
                // patch of that pavement, still as the coating but a drop below it, counted
                // against it until the level was asked too: −0.6 to −1.4 points more on
                // each, 67 false readings fewer and 4 more in all 33 000 crack-free
                // profiles, 5 crack profiles gained and 7 lost.)
                let still_blocks = range
                    .clone()
                    .filter(|&b| {
                        variance[b] <= 4.0 * coat_var && (mean[b] - coat).abs() <= 0.5 * drop
                    })
                    .count();
                let pave_var = range.clone().map(|b| variance[b]).sum::<f32>() / kf;
                let spread = range
                    .clone()
                    .map(|b| (mean[b] - pave) * (mean[b] - pave))
                    .sum::<f32>()
                    / kf;
                // A long-waved texture's blocks lie at levels spread wider than its
                // roughness, but all of them below the coating: a crack's rims do not.
                let below = || levels.clone().all(|b| mean[b] - coat >= 0.5 * drop);
                4 * still_blocks <= k
                    && pave_var >= 4.0 * coat_var
                    && (spread <= 4.0 * pave_var || below())
                    && drop as f64 >= min_depth_mm
                    && drop * drop >= 4.0 * pave_var
                    && levels
                        .clone()
                        .all(|b| ((mean[b] - coat) as f64) <= COATING_BLOCK_MM)
            });
        if coated {
            mask |= (((1u64 << (s1 - s0)) - 1) as u32) << s0;
        }
    }
    (mask, as_still_as_noise)
}

/// The element of `v` (finite, at most 32) a sort would put at `v.len() / 2`: the one
/// with that many below it, ties ranked by place — no sort, the same value (with the
/// clipping's fixed point below, 2 500 of the M4F detector's instructions, issue #15).
fn median_of(v: &[f32]) -> f32 {
    let want = v.len() / 2;
    for (i, &x) in v.iter().enumerate() {
        let below =
            v.iter().filter(|&&y| y < x).count() + v[..i].iter().filter(|&&y| y == x).count();
        if below == want {
            return x;
        }
    }
    v[want]
}

/// Mean and standard deviation of the values of `v` below `below`, in eight lanes, and how
/// many they are.
fn clipped(v: &[f32], below: f32) -> (f32, f32, f32) {
    const L: usize = 8;
    let (mut s1, mut s2, mut k) = ([0f32; L], [0f32; L], [0f32; L]);
    let chunks = v.chunks_exact(L);
    let rest = chunks.remainder();
    for c in chunks {
        for j in 0..L {
            // A 0/1 weight, not a branch: the eight lanes stay in one register each.
            let one = ((c[j] < below) as u32) as f32;
            let x = c[j] * one;
            s1[j] += x;
            s2[j] += x * x;
            k[j] += one;
        }
    }
    let (mut a, mut b, mut m) = (0f32, 0f32, 0f32);
    for j in 0..L {
        a += s1[j];
        b += s2[j];
        m += k[j];
    }
    for &x in rest {
        if x < below {
            a += x;
            b += x * x;
            m += 1.0;
        }
    }
    let count = m;
    let m = m.max(1.0);
    let mean = a / m;
    (mean, libm::sqrtf((b / m - mean * mean).max(0.0)), count)
}

/// The points `lo..=hi` around `at` where the depression `q` stands above `level`: the walk
/// outward crosses dips below the level of up to `tolerance` points (a crack's floor carries
/// texture too, and a bump on it must not end the crack), and stops at the first longer one.
fn crossings(q: &[f32], at: usize, level: f32, tolerance: usize) -> (usize, usize) {
    let n = q.len();
    let (mut lo, mut hi) = (at, at);
    let (mut i, mut gap) = (at, 0usize);
    while i > 0 {
        i -= 1;
        if q[i] > level {
            lo = i;
            gap = 0;
        } else {
            gap += 1;
            if gap > tolerance {
                break;
            }
        }
    }
    let (mut i, mut gap) = (at, 0usize);
    while i + 1 < n {
        i += 1;
        if q[i] > level {
            hi = i;
            gap = 0;
        } else {
            gap += 1;
            if gap > tolerance {
                break;
            }
        }
    }
    (lo, hi)
}

#[inline(always)]
fn pick<const MAX: bool>(a: f32, b: f32) -> f32 {
    // Plain comparisons (the inputs are finite): they compile to minss/maxss.
    if MAX {
        if b > a { b } else { a }
    } else if b < a {
        b
    } else {
        a
    }
}

/// Min (`MAX` false) or max of `src` over the centred window `i−r..=i+r` (clipped to the
/// profile), into `out`, directly: 2r comparisons a point, in lanes — for the small windows
/// of the despiking (r ≤ 4).
fn extreme<const MAX: bool>(src: &[f32], r: usize, out: &mut [f32]) {
    let n = src.len();
    if r == 2 && n >= 5 {
        return extreme5::<MAX>(src, out);
    }
    if r == 4 && n >= 9 {
        return extreme9::<MAX>(src, out);
    }
    // One pass per offset of the window, each over the whole profile in lanes.
    out.copy_from_slice(src);
    for d in 1..=r.min(n - 1) {
        for (o, &v) in out[..n - d].iter_mut().zip(&src[d..]) {
            *o = pick::<MAX>(*o, v);
        }
        for (o, &v) in out[d..].iter_mut().zip(&src[..n - d]) {
            *o = pick::<MAX>(*o, v);
        }
    }
}

/// [`extreme`] over 5 points (the despiking's element, `spike_points` 3 or 4), in one pass:
/// the window `i−2..=i+2` is the pair `(i−2, i−1)`, the pair `(i, i+1)` and the point `i+2`,
/// and each pair is taken once and kept two points — 3 comparisons a point against 4, and no
/// passes over `out` (on the M4F the despiking was half of the detector, issue #15). The
/// same values as the passes: a minimum does not depend on the order it is taken in.
fn extreme5<const MAX: bool>(x: &[f32], out: &mut [f32]) {
    let n = x.len();
    let p = pick::<MAX>;
    out[0] = p(p(x[0], x[1]), x[2]);
    out[1] = p(p(x[0], x[1]), p(x[2], x[3]));
    let (mut before, mut last) = (p(x[0], x[1]), p(x[1], x[2]));
    for (o, w) in out[2..n - 2].iter_mut().zip(x.windows(5)) {
        let pair = p(w[2], w[3]);
        *o = p(p(before, pair), w[4]);
        before = last;
        last = pair;
    }
    out[n - 2] = p(p(x[n - 4], x[n - 3]), p(x[n - 2], x[n - 1]));
    out[n - 1] = p(p(x[n - 3], x[n - 2]), x[n - 1]);
}

/// [`extreme`] over 9 points (the despiking's two dilations in one, `spike_points` 3 or 4),
/// in one pass: the window `i−4..=i+4` is the quad `i−4..=i−1`, the quad `i..=i+3` and the
/// point `i+4`, each quad the extreme of two pairs taken once — 4 comparisons a point
/// against the 6 of two 5-point passes. The 8 points within 4 of an end take their clipped
/// windows directly.
fn extreme9<const MAX: bool>(x: &[f32], out: &mut [f32]) {
    let n = x.len();
    let p = pick::<MAX>;
    let direct = |i: usize| {
        let w = &x[i.saturating_sub(4)..(i + 5).min(n)];
        w.iter().fold(w[0], |a, &v| p(a, v))
    };
    for i in (0..4).chain(n - 4..n) {
        out[i] = direct(i);
    }
    let pair = |j: usize| p(x[j], x[j + 1]);
    // q0..q3: the quads starting at i − 4 … i − 1; p2, p3 the pairs starting at i, i + 1.
    let (mut q0, mut q1, mut q2, mut q3) = (
        p(pair(0), pair(2)),
        p(pair(1), pair(3)),
        p(pair(2), pair(4)),
        p(pair(3), pair(5)),
    );
    let (mut p2, mut p3) = (pair(4), pair(5));
    // w = x[i + 2..=i + 4].
    for (o, w) in out[4..n - 4].iter_mut().zip(x[6..].windows(3)) {
        let ahead = p(w[0], w[1]);
        let quad = p(p2, ahead);
        *o = p(p(q0, quad), w[2]);
        (q0, q1, q2, q3) = (q1, q2, q3, quad);
        (p2, p3) = (p3, ahead);
    }
}

/// Points per block of the coarse grid the wide opening runs on.
const BLOCK: usize = 4;

/// The opening of `q` (erosion, then dilation, each over ±`r` points), into `out`, on a grid
/// of blocks of [`BLOCK`] points: each block's minimum, the opening over ±⌈r/BLOCK⌉ blocks
/// (van Herk / Gil–Werman: three passes whatever the width), and each point's value the
/// lesser of its own and its blocks' — so `q − out ≥ 0` exactly. The element is wider than
/// `r` by at most two blocks (1.2 mm against 40): what a valley is does not change, and a
/// quarter of the points carry the sequential passes.
fn opening(q: &[f32], r: usize, out: &mut [f32], coarse: &mut Coarse) {
    let n = q.len();
    let nb = n.div_ceil(BLOCK);
    let [m, fwd, bwd, e] = coarse;
    let whole = n / BLOCK;
    for (mk, c) in m[..whole].iter_mut().zip(q.chunks_exact(BLOCK)) {
        *mk = pick::<false>(pick::<false>(c[0], c[1]), pick::<false>(c[2], c[3]));
    }
    if whole < nb {
        let c = &q[whole * BLOCK..];
        m[whole] = c.iter().fold(c[0], |a, &v| pick::<false>(a, v));
    }
    let rb = r.div_ceil(BLOCK);
    window::<false>(&m[..nb], rb, &mut fwd[..nb], &mut bwd[..nb], &mut e[..nb]);
    window::<true>(&e[..nb], rb, &mut fwd[..nb], &mut bwd[..nb], &mut m[..nb]);
    // Each block takes the highest opening of itself and its neighbours: a step inside a
    // block lies below its own block's value (the block's minimum came from the low side)
    // and would read as a one-block valley; its neighbour on the high side holds it.
    let near = e;
    for k in 0..nb {
        let lo = if k > 0 { m[k - 1] } else { m[k] };
        let hi = if k + 1 < nb { m[k + 1] } else { m[k] };
        near[k] = pick::<true>(pick::<true>(lo, m[k]), hi);
    }
    for ((o4, q4), &v) in out
        .chunks_exact_mut(BLOCK)
        .zip(q.chunks_exact(BLOCK))
        .zip(near.iter())
    {
        for j in 0..BLOCK {
            o4[j] = pick::<false>(v, q4[j]);
        }
    }
    for i in whole * BLOCK..n {
        out[i] = pick::<false>(near[nb - 1], q[i]);
    }
}

/// Running max (`MAX`) or min of `src` over the centred window `i−r..=i+r` (clipped to the
/// profile), into `out`. Van Herk / Gil–Werman: with blocks of l = 2r+1 points, a forward
/// pass (`fwd`) and a backward pass (`bwd`) within blocks; a window of l points either is a
/// block (both passes give its extreme) or spans two, whose halves the passes hold.
fn window<const MAX: bool>(
    src: &[f32],
    r: usize,
    fwd: &mut [f32],
    bwd: &mut [f32],
    out: &mut [f32],
) {
    let n = src.len();
    let l = 2 * r + 1;
    for (s, f) in src.chunks(l).zip(fwd.chunks_mut(l)) {
        let mut m = s[0];
        for (&x, y) in s.iter().zip(f.iter_mut()) {
            m = pick::<MAX>(m, x);
            *y = m;
        }
    }
    for (s, b) in src.chunks(l).zip(bwd.chunks_mut(l)) {
        let mut m = s[s.len() - 1];
        for (&x, y) in s.iter().zip(b.iter_mut()).rev() {
            m = pick::<MAX>(m, x);
            *y = m;
        }
    }
    // The first r windows start at 0 and end inside the first block.
    for i in 0..r.min(n) {
        out[i] = fwd[(i + r).min(n - 1)];
    }
    if n > 2 * r {
        for i in r..n - r {
            out[i] = pick::<MAX>(bwd[i - r], fwd[i + r]);
        }
    }
    // The last r windows end at the profile's end.
    for i in (n.saturating_sub(r)).max(r)..n {
        let a = i - r;
        out[i] = if a / l == (n - 1) / l {
            bwd[a]
        } else {
            pick::<MAX>(bwd[a], fwd[n - 1])
        };
    }
}

mod gradient;
mod report;

#[cfg(test)]
mod tests;

/// The points of the profiles the groove method's rules and constants were set on: the LSS's
/// 512 across its field of view (SPEC §3.1; `acsm_lss::ScanConfig`'s default).
pub const REFERENCE_POINTS: usize = 512;

/// The points the groove method looks at a profile of `n` points on, end to end over the
/// same view: [`REFERENCE_POINTS`], or the profile's own when it has them, twice them, or a
/// half or a quarter of them (within 1 %, see [`look`]: twice the points it folds by 2, and
/// a half or a quarter it looks at as the reference folded by 2 or 4 — the means of 2 or 4
/// of its points are what a coarser sensor's spot sees).
///
/// Why (issue #16): its rules count points — the despiking's element, the step test's
/// blocks, the smooth blocks, the binder's runs, the floor test's road — and so does every
/// level's statistics (how many notches of a width it measures the texture on). Measured on
/// the families (`detector_families -- 400 1 --points=N`, and held out from seed 1001),
/// another sensor's 384, 640 or 768 points over the same 75 mm read 3–4.5 % false cracks on
/// crack-free dense-graded asphalt and up to 3.8 % on two outliers (1 % and 0.5–0.8 % at
/// 512), and at 128 points found 29–31 % of the cracks beside a pothole step (94 % at 512);
/// resampled to 512, 1.0–1.2 %, 0.5–1.2 % and 88 %. The same 512 points over a view of 50,
/// 100 or 150 mm do not need it (`--fov=MM`): there the points' rules carry over, and a
/// profile resampled to the reference spacing instead read more false cracks, not fewer
/// (dense-graded at 100 mm 0.2 → 3.2 %).
fn resampled_points(n: usize) -> usize {
    // (n − 1)·k within 1 % of the reference's 511 intervals, k = ½, 1, 2, 4 — in integers,
    // doubled (on the Cortex-M4F an f64 comparison is a library call, issue #15).
    let reference = 200 * (REFERENCE_POINTS - 1);
    if [1, 2, 4, 8].iter().any(|&k2| {
        let d = (n - 1) * k2;
        99 * d <= reference && reference <= 101 * d
    }) {
        n
    } else {
        REFERENCE_POINTS
    }
}

/// `src` onto `out`'s points, end to end. Onto fewer points each output point is the mean
/// over its own cell (as wide as the output's spacing; cut at the view's ends) of the
/// profile as the sensor saw it — every point the height over its own cell, as a spot
/// sees it — so the heights' integral is kept; onto more, the mean over its cell of the
/// line through the profile's points, exact on a level and on a line. Bounded work: each
/// output point reads the input points its cell overlaps.
fn resample(src: &[f32], out: &mut [f32]) {
    let (n, m) = (src.len(), out.len());
    // Input points per output point.
    let c = (n - 1) as f32 / (m - 1) as f32;
    if c > 1.0 {
        let end = n as f32 - 0.5;
        for (j, o) in out.iter_mut().enumerate() {
            let u = j as f32 * c;
            let (lo, hi) = ((u - 0.5 * c).max(-0.5), (u + 0.5 * c).min(end));
            let k0 = ((lo + 0.5) as usize).min(n - 1);
            let k1 = ((hi + 0.5) as usize).min(n - 1);
            let mut acc = 0f32;
            for (k, &v) in src.iter().enumerate().take(k1 + 1).skip(k0) {
                let w = hi.min(k as f32 + 0.5) - lo.max(k as f32 - 0.5);
                if w > 0.0 {
                    acc += v * w;
                }
            }
            *o = acc / (hi - lo);
        }
        return;
    }
    let last = (n - 1) as f32;
    let at = |x: f32| {
        let k = (x as usize).min(n - 2);
        src[k] + (src[k + 1] - src[k]) * (x - k as f32)
    };
    for (j, o) in out.iter_mut().enumerate() {
        let u = j as f32 * c;
        let (lo, hi) = ((u - 0.5 * c).max(0.0), (u + 0.5 * c).min(last));
        let mut acc = 0f32;
        for k in (lo as usize)..=(hi as usize).min(n - 2) {
            let (a, b) = (lo.max(k as f32), hi.min((k + 1) as f32));
            if b > a {
                acc += 0.5 * (at(a) + at(b)) * (b - a);
            }
        }
        *o = if hi > lo {
            acc / (hi - lo)
        } else {
            at(u.min(last))
        };
    }
}

/// How the groove method looks at `n` points ([`resampled_points`]) with
/// [`DetectorConfig::fold`] `fold`: how many points it folds into one (fewer where the
/// profile would be folded under [`MIN_POINTS`]), and the fold its lengths in points are
/// counted at ([`folded`]: 1, 2 or 4 — [`REFERENCE_POINTS`] over the folded profile's, to
/// the nearest of them).
fn look(n: usize, fold: u32) -> (usize, usize) {
    // Twice the reference's points: folded by 2 first (the exact mean of each pair).
    let finer = if n > REFERENCE_POINTS + REFERENCE_POINTS / 2 {
        2
    } else {
        1
    };
    let mut points = finer * fold as usize;
    while points > 1 && n / points < MIN_POINTS {
        points /= 2;
    }
    // 511 / (intervals) under √2 or 2√2, squared, in integers.
    let (reference, intervals) = ((REFERENCE_POINTS - 1).pow(2), (n / points - 1).pow(2));
    let lengths = if reference < 2 * intervals {
        1
    } else if reference < 8 * intervals {
        2
    } else {
        4
    };
    (points, lengths)
}

/// A length of `full` points at the sensor's resolution, counted on a profile folded by
/// `fold` ([`DetectorConfig::fold`]): the same millimetres, at least one point.
fn folded(full: usize, fold: usize) -> usize {
    (full / fold).max(1)
}
