//! MCAP logs with JSON channels that Foxglove opens and plots (SPEC §2.3).
//!
//! Channels: `/crack` (ground-truth centreline, once), `/tool/pose` (foxglove.PoseInFrame),
//! `/tool/trail` (foxglove.PosesInFrame, the last 2 s), `/tool/true_offset`, `/lss/profile`
//! (heights), `/lss/points` (every fourth profile as a foxglove.PointCloud where it lies on
//! the road), `/lss/offset` (raw and filtered), `/command`
//! (targets and program state), `/events` and the same as `/log` (`foxglove.Log`, for
//! Foxglove's Log panel), and `/scene` (`foxglove.SceneUpdate`: the crack, the VSS's tiles
//! and each ICU path as line strips Foxglove's 3D panel draws). Chunks are zstd-compressed
//! and profile heights rounded to the sensor's resolution by default ([`LogOptions`]:
//! issue #14, a log was 85 % heights as long decimals; 811 → 205 KB for the default run).
//! The file is flushed every [`FLUSH_EVERY_S`] of simulated time so that a crash loses at
//! most the open chunk; [`McapRecorder::finish`] writes the summary section.

use crate::sim::{IcuMessage, Recorder};
use acsm_core::geometry::Pose;
use acsm_core::supervisor::{Mode, Transition};
use acsm_lss::{Crack, LssReading};
use mcap::records::MessageHeader;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

pub const FLUSH_EVERY_S: f64 = 1.0;
/// Plant samples are logged at this period (the plant steps at 1 ms).
const POSE_PERIOD_S: f64 = 0.01;

/// How a log is written.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogOptions {
    /// zstd chunk compression (on by default: a log is 85 % `/lss/profile` heights).
    pub compress: bool,
    /// Profile heights are written rounded to multiples of this (mm): the sensor's
    /// resolution (`scan.quantum_mm`) where it has one, else 1 µm, finer than any
    /// triangulation sensor resolves.
    pub height_resolution_mm: f64,
    /// Where the scan line lies (`scan.lookahead_mm` ahead of the tool) and how long it is
    /// (`scan.fov_mm`), to place `/lss/points` on the road.
    pub scan_lookahead_mm: f64,
    pub scan_fov_mm: f64,
}

impl Default for LogOptions {
    fn default() -> Self {
        Self {
            compress: true,
            height_resolution_mm: 0.001,
            scan_lookahead_mm: 50.0,
            scan_fov_mm: 75.0,
        }
    }
}

/// Where the channels' messages go: an MCAP file, or (`live`) a Foxglove WebSocket server.
enum Output {
    File {
        w: Box<mcap::Writer<BufWriter<File>>>,
        ch: BTreeMap<&'static str, u16>,
        seq: u32,
        last_flush_s: f64,
        error: Option<mcap::McapError>,
    },
    #[cfg(feature = "live")]
    Live(crate::live::LiveOutput),
}

/// The log's channels (SPEC §2.3) as typed JSON messages, written to an MCAP file
/// ([`McapRecorder::create`]) or, with the `live` feature, served live to Foxglove
/// ([`McapRecorder::serve`]: the same channels, the same messages).
pub struct McapRecorder {
    out: Output,
    opts: LogOptions,
    /// The tool's recent poses for `/tool/trail`, and when the trail was last written.
    trail: std::collections::VecDeque<Pose>,
    last_trail_s: f64,
    profiles_seen: u64,
    last_pose_s: f64,
    /// Set from outside (a signal handler) to end the run early with the log finished.
    cancel: Option<&'static std::sync::atomic::AtomicBool>,
}

/// The messages of every channel, typed. Their JSON Schemas are generated from these types
/// (`schemars`: the schema and the message come from one definition, so no message can
/// disagree with its schema — issue #14 found `/lss/offset` failing its hand-written schema
/// whenever `raw_mm` was null). `schemars` over the `foxglove` crate's writer: these are our
/// own message types, written by the `mcap` writer we already use; the `foxglove` crate would
/// bring its own writer and typed schemas for its well-known types only.
pub mod messages {
    use schemars::JsonSchema;
    use serde::Serialize;

    /// `/crack`: the ground-truth centreline (mm), once.
    #[derive(Serialize, JsonSchema)]
    #[serde(deny_unknown_fields)]
    pub struct Crack {
        pub points: Vec<[f64; 2]>,
        pub length_mm: f64,
    }

    #[derive(Serialize, JsonSchema)]
    #[serde(deny_unknown_fields)]
    pub struct Time {
        pub sec: u64,
        pub nsec: u64,
    }

