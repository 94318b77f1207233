//! The crack world: a centreline polyline with a cross-section per segment (SPEC §2.1).
//!
//! CSV: a header row, then `x_mm,y_mm[,width_mm[,depth_mm]]` per vertex in the world frame
//! of the robot base; width (default 6) and depth (default 10) apply to the segment that
//! starts at that vertex; width 0 makes that segment invisible (a gap: sealed, filled or
//! worn); `#` starts a comment line. Errors name the line and the problem.

use acsm_core::geometry::Point;
use std::fmt;

pub const DEFAULT_WIDTH_MM: f64 = 6.0;
pub const DEFAULT_DEPTH_MM: f64 = 10.0;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    pub a: Point,
    pub b: Point,
    pub width_mm: f64,
    pub depth_mm: f64,
    /// Arc length of the crack at `a`.
    pub start_mm: f64,
}

impl Segment {
    pub fn length_mm(&self) -> f64 {
        (self.b - self.a).norm()
    }
    /// Closest point parameter (0..1) and distance.
    pub fn closest(&self, p: Point) -> (f64, f64) {
        let ab = self.b - self.a;
        let t = ((p - self.a).dot(&ab) / ab.norm_squared().max(1e-12)).clamp(0.0, 1.0);
        (t, (p - (self.a + ab * t)).norm())
    }
    pub fn visible(&self) -> bool {
        self.width_mm > 0.0
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Crack {
    pub segments: Vec<Segment>,
}

/// A crack file that cannot be read: where (1-based line) and what.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CrackFileError {
    #[error("line {line}: {problem}")]
    Line { line: usize, problem: String },
    #[error("crack file has {vertices} vertices; a crack needs at least 2")]
    TooFewVertices { vertices: usize },
    #[error("crack file has no header row")]
    NoHeader,
    /// A vertex given as data (not a file) is bad: which row (0-based) and what.
    #[error("row {row}: {problem}")]
    Row { row: usize, problem: String },
}

/// A crack file that cannot be opened or read, with its path.
#[derive(Debug, thiserror::Error)]
pub enum CrackLoadError {
    #[error("{path}: {source}")]
    Io {
        path: std::path::PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: {source}")]
    File {
        path: std::path::PathBuf,
        source: CrackFileError,
    },
}

/// A file's text without its byte-order mark, and its header: the first line that is not
/// blank or a `#` comment (0-based) — or `NoHeader`.
pub(crate) fn header(text: &str) -> Result<(&str, usize, &str), CrackFileError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    text.lines()
        .enumerate()
        .find(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .map(|(at, line)| (text, at, line))
        .ok_or(CrackFileError::NoHeader)
}

/// The field delimiter a header line uses: whichever of `,` `;` and tab it holds most of
/// (a spreadsheet's choice by locale), `,` if none.
pub(crate) fn sniff_delimiter(header_line: &str) -> u8 {
    [b',', b';', b'\t']
        .into_iter()
        .max_by_key(|&d| header_line.bytes().filter(|&b| b == d).count())
        .filter(|&d| header_line.as_bytes().contains(&d))
        .unwrap_or(b',')
}

impl Crack {
    /// Reads a crack file (SPEC §2.1); the error names the file, and the line where it is
    /// the file's content.
    pub fn read_csv_file(path: &std::path::Path) -> Result<Self, CrackLoadError> {
        let text = std::fs::read_to_string(path).map_err(|source| CrackLoadError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse_csv(&text).map_err(|source| CrackLoadError::File {
            path: path.to_path_buf(),
            source,
        })
    }

    /// A crack through `vertices` with one cross-section throughout.
    pub fn from_vertices(vertices: &[Point], width_mm: f64, depth_mm: f64) -> Self {
        let rows: Vec<(Point, f64, f64)> =
            vertices.iter().map(|&p| (p, width_mm, depth_mm)).collect();
        Self::from_rows(&rows)
    }

    /// From `(vertex, width, depth)` rows; the last row's cross-section is unused.
    pub fn from_rows(rows: &[(Point, f64, f64)]) -> Self {
        let mut segments = Vec::with_capacity(rows.len().saturating_sub(1));
        let mut s = 0.0;
        for w in rows.windows(2) {
            let seg = Segment {
                a: w[0].0,
                b: w[1].0,
                width_mm: w[0].1,
                depth_mm: w[0].2,
                start_mm: s,
            };
            s += seg.length_mm();
            segments.push(seg);
        }
        Self { segments }
    }

    /// From `(x, y, width, depth)` rows given as data, checked as a file would be.
    pub fn try_from_rows(rows: &[(f64, f64, f64, f64)]) -> Result<Self, CrackFileError> {
        let mut out: Vec<(Point, f64, f64)> = Vec::with_capacity(rows.len());
        for (row, &(x, y, w, d)) in rows.iter().enumerate() {
            let bad = |problem: String| CrackFileError::Row { row, problem };
            if !(x.is_finite() && y.is_finite() && w.is_finite() && d.is_finite()) {
                return Err(bad(format!("({x}, {y}, {w}, {d}) is not finite")));
            }
            if w < 0.0 || d < 0.0 {
                return Err(bad(format!("width {w} and depth {d} must not be negative")));
            }
            let p = Point::new(x, y);
            if out.last().is_some_and(|(q, _, _)| (p - *q).norm() < 1e-9) {
                return Err(bad(format!("vertex ({x}, {y}) repeats the previous one")));
            }
            out.push((p, w, d));
        }
        if out.len() < 2 {
            return Err(CrackFileError::TooFewVertices {
                vertices: out.len(),
            });
        }
        Ok(Self::from_rows(&out))
    }

    /// Parses a crack file (SPEC §2.1) with the `csv` crate, as a spreadsheet saves one
    /// (issue #14): a UTF-8 byte-order mark, quoted fields and headers, columns in any order
    /// by name, and a comma, semicolon or tab between fields (whichever the header uses).
    /// With the columns in the SPEC's order, a row may also carry the optional ones the
    /// header leaves out (`x_mm,y_mm` then `0,0,4`: a 4 mm wide segment).
    pub fn parse_csv(text: &str) -> Result<Self, CrackFileError> {
        const COLUMNS: [&str; 4] = ["x_mm", "y_mm", "width_mm", "depth_mm"];
        let (text, header_at, header_line) = header(text)?;
        let header_line_no = header_at + 1;
        let delimiter = sniff_delimiter(header_line);
        let mut reader = csv::ReaderBuilder::new()
            .delimiter(delimiter)
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .flexible(true)
            .has_headers(false)
            .from_reader(text.as_bytes());
        let at_line = |r: &csv::StringRecord| r.position().map_or(0, |p| p.line() as usize);
        let mut records = reader.records();
        let mut header = None;
        for r in records.by_ref() {
            let r = r.map_err(|e| CrackFileError::Line {
                line: e.position().map_or(header_line_no, |p| p.line() as usize),
                problem: e.to_string(),
            })?;
            if r.iter().all(str::is_empty) {
                continue;
            }
            header = Some(r);
            break;
        }
        let Some(header) = header else {
            return Err(CrackFileError::NoHeader);
        };
        let line = at_line(&header);
        // Which of the four each column is.
        let mut index = [None::<usize>; 4];
        for (k, name) in header.iter().enumerate() {
            let Some(c) = COLUMNS.iter().position(|&c| c == name) else {
                return Err(CrackFileError::Line {
                    line,
                    problem: if k < 2 && !header.iter().any(|h| h == "x_mm" || h == "y_mm") {
                        format!(
                            "header needs x_mm and y_mm columns (found {:?})",
                            header_line.trim()
                        )
                    } else {
                        format!("column {name:?} is none of x_mm, y_mm, width_mm, depth_mm")
                    },
                });
            };
            if index[c].is_some() {
                return Err(CrackFileError::Line {
                    line,
                    problem: format!("column {name:?} appears twice"),
                });
            }
            index[c] = Some(k);
        }
        if index[0].is_none() || index[1].is_none() {
            return Err(CrackFileError::Line {
                line,
                problem: format!(
                    "header needs x_mm and y_mm columns (found {:?})",
                    header_line.trim()
                ),
            });
        }
        // In the SPEC's order, the optional columns may follow in the rows alone.
        let in_order = (0..header.len()).all(|k| index[k] == Some(k));
        let most = if in_order { 4 } else { header.len() };
        if in_order {
            for (k, slot) in index.iter_mut().enumerate() {
                slot.get_or_insert(k);
            }
        }
        let mut rows: Vec<(Point, f64, f64)> = Vec::new();
        for r in records {
            let r = r.map_err(|e| CrackFileError::Line {
                line: e.position().map_or(0, |p| p.line() as usize),
                problem: e.to_string(),
            })?;
            if r.iter().all(str::is_empty) {
                continue;
            }
            let line = at_line(&r);
            if r.len() < 2 || r.len() > most {
                return Err(CrackFileError::Line {
                    line,
                    problem: format!(
                        "{} fields; expected {}",
                        r.len(),
                        if most == 2 {
                            "2".to_string()
                        } else {
                            format!("2 to {most}")
                        }
                    ),
                });
            }
            let field = |c: usize| index[c].and_then(|k| r.get(k)).filter(|f| !f.is_empty());
            let num = |c: usize| -> Result<Option<f64>, CrackFileError> {
                let Some(f) = field(c) else { return Ok(None) };
                let v: f64 = f.parse().map_err(|_| CrackFileError::Line {
                    line,
                    problem: format!("{} {f:?} is not a number", COLUMNS[c]),
                })?;
                if !v.is_finite() {
                    return Err(CrackFileError::Line {
                        line,
                        problem: format!("{} {v} is not finite", COLUMNS[c]),
                    });
                }
                Ok(Some(v))
            };
            let missing = |c: usize| CrackFileError::Line {
                line,
                problem: format!("{} is missing", COLUMNS[c]),
            };
            let x = num(0)?.ok_or_else(|| missing(0))?;
            let y = num(1)?.ok_or_else(|| missing(1))?;
            let w = num(2)?.unwrap_or(DEFAULT_WIDTH_MM);
            let d = num(3)?.unwrap_or(DEFAULT_DEPTH_MM);
            for (v, c) in [(w, 2), (d, 3)] {
                if v < 0.0 {
                    return Err(CrackFileError::Line {
                        line,
                        problem: format!("{} {v} is negative", COLUMNS[c]),
                    });
                }
            }
            let p = Point::new(x, y);
            if let Some((q, _, _)) = rows.last() {
                if (p - *q).norm() < 1e-9 {
                    return Err(CrackFileError::Line {
                        line,
                        problem: format!("vertex ({x}, {y}) repeats the previous one"),
                    });
                }
            }
            rows.push((p, w, d));
        }
        if rows.len() < 2 {
            return Err(CrackFileError::TooFewVertices {
                vertices: rows.len(),
            });
        }
        Ok(Self::from_rows(&rows))
    }

    pub fn to_csv(&self) -> String {
        let mut s = String::from("x_mm,y_mm,width_mm,depth_mm\n");
        for (p, w, d) in self.vertices() {
            s += &format!("{:.3},{:.3},{w:.3},{d:.3}\n", p.x, p.y);
        }
        s
    }

    /// The file's rows: every vertex with the cross-section of the segment it starts (the
    /// last vertex repeats the last segment's, as the file does).
    pub fn vertices(&self) -> impl Iterator<Item = (Point, f64, f64)> + '_ {
        self.segments
            .iter()
            .map(|g| (g.a, g.width_mm, g.depth_mm))
            .chain(self.segments.last().map(|g| (g.b, g.width_mm, g.depth_mm)))
    }

