"""The VSS from pixels (issue #13), as a figure: the camera's image of a stretch of the
built-in lane with the crack tiles each detector finds, and the tile grid over the robot's
workspace for a rough crack with the path the ICU plans from the bar filter's tiles.

    python3 examples/vss_tiles.py [OUT_DIR]     (default: docs/) -> OUT_DIR/vss-tiles.png
"""

import math
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import acsm  # noqa: E402


def strokes(ax, tiles, colour, label, to_px):
    """Each tile as a stroke along its direction number through its centre."""
    for k, (x, y, d) in enumerate(zip(tiles["x_mm"], tiles["y_mm"], tiles["direction"])):
        a = math.radians(22.5 * int(d))
        dx, dy = 21.0 * math.cos(a), 21.0 * math.sin(a)
        (c0, r0), (c1, r1) = to_px(x - dx, y - dy), to_px(x + dx, y + dy)
        ax.plot([c0, c1], [r0, r1], color=colour, lw=1.2, label=label if k == 0 else None)


def main(out: pathlib.Path) -> pathlib.Path:
    out.mkdir(parents=True, exist_ok=True)
    fig, (left, right) = plt.subplots(1, 2, figsize=(13, 8), width_ratios=[1.6, 1])

    # A 3.5 m stretch of the lane: cracks, a sealed stretch, a stain, a shadow, paint.
    x0 = 3000.0
    img, info = acsm.render_road("lane", seed=1, x_mm=x0, lines=2200)
    px, y0 = info["pixel_mm"], info["y0_mm"]
    to_px = lambda x, y: ((y - y0) / px, (x - x0) / px)  # noqa: E731
    left.imshow(img, cmap="gray", vmin=0, vmax=255, interpolation="antialiased")
    strokes(left, info["truth"], "#ffd400", "true crack tiles", to_px)
    for det, colour in (("histogram", "#e31a1c"), ("bar", "#1f78ff")):
        t = acsm.vss_tiles(img, detector=det, x0_mm=x0, y0_mm=y0)
        strokes(left, t, colour, f"{det} ({len(t['i'])} tiles)", to_px)
    left.set_title("lane, seed 1: x 3.0–6.5 m along the lane (down), 12 ft across")
    left.set_xticks([]), left.set_yticks([])
    left.legend(loc="lower left", fontsize=8)

    # Modes 1 and 3: the grid over the workspace, the bar filter's tiles, the ICU's path.
    cfg = '[vss]\nsource = "image"\ndetector = "bar"\n'
    p = acsm.vss_plan(scenario="rough-voc", seed=1001, config=cfg)
    px, x0, y0 = p["pixel_mm"], p["x0_mm"], p["y0_mm"]
    to_px = lambda x, y: ((y - y0) / px, (x - x0) / px)  # noqa: E731
    right.imshow(p["image"], cmap="gray", vmin=0, vmax=255)
    strokes(right, p["truth"], "#ffd400", "true crack tiles", to_px)
    strokes(right, p["tiles"], "#1f78ff", "bar filter's tiles", to_px)
    if len(p["path_mm"]):
        c, r = zip(*(to_px(x, y) for x, y in p["path_mm"]))
        right.plot(c, r, color="#33cc33", lw=1.5, label="ICU path (through the VOC's error)")
    right.set_title(f"rough-voc seed 1001: the grid over the workspace\n{p['plan_error'] or ''}")
    right.set_xticks([]), right.set_yticks([])
    right.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    path = out / "vss-tiles.png"
    fig.savefig(path, dpi=110)
    return path


if __name__ == "__main__":
    print(main(pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "docs")))