    impl Time {
        /// `t_s` seconds of simulated time, as the message's log time (whole ns).
        pub fn at(t_s: f64) -> Self {
            let ns = (t_s.max(0.0) * 1e9) as u64;
            Self {
                sec: ns / 1_000_000_000,
                nsec: ns % 1_000_000_000,
            }
        }
    }

    #[derive(Serialize, JsonSchema)]
    #[serde(deny_unknown_fields)]
    pub struct Vector3 {
        pub x: f64,
        pub y: f64,
        pub z: f64,
    }

    #[derive(Serialize, JsonSchema)]
    #[serde(deny_unknown_fields)]
    pub struct Quaternion {
        pub x: f64,
        pub y: f64,
        pub z: f64,
        pub w: f64,
    }

    #[derive(Serialize, JsonSchema)]
    #[serde(deny_unknown_fields)]
    pub struct PoseMsg {
        pub position: Vector3,
        pub orientation: Quaternion,
    }

    impl PoseMsg {
        /// A tool pose in the road plane, in metres and a yaw quaternion.
        pub fn of(p: &acsm_core::geometry::Pose) -> Self {
            let (s, c) = (p.heading_rad / 2.0).sin_cos();
            Self {
                position: Vector3 {
                    x: p.x_mm / 1000.0,
                    y: p.y_mm / 1000.0,
                    z: 0.0,
                },
                orientation: Quaternion {
                    x: 0.0,
                    y: 0.0,
                    z: s,
                    w: c,
                },
            }
        }

        pub fn identity() -> Self {
            Self::of(&acsm_core::geometry::Pose::new(0.0, 0.0, 0.0))
        }
    }

    /// `/tool/pose`: Foxglove's `foxglove.PoseInFrame` (metres, the world frame).
    #[derive(Serialize, JsonSchema)]
    #[serde(deny_unknown_fields)]
    pub struct PoseInFrame {
        pub timestamp: Time,
        pub frame_id: String,
        pub pose: PoseMsg,
    }

    /// `/tool/trail`: the tool's last two seconds as Foxglove's `foxglove.PosesInFrame`.
    #[derive(Serialize, JsonSchema)]
    #[serde(deny_unknown_fields)]
    pub struct PosesInFrame {
        pub timestamp: Time,
        pub frame_id: String,
        pub poses: Vec<PoseMsg>,
    }

    /// A field of a packed point (`foxglove.PackedElementField`; type 7 = float32).
    #[derive(Serialize, JsonSchema)]
    #[serde(deny_unknown_fields)]
    pub struct PackedElementField {
        pub name: String,
        pub offset: u32,
        pub r#type: u8,
    }

    /// `/lss/points`: the profile where it lies on the road, as Foxglove's
    /// `foxglove.PointCloud` (x, y, z float32 in metres, little-endian, base64 in JSON).
    #[derive(Serialize, JsonSchema)]
    #[serde(deny_unknown_fields)]
    pub struct PointCloud {
        pub timestamp: Time,
        pub frame_id: String,
        pub pose: PoseMsg,
        pub point_stride: u32,
        pub fields: Vec<PackedElementField>,
        pub data: String,
    }

    /// `/tool/true_offset`: the tool's distance to the crack's centreline, and where it is.
    #[derive(Serialize, JsonSchema)]
    #[serde(deny_unknown_fields)]
    pub struct TrueOffset {
        pub t_s: f64,
        pub true_offset_mm: f64,
        pub x_mm: f64,
        pub y_mm: f64,
        pub heading_deg: f64,
    }

    /// `/lss/profile`: the heights across the scan line (mm; null: a dropped point).
    #[derive(Serialize, JsonSchema)]
    #[serde(deny_unknown_fields)]
    pub struct Profile {
        pub t_s: f64,
        /// Rounded to the sensor's resolution ([`super::LogOptions::height_resolution_mm`]).
        pub heights_mm: Vec<Option<f64>>,
        pub tool_x_mm: f64,
        pub tool_y_mm: f64,
    }

    /// `/lss/offset`: the filtered offset (saturated while no crack is in view) and this
    /// profile's detection (null: no crack found).
    #[derive(Serialize, JsonSchema)]
    #[serde(deny_unknown_fields)]
    pub struct LssOffset {
        pub t_s: f64,
        /// The offset the controller uses (null: a controller's "no crack found" byte).
        pub filtered_mm: Option<f64>,
        pub raw_mm: Option<f64>,
        pub in_view: bool,
    }

    /// `/command`: a target issued, and what for.
    #[derive(Serialize, JsonSchema)]
    #[serde(deny_unknown_fields)]
    pub struct Command {
        pub t_s: f64,
        pub x_mm: f64,
        pub y_mm: f64,
        pub heading_deg: f64,
        pub state: String,
    }

