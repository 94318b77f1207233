"""ACSM Robot Positioning System, for analysis: the Rust control core and simulator with
numpy arrays in and out, in scipy's conventions (see ``_acsm.pyi`` for the signatures)."""

from ._acsm import (
    PathTracker,
    ReportLaw,
    SlideSolver,
    __version__,
    butter_sos,
    cheby1_sos,
    compare_sensor,
    detect_crack,
    read_mcap,
    scara_forward,
    scara_inverse,
    scenarios,
    simulate,
    sosfilt,
    sweep,
)

__all__ = [
    "PathTracker",
    "ReportLaw",
    "SlideSolver",
    "__version__",
    "butter_sos",
    "cheby1_sos",
    "compare_sensor",
    "detect_crack",
    "read_mcap",
    "scara_forward",
    "scara_inverse",
    "scenarios",
    "simulate",
    "sosfilt",
    "sweep",
]
