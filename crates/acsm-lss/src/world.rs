//! The road world: a lane with many cracks and the marks that look like them (issue #13).
//!
//! The VSS looks at a whole lane, not at one crack (§4.3.3): a line-scan camera 12 ft wide
//! ahead of the robot sees every crack of the lane — transverse, longitudinal, branching and
//! crossing — and, among them, what fools a detector that sees only grey shades (the report
//! names grease stains, shadows and already-sealed cracks; paint, tyre marks, patches and
//! joints are as common). [`Road`] holds them all in the road's frame: x along the lane from
//! its start (the vehicle's travel), y across it from the lane's centre, millimetres.
//!
//! # File
//!
//! A crack file of SPEC §2.1 extended compatibly: the same columns (`x_mm,y_mm`,
//! `width_mm`, `depth_mm`) plus `feature`, `id` and `shade`, by name in any order, as
//! [`crate::Crack::parse_csv`] reads them (BOM, quotes, `,` `;` or tab). A file without a
//! `feature` column is a plain crack file: one crack in a default lane around it.
//! Rows with the same `feature` and `id` are one feature's vertices, in file order.
//!
//! | feature | vertices | `width_mm` | `depth_mm` | `shade` (grey relative to the road) |
//! |---|---|---|---|---|
//! | `crack` | centreline | per segment (0: sealed, §2.1) | per segment | — |
//! | `stain` (oil, grease) | polygon | — | — | 0.5 |
//! | `shadow` (truck, pole) | polygon | — | — | 0.45 |
//! | `patch` | polygon | — | — | 0.8 |
//! | `paint` (lane line) | polyline | 100 | height above the road, 2.5 | 1.9 |
//! | `tyre` (tyre mark) | polyline | 180 | — | 0.75 |
//! | `joint` (sawn, filled) | polyline | 6 | 0 (filled flush) | 0.55 |
//! | `lane` | one row: `x_mm` its length, `y_mm` its width | — | — | — |
//!
//! A stain, shadow or tyre mark has no depth: the LSS sees the road through it; paint is
//! raised; a sealed crack and a filled joint are flush (the laser's view of the marks:
//! [`crate::LssEmulator::with_marks`]).

use crate::crack::{Crack, CrackFileError, DEFAULT_DEPTH_MM, DEFAULT_WIDTH_MM};
use crate::rng::Rng;
use acsm_core::geometry::Point;

/// 12 ft: the camera's swath and a lane (§4.3.3).
pub const LANE_WIDTH_MM: f64 = 3657.6;

/// What a mark is; each is drawn and sensed by its own physics.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MarkKind {
    Stain,
    Shadow,
    Patch,
    Paint,
    Tyre,
    Joint,
}

impl MarkKind {
    pub const ALL: [MarkKind; 6] = [
        MarkKind::Stain,
        MarkKind::Shadow,
        MarkKind::Patch,
        MarkKind::Paint,
        MarkKind::Tyre,
        MarkKind::Joint,
    ];

    pub fn name(self) -> &'static str {
        match self {
            MarkKind::Stain => "stain",
            MarkKind::Shadow => "shadow",
            MarkKind::Patch => "patch",
            MarkKind::Paint => "paint",
            MarkKind::Tyre => "tyre",
            MarkKind::Joint => "joint",
        }
    }

    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == s)
    }

    /// An area (a closed polygon) or a band along a polyline.
    pub fn is_area(self) -> bool {
        matches!(self, MarkKind::Stain | MarkKind::Shadow | MarkKind::Patch)
    }

    /// Grey relative to the road beside it.
    pub fn default_shade(self) -> f64 {
        match self {
            MarkKind::Stain => 0.5,
            MarkKind::Shadow => 0.45,
            MarkKind::Patch => 0.8,
            MarkKind::Paint => 1.9,
            MarkKind::Tyre => 0.75,
            MarkKind::Joint => 0.55,
        }
    }

    pub fn default_width_mm(self) -> f64 {
        match self {
            MarkKind::Paint => 100.0,
            MarkKind::Tyre => 180.0,
            MarkKind::Joint => 6.0,
            _ => 0.0,
        }
    }

    /// Height above the road (mm; negative: below): paint is raised, the rest flush.
    pub fn default_height_mm(self) -> f64 {
        match self {
            MarkKind::Paint => 2.5,
            _ => 0.0,
        }
    }
}