    /// `/events`: a line of text.
    #[derive(Serialize, JsonSchema)]
    #[serde(deny_unknown_fields)]
    pub struct Event {
        pub t_s: f64,
        pub text: String,
    }

    /// `/log`: the `/events` as Foxglove's `foxglove.Log` (its Log panel lists them).
    #[derive(Serialize, JsonSchema)]
    #[serde(deny_unknown_fields)]
    pub struct Log {
        pub timestamp: Time,
        /// 1 debug, 2 info, 3 warning, 4 error, 5 fatal.
        pub level: u8,
        pub message: String,
        pub name: String,
        pub file: String,
        pub line: u32,
    }

    /// `/rps/state`: a supervisor transition (App. G), with a number per state for plots.
    #[derive(Serialize, JsonSchema)]
    #[serde(deny_unknown_fields)]
    pub struct SupervisorTransition {
        pub t_s: f64,
        pub mode: u8,
        pub from: String,
        pub to: String,
        pub reason: String,
        pub state_code: f64,
    }

    #[derive(Serialize, JsonSchema)]
    #[serde(deny_unknown_fields)]
    pub struct Color {
        pub r: f64,
        pub g: f64,
        pub b: f64,
        pub a: f64,
    }

    #[derive(Serialize, JsonSchema)]
    #[serde(deny_unknown_fields)]
    pub struct Duration {
        pub sec: u64,
        pub nsec: u64,
    }

    /// Foxglove's `foxglove.LinePrimitive` (metres): `type` 0 a strip, 2 a list of pairs.
    #[derive(Serialize, JsonSchema)]
    #[serde(deny_unknown_fields)]
    pub struct LinePrimitive {
        #[serde(rename = "type")]
        pub kind: u8,
        pub pose: PoseMsg,
        pub thickness: f64,
        pub scale_invariant: bool,
        pub points: Vec<Vector3>,
        pub color: Color,
        pub colors: Vec<Color>,
        pub indices: Vec<u32>,
    }

    /// Foxglove's `foxglove.SceneEntity`, with lines only (the other primitives empty).
    #[derive(Serialize, JsonSchema)]
    #[serde(deny_unknown_fields)]
    pub struct SceneEntity {
        pub timestamp: Time,
        pub frame_id: String,
        pub id: String,
        pub lifetime: Duration,
        pub frame_locked: bool,
        pub metadata: Vec<serde_json::Value>,
        pub arrows: Vec<serde_json::Value>,
        pub cubes: Vec<serde_json::Value>,
        pub spheres: Vec<serde_json::Value>,
        pub cylinders: Vec<serde_json::Value>,
        pub lines: Vec<LinePrimitive>,
        pub triangles: Vec<serde_json::Value>,
        pub texts: Vec<serde_json::Value>,
        pub models: Vec<serde_json::Value>,
    }

    /// `/scene`: Foxglove's `foxglove.SceneUpdate` — an entity replaces the one of its id.
    #[derive(Serialize, JsonSchema)]
    #[serde(deny_unknown_fields)]
    pub struct SceneUpdate {
        pub deletions: Vec<serde_json::Value>,
        pub entities: Vec<SceneEntity>,
    }

    impl SceneUpdate {
        /// One entity `id` of one line primitive through `points_mm` (`list`: pairs).
        pub fn lines(
            t_s: f64,
            id: &str,
            points_mm: &[[f64; 2]],
            list: bool,
            rgba: [f64; 4],
        ) -> Self {
            let identity = PoseMsg {
                position: Vector3 {
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                },
                orientation: Quaternion {
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                    w: 1.0,
                },
            };
            Self {
                deletions: Vec::new(),
                entities: vec![SceneEntity {
                    timestamp: Time::at(t_s),
                    frame_id: "world".into(),
                    id: id.into(),
                    lifetime: Duration { sec: 0, nsec: 0 },
                    frame_locked: false,
                    metadata: Vec::new(),
                    arrows: Vec::new(),
                    cubes: Vec::new(),
                    spheres: Vec::new(),
                    cylinders: Vec::new(),
                    lines: vec![LinePrimitive {
                        kind: if list { 2 } else { 0 },
                        pose: identity,
                        thickness: 0.004,
                        scale_invariant: false,
                        points: points_mm
                            .iter()
                            .map(|p| Vector3 {
                                x: p[0] / 1000.0,
                                y: p[1] / 1000.0,
                                z: 0.0,
                            })
                            .collect(),
                        color: Color {
                            r: rgba[0],
                            g: rgba[1],
                            b: rgba[2],
                            a: rgba[3],
                        },
                        colors: Vec::new(),
                        indices: Vec::new(),
                    }],
                    triangles: Vec::new(),
                    texts: Vec::new(),
                    models: Vec::new(),
                }],
            }
        }
    }