    pub fn length_mm(&self) -> f64 {
        self.segments
            .last()
            .map_or(0.0, |s| s.start_mm + s.length_mm())
    }

    /// The arc length to the end of the last segment that shows (width > 0): where the crack
    /// ends for a sensor, and for sealing — trailing gaps (a crack file's last segments at
    /// width 0, a rough crack that ends in one of its gaps) are no crack to follow. The whole
    /// length if no segment shows.
    pub fn visible_length_mm(&self) -> f64 {
        self.segments
            .iter()
            .rev()
            .find(|g| g.visible())
            .map_or(self.length_mm(), |g| g.start_mm + g.length_mm())
    }

    pub fn start(&self) -> Point {
        self.segments[0].a
    }

    pub fn end(&self) -> Point {
        self.segments[self.segments.len() - 1].b
    }

    /// Heading of the first segment (rad).
    pub fn start_heading(&self) -> f64 {
        let d = self.segments[0].b - self.segments[0].a;
        d.y.atan2(d.x)
    }

    /// Distance from `p` to the centreline (gaps included: the crack is still there) and the
    /// arc length of the closest point.
    pub fn locate(&self, p: Point) -> (f64, f64) {
        let mut best = (f64::INFINITY, 0.0);
        for s in &self.segments {
            let (t, d) = s.closest(p);
            if d < best.0 {
                best = (d, s.start_mm + t * s.length_mm());
            }
        }
        best
    }

