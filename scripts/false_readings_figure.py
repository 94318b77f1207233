"""Plot profiles of one of the independent generator's families with the groove detector's
reading over each (issue #16: what a false reading looks like).

    python3 scripts/false_readings_figure.py none-long-wave 2,40,72,118,185,351 docs/long-wave-false.png

Needs the `acsm` Python module (`pip install ./crates/acsm-py`) and matplotlib; the profiles
are `tests/python/profile_physics.py`'s, drawn at the family's seeds.
"""

import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "tests" / "python"))
import acsm  # noqa: E402
from profile_physics import CLEAR_FAMILIES, CRACK_FAMILIES, hash_name  # noqa: E402


def main() -> None:
    family, seeds, out = sys.argv[1], [int(s) for s in sys.argv[2].split(",")], sys.argv[3]
    make = {**CLEAR_FAMILIES, **CRACK_FAMILIES}[family]
    fig, axes = plt.subplots(len(seeds), 1, figsize=(10, 1.9 * len(seeds)), squeeze=False)
    for ax, seed in zip(axes[:, 0], seeds):
        case = make(np.random.default_rng([hash_name(family), seed]))
        h, s = case.heights_mm, case.spacing_mm
        x = (np.arange(len(h)) - (len(h) - 1) / 2) * s
        ax.plot(x, h, lw=0.7, color="0.2")
        r = acsm.detect_crack(h, s)
        title = f"{family}, seed {seed}: "
        if r is None:
            title += "no crack"
        else:
            lo, hi = r["offset_mm"] - r["width_mm"] / 2, r["offset_mm"] + r["width_mm"] / 2
            ax.axvspan(lo, hi, color="tab:red", alpha=0.25)
            title += (f"read {r['width_mm']:.1f} mm wide, {r['depth_mm']:.2f} mm deep, "
                      f"score {r['score']:.1f}, roughness beside {r['roughness_mm']:.2f} mm")
        if case.truth is not None:
            ax.axvline(case.truth.offset_mm, color="tab:green", lw=1)
        ax.set_title(title, fontsize=8)
        ax.set_ylabel("height, mm", fontsize=7)
        ax.tick_params(labelsize=7)
    axes[-1, 0].set_xlabel("along the scan line, mm", fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=80)


if __name__ == "__main__":
    main()