    /// `/icu`: a status frame to the ICU or a path download from it (App. G).
    #[derive(Serialize, JsonSchema)]
    #[serde(deny_unknown_fields)]
    pub struct IcuMessage {
        pub t_s: f64,
        /// `to_icu` or `to_rps`.
        pub direction: String,
        /// App. G's name of the status, or `path`.
        pub kind: String,
        pub x_mm: f64,
        pub y_mm: f64,
        pub r_deg: f64,
        pub points: usize,
        /// The path's points: x (mm), y (mm), direction (deg).
        pub path: Vec<[f64; 3]>,
    }
}

/// The JSON Schema of a channel's message type.
fn schema<T: schemars::JsonSchema>() -> Vec<u8> {
    serde_json::to_vec(&schemars::schema_for!(T)).expect("a schema serialises")
}

/// Every channel: its topic, schema name and JSON Schema.
pub(crate) fn channels() -> [(&'static str, &'static str, Vec<u8>); 13] {
    use messages as m;
    [
        ("/crack", "acsm.Crack", schema::<m::Crack>()),
        (
            "/tool/pose",
            "foxglove.PoseInFrame",
            schema::<m::PoseInFrame>(),
        ),
        (
            "/tool/true_offset",
            "acsm.TrueOffset",
            schema::<m::TrueOffset>(),
        ),
        ("/lss/profile", "acsm.Profile", schema::<m::Profile>()),
        (
            "/lss/points",
            "foxglove.PointCloud",
            schema::<m::PointCloud>(),
        ),
        (
            "/tool/trail",
            "foxglove.PosesInFrame",
            schema::<m::PosesInFrame>(),
        ),
        ("/lss/offset", "acsm.LssOffset", schema::<m::LssOffset>()),
        ("/command", "acsm.Command", schema::<m::Command>()),
        ("/events", "acsm.Event", schema::<m::Event>()),
        ("/log", "foxglove.Log", schema::<m::Log>()),
        (
            "/rps/state",
            "acsm.SupervisorTransition",
            schema::<m::SupervisorTransition>(),
        ),
        ("/icu", "acsm.IcuMessage", schema::<m::IcuMessage>()),
        ("/scene", "foxglove.SceneUpdate", schema::<m::SceneUpdate>()),
    ]
}

impl McapRecorder {
    pub fn create(path: &Path, crack: &Crack) -> Result<Self, mcap::McapError> {
        Self::create_with(path, crack, LogOptions::default())
    }

    pub fn create_with(
        path: &Path,
        crack: &Crack,
        opts: LogOptions,
    ) -> Result<Self, mcap::McapError> {
        let file = File::create(path)?;
        let mut w = mcap::WriteOptions::new()
            .compression(opts.compress.then_some(mcap::Compression::Zstd))
            .profile("")
            .create(BufWriter::new(file))?;
        let mut ch = BTreeMap::new();
        for (topic, name, schema) in channels() {
            let sid = w.add_schema(name, "jsonschema", &schema)?;
            let cid = w.add_channel(sid, topic, "json", &BTreeMap::new())?;
            ch.insert(topic, cid);
        }
        let out = Output::File {
            w: Box::new(w),
            ch,
            seq: 0,
            last_flush_s: 0.0,
            error: None,
        };
        let mut r = Self::with_output(out, opts);
        r.crack(crack);
        Ok(r)
    }

    /// Serves `topics` live over the Foxglove WebSocket protocol on `addr` (`host:port`;
    /// port 0 takes a free one, see [`Self::live_port`]), advertised at once; a client that
    /// subscribes later is sent the latest message of each at once (the crack, the scene,
    /// the last event), so nothing written once is missed by joining late.
    #[cfg(feature = "live")]
    pub fn serve(
        addr: &str,
        opts: LogOptions,
        topics: &[&str],
    ) -> Result<Self, crate::live::LiveError> {
        Ok(Self::with_output(
            Output::Live(crate::live::LiveOutput::serve(addr, topics)?),
            opts,
        ))
    }

    /// The port a live view listens on.
    pub fn live_port(&self) -> Option<u16> {
        match &self.out {
            #[cfg(feature = "live")]
            Output::Live(l) => Some(l.port()),
            _ => None,
        }
    }

    fn with_output(out: Output, opts: LogOptions) -> Self {
        Self {
            out,
            opts: LogOptions {
                height_resolution_mm: if opts.height_resolution_mm > 0.0 {
                    opts.height_resolution_mm
                } else {
                    0.001
                },
                ..opts
            },
            trail: std::collections::VecDeque::new(),
            last_trail_s: f64::NEG_INFINITY,
            profiles_seen: 0,
            last_pose_s: f64::NEG_INFINITY,
            cancel: None,
        }
    }

