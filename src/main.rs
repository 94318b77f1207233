//! `acsm` — the ACSM RPS command line. `acsm sim` runs the closed loop in simulation
//! (SPEC §2.2); with no arguments it runs the built-in default scenario. This binary only
//! parses arguments and wires the crates together (`acsm-sim`, `acsm-rps`, `acsm-icu`);
//! `clap` and `indicatif` live here and nowhere below.

use acsm_karel::icu::StatusKind;
use acsm_lss::{Crack, CrackLoadError};
use acsm_rps::config::{LawKind, RpsConfig};
use acsm_sim::config::{ConfigFileError, SimConfig};
use acsm_sim::log::McapRecorder;

/// Set by SIGINT or SIGTERM once [`on_interrupt_set`] has installed the handler.
static INTERRUPTED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Makes SIGINT and SIGTERM set `flag` instead of killing the process, so that what is being
/// written can be finished. The handler only stores to an atomic (async-signal-safe). The
/// one `unsafe` in the binary: installing a signal handler has no safe form in std.
#[allow(unsafe_code)]
fn on_interrupt_set(flag: &'static std::sync::atomic::AtomicBool) {
    #[cfg(unix)]
    {
        extern "C" fn handler(_: libc::c_int) {
            INTERRUPTED.store(true, std::sync::atomic::Ordering::Relaxed);
        }
        let _ = flag;
        // SAFETY: `handler` is async-signal-safe (one atomic store) and lives for the
        // whole program.
        unsafe {
            libc::signal(libc::SIGINT, handler as *const () as libc::sighandler_t);
            libc::signal(libc::SIGTERM, handler as *const () as libc::sighandler_t);
        }
    }
}
use acsm_sim::plot;
use acsm_sim::scenario::{self, UnknownScenario};
use acsm_sim::sim::{NoRecorder, Recorder, SimError, SimOutput, run_on_road};
use acsm_sim::sweep::{RunError, RunSpec, SweepError};
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// What can stop a command, with what and where.
#[derive(Debug, thiserror::Error)]
enum CliError {
    /// `acsm sim`: the run did not complete (exit status 3, `--allow-incomplete` for 0).
    #[error("the run did not complete: {0} (exit status 3; --allow-incomplete to exit 0)")]
    Incomplete(String),
    #[error("{path}: {source}")]
    Config {
        path: PathBuf,
        source: ConfigFileError,
    },
    #[error("{0}")]
    Preset(ConfigFileError),
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{0}")]
    Crack(#[from] CrackLoadError),
    #[error("{0}")]
    Scenario(#[from] UnknownScenario),
    #[error("{0}")]
    Sim(#[from] SimError),
    #[error("{context}: {source}")]
    Run { context: String, source: RunError },
    #[error("{0}")]
    Sweep(#[from] SweepError),
    #[error("configuration: {0}")]
    Invalid(#[from] acsm_core::config::ConfigError),
    #[error("{0}")]
    Follow(#[from] acsm_rps::follow::FollowError),
    #[error("{0}")]
    Icu(#[from] acsm_icu::serial::IcuError),
    #[error("path planning: {0}")]
    Plan(#[from] acsm_icu::planner::PlanError),
    #[error("{0}")]
    Rig(#[from] acsm_sim::rig::RigError),
    #[error("{path}: {source}")]
    Log {
        path: PathBuf,
        source: acsm_sim::log::ReadError,
    },
    #[error("{path}: {source}")]
    Spectrum {
        path: PathBuf,
        source: acsm_sim::spectrum::SpectrumError,
    },
    #[error("{0}")]
    Live(#[from] acsm_sim::live::LiveError),
    #[error("{path}: {source}")]
    Identify {
        path: PathBuf,
        source: acsm_sim::identify::IdentifyError,
    },
    #[error("{path}: {source}")]
    Mcap {
        path: PathBuf,
        source: mcap::McapError,
    },
    #[error("{0}: no /lss/offset channel")]
    NoOffsets(PathBuf),
    #[error("the RPS ended with {0:?}")]
    RpsEnded(StatusKind),
    #[error("progress bar: {0}")]
    Progress(#[from] indicatif::style::TemplateError),
    #[error("{path}: {message}")]
    Image { path: PathBuf, message: String },
    #[error("{path}: a road for `acsm sim` holds one crack to follow, not {cracks}")]
    RoadCracks { path: PathBuf, cracks: usize },
    #[error("no built-in road {0:?}: one of {list}", list = acsm_lss::world::Road::SCENARIOS.join(", "))]
    UnknownRoad(String),
    #[error("the configuration does not serialise: {0}")]
    Serialise(#[from] toml::ser::Error),
}

fn io_at(path: &Path) -> impl FnOnce(std::io::Error) -> CliError + '_ {
    move |source| CliError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// `-` as a file to write: standard output (the human summary then goes to stderr).
fn is_stdout(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// Prints a line of the human summary: to stdout, or to stderr when stdout carries a file
/// written as `-`.
macro_rules! say {
    ($to_stderr:expr, $($t:tt)*) => {
        if $to_stderr { eprintln!($($t)*) } else { println!($($t)*) }
    };
}

/// Writes `text` to `path`, creating its folder; `-` is standard output.
fn write_file(path: &Path, text: &str) -> Result<(), CliError> {
    if is_stdout(path) {
        println!("{text}");
        return Ok(());
    }
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io_at(dir))?;
    }
    std::fs::write(path, text).map_err(io_at(path))
}

#[derive(Parser)]
#[command(
    name = "acsm",
    version,
    about = "ACSM Robot Positioning System: crack following with a SCARA arm on a slide, guided by a laser line sensor"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Follow a crack in simulation and report how well (the default command).
    #[command(
        after_help = "Exit status: 0 when the run completed (the crack, or the part of it in the robot's workspace, followed to its end); 3 when it did not (lost, no crack found, timed out, a controller error), unless --allow-incomplete; 1 on bad input (a crack file, a config, a crack that turns back in x).\n\nExamples:\n  acsm sim --scenario rough --seed 7 --mode 3 --plot out/run.svg\n  acsm sim --crack my.csv --config my.toml --mcap out/run.mcap --summary-json -\n  acsm sim --scenario false-crack --allow-incomplete"
    )]
    Sim(SimArgs),
    /// Run a scenario over many seeds (rough cracks differ per seed) and summarise, with a
    /// progress bar.
    #[command(
        after_help = "Exit status: 0 when every run ran (lost or incomplete runs are counted, not failures); 1 if any run errs (a bad config, a crack the robot cannot take) or on bad input.\n\nExamples:\n  acsm sweep --scenario rough-voc --mode 3 --seeds 200 --first-seed 1001\n  acsm sweep --seeds 50 --config docs/configs/physical-scan.toml --jsonl out/runs.jsonl"
    )]
    Sweep(SweepArgs),
    /// The report's comparison of force, absolute and relative proximity sensing on the
    /// App. A plant (§5.1, Fig 5.1–5.3).
    #[command(after_help = "Example:\n  acsm compare --plots docs")]
    Compare {
        /// Write one SVG per path into this folder.
        #[arg(long)]
        plots: Option<PathBuf>,
    },
    /// Every mode (1, 2, 3) on each scenario: a markdown table of completion, true offsets,
    /// searches, centrings, paths and time (docs/results.md).
    #[command(after_help = "Example:\n  acsm modes > out/modes.md")]
    Modes(ModesArgs),
    /// The hardware-in-the-loop rig: arm, slide, crack world and LSS in real time, with the
    /// LSS link and a robot motion link on serial ports (docs/protocols.md).
    #[command(
        after_help = "Example (with `acsm follow` on the other ends of the two lines):\n  acsm rig --lss-port /dev/ttyUSB0 --motion-port /dev/ttyUSB1 --scenario turn45 --summary-json out/rig.json\n  acsm rig --lss-port /dev/ttyUSB0 --motion-port /dev/ttyUSB1 --foxglove   # watch it live in Foxglove at ws://127.0.0.1:8765"
    )]
    Rig(RigArgs),
    /// The controller: the path from the ICU, readings from the LSS, moves to the robot.
    #[command(
        after_help = "Example:\n  acsm follow --lss-port /dev/ttyS0 --motion-port /dev/ttyS1 --icu-port /dev/ttyS2 --mode 3 --report-json out/follow.json\n  acsm follow --lss-port /dev/ttyS0 --motion-port /dev/ttyS1 --icu-port /dev/ttyS2 --foxglove 0.0.0.0:8766"
    )]
    Follow(FollowArgs),
    /// The ICU end: sends a crack's path and prints the status stream.
    #[command(
        after_help = "Examples:\n  acsm icu --port /dev/ttyS2 --scenario voc-2in\n  acsm icu --port /dev/ttyS2 --crack my.csv --plan exact --log out/icu.jsonl"
    )]
    Icu(IcuArgs),
    /// The LSS PC end alone: live emulated profiles of a tool held over a crack, or a replay
    /// of an `acsm sim --mcap` log, served one byte per request.
    #[command(
        after_help = "Examples:\n  acsm lss-serve --port /dev/ttyS0 --scenario straight\n  acsm lss-serve --port /dev/ttyS0 --replay out/run.mcap"
    )]
    LssServe(LssServeArgs),
    /// The VSS from pixels: render a road as the line-scan camera sees it, find its crack
    /// tiles with the report's detector and the bar-filter baseline, and score both against
    /// the road's true cracks (issue #13, §4.3.3).
    #[command(
        after_help = "Examples:\n  acsm vss --road lane --seed 3 --overlay out/lane.png\n  acsm vss --road-file my-road.csv --png out/road.png --summary-json -"
    )]
    Vss(VssArgs),
    /// List the built-in scenarios.
    #[command(after_help = "Example:\n  acsm scenarios")]
    Scenarios,
    /// Bring-up (§4.7.4): the spectrum of a log's LSS offsets while following, and the
    /// low-pass filter it calls for — the signal's edge above the noise floor as the cutoff,
    /// the lowest Chebyshev I order that rejects the noise at twice it by --rejection-db —
    /// printed as a `[filter]` section.
    #[command(
        after_help = "Example:\n  acsm sim --scenario rough --mcap out/run.mcap && acsm lss-spectrum out/run.mcap --plot out/spectrum.svg"
    )]
    LssSpectrum {
        /// The log (`acsm sim --mcap`, or a recording of the real LSS in the same form).
        log: PathBuf,
        /// The noise rejection asked at twice the cutoff (dB).
        #[arg(long, default_value_t = 40.0)]
        rejection_db: f64,
        /// Draw the spectrum, the noise floor and the recommended filter as SVG.
        #[arg(long)]
        plot: Option<PathBuf>,
        /// Write the spectrum and the recommendation as JSON (`-`: standard output).
        #[arg(long)]
        summary_json: Option<PathBuf>,
    },
    /// Bring-up (§4.4.1, §4.7.1, App. A): fit the plant model the simulator runs — `$SPEED`
    /// and acceleration (the move-time law), the per-axis second-order response (ωn, ζ), the
    /// dead time and the pending-move limit — to a log's issued moves (`/command`) and the
    /// tool's measured poses (`/tool/true_offset`), and print it as a `[plant]` section.
    #[command(
        after_help = "Examples:\n  acsm sim --scenario rough --mcap out/run.mcap && acsm identify out/run.mcap\n  acsm identify robot.mcap --config my.toml --summary-json - > fit.json"
    )]
    Identify {
        /// The log (`acsm sim --mcap`, or a real robot's moves and poses in the same form).
        log: PathBuf,
        /// What is not fitted (the wrist rate, the integration step) comes from this config.
        #[command(flatten)]
        cfg: ConfigArgs,
        /// Write the fit and the move times it predicts as JSON (`-`: standard output).
        #[arg(long)]
        summary_json: Option<PathBuf>,
    },
    /// Tools for `acsm sim --mcap` logs.
    #[command(after_help = "Example:\n  acsm log recover out/killed.mcap out/whole.mcap")]
    Log {
        #[command(subcommand)]
        action: LogAction,
    },
    /// Print the default configuration as TOML (every gain, rate and limit).
    #[command(
        after_help = "Examples:\n  acsm config > my.toml          # edit, then: acsm sim --config my.toml\n  acsm config --rps > rps.toml   # the controller's: acsm follow --config rps.toml"
    )]
    Config {
        /// Start from our defaults or the report's GMF A-510 set-up (App. D `lssint`).
        #[arg(long, value_parser = ["default", "report-gmf"], default_value = "default")]
        preset: String,
        /// Print the controller's configuration (`acsm follow --config`) instead.
        #[arg(long)]
        rps: bool,
    },
}