    /// As [`Crack::locate`], searching only `window` segments either side of segment `hint`
    /// (the caller's last answer: a tool moves along the crack, not across it). Returns the
    /// segment index too, for the next call.
    pub fn locate_near(&self, p: Point, hint: usize, window: usize) -> (f64, f64, usize) {
        let lo = hint.saturating_sub(window);
        let hi = (hint + window + 1).min(self.segments.len());
        let mut best = (f64::INFINITY, 0.0, hint);
        for (k, s) in self.segments[lo..hi].iter().enumerate() {
            let (t, d) = s.closest(p);
            if d < best.0 {
                best = (d, s.start_mm + t * s.length_mm(), lo + k);
            }
        }
        best
    }

    /// Heading of segment `k` (rad).
    pub fn heading_of(&self, k: usize) -> f64 {
        let s = &self.segments[k.min(self.segments.len() - 1)];
        let d = s.b - s.a;
        d.y.atan2(d.x)
    }

    /// Point and heading at arc length `s_mm` (clamped to the crack).
    pub fn at(&self, s_mm: f64) -> (Point, f64) {
        let s_mm = s_mm.clamp(0.0, self.length_mm());
        let seg = self
            .segments
            .iter()
            .find(|g| s_mm <= g.start_mm + g.length_mm())
            .unwrap_or(self.segments.last().expect("a crack has segments"));
        let d = seg.b - seg.a;
        let t = ((s_mm - seg.start_mm) / seg.length_mm().max(1e-12)).clamp(0.0, 1.0);
        (seg.a + d * t, d.y.atan2(d.x))
    }