    /// The crack's ground truth: `/crack`, and its centreline on `/scene`.
    pub fn crack(&mut self, crack: &Crack) {
        let pts: Vec<[f64; 2]> = crack.vertices().map(|(p, _, _)| [p.x, p.y]).collect();
        self.scene(
            0.0,
            "crack",
            &messages::SceneUpdate::lines(0.0, "crack", &pts, false, [1.0, 0.85, 0.0, 1.0]),
        );
        self.write(
            "/crack",
            0.0,
            &messages::Crack {
                points: pts,
                length_mm: crack.length_mm(),
            },
        );
    }

    /// `/lss/offset` from a controller, which has the byte's value alone (`None`: the LSS
    /// said "no crack found").
    pub fn controller_reading(&mut self, t_s: f64, offset_mm: Option<f64>) {
        self.write(
            "/lss/offset",
            t_s,
            &messages::LssOffset {
                t_s,
                filtered_mm: offset_mm,
                raw_mm: None,
                in_view: offset_mm.is_some(),
            },
        );
    }

    /// `/tool/pose` and `/tool/trail` alone: a pose with no ground truth beside it (the
    /// controller's view of the robot).
    /// True when it was written (one each [`POSE_PERIOD_S`]).
    pub fn pose(&mut self, t_s: f64, p: &Pose) -> bool {
        if t_s - self.last_pose_s < POSE_PERIOD_S - 1e-9 {
            return false;
        }
        self.last_pose_s = t_s;
        self.trail(t_s, p);
        self.write(
            "/tool/pose",
            t_s,
            &messages::PoseInFrame {
                timestamp: messages::Time::at(t_s),
                frame_id: "world".into(),
                pose: messages::PoseMsg::of(p),
            },
        );
        true
    }

    /// `/lss/points`: point i of n at `(i/(n−1) − ½)·fov` along the scan line's normal, the
    /// line `scan_lookahead_mm` ahead of the tool, as the emulator scans (dropped points
    /// left out).
    fn points(&mut self, t_s: f64, tool: &Pose, heights: &[Option<f64>]) {
        use base64::Engine;
        let n = heights.len();
        // Every fourth profile (8 Hz at 33 Hz): a picture for the 3D panel, not the record —
        // `/lss/profile` has every height; packed floats hardly compress.
        self.profiles_seen += 1;
        if n < 2 || (self.profiles_seen - 1) % 4 != 0 {
            return;
        }
        let centre = tool.at(self.opts.scan_lookahead_mm, 0.0);
        let normal = tool.normal();
        let spacing = self.opts.scan_fov_mm / (n - 1) as f64;
        let mut data = Vec::with_capacity(12 * n);
        for (i, h) in heights.iter().enumerate() {
            let Some(h) = h else { continue };
            let p = centre + normal * (-0.5 * self.opts.scan_fov_mm + spacing * i as f64);
            for v in [p.x / 1000.0, p.y / 1000.0, h / 1000.0] {
                data.extend_from_slice(&(v as f32).to_le_bytes());
            }
        }
        let field = |name: &str, offset| messages::PackedElementField {
            name: name.into(),
            offset,
            r#type: 7,
        };
        self.write(
            "/lss/points",
            t_s,
            &messages::PointCloud {
                timestamp: messages::Time::at(t_s),
                frame_id: "world".into(),
                pose: messages::PoseMsg::identity(),
                point_stride: 12,
                fields: std::vec![field("x", 0), field("y", 4), field("z", 8)],
                data: base64::engine::general_purpose::STANDARD.encode(&data),
            },
        );
    }

    /// `/tool/trail`: every 0.25 s, the tool's poses of the last 2 s (one each 40 ms; the
    /// poses come every [`POSE_PERIOD_S`]).
    fn trail(&mut self, t_s: f64, p: &Pose) {
        self.trail.push_back(*p);
        while self.trail.len() > 200 {
            self.trail.pop_front();
        }
        if t_s - self.last_trail_s < 0.25 - 1e-9 {
            return;
        }
        self.last_trail_s = t_s;
        let poses = self
            .trail
            .iter()
            .step_by(4)
            .map(messages::PoseMsg::of)
            .collect();
        self.write(
            "/tool/trail",
            t_s,
            &messages::PosesInFrame {
                timestamp: messages::Time::at(t_s),
                frame_id: "world".into(),
                poses,
            },
        );
    }