#[derive(clap::Args)]
struct VssArgs {
    /// A built-in road: lane (every kind of crack and mark), directions (16 straight
    /// cracks), clean, or one look-alike alone: stains, shadows, sealed, paint, tyres,
    /// patches, joints.
    #[arg(long, default_value = "lane", conflicts_with = "road_file")]
    road: String,
    /// A road file (CSV: a crack file with feature, id and shade columns) or a plain crack
    /// file.
    #[arg(long)]
    road_file: Option<PathBuf>,
    /// The seed of the built-in road and of the camera's texture and noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    cfg: ConfigArgs,
    /// Write the camera's grey image (PNG, lines down the page).
    #[arg(long)]
    png: Option<PathBuf>,
    /// Write the image in colour with the tiles each detector found (histogram red, bar
    /// blue) and the true cracks' tiles (yellow).
    #[arg(long)]
    overlay: Option<PathBuf>,
    /// Shrink the overlay this many times (block means).
    #[arg(long, default_value_t = 2)]
    overlay_scale: usize,
    /// Write the scores as JSON (`-`: standard output).
    #[arg(long)]
    summary_json: Option<PathBuf>,
}

#[derive(Subcommand)]
enum LogAction {
    /// Rewrite the whole messages of a log cut short (a killed run) as a complete MCAP file
    /// that every reader opens; says how many messages were kept and where the input stops.
    Recover {
        /// The log cut short.
        input: PathBuf,
        /// The complete file to write.
        output: PathBuf,
    },
}

/// The configuration: a preset with a file of overrides laid over it.
#[derive(clap::Args)]
struct ConfigArgs {
    /// TOML overrides of the configuration: any gain, rate or limit (`acsm config` prints
    /// them all).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Start from the report's own set-up (App. D `lssint`, GMF gains, 4 Hz filter) instead
    /// of ours.
    #[arg(long, value_parser = ["default", "report-gmf"], default_value = "default")]
    preset: String,
}

impl Default for ConfigArgs {
    fn default() -> Self {
        Self {
            config: None,
            preset: "default".into(),
        }
    }
}

impl ConfigArgs {
    fn load(&self) -> Result<SimConfig, CliError> {
        load_config(&self.preset, self.config.as_ref())
    }
}