    /// Bounding box (min, max).
    pub fn bounds(&self) -> (Point, Point) {
        let mut lo = Point::new(f64::INFINITY, f64::INFINITY);
        let mut hi = -lo;
        for s in &self.segments {
            for p in [s.a, s.b] {
                lo = lo.inf(&p);
                hi = hi.sup(&p);
            }
        }
        (lo, hi)
    }
}

impl fmt::Display for Crack {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} segments, {:.0} mm",
            self.segments.len(),
            self.length_mm()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_defaults_comments_and_gaps() {
        let c = Crack::parse_csv(
            "# a crack\nx_mm,y_mm,width_mm,depth_mm\n0,0\n100,0,0\n200,0,4,3\n300,10\n",
        )
        .unwrap();
        assert_eq!(c.segments.len(), 3);
        assert_eq!(
            (c.segments[0].width_mm, c.segments[0].depth_mm),
            (DEFAULT_WIDTH_MM, DEFAULT_DEPTH_MM)
        );
        assert!(!c.segments[1].visible());
        assert_eq!((c.segments[2].width_mm, c.segments[2].depth_mm), (4.0, 3.0));
        assert!((c.length_mm() - (300.0 + 10.0f64.hypot(100.0) - 100.0)).abs() < 1e-9);
        let back = Crack::parse_csv(&c.to_csv()).unwrap();
        assert_eq!(back.segments.len(), 3);
    }

    #[test]
    fn the_visible_length_ends_at_the_last_segment_that_shows() {
        let c = |csv: &str| Crack::parse_csv(csv).unwrap();
        // An inner gap counts, a trailing one does not.
        let inner = c("x_mm,y_mm,width_mm\n0,0,6\n100,0,0\n200,0,4\n300,0,4\n");
        assert!((inner.visible_length_mm() - 300.0).abs() < 1e-9);
        let trailing = c("x_mm,y_mm,width_mm\n0,0,6\n100,0,0\n200,0,4\n300,0,0\n400,0,0\n");
        assert!((trailing.visible_length_mm() - 300.0).abs() < 1e-9);
        assert!((trailing.length_mm() - 400.0).abs() < 1e-9);
        // Nothing shows: the whole length.
        let none = c("x_mm,y_mm,width_mm\n0,0,0\n100,0,0\n");
        assert!((none.visible_length_mm() - 100.0).abs() < 1e-9);
    }

    #[test]
    fn errors_name_the_line() {
        let e = Crack::parse_csv("x_mm,y_mm\n0,0\n10,abc\n").unwrap_err();
        assert_eq!(e.to_string(), "line 3: y_mm \"abc\" is not a number");
        let e = Crack::parse_csv("x,y\n0,0\n").unwrap_err();
        assert!(e.to_string().starts_with("line 1: header"), "{e}");
        let e = Crack::parse_csv("x_mm,y_mm\n0,0\n1,1,-2\n").unwrap_err();
        assert_eq!(e.to_string(), "line 3: width_mm -2 is negative");
        assert_eq!(
            Crack::parse_csv("x_mm,y_mm\n0,0\n"),
            Err(CrackFileError::TooFewVertices { vertices: 1 })
        );
        assert_eq!(
            Crack::parse_csv("# nothing\n"),
            Err(CrackFileError::NoHeader)
        );
        let e = Crack::parse_csv("x_mm,y_mm\n0,0\n0,0\n").unwrap_err();
        assert!(e.to_string().contains("line 3") && e.to_string().contains("repeats"));
        let e = Crack::parse_csv("x_mm,y_mm\n0,0,1,2,3\n").unwrap_err();
        assert!(e.to_string().starts_with("line 2: 5 fields"));
    }