    fn write(&mut self, topic: &'static str, t_s: f64, v: &impl serde::Serialize) {
        self.write_keyed(topic, "", t_s, v);
    }

    /// A `/scene` update of one entity: a live view keeps the latest of each entity for a
    /// client that joins later.
    fn scene(&mut self, t_s: f64, entity: &str, v: &messages::SceneUpdate) {
        self.write_keyed("/scene", entity, t_s, v);
    }

    fn write_keyed(&mut self, topic: &'static str, key: &str, t_s: f64, v: &impl serde::Serialize) {
        let data = serde_json::to_vec(v).expect("messages serialise");
        match &mut self.out {
            Output::File {
                w,
                ch,
                seq,
                last_flush_s,
                error,
            } => {
                if error.is_some() {
                    return;
                }
                let ns = (t_s.max(0.0) * 1e9) as u64;
                *seq += 1;
                let header = MessageHeader {
                    channel_id: ch[topic],
                    sequence: *seq,
                    log_time: ns,
                    publish_time: ns,
                };
                if let Err(e) = w.write_to_known_channel(&header, &data) {
                    *error = Some(e);
                    return;
                }
                if t_s - *last_flush_s >= FLUSH_EVERY_S {
                    *last_flush_s = t_s;
                    if let Err(e) = w.flush() {
                        *error = Some(e);
                    }
                }
            }
            #[cfg(feature = "live")]
            Output::Live(l) => l.publish(topic, key, &data),
        }
        let _ = key;
    }

    /// Writes an MCAP metadata record (a name and string pairs), e.g. `acsm.run`: what the
    /// run was — its crack or scenario, seed, mode and whole configuration — so that a log
    /// says how to make it again (issue #14; Foxglove lists it under the file's metadata).
    pub fn metadata(
        &mut self,
        name: &str,
        pairs: &[(&str, String)],
    ) -> Result<(), mcap::McapError> {
        let metadata = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.clone()))
            .collect();
        match &mut self.out {
            Output::File { w, .. } => w.write_metadata(&mcap::records::Metadata {
                name: name.to_string(),
                metadata,
            }),
            #[cfg(feature = "live")]
            Output::Live(_) => Ok(()),
        }
    }

    /// Ends the run early (with the log finished by [`Self::finish`]) once `flag` is set,
    /// e.g. by a SIGINT or SIGTERM handler.
    pub fn cancel_on(mut self, flag: &'static std::sync::atomic::AtomicBool) -> Self {
        self.cancel = Some(flag);
        self
    }

    /// Writes the summary section and closes the file; reports the first write error.
    pub fn finish(self) -> Result<(), mcap::McapError> {
        match self.out {
            Output::File { mut w, error, .. } => {
                if let Some(e) = error {
                    return Err(e);
                }
                w.finish()?;
                Ok(())
            }
            #[cfg(feature = "live")]
            Output::Live(l) => {
                l.stop();
                Ok(())
            }
        }
    }
}