/// The crack: a file, or a built-in scenario and its seed.
#[derive(clap::Args)]
struct CrackArgs {
    /// A crack file (CSV, SPEC §2.1: `x_mm,y_mm[,width_mm[,depth_mm]]`); for `acsm sim` also
    /// a road file with one crack and the marks beside it (see `acsm vss`).
    #[arg(long, conflicts_with = "scenario")]
    crack: Option<PathBuf>,
    /// A built-in scenario (see `acsm scenarios`); default: wandering.
    #[arg(long)]
    scenario: Option<String>,
    /// The seed of everything random: rough cracks, pavement texture, sensor noise, VSS and
    /// VOC errors. The same seed gives the same run to the last digit.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

impl Default for CrackArgs {
    fn default() -> Self {
        Self {
            crack: None,
            scenario: None,
            seed: 1,
        }
    }
}

impl CrackArgs {
    fn load(&self) -> Result<Crack, CliError> {
        crack_arg(&self.crack, &self.scenario, self.seed)
    }
}

/// A serial line's rate.
#[derive(clap::Args)]
struct LineArgs {
    /// Line rate in baud (the report's links run at 4800, 8 data bits, odd parity, App. D).
    #[arg(long, default_value_t = 4800)]
    baud: u32,
}

#[derive(clap::Args, Default)]
struct SimArgs {
    #[command(flatten)]
    crack: CrackArgs,
    /// Control mode (§4.8): 1 = the ICU's path verified by the LSS, 2 = the LSS alone from
    /// a taught start, 3 = the LSS for position and the VSS direction for orientation.
    /// Default: the configuration's `supervisor.mode` (2).
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=3))]
    mode: Option<u8>,
    #[command(flatten)]
    cfg: ConfigArgs,
    /// Write the run's summary as JSON (SPEC §2.2: completed, offsets, speed, ...; `-`:
    /// standard output, the human summary then on stderr).
    #[arg(long)]
    summary_json: Option<PathBuf>,
    /// Write a log of the run as MCAP (SPEC §2.3; Foxglove and the `mcap` Python package
    /// read it).
    #[arg(long)]
    mcap: Option<PathBuf>,
    /// Draw the crack, the tool's path and the true offset as SVG.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Exit 0 even when the run does not complete (a false crack ending in no_crack, say).
    #[arg(long)]
    allow_incomplete: bool,
    /// Write the MCAP log's chunks without zstd compression (compressed by default; profile
    /// heights are rounded to the sensor's resolution, `scan.quantum_mm`, or 1 µm).
    #[arg(long)]
    mcap_uncompressed: bool,
}

#[derive(clap::Args)]
struct SweepArgs {
    /// The built-in scenario to run (see `acsm scenarios`).
    #[arg(long, default_value = "rough")]
    scenario: String,
    /// Number of seeds (at least 1).
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..))]
    seeds: u64,
    /// Runs at once (threads); default: the machine's cores. The results do not depend on it.
    #[arg(long)]
    jobs: Option<usize>,
    /// The first seed (seeds run from here on; pick unseen ones to judge a change).
    #[arg(long, default_value_t = 1)]
    first_seed: u64,
    #[command(flatten)]
    cfg: ConfigArgs,
    /// Control mode (1, 2 or 3); default: the configuration's.
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=3))]
    mode: Option<u8>,
    /// Write every run's summary as JSON lines (`-`: standard output).
    #[arg(long)]
    jsonl: Option<PathBuf>,
    /// Write the sweep's aggregate (completed, mean RMS, max per run: median, 90th, worst,
    /// speed, times) as JSON (`-`: standard output).
    #[arg(long)]
    summary_json: Option<PathBuf>,
}

#[derive(clap::Args)]
struct ModesArgs {
    /// Comma-separated scenarios.
    #[arg(
        long,
        default_value = "wandering,voc-1in,voc-2in,voc-3in,voc-4in,vss-noisy,false-crack,sharp-turn,gap,turn60,rough"
    )]
    scenarios: String,
    /// The seed of every run.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    cfg: ConfigArgs,
}

#[derive(clap::Args)]
struct RigArgs {
    /// The serial port the rig's LSS answers on (the controller's `--lss-port` at the other
    /// end of the cable).
    #[arg(long)]
    lss_port: String,
    /// The serial port the rig's robot takes motion commands on.
    #[arg(long)]
    motion_port: String,
    #[command(flatten)]
    crack: CrackArgs,
    #[command(flatten)]
    cfg: ConfigArgs,
    #[command(flatten)]
    line: LineArgs,
    /// Stop after this many seconds.
    #[arg(long, default_value_t = 60.0)]
    max_s: f64,
    /// Write the rig's summary (true offsets, moves, refusals, holds) as JSON.
    #[arg(long)]
    summary_json: Option<PathBuf>,
    #[command(flatten)]
    live: LiveArgs,
}

/// The live view (issue #14).
#[derive(clap::Args)]
struct LiveArgs {
    /// Serve the run live to Foxglove (its WebSocket protocol) on ADDR, host:port (default
    /// 127.0.0.1:8765; port 0 takes a free one, printed on standard error): the log's
    /// channels, schemas and layout (`docs/foxglove/acsm-layout.json`), as they happen.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "127.0.0.1:8765")]
    foxglove: Option<String>,
}

impl LiveArgs {
    /// The live view, if asked for, announced on standard error.
    fn start(&self, what: &str, topics: &[&str]) -> Result<Option<McapRecorder>, CliError> {
        let Some(addr) = &self.foxglove else {
            return Ok(None);
        };
        let live = McapRecorder::serve(addr, acsm_sim::log::LogOptions::default(), topics)?;
        let host = addr.rsplit_once(':').map_or("127.0.0.1", |(h, _)| h);
        eprintln!(
            "acsm {what}: live view on ws://{host}:{} (Foxglove: Open connection → Foxglove WebSocket)",
            live.live_port().unwrap_or(0)
        );
        Ok(Some(live))
    }
}

#[derive(clap::Args)]
struct FollowArgs {
    /// The serial port of the LSS PC (readings, §3.3.1).
    #[arg(long)]
    lss_port: String,
    /// The serial port of the robot's motion link.
    #[arg(long)]
    motion_port: String,
    /// The serial port of the ICU (path downloads in, status frames out, App. G).
    #[arg(long)]
    icu_port: String,
    /// The controller's configuration (TOML; `acsm config --rps` prints the defaults).
    #[arg(long)]
    config: Option<PathBuf>,
    #[command(flatten)]
    line: LineArgs,
    /// No LSS byte within this long is a timeout (ms); default: the configuration's
    /// `link.lss_timeout_ms` (100).
    #[arg(long)]
    lss_timeout_ms: Option<u64>,
    /// No usable LSS reading for this many timeouts' time: hold motion, signal the ICU
    /// (1001, or 1004 if bytes came but none usable), stop; default: the configuration's
    /// `link.max_lss_timeouts` (3).
    #[arg(long)]
    max_lss_timeouts: Option<u32>,
    /// Fault injection for tests and soak runs: panic inside the control loop after this
    /// many moves (the robot must still be held and the ICU told 1005).
    #[arg(long, hide = true)]
    inject_panic_after_moves: Option<u64>,
    /// With no valid path from the ICU within this long (s), stop; default: the
    /// configuration's `link.path_timeout_s` (30).
    #[arg(long)]
    path_timeout_s: Option<f64>,
    /// Write what the controller did (moves, readings, timeouts, signals, end) as JSON.
    #[arg(long)]
    report_json: Option<PathBuf>,
    /// Control mode (1, 2 or 3, §4.8); default: the configuration's `supervisor.mode`.
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=3))]
    mode: Option<u8>,
    #[command(flatten)]
    live: LiveArgs,
}