    /// Issue #14: what a spreadsheet saves — a byte-order mark, quoted headers, columns by
    /// name in another order, semicolons or tabs — reads as the plain file does.
    #[test]
    fn spreadsheet_exports_read_as_the_plain_file() {
        let plain =
            Crack::parse_csv("x_mm,y_mm,width_mm,depth_mm\n0,0,5,8\n100,20,3,2\n250,0,4,4\n")
                .unwrap();
        for text in [
            "\u{feff}x_mm,y_mm,width_mm,depth_mm\n0,0,5,8\n100,20,3,2\n250,0,4,4\n",
            "\"x_mm\",\"y_mm\",\"width_mm\",\"depth_mm\"\r\n\"0\",\"0\",\"5\",\"8\"\r\n100,20,3,2\r\n250,0,4,4\r\n",
            "depth_mm;width_mm;y_mm;x_mm\n8;5;0;0\n2;3;20;100\n4;4;0;250\n",
            "\u{feff}\"y_mm\"\t\"x_mm\"\t\"depth_mm\"\t\"width_mm\"\n0\t0\t8\t5\n20\t100\t2\t3\n0\t250\t4\t4\n",
            "# exported\n\nx_mm , y_mm , width_mm , depth_mm\n 0 , 0 , 5 , 8 \n100,20,3,2\n\n250,0,4,4\n",
        ] {
            let c = Crack::parse_csv(text).unwrap_or_else(|e| panic!("{text:?}: {e}"));
            assert_eq!(c, plain, "{text:?}");
        }
        // By name, out of order, an unknown or a doubled column is named at its line.
        let e = Crack::parse_csv("y_mm;x_mm;colour\n0;0;red\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "line 1: column \"colour\" is none of x_mm, y_mm, width_mm, depth_mm"
        );
        let e = Crack::parse_csv("x_mm,y_mm,x_mm\n0,0,0\n").unwrap_err();
        assert_eq!(e.to_string(), "line 1: column \"x_mm\" appears twice");
        let e = Crack::parse_csv("y_mm;x_mm\n0;0\n1;2;3\n").unwrap_err();
        assert_eq!(e.to_string(), "line 3: 3 fields; expected 2");
        let e = Crack::parse_csv("\u{feff}y_mm;x_mm\n0;0\n1;zz\n").unwrap_err();
        assert_eq!(e.to_string(), "line 3: x_mm \"zz\" is not a number");
    }

    #[test]
    fn locate_near_agrees_with_locate() {
        let pts: Vec<Point> = (0..200)
            .map(|k| Point::new(k as f64 * 5.0, 20.0 * (k as f64 / 7.0).sin()))
            .collect();
        let c = Crack::from_vertices(&pts, 6.0, 10.0);
        let mut hint = 0;
        for k in 0..300 {
            let p = Point::new(k as f64 * 3.3, 5.0 * (k as f64 / 3.0).cos());
            let (d, s) = c.locate(p);
            let (dn, sn, h) = c.locate_near(p, hint, 16);
            assert!((d - dn).abs() < 1e-9 && (s - sn).abs() < 1e-9, "{k}");
            hint = h;
        }
    }

    #[test]
    fn locate_and_at_agree() {
        let c = Crack::from_vertices(
            &[
                Point::new(0.0, 0.0),
                Point::new(100.0, 0.0),
                Point::new(100.0, 50.0),
            ],
            6.0,
            10.0,
        );
        let (p, h) = c.at(120.0);
        assert!(
            (p - Point::new(100.0, 20.0)).norm() < 1e-9
                && (h - std::f64::consts::FRAC_PI_2).abs() < 1e-12
        );
        let (d, s) = c.locate(Point::new(103.0, 20.0));
        assert!((d - 3.0).abs() < 1e-9 && (s - 120.0).abs() < 1e-9);
    }
}