/// A look-alike: an area or a band that is not a crack.
#[derive(Clone, Debug, PartialEq)]
pub struct Mark {
    pub kind: MarkKind,
    /// Polygon (areas) or centreline (bands).
    pub points: Vec<Point>,
    /// Band width (mm); 0 for areas.
    pub width_mm: f64,
    /// Height above the road (mm): paint's thickness.
    pub height_mm: f64,
    /// Grey relative to the road.
    pub shade: f64,
}

impl Mark {
    pub fn new(kind: MarkKind, points: Vec<Point>) -> Self {
        Self {
            kind,
            points,
            width_mm: kind.default_width_mm(),
            height_mm: kind.default_height_mm(),
            shade: kind.default_shade(),
        }
    }

    /// Bounding box (min, max), widened by half the band.
    pub fn bounds(&self) -> (Point, Point) {
        let mut lo = Point::new(f64::INFINITY, f64::INFINITY);
        let mut hi = -lo;
        for p in &self.points {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let h = Point::new(self.width_mm, self.width_mm) * 0.5;
        (lo - h, hi + h)
    }

    /// Signed distance (mm) from `p` to the mark's edge: negative inside.
    pub fn signed_distance(&self, p: Point) -> f64 {
        if self.kind.is_area() {
            let n = self.points.len();
            let mut d = f64::INFINITY;
            let mut inside = false;
            for k in 0..n {
                let (a, b) = (self.points[k], self.points[(k + 1) % n]);
                d = d.min(distance_to_segment(p, a, b));
                if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y)
                {
                    inside = !inside;
                }
            }
            if inside { -d } else { d }
        } else {
            let d = self
                .points
                .windows(2)
                .map(|w| distance_to_segment(p, w[0], w[1]))
                .fold(f64::INFINITY, f64::min);
            d - 0.5 * self.width_mm
        }
    }
}

/// Distance from `p` to the segment `a`–`b`.
pub fn distance_to_segment(p: Point, a: Point, b: Point) -> f64 {
    let ab = b - a;
    let t = ((p - a).dot(&ab) / ab.norm_squared().max(1e-12)).clamp(0.0, 1.0);
    (p - (a + ab * t)).norm()
}

/// A lane: x from 0 to `length_mm` along it, y from −`width_mm`/2 to +`width_mm`/2.
#[derive(Clone, Debug, PartialEq)]
pub struct Road {
    pub length_mm: f64,
    pub width_mm: f64,
    pub cracks: Vec<Crack>,
    pub marks: Vec<Mark>,
}

#[derive(Debug, serde::Deserialize)]
struct Row {
    feature: String,
    #[serde(default)]
    id: String,
    x_mm: f64,
    y_mm: f64,
    width_mm: Option<f64>,
    depth_mm: Option<f64>,
    shade: Option<f64>,
}

impl Road {
    /// An empty lane, 12 ft wide.
    pub fn lane(length_mm: f64) -> Self {
        Self {
            length_mm,
            width_mm: LANE_WIDTH_MM,
            cracks: Vec::new(),
            marks: Vec::new(),
        }
    }

    /// A lane holding one crack (a plain crack file): 12 ft wide, as long as the crack
    /// reaches plus a metre.
    pub fn around(crack: Crack) -> Self {
        let (_, hi) = crack.bounds();
        let mut road = Self::lane((hi.x + 1000.0).max(1000.0));
        road.cracks.push(crack);
        road
    }