#[derive(clap::Args)]
struct IcuArgs {
    /// The serial port of the ICU's line to the RPS.
    #[arg(long)]
    port: String,
    #[command(flatten)]
    crack: CrackArgs,
    #[command(flatten)]
    line: LineArgs,
    /// Give up when the RPS has not ended the crack within this many seconds.
    #[arg(long, default_value_t = 60)]
    timeout_s: u64,
    /// Write each status frame as a JSON line.
    #[arg(long)]
    log: Option<PathBuf>,
    /// `vss`: plan the path from the emulated VSS (with the configuration's and the
    /// scenario's VSS/VOC errors) and correct it as the RPS reports; `exact`: send the
    /// crack's own vertices once.
    #[arg(long, value_parser = ["vss", "exact"], default_value = "vss")]
    plan: String,
    /// The configuration (the `[vss]` and `[planner]` sections matter here).
    #[command(flatten)]
    cfg: ConfigArgs,
}

#[derive(clap::Args)]
struct LssServeArgs {
    /// The serial port the LSS PC answers on.
    #[arg(long)]
    port: String,
    /// Replay the /lss/offset channel of this MCAP log.
    #[arg(long, conflicts_with_all = ["scenario", "crack"])]
    replay: Option<PathBuf>,
    #[command(flatten)]
    crack: CrackArgs,
    /// Live: the tool held this far to the left of the crack's start (mm).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    offset_mm: f64,
    #[command(flatten)]
    line: LineArgs,
    /// New profiles per second (the MVS-30's 33 Hz, §3.2).
    #[arg(long, default_value_t = 33.0)]
    rate_hz: f64,
    /// The byte format: `gmf` (signed, App. D) or `adept` (offset binary, App. C).
    #[arg(long, value_parser = ["gmf", "adept"], default_value = "gmf")]
    dialect: String,
    /// Stop after this many seconds.
    #[arg(long, default_value_t = 3600.0)]
    max_s: f64,
}

fn lss_serve(a: LssServeArgs) -> Result<(), CliError> {
    use acsm_sim::lss_serve::{Source, run};
    let cfg = SimConfig::default();
    let dialect = if a.dialect == "adept" {
        acsm_karel::lss::Dialect::Adept
    } else {
        acsm_karel::lss::Dialect::Gmf
    };
    let crack;
    let source = match &a.replay {
        Some(p) => {
            let cols = acsm_sim::log::read_columns(p).map_err(|source| CliError::Log {
                path: p.clone(),
                source,
            })?;
            let offsets_mm = cols
                .get("/lss/offset")
                .and_then(|c| c.get("filtered_mm"))
                .cloned()
                .ok_or_else(|| CliError::NoOffsets(p.clone()))?;
            Source::Replay { offsets_mm }
        }
        None => {
            crack = a.crack.load()?;
            Source::Live {
                crack: &crack,
                offset_mm: a.offset_mm,
                seed: a.crack.seed,
            }
        }
    };
    let r = run(
        &a.port,
        a.line.baud,
        dialect,
        &cfg,
        source,
        a.rate_hz,
        a.max_s,
    )?;
    println!(
        "acsm lss-serve — {}: {} values, {} sent, {} noise bytes",
        r.end, r.values, r.sent, r.noise_bytes
    );
    Ok(())
}

/// The crack of `--crack FILE` or `--scenario NAME` (default: wandering).
fn crack_arg(
    crack: &Option<PathBuf>,
    scenario: &Option<String>,
    seed: u64,
) -> Result<Crack, CliError> {
    Ok(match crack {
        Some(path) => Crack::read_csv_file(path)?,
        None => scenario::build(scenario.as_deref().unwrap_or("wandering"), seed)?.0,
    })
}

fn rig(a: RigArgs) -> Result<(), CliError> {
    let cfg = a.cfg.load()?;
    cfg.check()?;
    let crack = a.crack.load()?;
    let o = acsm_sim::rig::RigOptions {
        lss_port: &a.lss_port,
        motion_port: &a.motion_port,
        crack: &crack,
        cfg: &cfg,
        seed: a.crack.seed,
        baud: a.line.baud,
        dialect: acsm_karel::lss::Dialect::Gmf,
        max_s: a.max_s,
    };
    let mut live = a.live.start("rig", acsm_sim::live::RIG)?;
    if let Some(l) = live.as_mut() {
        l.crack(&crack);
    }
    let s = match live.as_mut() {
        Some(l) => acsm_sim::rig::run(&o, l)?,
        None => acsm_sim::rig::run(&o, &mut acsm_sim::sim::NoRecorder)?,
    };
    if let Some(l) = live {
        let _ = l.finish();
    }
    println!(
        "acsm rig — {} ({:.2} s): RMS {:.2} mm, max {:.2} mm, followed {:.0} of {:.0} mm, {} moves ({} refused, {} holds)",
        s.end_reason,
        s.duration_s,
        s.rms_offset_mm,
        s.max_offset_mm,
        s.followed_mm,
        s.crack_length_mm,
        s.moves,
        s.refused,
        s.holds
    );
    if let Some(p) = &a.summary_json {
        write_file(p, &serde_json::to_string_pretty(&s).expect("serialises"))?;
    }
    Ok(())
}

/// The controller's configuration: the file's (an `RpsConfig` TOML, see `acsm config
/// --rps`) or the defaults, with the command line's overrides; checked before any port opens.
fn rps_config(a: &FollowArgs) -> Result<RpsConfig, CliError> {
    let mut cfg = match &a.config {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(io_at(p))?;
            toml::from_str(&text).map_err(|e| CliError::Config {
                path: p.clone(),
                source: ConfigFileError::Toml(e),
            })?
        }
        None => RpsConfig::default(),
    };
    if let Some(m) = a.mode {
        cfg.supervisor.mode = m;
    }
    if let Some(v) = a.lss_timeout_ms {
        cfg.link.lss_timeout_ms = v;
    }
    if let Some(v) = a.max_lss_timeouts {
        cfg.link.max_lss_timeouts = v;
    }
    if let Some(v) = a.path_timeout_s {
        cfg.link.path_timeout_s = v;
    }
    cfg.check()?;
    Ok(cfg)
}

fn follow(a: FollowArgs) -> Result<(), CliError> {
    let cfg = rps_config(&a)?;
    let o = acsm_rps::follow::FollowOptions {
        lss_port: &a.lss_port,
        motion_port: &a.motion_port,
        icu_port: &a.icu_port,
        cfg: &cfg,
        baud: a.line.baud,
        dialect: acsm_karel::lss::Dialect::Gmf,
        panic_after_moves: a.inject_panic_after_moves,
    };
    let mut sink = FollowView {
        live: a.live.start("follow", acsm_sim::live::CONTROLLER)?,
        t0: std::time::Instant::now(),
    };
    let r = acsm_rps::follow::run(&o, &mut sink);
    if let Some(l) = sink.live.take() {
        let _ = l.finish();
    }
    let r = r?;
    println!(
        "acsm follow — {}: {} moves, {} readings, {} LSS timeouts, {} LSS bytes dropped, {} path errors, {} paths, signals [{}]",
        r.end,
        r.moves,
        r.readings,
        r.lss_timeouts,
        r.lss_dropped,
        r.path_errors,
        r.paths,
        r.signals.join(" ")
    );
    if let Some(p) = &a.report_json {
        write_file(p, &serde_json::to_string_pretty(&r).expect("serialises"))?;
    }
    Ok(())
}

