"""Type stubs for the Rust extension ``acsm._acsm`` (hand-written; see src/lib.rs)."""

from os import PathLike
from typing import Callable, Literal, Optional, Sequence, Tuple, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str

class Crack(TypedDict):
    """A crack in one LSS profile (see `detect_crack` for the conventions)."""
    offset_mm: float
    """Crack centre along the scan line from the sensor centre (mm); > 0 = left of the heading."""
    width_mm: float
    """Width at half depth (mm): half the rim-to-rim width of a V, all of a vertical-walled crack."""
    depth_mm: float
    """Deepest point below the road beside the crack (mm)."""
    confidence: float
    """Calibrated probability (0..1) that this reading is the crack (acsm_core::detector::CALIBRATION)."""
    score: float
    """The detection statistic: spreads of this profile's valleys of the crack's width by which it stands out."""
    roughness_mm: float
    """RMS height of the road beside the crack about a line on each side (mm)."""

class Summary(TypedDict):
    completed: bool
    rms_offset_mm: float
    max_offset_mm: float
    lost_events: int
    searches: int
    searching_s: float
    duration_s: float
    mean_speed_mm_s: float
    crack_length_mm: float
    reachable_mm: float
    """How much of the crack, from its start, lies in the robot's workspace (Fig E.3); `completed` means this part was followed."""
    workspace_exit: str | None
    """Where and why the crack leaves the workspace (None when all of it is in)."""
    cycles: int
    end_reason: str
    """How the run ended, for a person (e.g. "reached the end of the crack")."""
    end_code: str
    """How the run ended, stable: timeout, end_of_crack, end_of_path, icu_no_crack,
    icu_end_crack, search_found_nothing, lost, controller_error, controller_busy, interrupted, no_path (Modes 1 and 3: the ICU planned no path from what the VSS saw), workspace_edge (the crack leaves the workspace: followed to the edge)."""
    law: str
    profiles: int
    followed_mm: float
    plant_steps: int
    mode: int
    paths_received: int
    centrings: int
    icu_messages: int

class Series(TypedDict):
    t_s: npt.NDArray[np.float64]
    x_mm: npt.NDArray[np.float64]
    y_mm: npt.NDArray[np.float64]
    heading_rad: npt.NDArray[np.float64]
    true_offset_mm: npt.NDArray[np.float64]
    heading_error_rad: npt.NDArray[np.float64]

class SlideMove(TypedDict):
    slide_mm: float
    config: Literal["left", "right"]
    joints_rad: Tuple[float, float, float]

def cheby1_sos(order: int, ripple_db: float, cutoff_hz: float, fs: float) -> npt.NDArray[np.float64]:
    """Chebyshev I low-pass, (n, 6) SOS as scipy.signal.cheby1(..., output='sos'). ValueError on bad parameters."""

def butter_sos(order: int, cutoff_hz: float, fs: float) -> npt.NDArray[np.float64]:
    """Butterworth low-pass, (n, 6) SOS as scipy.signal.butter(..., output='sos')."""