impl Recorder for McapRecorder {
    fn cancelled(&self) -> bool {
        self.cancel
            .is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed))
    }

    fn profile(&mut self, t_s: f64, tool: &Pose, heights: &[f32], r: &LssReading) {
        let q = self.opts.height_resolution_mm;
        let hs: Vec<Option<f64>> = heights
            .iter()
            .map(|h| h.is_finite().then(|| (*h as f64 / q).round() * q))
            .collect();
        self.points(t_s, tool, &hs);
        self.write(
            "/lss/profile",
            t_s,
            &messages::Profile {
                t_s,
                heights_mm: hs,
                tool_x_mm: tool.x_mm,
                tool_y_mm: tool.y_mm,
            },
        );
        self.write(
            "/lss/offset",
            t_s,
            &messages::LssOffset {
                t_s,
                filtered_mm: Some(r.offset_mm),
                raw_mm: r.raw.map(|c| c.offset_mm),
                in_view: r.crack_in_view(),
            },
        );
    }
    fn plant(&mut self, t_s: f64, p: &Pose, true_offset_mm: f64) {
        // The truth beside each pose written.
        if !self.pose(t_s, p) {
            return;
        }
        self.write(
            "/tool/true_offset",
            t_s,
            &messages::TrueOffset {
                t_s,
                true_offset_mm,
                x_mm: p.x_mm,
                y_mm: p.y_mm,
                heading_deg: p.heading_rad.to_degrees(),
            },
        );
    }
    fn command(&mut self, t_s: f64, target: &Pose, state: &str) {
        self.write(
            "/command",
            t_s,
            &messages::Command {
                t_s,
                x_mm: target.x_mm,
                y_mm: target.y_mm,
                heading_deg: target.heading_rad.to_degrees(),
                state: state.into(),
            },
        );
    }
    fn event(&mut self, t_s: f64, text: &str) {
        self.write(
            "/events",
            t_s,
            &messages::Event {
                t_s,
                text: text.into(),
            },
        );
        // A fault or a refusal is a warning; the rest is the job's course.
        let warn = ["refused", "error", "lost", "fault", "not commanded"]
            .iter()
            .any(|w| text.contains(w));
        self.write(
            "/log",
            t_s,
            &messages::Log {
                timestamp: messages::Time::at(t_s),
                level: if warn { 3 } else { 2 },
                message: text.into(),
                name: "acsm".into(),
                file: String::new(),
                line: 0,
            },
        );
    }
    fn state(&mut self, t_s: f64, mode: Mode, tr: &Transition) {
        // A number per state too, so Foxglove's plot panel can draw the state over time.
        self.write(
            "/rps/state",
            t_s,
            &messages::SupervisorTransition {
                t_s,
                mode: mode.number(),
                from: tr.from.name().into(),
                to: tr.to.name().into(),
                reason: tr.reason.text().into(),
                state_code: tr.to.code() as f64,
            },
        );
    }
    fn tiles(&mut self, t_s: f64, tiles: &acsm_icu::tiles::TileMap) {
        // Each crack tile as a stroke along its direction number through the VOC's centre.
        let mut pts = Vec::new();
        for row in 0..tiles.rows {
            for col in 0..tiles.cols {
                if let Some(t) = tiles.get(col, row) {
                    let c = tiles.centre(col as f64, row as f64);
                    let h = t.direction.map_or(0.0, |n| tiles.direction_rad(n));
                    let d =
                        acsm_core::geometry::Point::new(h.cos(), h.sin()) * (0.4 * tiles.tile_mm);
                    pts.push([c.x - d.x, c.y - d.y]);
                    pts.push([c.x + d.x, c.y + d.y]);
                }
            }
        }
        if !pts.is_empty() {
            self.scene(
                t_s,
                "vss_tiles",
                &messages::SceneUpdate::lines(t_s, "vss_tiles", &pts, true, [0.9, 0.1, 0.1, 1.0]),
            );
        }
    }
    fn icu(&mut self, t_s: f64, message: IcuMessage) {
        let (direction, kind, at, path) = message.parts();
        let pts: Vec<[f64; 3]> = path
            .iter()
            .map(|w| [w.x_mm, w.y_mm, w.heading_rad.to_degrees()])
            .collect();
        if !path.is_empty() {
            let xy: Vec<[f64; 2]> = path.iter().map(|w| [w.x_mm, w.y_mm]).collect();
            self.scene(
                t_s,
                "icu_path",
                &messages::SceneUpdate::lines(t_s, "icu_path", &xy, false, [0.2, 0.8, 0.2, 1.0]),
            );
        }
        self.write(
            "/icu",
            t_s,
            &messages::IcuMessage {
                t_s,
                direction: direction.into(),
                kind: kind.into(),
                x_mm: at.x_mm,
                y_mm: at.y_mm,
                r_deg: at.heading_rad.to_degrees(),
                points: path.len(),
                path: pts,
            },
        );
    }
}

/// The numeric fields of every JSON message in an MCAP file, per topic: `log_time_s` plus
/// each top-level number (nested objects flattened with dots, e.g. `pose.position.x`).
/// Fields a message lacks are NaN, so every column of a topic has one entry per message.
pub type Columns = BTreeMap<String, BTreeMap<String, Vec<f64>>>;

#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error("{0}")]
    Io(#[from] std::io::Error),
    #[error("not a readable MCAP file: {0}")]
    Mcap(#[from] mcap::McapError),
    #[error("the file was {0}; `acsm log recover` rewrites what is whole")]
    Truncated(Cut),
    #[error("message {index} on {topic} is not JSON: {why}")]
    Json {
        topic: String,
        index: usize,
        why: String,
    },
}

/// Reads `path` into [`Columns`]; a file cut short (a killed run) is an error — see
/// [`read_columns_whole`] for what of it is whole.
pub fn read_columns(path: &Path) -> Result<Columns, ReadError> {
    let (cols, cut) = read_columns_whole(path)?;
    match cut {
        None => Ok(cols),
        Some(c) => Err(ReadError::Truncated(c)),
    }
}

/// Where a file stopped being readable: the messages read before, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct Cut {
    pub messages: usize,
    pub why: String,
}

impl std::fmt::Display for Cut {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "cut short after {} whole messages ({})",
            self.messages, self.why
        )
    }
}