    /// Parses a road file (module docs), or a plain crack file (SPEC §2.1).
    pub fn parse_csv(text: &str) -> Result<Self, CrackFileError> {
        let (body, header_at, header_line) = crate::crack::header(text)?;
        let delimiter = crate::crack::sniff_delimiter(header_line);
        let names: Vec<String> = header_line
            .split(delimiter as char)
            .map(|h| h.trim().trim_matches('"').to_string())
            .collect();
        if !names.iter().any(|n| n == "feature") {
            return Crack::parse_csv(text).map(Self::around);
        }
        const KNOWN: [&str; 7] = [
            "feature", "id", "x_mm", "y_mm", "width_mm", "depth_mm", "shade",
        ];
        if let Some(n) = names.iter().find(|n| !KNOWN.contains(&n.as_str())) {
            return Err(CrackFileError::Line {
                line: header_at + 1,
                problem: format!("column {n:?} is none of {}", KNOWN.join(", ")),
            });
        }
        let mut reader = csv::ReaderBuilder::new()
            .delimiter(delimiter)
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .from_reader(body.as_bytes());
        // Features in order of first appearance, each with its rows and first line.
        let mut groups: Vec<((String, String), usize, Vec<Row>)> = Vec::new();
        let mut lane: Option<(f64, f64)> = None;
        let headers = reader
            .headers()
            .map_err(|e| CrackFileError::Line {
                line: header_at + 1,
                problem: e.to_string(),
            })?
            .clone();
        for record in reader.records() {
            let record = record.map_err(|e| CrackFileError::Line {
                line: e.position().map_or(0, |p| p.line() as usize),
                problem: e.to_string(),
            })?;
            let line = record.position().map_or(0, |p| p.line() as usize);
            let r: Row = record
                .deserialize(Some(&headers))
                .map_err(|e| CrackFileError::Line {
                    line,
                    problem: match e.kind() {
                        csv::ErrorKind::Deserialize { err, .. } => match err.field() {
                            Some(k) => format!(
                                "{}: {}",
                                headers.get(k as usize).unwrap_or("?"),
                                err.kind()
                            ),
                            None => err.kind().to_string(),
                        },
                        _ => e.to_string(),
                    },
                })?;
            let bad = |problem: String| CrackFileError::Line { line, problem };
            for (name, v) in [
                ("x_mm", Some(r.x_mm)),
                ("y_mm", Some(r.y_mm)),
                ("width_mm", r.width_mm),
                ("depth_mm", r.depth_mm),
                ("shade", r.shade),
            ] {
                if v.is_some_and(|v| !v.is_finite()) {
                    return Err(bad(format!("{name} is not finite")));
                }
            }
            if r.width_mm.is_some_and(|w| w < 0.0) || r.shade.is_some_and(|s| s < 0.0) {
                return Err(bad("width_mm and shade must not be negative".into()));
            }
            match r.feature.as_str() {
                "lane" => {
                    if r.x_mm <= 0.0 || r.y_mm <= 0.0 {
                        return Err(bad(format!(
                            "a lane of {} × {} mm: length and width must be positive",
                            r.x_mm, r.y_mm
                        )));
                    }
                    lane = Some((r.x_mm, r.y_mm));
                }
                "crack" => {}
                f if MarkKind::from_name(f).is_some() => {}
                f => {
                    return Err(bad(format!(
                        "feature {f:?} is none of lane, crack, stain, shadow, patch, paint, tyre, joint"
                    )));
                }
            }
            if r.feature == "lane" {
                continue;
            }
            let key = (r.feature.clone(), r.id.clone());
            match groups.iter_mut().find(|g| g.0 == key) {
                Some(g) => g.2.push(r),
                None => groups.push((key, line, vec![r])),
            }
        }
        let mut road = Road::lane(0.0);
        for ((feature, id), line, rows) in groups {
            let bad = |problem: String| CrackFileError::Line { line, problem };
            let points: Vec<Point> = rows.iter().map(|r| Point::new(r.x_mm, r.y_mm)).collect();
            if feature == "crack" {
                let rows: Vec<(f64, f64, f64, f64)> = rows
                    .iter()
                    .map(|r| {
                        (
                            r.x_mm,
                            r.y_mm,
                            r.width_mm.unwrap_or(DEFAULT_WIDTH_MM),
                            r.depth_mm.unwrap_or(DEFAULT_DEPTH_MM),
                        )
                    })
                    .collect();
                let crack = Crack::try_from_rows(&rows)
                    .map_err(|e| bad(format!("crack {id:?} (from this line): {e}")))?;
                road.cracks.push(crack);
                continue;
            }
            let kind = MarkKind::from_name(&feature).expect("checked above");
            let need = if kind.is_area() { 3 } else { 2 };
            if points.len() < need {
                return Err(bad(format!(
                    "{feature} {id:?} has {} vertices; a {} needs at least {need}",
                    points.len(),
                    if kind.is_area() { "polygon" } else { "band" }
                )));
            }
            let mut mark = Mark::new(kind, points);
            if let Some(w) = rows[0].width_mm {
                if !kind.is_area() && w <= 0.0 {
                    return Err(bad(format!("{feature} {id:?}: width_mm must be positive")));
                }
                mark.width_mm = if kind.is_area() { 0.0 } else { w };
            }
            if let Some(d) = rows[0].depth_mm {
                mark.height_mm = if kind == MarkKind::Paint { d } else { -d };
            }
            if let Some(s) = rows[0].shade {
                mark.shade = s;
            }
            road.marks.push(mark);
        }
        match lane {
            Some((l, w)) => {
                road.length_mm = l;
                road.width_mm = w;
            }
            None => {
                // As long as the features reach, plus a metre.
                let far = road
                    .cracks
                    .iter()
                    .map(|c| c.bounds().1.x)
                    .chain(road.marks.iter().map(|m| m.bounds().1.x))
                    .fold(0.0, f64::max);
                road.length_mm = far + 1000.0;
            }
        }
        if road.cracks.is_empty() && road.marks.is_empty() {
            return Err(CrackFileError::TooFewVertices { vertices: 0 });
        }
        Ok(road)
    }