def _sosfilt_rows(
    sos: npt.NDArray[np.float64],
    x: npt.NDArray[np.float64],
    zi: Optional[npt.NDArray[np.float64]] = None,
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Each row of x (rows, n) filtered from its own state zi (rows, sections, 2): (y, zf).
    `acsm.sosfilt` (in __init__.py) is the scipy-compatible wrapper around it."""

def sosfilt_zi(sos: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """The steady-state delays for a unit step, (sections, 2), as scipy.signal.sosfilt_zi."""

def detect_crack(
    heights: npt.NDArray[np.float64],
    spacing_mm: float,
    method: Optional[Literal["groove", "gradient", "report"]] = None,
    edge_factor: Optional[float] = None,
    min_depth_sigma: Optional[float] = None,
    min_score: Optional[float] = None,
    min_depth_mm: Optional[float] = None,
    min_width_mm: Optional[float] = None,
    max_width_mm: Optional[float] = None,
    spike_points: Optional[int] = None,
    min_floor_margin: Optional[float] = None,
    fold: Optional[int] = None,
) -> Optional[Crack]:
    """The LSS crack detector on one profile; None for no crack.

    Conventions: `heights` are float64 (stored as float32, the sensor's resolution is far
    coarser), in mm, up positive (a crack is lower than the road); NaN, ±inf and |h| > 1e4 mm
    are dropped points, bridged by lines between their neighbours; where the groove method
    then finds nothing, runs of 2 or more whose neighbours differ as a wall's shadow would (by
    at least half the distance between them) are held at the lower neighbour's level and the
    profile looked at again, and a crack it finds there is read if it lies on such a run — a
    hairline crack is mostly shadow. Where the heights lie on a grid (a quantised sensor:
    nine in ten steps between read neighbours whole multiples of the least), a groove's floor
    lies at least two quanta below its road. 16 to 1024 points, spacing_mm 1e-6 to 1e6; point i of n lies at (i − (n−1)/2)·spacing_mm
    along the scan line from the sensor centre, so offset_mm > 0 is a crack left of the
    heading. Fewer than half the points valid: no crack. Methods: "groove" (default, a
    morphological top-hat and a multi-scale notch, issue #16), "gradient" (per-point edges,
    before issue #16) and "report" (§3.2's rule as written). Every parameter is checked:
    ValueError names the one out of range. Runs of up to `spike_points` (default 4) points
    are spikes: a crack must be wider (0.73 mm at 512 points over 75 mm). The groove method
    looks at any other number of points on 512 over the same view (resampled; twice them
    folded by 2; a half or a quarter of them as 512 folded by 2 or 4), its spikes counted in
    the same millimetres. A groove reading's
    deepest point lies below the road's floor — the level only the deepest 5 % of the rest of
    the profile reach — by `min_floor_margin` (default 0.2, 0 = off) of the road's 5–95 %
    height range: a gap between two stones of a coarse texture reaches only the binder that
    the texture shows elsewhere. A groove one of a row of like grooves (three or more: a
    concrete road's tining) is no crack, and nor is either of two like grooves alone in
    view (as wide and as deep as each other, far apart, standing far out of the road
    between them), which no one profile tells from a tine and a crack. A crack the end of
    the view cuts (one wall in view) is read at the middle of its part in view — but not
    when that part is no wider than a spike's run, nor when the road beside its wall is a
    coating (a paint stripe's or an overbanded seal's edge: smooth to twice the sensor's
    noise, the pavement beyond twice as rough — or the whole road beyond the wall no rougher
    than the pavement — the wall at most 3 mm high). A tilt, a steep
    roll and a bowed line (a clean parabola through the road's tops, 0.3–3 mm to the ends,
    held to both ends, no edge in view) are taken out before the groove method looks, so
    `depth_mm` is measured on the levelled profile. `fold` (1, 2 or 4,
    default 1): the groove method looks at the means of that many points, a half or a
    quarter of its work for a coarser look (its lengths in points are the same millimetres).
    """

class ReportLaw:
    """The report's hybrid law (App. D gen_point); presets 'gmf' and 'adept'."""
    def __init__(self, preset: Literal["gmf", "adept"] = "gmf", phi0_deg: float = 0.0, least_squares_points: int = 0) -> None: ...
    def step(self, x_mm: float, y_mm: float, heading_deg: float, offset_mm: Optional[float]) -> Tuple[float, float, float]: ...

class PathTracker:
    """The path-memory tracker (scan line lookahead_mm ahead of the tool)."""
    def __init__(self, x_mm: float, y_mm: float, heading_deg: float, lookahead_mm: float = 50.0, step_mm: float = 14.0) -> None: ...
    def step(
        self, sensed_at: Tuple[float, float, float], offset_mm: Optional[float], commanded: Tuple[float, float, float]
    ) -> Tuple[float, float, float, Literal["following", "coasting", "turning", "lost"]]: ...

def scara_forward(shoulder_rad: float, elbow_rad: float, wrist_rad: float) -> Tuple[float, float, float]: ...
def scara_inverse(x_mm: float, y_mm: float, heading_rad: float, config: Literal["left", "right"] = "right") -> Tuple[float, float, float]:
    """Joint angles (rad) for the tool at (x, y) with the heading, in single precision as on the
    target (the tool within 0.5 µm of the point through `scara_forward`; the heading exact)."""

class SlideSolver:
    """The App. F slide-redundancy solver. ValueError for unreachable, non-monotonic or too-far points."""
    def __init__(self, min_mm: float = -615.0, max_mm: float = 615.0, arc_radius_mm: float = 561.0, monotonic_tolerance_mm: float = 2.0) -> None: ...
    def start(self, x_mm: float, y_mm: float, heading_rad: float) -> SlideMove: ...
    def step(self, x_mm: float, y_mm: float, heading_rad: float) -> SlideMove: ...
    def region(self, x_mm: float, y_mm: float) -> Literal["arc", "rear", "b-left", "b-right", "a", "outside"]:
        """Where a world point lies in the workspace (Fig E.3): on the arm's arc, behind it at the rear
        slide limit, in region B (one arm configuration only, which), region A (under the base at the
        rear limit: no path may have a point there) or out of reach."""
    def check_path(self, vertices: npt.NDArray[np.float64], spacing_mm: float = 5.0) -> PathReach:
        """A whole path ((n, 2) array of x_mm, y_mm) walked through this solver before anything
        moves: how far the robot can follow it and where and why it would stop."""

class PathStop(TypedDict):
    vertex: int
    """The vertex the leaving segment starts from (0-based)."""
    x_mm: float
    y_mm: float
    """The last point the robot reaches."""
    along_mm: float
    why: str

class PathReach(TypedDict):
    length_mm: float
    reachable_mm: float
    stop: Optional[PathStop]

def simulate(
    crack: Union[str, PathLike[str], npt.NDArray[np.float64], None] = None,
    scenario: Optional[str] = None,
    mode: Optional[int] = None,
    seed: int = 1,
    config: Optional[str] = None,
    preset: Literal["default", "report-gmf"] = "default",
) -> Tuple[Summary, Series]:
    """Runs `acsm sim` in-process (GIL released). config is TOML text laid over the preset.
    mode is §4.8's 1, 2 or 3 (None: the configuration's `[supervisor] mode`, 2 by default);
    a scenario brings its VSS/VOC errors (as `acsm sim`)."""

def sweep(
    seeds: Sequence[int],
    scenario: str = "rough",
    config: Optional[str] = None,
    preset: Literal["default", "report-gmf"] = "default",
    threads: Optional[int] = None,
    progress: Optional[Callable[[int, int], None]] = None,
    mode: Optional[int] = None,
) -> list[Summary]:
    """Runs a scenario for each seed in Rust threads with the GIL released. mode None: the
    configuration's `[supervisor] mode`. Ctrl-C or an exception in progress stops it."""

def read_mcap(path: Union[str, PathLike[str]]) -> dict[str, dict[str, npt.NDArray[np.float64]]]:
    """An acsm MCAP log as {topic: {field: array}}; OSError if unreadable, ValueError if not MCAP/JSON."""

class LssSpectrum(TypedDict):
    freq_hz: npt.NDArray[np.float64]
    psd_mm2_hz: npt.NDArray[np.float64]
    """One-sided periodogram of the raw offsets while a crack was in view (mm²/Hz)."""
    sample_hz: float
    samples: int
    noise_floor_mm2_hz: float
    signal_edge_hz: float
    """The highest frequency (below half the band) 10 dB over the noise floor."""
    cutoff_hz: float
    order: int
    """The lowest Chebyshev I order (0.5 dB ripple) rejecting rejection_db at rejection_at_hz."""
    rejection_at_hz: float
    rejection_db: float
    filter_toml: str

def lss_spectrum(path: Union[str, PathLike[str]], rejection_db: float = 40.0) -> LssSpectrum:
    """§4.7.4 bring-up: the spectrum of a log's LSS offsets and the filter it calls for
    (`acsm lss-spectrum`). OSError if unreadable, ValueError if too few offsets or a bad rejection."""

class PlantFit(TypedDict):
    speed_mm_s: float
    accel_mm_s2: float
    natural_frequency_rad_s: float
    damping: float
    dead_time_s: float
    max_pending_moves: int
    rms_residual_mm: float
    """RMS of the replayed tool position against the logged one."""
    commands: int
    poses: int
    evaluations: int
    move_times_s: dict[float, float]
    """The fitted plant's rest-to-rest move time for 2, 5, 10, 20, 50 and 100 mm."""
    plant_toml: str

def identify_plant(path: Union[str, PathLike[str]], preset: Literal["default", "report-gmf"] = "default", config: Optional[str] = None) -> PlantFit:
    """Bring-up (`acsm identify`): the plant model (the simulator's: `$SPEED`, acceleration,
    ωn, ζ, dead time, pending moves) fitted to a log's `/command` moves and `/tool/true_offset`
    poses by replaying the moves through the model. OSError if unreadable, ValueError if
    too little motion or a bad config."""

class SensorRun(TypedDict):
    t_s: npt.NDArray[np.float64]
    x_in: npt.NDArray[np.float64]
    y_in: npt.NDArray[np.float64]
    error_in: npt.NDArray[np.float64]
    """Signed distance to the path (in, + = left of the path's direction)."""
    heading_error_rad: npt.NDArray[np.float64]
    """Tool heading less the path's direction at the tool (rad; the report's Fig 5.2)."""
    overshoot: float
    settling_s: Optional[float]
    rms_in: float

def compare_sensor(sensor: Literal["force", "absolute", "relative"], path: Literal["yx", "kink"] = "yx", steps: int = 120, speed_in_s: float = 5.0) -> SensorRun:
    """One run of the report's §5.1 sensor comparison on the App. A plant (inches). The
    tangential speed is ours (App. A's listing prints none usable); the LSS's scan line is
    75 mm long, and out of view the loop keeps its last error (App. D)."""

def scenarios() -> list[str]: ...

class Tiles(TypedDict):
    """Crack tiles of 2 × 2 in (32 × 32 pixels): tile (i, j) covers lines 32i‥32i+31 and
    pixels 32j‥32j+31; direction d means a heading of d · 22.5° from +x (along the lane)
    towards +y (across it), modulo 180°; x_mm, y_mm: the tile's centre on the road."""
    i: npt.NDArray[np.int64]
    j: npt.NDArray[np.int64]
    direction: npt.NDArray[np.uint8]
    x_mm: npt.NDArray[np.float64]
    y_mm: npt.NDArray[np.float64]

class RoadImageInfo(TypedDict):
    pixel_mm: float
    x0_mm: float
    y0_mm: float
    truth: Tiles

def render_road(
    road: Union[str, PathLike[str], None] = None,
    seed: int = 1,
    config: Optional[str] = None,
    preset: Literal["default", "report-gmf"] = "default",
    x_mm: Optional[float] = None,
    lines: Optional[int] = None,
) -> Tuple[npt.NDArray[np.uint8], RoadImageInfo]:
    """The VSS line-scan camera's image of a road (issue #13): a built-in road's name
    ("lane" by default; `acsm vss --help` lists them) or a road/crack CSV path, rendered at
    1/16 in pixels as a (lines, pixels) uint8 array (the buffer moves into numpy, no copy),
    lines along the lane; `[vss.camera]` of config sets the camera and lighting. With x_mm
    and/or lines, only that stretch. The info holds the image's place on the road and the
    true crack tiles."""

def vss_tiles(
    image: npt.ArrayLike,
    detector: Literal["histogram", "bar"] = "histogram",
    config: Optional[str] = None,
    preset: Literal["default", "report-gmf"] = "default",
    x0_mm: float = 0.0,
    y0_mm: Optional[float] = None,
    pixel_mm: Optional[float] = None,
) -> Tiles:
    """The crack tiles a detector finds in a (lines, pixels) uint8 image: "histogram" (the
    report's moments and 5 × 5 comparisons, §4.3.3) or "bar" (the oriented bar-filter
    baseline); thresholds from `[vss.histogram]` / `[vss.bar]` of config. x0_mm, y0_mm
    (default: a 12 ft line centred on the lane) and pixel_mm place the tiles on the road.
    ValueError for an image smaller than a tile, a bad detector or threshold."""


class VssPlan(TypedDict):
    image: npt.NDArray[np.uint8]
    pixel_mm: float
    x0_mm: float
    y0_mm: float
    tiles: Tiles
    truth: Tiles
    crack_mm: npt.NDArray[np.float64]
    path_mm: npt.NDArray[np.float64]
    plan_error: Optional[str]

def vss_plan(
    crack: Union[str, PathLike[str], npt.NDArray[np.float64], None] = None,
    scenario: Optional[str] = None,
    seed: int = 1,
    config: Optional[str] = None,
    preset: Literal["default", "report-gmf"] = "default",
) -> VssPlan:
    """What Modes 1 and 3 start from: the camera's image of the tile grid over the
    workspace (robot frame, mm), the tiles the VSS reports (`[vss] source = "image"`: found
    by `[vss] detector` in that image; else the emulated output), the true tiles, the crack,
    and the path the ICU plans (through the VOC's error), or why it plans none."""