/// What `acsm follow` shows: its lines on standard error, and with `--foxglove` the run live
/// — readings, the robot's pose, moves, transitions, paths and signals — on the log's
/// channels.
struct FollowView {
    live: Option<McapRecorder>,
    t0: std::time::Instant,
}

impl FollowView {
    fn t(&self) -> f64 {
        self.t0.elapsed().as_secs_f64()
    }
}

impl acsm_rps::follow::FollowSink for FollowView {
    fn line(&mut self, text: &str) {
        eprintln!("acsm follow: {text}");
        let t = self.t();
        if let Some(l) = self.live.as_mut() {
            use acsm_sim::sim::Recorder;
            l.event(t, text);
        }
    }
    fn reading(&mut self, reading: acsm_karel::lss::LssReading, pose: &acsm_core::geometry::Pose) {
        let t = self.t();
        if let Some(l) = self.live.as_mut() {
            let mm = match reading {
                acsm_karel::lss::LssReading::Offset(mm) => Some(mm),
                acsm_karel::lss::LssReading::NoCrack => None,
            };
            l.controller_reading(t, mm);
            l.pose(t, pose);
        }
    }
    fn moved(&mut self, target: &acsm_core::geometry::Pose, state: acsm_core::supervisor::State) {
        let t = self.t();
        if let Some(l) = self.live.as_mut() {
            use acsm_sim::sim::Recorder;
            l.command(t, target, state.name());
        }
    }
    fn transition(
        &mut self,
        mode: acsm_core::supervisor::Mode,
        tr: &acsm_core::supervisor::Transition,
    ) {
        let t = self.t();
        if let Some(l) = self.live.as_mut() {
            use acsm_sim::sim::Recorder;
            l.state(t, mode, tr);
        }
    }
    fn path(&mut self, points: &[acsm_core::path::Waypoint]) {
        let t = self.t();
        if let Some(l) = self.live.as_mut() {
            use acsm_sim::sim::Recorder;
            l.icu(t, acsm_sim::sim::IcuMessage::Path(points));
        }
    }
    fn signal(&mut self, kind: acsm_karel::icu::StatusKind, at: &acsm_core::geometry::Pose) {
        let t = self.t();
        if let Some(l) = self.live.as_mut() {
            use acsm_sim::sim::Recorder;
            l.icu(t, acsm_sim::sim::IcuMessage::Status { kind, at: *at });
        }
    }
}

fn icu(a: IcuArgs) -> Result<(), CliError> {
    use std::io::Write;
    let crack = a.crack.load()?;
    let mut cfg = a.cfg.load()?;
    if let Some(name) = &a.crack.scenario {
        scenario::configure(name, a.crack.seed, &mut cfg);
    }
    cfg.check()?;
    let mut log = match &a.log {
        Some(p) => Some(std::io::BufWriter::new(
            std::fs::File::create(p).map_err(io_at(p))?,
        )),
        None => None,
    };
    let mut frames = 0u64;
    let mut on_frame = |f: &acsm_karel::icu::StatusFrame| {
        frames += 1;
        if let Some(w) = log.as_mut() {
            let _ = writeln!(
                w,
                "{}",
                serde_json::json!({"kind": format!("{:?}", f.kind), "code": f.kind.code(), "x_mm": f.x_mm, "y_mm": f.y_mm, "r_deg": f.r_deg})
            );
            let _ = w.flush();
        }
    };
    let timeout = std::time::Duration::from_secs(a.timeout_s);
    let end = if a.plan == "exact" {
        let path = acsm_sim::icu_link::path_for(&crack);
        let end = acsm_icu::serial::run(&a.port, a.line.baud, &path, timeout, &mut on_frame)?;
        println!(
            "acsm icu — sent {} points; {} status frames; last: {:?}",
            path.len(),
            frames,
            end
        );
        end
    } else {
        let tiles = acsm_sim::vss::observe(&crack, &cfg.vss, a.crack.seed);
        let plan = acsm_icu::planner::plan(&tiles, &cfg.planner)?;
        let stats = plan.stats.clone();
        let mut icu = acsm_icu::end::Icu::new(plan, &cfg.planner);
        let mut report = acsm_icu::serial::IcuReport::default();
        let end = acsm_icu::serial::serve(
            &a.port,
            a.line.baud,
            &mut icu,
            timeout,
            &mut report,
            &mut on_frame,
        )?;
        println!(
            "acsm icu — planned from {} VSS tiles ({} visited); sent {} paths ({} corrections); {} status frames; last: {:?}",
            stats.tiles, stats.visited, report.paths_sent, report.corrections, frames, end
        );
        end
    };
    match end {
        StatusKind::EndCrack => Ok(()),
        other => Err(CliError::RpsEnded(other)),
    }
}

