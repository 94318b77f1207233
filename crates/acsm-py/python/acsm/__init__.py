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
    identify_plant,
    lss_spectrum,
    read_mcap,
    render_road,
    scara_forward,
    scara_inverse,
    scenarios,
    simulate,
    sosfilt_zi,
    sweep,
    vss_plan,
    vss_tiles,
)
from . import _acsm

import numpy as _np

__all__ = [
    "PathTracker",
    "ReportLaw",
    "SlideSolver",
    "__version__",
    "butter_sos",
    "cheby1_sos",
    "compare_sensor",
    "detect_crack",
    "identify_plant",
    "lss_spectrum",
    "read_mcap",
    "render_road",
    "scara_forward",
    "scara_inverse",
    "scenarios",
    "simulate",
    "sosfilt",
    "sosfilt_zi",
    "sweep",
    "vss_plan",
    "vss_tiles",
]


def sosfilt(sos, x, axis=-1, zi=None):
    """Filter ``x`` along ``axis`` with the second-order sections ``sos`` ((n, 6), a0 = 1),
    as ``scipy.signal.sosfilt``: any array-like (lists, ints, float32, strided views, any
    number of dimensions) is cast to float64; ``zi`` (shape ``(n_sections, ...)`` with
    ``x``'s shape, ``axis`` replaced by 2) starts each channel's delays and ``(y, zf)`` is
    returned, else ``y``. The sections run in the Rust core, one channel at a time."""
    sos = _np.asarray(sos, dtype=_np.float64)
    if sos.ndim != 2:
        raise ValueError(f"sos must be 2-D (n, 6), not {sos.ndim}-D")
    x = _np.asarray(x)
    if x.dtype.kind not in "biuf":
        raise ValueError(f"x must be numbers, not {x.dtype}")
    if x.ndim == 0:
        raise ValueError("x must have at least one dimension")
    x = x.astype(_np.float64, copy=False)
    ax = axis % x.ndim if -x.ndim <= axis < x.ndim else None
    if ax is None:
        raise ValueError(f"axis {axis} is out of range for {x.ndim}-D x")
    xm = _np.moveaxis(x, ax, -1)
    lead, n = xm.shape[:-1], xm.shape[-1]
    rows = _np.ascontiguousarray(xm.reshape(-1, n))
    n_sec = sos.shape[0]
    z3 = None
    if zi is not None:
        zi = _np.asarray(zi, dtype=_np.float64)
        want = (n_sec,) + x.shape[:ax] + (2,) + x.shape[ax + 1:]
        if zi.shape != want:
            raise ValueError(f"zi has shape {zi.shape}; expected {want}")
        # (n_sections, ..., 2, ...) -> (..., n_sections, 2), channels in xm's order.
        zm = _np.moveaxis(_np.moveaxis(zi, ax + 1, -1), 0, -2)
        z3 = _np.ascontiguousarray(zm.reshape(-1, n_sec, 2))
    y2, zf3 = _acsm._sosfilt_rows(sos, rows, z3)
    y = _np.moveaxis(y2.reshape(lead + (n,)), -1, ax)
    if zi is None:
        return y
    zf = _np.moveaxis(_np.moveaxis(zf3.reshape(lead + (n_sec, 2)), -2, 0), -1, ax + 1)
    return y, zf