    /// The file [`Road::parse_csv`] reads.
    pub fn to_csv(&self) -> String {
        let mut s = String::from("feature,id,x_mm,y_mm,width_mm,depth_mm,shade\n");
        s += &format!("lane,,{:.3},{:.3},,,\n", self.length_mm, self.width_mm);
        for (k, c) in self.cracks.iter().enumerate() {
            for (p, w, d) in c.vertices() {
                s += &format!("crack,{k},{:.3},{:.3},{w:.3},{d:.3},\n", p.x, p.y);
            }
        }
        for (k, m) in self.marks.iter().enumerate() {
            let depth = if m.kind == MarkKind::Paint {
                m.height_mm
            } else {
                -m.height_mm
            };
            for p in &m.points {
                s += &format!(
                    "{},{k},{:.3},{:.3},{:.3},{:.3},{:.3}\n",
                    m.kind.name(),
                    p.x,
                    p.y,
                    m.width_mm,
                    depth,
                    m.shade
                );
            }
        }
        s
    }

    pub fn read_csv_file(path: &std::path::Path) -> Result<Self, crate::CrackLoadError> {
        let text = std::fs::read_to_string(path).map_err(|source| crate::CrackLoadError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse_csv(&text).map_err(|source| crate::CrackLoadError::File {
            path: path.to_path_buf(),
            source,
        })
    }

    /// The built-in roads, by name (`acsm vss --road NAME`).
    pub const SCENARIOS: [&'static str; 10] = [
        "lane",
        "directions",
        "clean",
        "stains",
        "shadows",
        "sealed",
        "paint",
        "tyres",
        "patches",
        "joints",
    ];

    /// A built-in road, seeded. `lane`: a 20 m lane with every kind of crack and mark;
    /// `directions`: 16 straight cracks, one per 22.5° heading; `clean`: bare road; the
    /// rest: one kind of look-alike alone (no crack), to count what each makes a detector
    /// see.
    pub fn scenario(name: &str, seed: u64) -> Option<Self> {
        let mut rng = Rng::new(seed ^ 0x0520_AD00);
        let mut road = Road::lane(20_000.0);
        let half = road.width_mm / 2.0;
        let mut u = |lo: f64, hi: f64| lo + (hi - lo) * rng.uniform();
        match name {
            "clean" => {}
            "directions" => {
                // 16 cracks 600 mm long, one every 1.2 m, headings k · 22.5°.
                for k in 0..16 {
                    let h = (k as f64 * 22.5).to_radians();
                    let c = Point::new(900.0 + 1200.0 * k as f64, u(-300.0, 300.0));
                    let d = Point::new(h.cos(), h.sin()) * 300.0;
                    road.cracks.push(Crack::from_vertices(
                        &[c - d, c + d],
                        u(4.0, 12.0),
                        u(4.0, 12.0),
                    ));
                }
            }
            "lane" => {
                // Transverse cracks across most of the lane, rough.
                for x0 in [2500.0, 7000.0, 12500.0, 17000.0] {
                    let x0 = x0 + u(-400.0, 400.0);
                    road.cracks.push(meander(
                        Point::new(x0, -half + u(200.0, 600.0)),
                        u(80.0, 100.0).to_radians(),
                        u(2000.0, 3000.0),
                        &mut u,
                    ));
                }
                // A longitudinal crack with a sealed stretch, and a branch off it.
                let long = meander(
                    Point::new(3500.0, u(-800.0, 800.0)),
                    u(-8.0, 8.0).to_radians(),
                    7000.0,
                    &mut u,
                );
                let mut rows: Vec<(Point, f64, f64)> = long
                    .segments
                    .iter()
                    .map(|s| (s.a, s.width_mm, s.depth_mm))
                    .collect();
                let n = rows.len();
                for r in &mut rows[n / 3..n / 2] {
                    r.1 = 0.0;
                }
                rows.push((long.end(), 6.0, 10.0));
                let branch_at = rows[2 * n / 3].0;
                road.cracks.push(Crack::from_rows(&rows));
                road.cracks.push(meander(
                    branch_at,
                    u(35.0, 60.0).to_radians(),
                    1200.0,
                    &mut u,
                ));
                // A diagonal crack crossing a transverse one.
                road.cracks.push(meander(
                    Point::new(15_500.0, -half + 400.0),
                    u(40.0, 55.0).to_radians(),
                    2500.0,
                    &mut u,
                ));
                // The look-alikes.
                road.marks.push(Mark::new(
                    MarkKind::Paint,
                    vec![
                        Point::new(0.0, half - 150.0),
                        Point::new(20_000.0, half - 150.0),
                    ],
                ));
                for y in [-800.0, 800.0] {
                    road.marks.push(Mark::new(
                        MarkKind::Tyre,
                        vec![
                            Point::new(9000.0, y),
                            Point::new(11_000.0, y + u(-60.0, 60.0)),
                        ],
                    ));
                }
                road.marks.push(blob(
                    MarkKind::Stain,
                    Point::new(5200.0, 300.0),
                    250.0,
                    &mut u,
                ));
                road.marks.push(blob(
                    MarkKind::Stain,
                    Point::new(14_000.0, -700.0),
                    180.0,
                    &mut u,
                ));
                road.marks.push(Mark::new(
                    MarkKind::Shadow,
                    rect(
                        Point::new(18_400.0, -half),
                        Point::new(20_000.0, -half + 900.0),
                    ),
                ));
                road.marks.push(Mark::new(
                    MarkKind::Shadow,
                    vec![
                        Point::new(8000.0, -half),
                        Point::new(8150.0, -half),
                        Point::new(9300.0, half),
                        Point::new(9150.0, half),
                    ],
                ));
                road.marks.push(Mark::new(
                    MarkKind::Patch,
                    rect(Point::new(10_000.0, -300.0), Point::new(11_200.0, 700.0)),
                ));
                road.marks.push(Mark::new(
                    MarkKind::Joint,
                    vec![Point::new(19_500.0, -half), Point::new(19_500.0, half)],
                ));
            }
            "stains" => {
                for k in 0..12 {
                    let c = Point::new(1000.0 + 1500.0 * k as f64, u(-1200.0, 1200.0));
                    let r = u(80.0, 350.0);
                    road.marks.push(blob(MarkKind::Stain, c, r, &mut u));
                }
            }
            "shadows" => {
                // The truck's straight-edged shadow along one side, and poles across.
                road.marks.push(Mark::new(
                    MarkKind::Shadow,
                    rect(Point::new(0.0, -half), Point::new(20_000.0, -half + 1100.0)),
                ));
                for k in 0..6 {
                    let x = 1500.0 + 3000.0 * k as f64;
                    let lean = u(-600.0, 600.0);
                    let w = u(100.0, 250.0);
                    road.marks.push(Mark::new(
                        MarkKind::Shadow,
                        vec![
                            Point::new(x, -half),
                            Point::new(x + w, -half),
                            Point::new(x + w + lean, half),
                            Point::new(x + lean, half),
                        ],
                    ));
                }
            }
            "sealed" => {
                for k in 0..5 {
                    let c = meander(
                        Point::new(1500.0 + 3800.0 * k as f64, -half + 300.0),
                        u(70.0, 110.0).to_radians(),
                        2800.0,
                        &mut u,
                    );
                    let rows: Vec<(Point, f64, f64)> = c
                        .segments
                        .iter()
                        .map(|s| (s.a, 0.0, s.depth_mm))
                        .chain([(c.end(), 0.0, 10.0)])
                        .collect();
                    road.cracks.push(Crack::from_rows(&rows));
                }
            }
            "paint" => {
                for y in [-half + 150.0, half - 150.0] {
                    road.marks.push(Mark::new(
                        MarkKind::Paint,
                        vec![Point::new(0.0, y), Point::new(20_000.0, y)],
                    ));
                }
                // A stop bar across the lane.
                let mut bar = Mark::new(
                    MarkKind::Paint,
                    vec![Point::new(10_000.0, -half), Point::new(10_000.0, half)],
                );
                bar.width_mm = 300.0;
                road.marks.push(bar);
            }
            "tyres" => {
                for y in [-900.0, 900.0] {
                    for k in 0..3 {
                        let x = 1000.0 + 6500.0 * k as f64;
                        road.marks.push(Mark::new(
                            MarkKind::Tyre,
                            vec![
                                Point::new(x, y + u(-100.0, 100.0)),
                                Point::new(x + 2500.0, y + u(-100.0, 100.0)),
                                Point::new(x + 5000.0, y + u(-100.0, 100.0)),
                            ],
                        ));
                    }
                }
            }
            "patches" => {
                for k in 0..5 {
                    let a = Point::new(1500.0 + 3800.0 * k as f64, u(-1500.0, 0.0));
                    road.marks.push(Mark::new(
                        MarkKind::Patch,
                        rect(a, a + Point::new(u(600.0, 2000.0), u(600.0, 1400.0))),
                    ));
                }
            }
            "joints" => {
                for k in 0..4 {
                    let x = 2500.0 + 5000.0 * k as f64;
                    road.marks.push(Mark::new(
                        MarkKind::Joint,
                        vec![Point::new(x, -half), Point::new(x, half)],
                    ));
                }
            }
            _ => return None,
        }
        Some(road)
    }
}

/// A rough crack from `start` heading `heading` for `length_mm`: 40 mm segments whose
/// heading wanders, with width 3–12 mm and depth 3–15 mm varying along it.
fn meander(
    start: Point,
    heading: f64,
    length_mm: f64,
    u: &mut impl FnMut(f64, f64) -> f64,
) -> Crack {
    let n = (length_mm / 40.0).ceil() as usize;
    let mut rows = Vec::with_capacity(n + 1);
    let (mut p, mut h) = (start, heading);
    let (mut w, mut d) = (u(3.0, 12.0), u(3.0, 15.0));
    for _ in 0..=n {
        rows.push((p, w, d));
        h += u(-0.25, 0.25) + 0.1 * (heading - h);
        p += Point::new(h.cos(), h.sin()) * 40.0;
        w = (w + u(-0.8, 0.8)).clamp(3.0, 12.0);
        d = (d + u(-1.0, 1.0)).clamp(3.0, 15.0);
    }
    Crack::from_rows(&rows)
}

/// An irregular closed blob of mean radius `r` about `c`.
fn blob(kind: MarkKind, c: Point, r: f64, u: &mut impl FnMut(f64, f64) -> f64) -> Mark {
    let n = 24;
    let phase = u(0.0, std::f64::consts::TAU);
    let (a2, a3) = (u(0.0, 0.25), u(0.0, 0.15));
    let points = (0..n)
        .map(|k| {
            let t = k as f64 / n as f64 * std::f64::consts::TAU;
            let rr = r * (1.0 + a2 * (2.0 * t + phase).cos() + a3 * (3.0 * t - phase).sin());
            c + Point::new(t.cos(), t.sin()) * rr
        })
        .collect();
    Mark::new(kind, points)
}

fn rect(a: Point, b: Point) -> Vec<Point> {
    vec![a, Point::new(b.x, a.y), b, Point::new(a.x, b.y)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plain_crack_file_is_a_road_with_one_crack() {
        let road = Road::parse_csv("x_mm,y_mm\n0,0\n500,20\n").unwrap();
        assert_eq!(road.cracks.len(), 1);
        assert!(road.marks.is_empty());
        assert_eq!(road.width_mm, LANE_WIDTH_MM);
        assert!((road.length_mm - 1500.0).abs() < 1e-9);
    }

    #[test]
    fn a_road_file_holds_cracks_and_marks_by_id_in_any_column_order() {
        let text = "\u{feff}id;feature;y_mm;x_mm;shade\n\
                    ;lane;3000;8000;\n\
                    a;crack;0;100;\n\
                    b;crack;500;100;\n\
                    a;crack;10;900;\n\
                    b;crack;500;900;\n\
                    s;stain;0;2000;0.3\n\
                    s;stain;100;2100;\n\
                    s;stain;0;2200;\n";
        let road = Road::parse_csv(text).unwrap();
        assert_eq!((road.length_mm, road.width_mm), (8000.0, 3000.0));
        assert_eq!(road.cracks.len(), 2);
        assert_eq!(road.cracks[1].start(), Point::new(100.0, 500.0));
        assert_eq!(road.marks.len(), 1);
        assert_eq!(road.marks[0].kind, MarkKind::Stain);
        assert_eq!(road.marks[0].shade, 0.3);
        // The writer's file reads back to the same road.
        let again = Road::parse_csv(&road.to_csv()).unwrap();
        assert_eq!(again.cracks.len(), 2);
        assert_eq!(again.marks[0].points, road.marks[0].points);
    }

    #[test]
    fn bad_road_files_name_the_line_and_the_problem() {
        let cases = [
            (
                "feature,x_mm,y_mm\ncrack,0,0\nblob,1,1\n",
                "line 3",
                "\"blob\"",
            ),
            (
                "feature,x_mm,y_mm\nstain,0,0\nstain,1,1\n",
                "line 2",
                "at least 3",
            ),
            ("feature,x_mm,y_mm\ncrack,0,0\n", "line 2", "at least 2"),
            ("feature,x_mm,y_mm\ncrack,0,zero\n", "line 2", ""),
            ("feature,x_mm,y_mm,colour\n", "line 1", "\"colour\""),
            ("feature,x_mm,y_mm\nlane,-5,100\n", "line 2", "positive"),
        ];
        for (text, at, what) in cases {
            let e = Road::parse_csv(text).unwrap_err().to_string();
            assert!(e.contains(at) && e.contains(what), "{text:?} → {e}");
        }
    }

    #[test]
    fn an_area_is_inside_its_polygon_and_a_band_within_half_its_width() {
        let stain = Mark::new(
            MarkKind::Stain,
            rect(Point::new(0.0, 0.0), Point::new(100.0, 50.0)),
        );
        assert!((stain.signed_distance(Point::new(50.0, 25.0)) + 25.0).abs() < 1e-9);
        assert!((stain.signed_distance(Point::new(150.0, 25.0)) - 50.0).abs() < 1e-9);
        let paint = Mark::new(
            MarkKind::Paint,
            vec![Point::new(0.0, 0.0), Point::new(1000.0, 0.0)],
        );
        assert!((paint.signed_distance(Point::new(500.0, 30.0)) + 20.0).abs() < 1e-9);
    }

    #[test]
    fn every_built_in_road_is_repeatable_and_lies_in_its_lane() {
        for name in Road::SCENARIOS {
            let a = Road::scenario(name, 3).unwrap();
            assert_eq!(a, Road::scenario(name, 3).unwrap(), "{name}");
            for c in &a.cracks {
                let (lo, hi) = c.bounds();
                assert!(lo.x >= 0.0 && hi.x <= a.length_mm, "{name}: {lo:?} {hi:?}");
                assert!(
                    lo.y.abs() <= a.width_mm / 2.0 + 1.0 && hi.y.abs() <= a.width_mm / 2.0 + 1.0,
                    "{name}: {lo:?} {hi:?}"
                );
            }
        }
        assert!(Road::scenario("nowhere", 1).is_none());
    }
}