fn modes(a: ModesArgs) -> Result<(), CliError> {
    let cfg = a.cfg.load()?;
    println!(
        "| scenario | mode | completed | RMS mm | max mm | searches | centrings | paths | time s | mm/s | end |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for name in a.scenarios.split(',').map(str::trim) {
        for mode in [1u8, 2, 3] {
            let spec = RunSpec {
                scenario: name,
                seed: a.seed,
                mode: Some(mode),
                base: &cfg,
            };
            let s = spec.run().map_err(|source| CliError::Run {
                context: format!("{name}, mode {mode}"),
                source,
            })?;
            println!(
                "| {name} | {mode} | {} | {:.2} | {:.1} | {} | {} | {} | {:.2} | {:.0} | {} |",
                if s.completed { "yes" } else { "no" },
                s.rms_offset_mm,
                s.max_offset_mm,
                s.searches,
                s.centrings,
                s.paths_received,
                s.duration_s,
                s.mean_speed_mm_s,
                s.end
            );
        }
    }
    // The ICU's plans of the same cracks: what the VSS saw, what the planner kept, and how
    // far the eq 4-16 tangent is from the exact one (§4.3.3).
    println!();
    println!(
        "| scenario | VSS tiles | isolated removed | grown | visited | chord-rule tangent error, max / RMS deg |"
    );
    println!("|---|---|---|---|---|---|");
    for name in a.scenarios.split(',').map(str::trim) {
        let spec = RunSpec {
            scenario: name,
            seed: a.seed,
            mode: None,
            base: &cfg,
        };
        let (crack, c) = spec.prepare()?;
        let tiles = acsm_sim::vss::observe(&crack, &c.vss, a.seed);
        match acsm_icu::planner::plan(&tiles, &c.planner) {
            Ok(p) => {
                let st = &p.stats;
                println!(
                    "| {name} | {} | {} | {} | {} | {:.2} / {:.2} |",
                    st.tiles,
                    st.isolated_removed,
                    st.grown,
                    st.visited,
                    st.chord_error_max_deg,
                    st.chord_error_rms_deg
                );
            }
            Err(e) => println!("| {name} | {} | — | — | — | {e} |", tiles.count()),
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command.unwrap_or(Command::Sim(SimArgs::default())) {
        Command::Sim(a) => sim(a),
        Command::Sweep(a) => sweep(a),
        Command::Compare { plots } => compare(plots),
        Command::Rig(a) => rig(a),
        Command::Follow(a) => follow(a),
        Command::Icu(a) => icu(a),
        Command::LssServe(a) => lss_serve(a),
        Command::Modes(a) => modes(a),
        Command::Vss(a) => vss(a),
        Command::Scenarios => {
            for s in scenario::SCENARIOS {
                println!("{:12} {}", s.name, s.about);
            }
            Ok(())
        }
        Command::Config { preset, rps } => print_config(&preset, rps),
        Command::LssSpectrum {
            log,
            rejection_db,
            plot,
            summary_json,
        } => lss_spectrum(&log, rejection_db, plot.as_deref(), summary_json.as_deref()),
        Command::Identify {
            log,
            cfg,
            summary_json,
        } => identify(&log, &cfg, summary_json.as_deref()),
        Command::Log {
            action: LogAction::Recover { input, output },
        } => acsm_sim::log::recover(&input, &output)
            .map_err(|source| CliError::Log {
                path: input.clone(),
                source,
            })
            .map(|r| {
                println!(
                    "acsm log recover — {}: {} messages written to {}{}",
                    input.display(),
                    r.messages,
                    output.display(),
                    r.cut
                        .map(|c| format!("; the input stops there: {}", c.why))
                        .unwrap_or_else(|| "; the input was whole".into())
                )
            }),
    };
    match result {
        // Interrupted (SIGINT/SIGTERM) with the log finished: the shell's 128 + SIGINT.
        Ok(()) if INTERRUPTED.load(std::sync::atomic::Ordering::Relaxed) => {
            eprintln!("acsm: interrupted; the log was finished");
            ExitCode::from(130)
        }
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("acsm: {e}");
            match e {
                CliError::Incomplete(_) => ExitCode::from(3),
                _ => ExitCode::FAILURE,
            }
        }
    }
}

fn identify(
    log: &std::path::Path,
    cfg: &ConfigArgs,
    summary_json: Option<&std::path::Path>,
) -> Result<(), CliError> {
    use acsm_sim::identify;
    let base = cfg.load()?.plant;
    let cols = acsm_sim::log::read_columns(log).map_err(|source| CliError::Log {
        path: log.to_path_buf(),
        source,
    })?;
    let rec = identify::of_log(&cols);
    let fit = identify::identify(&rec, &base).map_err(|source| CliError::Identify {
        path: log.to_path_buf(),
        source,
    })?;
    let plant = fit.plant(&base);
    let moves: Vec<(f64, f64)> = [2.0, 5.0, 10.0, 20.0, 50.0, 100.0]
        .iter()
        .map(|d| (*d, identify::move_time_s(&plant, *d)))
        .collect();
    let quiet = summary_json.is_some_and(is_stdout);
    say!(
        quiet,
        "acsm identify — {}: {} moves, {} poses, {} model replays\n  move times       {}\n\n{}",
        log.display(),
        fit.commands,
        fit.poses,
        fit.evaluations,
        moves
            .iter()
            .map(|(d, t)| format!("{d:.0} mm {:.0} ms", 1000.0 * t))
            .collect::<Vec<_>>()
            .join(", "),
        fit.toml()
    );
    if let Some(p) = summary_json {
        let j = serde_json::json!({
            "fit": fit,
            "move_times_s": moves.iter().map(|(d, t)| serde_json::json!({"distance_mm": d, "time_s": t})).collect::<Vec<_>>(),
            "plant_toml": fit.toml(),
        });
        write_file(p, &serde_json::to_string_pretty(&j).expect("serialises"))?;
    }
    Ok(())
}

fn lss_spectrum(
    log: &std::path::Path,
    rejection_db: f64,
    plot: Option<&std::path::Path>,
    summary_json: Option<&std::path::Path>,
) -> Result<(), CliError> {
    use acsm_sim::spectrum;
    let cols = acsm_sim::log::read_columns(log).map_err(|source| CliError::Log {
        path: log.to_path_buf(),
        source,
    })?;
    let (s, r) = spectrum::of_log(&cols, rejection_db).map_err(|source| CliError::Spectrum {
        path: log.to_path_buf(),
        source,
    })?;
    let quiet = [summary_json, plot]
        .iter()
        .any(|p| p.is_some_and(is_stdout));
    say!(
        quiet,
        "acsm lss-spectrum — {}: {} offsets at {:.1} Hz\n  noise floor      {:.3e} mm²/Hz\n  signal edge      {:.2} Hz ({} dB over the floor)\n  recommended      order {} Chebyshev I at {} Hz: {:.1} dB at {:.1} Hz (asked {} dB)\n\n{}",
        log.display(),
        s.samples,
        s.sample_hz,
        r.noise_floor_mm2_hz,
        r.signal_edge_hz,
        spectrum::SIGNAL_OVER_FLOOR.log10() * 10.0,
        r.order,
        r.cutoff_hz,
        r.rejection_db,
        r.rejection_at_hz,
        r.asked_db,
        r.toml()
    );
    if let Some(p) = summary_json {
        let j = serde_json::json!({"spectrum": s, "recommendation": r, "filter_toml": r.toml()});
        write_file(p, &serde_json::to_string_pretty(&j).expect("serialises"))?;
    }
    if let Some(p) = plot {
        write_file(
            p,
            &spectrum::svg(&s, &r, &format!("LSS offsets — {}", log.display())),
        )?;
    }
    Ok(())
}

fn vss(a: VssArgs) -> Result<(), CliError> {
    use acsm_lss::world::Road;
    use acsm_sim::camera;
    use acsm_vss::{bar, histogram};
    let cfg = a.cfg.load()?;
    cfg.check()?;
    let (road, name) = match &a.road_file {
        Some(p) => (Road::read_csv_file(p)?, p.display().to_string()),
        None => (
            Road::scenario(&a.road, a.seed).ok_or_else(|| CliError::UnknownRoad(a.road.clone()))?,
            format!("road {}", a.road),
        ),
    };
    let quiet = a.summary_json.as_deref().is_some_and(is_stdout);
    let t = std::time::Instant::now();
    let frame = camera::render(&road, &cfg.vss.camera, a.seed);
    let render_s = t.elapsed().as_secs_f64();
    let truth = camera::truth_tiles(&road, &frame);
    let t = std::time::Instant::now();
    let h = histogram::detect(&frame.image(), &cfg.vss.histogram)?;
    let hist_s = t.elapsed().as_secs_f64();
    let t = std::time::Instant::now();
    let b = bar::detect(&frame.image(), &cfg.vss.bar)?;
    let bar_s = t.elapsed().as_secs_f64();
    // The camera at 2 MPH (894 mm/s) takes a line every 1/16 in of travel.
    let camera_lines_per_s = 894.0 / cfg.vss.camera.pixel_mm;
    let metres = frame.lines as f64 * frame.pixel_mm / 1000.0;
    say!(
        quiet,
        "acsm vss — {name} (seed {}): {:.1} m × {:.2} m, {} lines × {} pixels of {:.4} mm",
        a.seed,
        metres,
        frame.width as f64 * frame.pixel_mm / 1000.0,
        frame.lines,
        frame.width,
        frame.pixel_mm
    );
    say!(
        quiet,
        "  rendered   {:.2} s: {:.0} lines/s, {:.1}× the camera at 2 MPH ({:.0} lines/s)",
        render_s,
        frame.lines as f64 / render_s,
        frame.lines as f64 / render_s / camera_lines_per_s,
        camera_lines_per_s
    );
    say!(
        quiet,
        "  truth      {} crack tiles of 2 × 2 in",
        truth.count()
    );
    say!(
        quiet,
        "  detector   precision  recall  F1     direction error  false tiles/m  time"
    );
    let mut detectors = serde_json::Map::new();
    for (label, found, secs) in [("histogram", &h, hist_s), ("bar", &b, bar_s)] {
        let s = camera::score(found, &truth);
        say!(
            quiet,
            "  {label:10} {:<10.3} {:<7.3} {:<6.3} {:<16} {:<14.2} {:.3} s ({:.0} lines/s)",
            s.precision,
            s.recall,
            s.f1,
            format!("{:.1}°", s.direction_error_deg),
            s.false_positive as f64 / metres,
            secs,
            frame.lines as f64 / secs
        );
        let mut v = serde_json::to_value(s).expect("a score serialises");
        v["false_tiles_per_m"] = (s.false_positive as f64 / metres).into();
        v["seconds"] = secs.into();
        v["lines_per_s"] = (frame.lines as f64 / secs).into();
        detectors.insert(label.into(), v);
    }
    if let Some(p) = &a.png {
        write_png(p, |p| frame.write_png(p))?;
        say!(quiet, "  image      {}", p.display());
    }
    if let Some(p) = &a.overlay {
        let marks = camera::Overlay {
            tiles: vec![
                (&truth, [255, 220, 0]),
                (&h, [230, 30, 30]),
                (&b, [40, 120, 255]),
            ],
            paths: Vec::new(),
        };
        let img = camera::overlay(&frame, &marks, a.overlay_scale);
        write_png(p, |p| img.save(p))?;
        say!(
            quiet,
            "  overlay    {} (truth yellow, histogram red, bar blue)",
            p.display()
        );
    }
    if let Some(p) = &a.summary_json {
        let summary = serde_json::json!({
            "road": name,
            "seed": a.seed,
            "lines": frame.lines,
            "pixels": frame.width,
            "pixel_mm": frame.pixel_mm,
            "lane_m": metres,
            "render_s": render_s,
            "render_lines_per_s": frame.lines as f64 / render_s,
            "camera_lines_per_s": camera_lines_per_s,
            "truth_tiles": truth.count(),
            "detectors": detectors,
        });
        write_file(p, &serde_json::to_string_pretty(&summary).expect("JSON"))?;
    }
    Ok(())
}

/// Writes a PNG through `save`, creating its folder; errors name the file.
fn write_png(
    path: &Path,
    save: impl FnOnce(&Path) -> Result<(), image::ImageError>,
) -> Result<(), CliError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io_at(dir))?;
    }
    save(path).map_err(|e| CliError::Image {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

fn print_config(preset: &str, rps: bool) -> Result<(), CliError> {
    let text = if rps {
        toml::to_string(&RpsConfig::default())?
    } else {
        toml::to_string(&SimConfig::preset(preset).map_err(CliError::Preset)?)?
    };
    print!("{text}");
    Ok(())
}

fn load_config(preset: &str, file: Option<&PathBuf>) -> Result<SimConfig, CliError> {
    let cfg = SimConfig::preset(preset).map_err(CliError::Preset)?;
    match file {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(io_at(p))?;
            cfg.with_toml(&text).map_err(|source| CliError::Config {
                path: p.clone(),
                source,
            })
        }
        None => Ok(cfg),
    }
}

fn compare(plots: Option<PathBuf>) -> Result<(), CliError> {
    use acsm_core::geometry::Point;
    use acsm_sim::compare::{Sensor, path, simulate, svg};
    println!(
        "App. A plant, dt 0.02 s, PID kp 20 ki 10, 5 in/s, start (0, 1) in, heading 0.754 rad"
    );
    println!(
        "{:6} {:26} {:>10} {:>11} {:>9}",
        "path", "sensor", "overshoot", "settling s", "RMS in"
    );
    for p in ["yx", "kink"] {
        let crack = path(p).expect("built-in path");
        let traces: Vec<_> = Sensor::ALL
            .iter()
            .map(|&s| simulate(&crack, s, Point::new(0.0, 1.0), 0.754, 5.0, 120))
            .collect();
        for t in &traces {
            let settle = t
                .settling_s
                .map_or("never".to_string(), |s| format!("{s:.2}"));
            println!(
                "{:6} {:26} {:>9.1}% {:>11} {:>9.4}",
                p,
                t.sensor.name(),
                100.0 * t.overshoot,
                settle,
                t.rms_in
            );
        }
        if let Some(dir) = &plots {
            let f = dir.join(format!("compare-{p}.svg"));
            write_file(
                &f,
                &svg(
                    &crack,
                    &traces,
                    &format!("Three sensors on the App. A plant — path {p}"),
                ),
            )?;
        }
    }
    Ok(())
}

fn sweep(a: SweepArgs) -> Result<(), CliError> {
    use std::io::Write;
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    let cfg = a.cfg.load()?;
    cfg.check()?;
    scenario::build(&a.scenario, a.first_seed)?;
    let quiet = [&a.jsonl, &a.summary_json]
        .iter()
        .any(|p| p.as_deref().is_some_and(is_stdout));
    let mut out: Option<Box<dyn Write>> = match &a.jsonl {
        Some(p) if is_stdout(p) => Some(Box::new(std::io::stdout().lock())),
        Some(p) => Some(Box::new(std::io::BufWriter::new(
            std::fs::File::create(p).map_err(io_at(p))?,
        ))),
        None => None,
    };
    let bar = indicatif::ProgressBar::new(a.seeds);
    bar.set_style(indicatif::ProgressStyle::with_template(
        "{bar:40} {pos}/{len} seeds, {elapsed} ({eta} left)",
    )?);
    let seeds: Vec<u64> = (a.first_seed..a.first_seed + a.seeds).collect();
    let jobs = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let started = std::time::Instant::now();
    let (done, cancel) = (AtomicUsize::new(0), AtomicBool::new(false));
    let runs = std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            acsm_sim::sweep::sweep(&cfg, &a.scenario, &seeds, a.mode, jobs, &done, &cancel)
        });
        while !worker.is_finished() {
            bar.set_position(done.load(Ordering::Acquire) as u64);
            std::thread::sleep(std::time::Duration::from_millis(50));
        }
        worker.join().expect("the sweep does not panic")
    })?;
    if let Some(w) = out.as_mut() {
        for (seed, s) in seeds.iter().zip(&runs) {
            writeln!(w, "{}", serde_json::json!({"seed": seed, "summary": s}))
                .map_err(io_at(a.jsonl.as_deref().expect("open")))?;
        }
    }
    if let Some(w) = out.as_mut() {
        w.flush()
            .map_err(io_at(a.jsonl.as_deref().expect("open")))?;
    }
    drop(out);
    bar.finish_and_clear();
    let n = runs.len() as f64;
    let done = runs.iter().filter(|s| s.completed).count();
    let mut maxes: Vec<f64> = runs.iter().map(|s| s.max_offset_mm).collect();
    maxes.sort_by(f64::total_cmp);
    let rms = runs.iter().map(|s| s.rms_offset_mm).sum::<f64>() / n;
    let speed = runs.iter().map(|s| s.mean_speed_mm_s).sum::<f64>() / n;
    let simulated: f64 = runs.iter().map(|s| s.duration_s).sum();
    say!(
        quiet,
        "acsm sweep — {} × {} seeds from {}, preset {}",
        a.scenario,
        a.seeds,
        a.first_seed,
        a.cfg.preset
    );
    say!(quiet, "  completed        {done} of {}", runs.len());
    say!(
        quiet,
        "  true offset      mean RMS {rms:.2} mm; max per run: median {:.2}, 90th {:.2}, worst {:.2} mm",
        maxes[maxes.len() / 2],
        maxes[(maxes.len() * 9 / 10).min(maxes.len() - 1)],
        maxes[maxes.len() - 1]
    );
    say!(quiet, "  speed            {speed:.0} mm/s mean");
    let wall = started.elapsed().as_secs_f64();
    say!(quiet, "  simulated        {simulated:.1} s in {wall:.2} s");
    if let Some(p) = &a.summary_json {
        let q = |f: f64| maxes[((maxes.len() as f64 * f) as usize).min(maxes.len() - 1)];
        let summary = serde_json::json!({
            "scenario": a.scenario,
            "first_seed": a.first_seed,
            "seeds": a.seeds,
            "mode": a.mode.unwrap_or(cfg.supervisor.mode),
            "preset": a.cfg.preset,
            "completed": done,
            "mean_rms_offset_mm": rms,
            "max_offset_mm": {"median": q(0.5), "p90": q(0.9), "worst": maxes[maxes.len() - 1]},
            "mean_speed_mm_s": speed,
            "simulated_s": simulated,
            "wall_s": wall,
            "jobs": jobs,
        });
        write_file(
            p,
            &serde_json::to_string_pretty(&summary).expect("serialises"),
        )?;
    }
    Ok(())
}