/// Reads every whole message of `path` in file order, without the summary section (so a
/// file cut short by a crash, SIGKILL or a full disk reads up to its last whole chunk),
/// into [`Columns`]; says where and why it stopped if it did not reach the end.
pub fn read_columns_whole(path: &Path) -> Result<(Columns, Option<Cut>), ReadError> {
    let buf = std::fs::read(path)?;
    // Cut short is one thing; not an MCAP file at all is another.
    if !buf.starts_with(mcap::MAGIC) {
        return Err(ReadError::Mcap(mcap::McapError::BadMagic));
    }
    let mut out: Columns = BTreeMap::new();
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    let mut cut = None;
    let mut read = 0usize;
    for m in mcap::MessageStream::new(&buf)? {
        let m = match m {
            Ok(m) => m,
            Err(e) => {
                cut = Some(Cut {
                    messages: read,
                    why: e.to_string(),
                });
                break;
            }
        };
        read += 1;
        let topic = m.channel.topic.clone();
        let n = *counts.get(&topic).unwrap_or(&0);
        let v: serde_json::Value =
            serde_json::from_slice(&m.data).map_err(|e| ReadError::Json {
                topic: topic.clone(),
                index: n,
                why: e.to_string(),
            })?;
        let cols = out.entry(topic.clone()).or_default();
        let mut fields = Vec::new();
        flatten("", &v, &mut fields);
        fields.push(("log_time_s".to_string(), m.log_time as f64 * 1e-9));
        for (k, x) in fields {
            let col = cols.entry(k).or_insert_with(|| vec![f64::NAN; n]);
            col.resize(n, f64::NAN);
            col.push(x);
        }
        counts.insert(topic, n + 1);
    }
    for (topic, cols) in out.iter_mut() {
        let n = counts[topic];
        for col in cols.values_mut() {
            col.resize(n, f64::NAN);
        }
    }
    Ok((out, cut))
}

/// What [`recover`] did.
#[derive(Clone, Debug, PartialEq)]
pub struct Recovered {
    pub messages: usize,
    pub cut: Option<Cut>,
}

/// Rewrites the whole messages of a file cut short (`input`) as a complete MCAP file
/// (`output`) with its summary section, which every reader opens (`acsm log recover`).
pub fn recover(input: &Path, output: &Path) -> Result<Recovered, ReadError> {
    let buf = std::fs::read(input)?;
    if !buf.starts_with(mcap::MAGIC) {
        return Err(ReadError::Mcap(mcap::McapError::BadMagic));
    }
    let mut w = mcap::WriteOptions::new()
        .compression(None)
        .profile("")
        .create(BufWriter::new(File::create(output)?))?;
    let mut messages = 0;
    let mut cut = None;
    for m in mcap::MessageStream::new(&buf)? {
        match m {
            Ok(m) => {
                w.write(&m)?;
                messages += 1;
            }
            Err(e) => {
                cut = Some(Cut {
                    messages,
                    why: e.to_string(),
                });
                break;
            }
        }
    }
    w.finish()?;
    Ok(Recovered { messages, cut })
}

fn flatten(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, f64)>) {
    match v {
        serde_json::Value::Number(x) => {
            out.push((prefix.to_string(), x.as_f64().unwrap_or(f64::NAN)))
        }
        serde_json::Value::Bool(b) => out.push((prefix.to_string(), if *b { 1.0 } else { 0.0 })),
        serde_json::Value::Object(o) => {
            for (k, x) in o {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, x, out);
            }
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::SimConfig;
    use crate::scenario;

    #[test]
    fn a_log_reads_back_into_columns() {
        let (crack, _) = scenario::build("turn45", 1).unwrap();
        let path = std::env::temp_dir().join(format!("acsm-log-test-{}.mcap", std::process::id()));
        let mut rec = McapRecorder::create(&path, &crack).unwrap();
        let out = crate::sim::run(&crack, &SimConfig::default(), 1, &mut rec).unwrap();
        rec.finish().unwrap();
        let cols = read_columns(&path).unwrap();
        std::fs::remove_file(&path).ok();
        let off = &cols["/lss/offset"];
        assert_eq!(off["filtered_mm"].len() as u64, out.summary.profiles);
        assert_eq!(off["in_view"].len(), off["log_time_s"].len());
        let pose = &cols["/tool/true_offset"];
        let max = pose["true_offset_mm"].iter().cloned().fold(0.0, f64::max);
        assert!(max <= out.summary.max_offset_mm + 1e-9 && max > 0.0);
        assert!(cols["/tool/pose"].contains_key("pose.position.x"));
        // raw_mm is null while no crack is in view: NaN there.
        assert_eq!(off["raw_mm"].len(), off["filtered_mm"].len());
    }
}