fn sim(a: SimArgs) -> Result<(), CliError> {
    let base = a.cfg.load()?;
    let seed = a.crack.seed;
    let mut marks = Vec::new();
    let (crack, name, cfg) = match (&a.crack.crack, &a.crack.scenario) {
        (Some(path), _) => {
            let mut cfg = base;
            if let Some(m) = a.mode {
                cfg.supervisor.mode = m;
            }
            // A crack file, or a road file with one crack to follow and its marks beside it.
            let mut road = acsm_lss::world::Road::read_csv_file(path)?;
            if road.cracks.len() != 1 {
                return Err(CliError::RoadCracks {
                    path: path.clone(),
                    cracks: road.cracks.len(),
                });
            }
            marks = std::mem::take(&mut road.marks);
            (road.cracks.remove(0), path.display().to_string(), cfg)
        }
        (None, s) => {
            let name = s.clone().unwrap_or_else(|| "wandering".into());
            let spec = RunSpec {
                scenario: &name,
                seed: seed,
                mode: a.mode,
                base: &base,
            };
            let (crack, cfg) = spec.prepare()?;
            (crack, name, cfg)
        }
    };
    // Every setting is checked before any output file is created.
    cfg.check()?;
    for p in [&a.summary_json, &a.mcap, &a.plot].into_iter().flatten() {
        if let Some(dir) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(io_at(dir))?;
        }
    }
    let started = std::time::Instant::now();
    let out: SimOutput = match &a.mcap {
        Some(p) => {
            // SIGINT or SIGTERM ends the run early with the log finished (issue #11): a
            // killed run's file is otherwise unreadable to seeking readers.
            on_interrupt_set(&INTERRUPTED);
            let opts = acsm_sim::log::LogOptions {
                compress: !a.mcap_uncompressed,
                height_resolution_mm: cfg.scan.quantum_mm,
                scan_lookahead_mm: cfg.scan.lookahead_mm,
                scan_fov_mm: cfg.scan.fov_mm,
            };
            let mut rec = McapRecorder::create_with(p, &crack, opts)
                .map_err(|source| CliError::Mcap {
                    path: p.clone(),
                    source,
                })?
                .cancel_on(&INTERRUPTED);
            rec.metadata(
                "acsm.run",
                &[
                    ("crack", name.clone()),
                    ("seed", seed.to_string()),
                    ("mode", cfg.supervisor.mode.to_string()),
                    ("preset", a.cfg.preset.to_string()),
                    ("version", env!("CARGO_PKG_VERSION").to_string()),
                    ("config_toml", toml::to_string(&cfg)?),
                ],
            )
            .map_err(|source| CliError::Mcap {
                path: p.clone(),
                source,
            })?;
            let out = run_on_road(&crack, &marks, &cfg, seed, &mut rec as &mut dyn Recorder)?;
            rec.finish().map_err(|source| CliError::Mcap {
                path: p.clone(),
                source,
            })?;
            out
        }
        None => run_on_road(&crack, &marks, &cfg, seed, &mut NoRecorder)?,
    };
    let wall = started.elapsed().as_secs_f64();
    let s = &out.summary;
    let law = match cfg.law.kind {
        LawKind::Tracker => format!(
            "path-memory tracker (scan line {} mm ahead)",
            cfg.scan.lookahead_mm
        ),
        LawKind::ReportGmf => "report's lssint, GMF gains (App. D)".into(),
        LawKind::ReportAdept => "report's law, Adept gains (App. C)".into(),
    };
    // A file written to stdout (`-`) keeps stdout for itself.
    let quiet = [&a.summary_json, &a.plot]
        .iter()
        .any(|p| p.as_deref().is_some_and(is_stdout));
    say!(
        quiet,
        "acsm sim — {name} (seed {}), Mode {}, {law}",
        seed,
        cfg.supervisor.mode
    );
    say!(
        quiet,
        "  crack            {:.0} mm ({} segments)",
        s.crack_length_mm,
        crack.segments.len()
    );
    say!(
        quiet,
        "  completed        {}  ({})",
        if s.completed { "yes" } else { "NO" },
        s.end
    );
    say!(
        quiet,
        "  true offset      RMS {:.2} mm, max {:.2} mm  (report's tolerance 25.4 mm)",
        s.rms_offset_mm,
        s.max_offset_mm
    );
    say!(
        quiet,
        "  speed            {:.0} mm/s along the crack over {:.2} s",
        s.mean_speed_mm_s,
        s.duration_s
    );
    say!(
        quiet,
        "  cycles           {} moves, {} LSS profiles, lost {} times, {} searches, {} centrings ({:.2} s off the crack)",
        s.cycles,
        s.profiles,
        s.lost_events,
        s.searches,
        s.centrings,
        s.searching_s
    );
    if s.mode != 2 {
        say!(
            quiet,
            "  ICU              {} paths received, {} status messages sent",
            s.paths_received,
            s.icu_messages
        );
    }
    say!(
        quiet,
        "  simulated        {:.2} s in {:.1} ms ({:.0}× real time)",
        s.duration_s,
        wall * 1e3,
        s.duration_s / wall.max(1e-9)
    );
    if let Some(p) = &a.summary_json {
        write_file(
            p,
            &serde_json::to_string_pretty(s).expect("summary serialises"),
        )?;
        say!(quiet, "  summary          {}", p.display());
    }
    if let Some(p) = &a.mcap {
        say!(quiet, "  log              {}", p.display());
    }
    if let Some(p) = &a.plot {
        write_file(p, &plot::svg(&crack, &out, &name))?;
        say!(quiet, "  plot             {}", p.display());
    }
    // Interrupted, the exit status is the shell's 130 (main), not "incomplete".
    if !s.completed && !a.allow_incomplete && s.end != acsm_sim::outcome::EndReason::Interrupted {
        return Err(CliError::Incomplete(s.end.to_string()));
    }
    Ok(())
}
