"""Reproduces the report's Fig 5.1 and 5.3: crack following with force sensing against
relative proximity sensing (the LSS) on the App. A plant, from the Rust core via `acsm`.

    pip install ./crates/acsm-py matplotlib
    python3 examples/fig5_force_vs_lss.py [OUT_DIR]     # writes fig5-1.png and fig5-3.png
"""
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import acsm  # noqa: E402

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "docs")
out.mkdir(parents=True, exist_ok=True)

for fig_name, path, title in (("fig5-1.png", "yx", "y = x from (0, 1)"), ("fig5-3.png", "kink", "y = x, then slope 0.5 from x = 4")):
    fig, (ax_path, ax_err) = plt.subplots(1, 2, figsize=(11, 4.5))
    xs = np.linspace(-0.5, 12, 200)
    crack = xs if path == "yx" else np.where(xs <= 4, xs, 4 + 0.5 * (xs - 4))
    ax_path.plot(xs, crack, color="0.7", lw=5, label="crack")
    for sensor, colour in (("force", "tab:blue"), ("relative", "tab:red")):
        r = acsm.compare_sensor(sensor, path)
        label = f"{'force' if sensor == 'force' else 'LSS (relative proximity)'}: overshoot {100 * r['overshoot']:.0f}%"
        keep = (r["x_in"] <= 12) & (r["y_in"] <= 9)
        ax_path.plot(r["x_in"][keep], r["y_in"][keep], color=colour, lw=1.5, label=label)
        ax_err.plot(r["t_s"], r["error_in"], color=colour, lw=1.5, label=label)
    ax_path.set(xlabel="x (in)", ylabel="y (in)", title=f"end-effector path — {title}", xlim=(-0.5, 12), ylim=(-0.5, 9))
    ax_path.set_aspect("equal")
    ax_path.legend(loc="lower right", fontsize=8)
    ax_err.axhline(0, color="0.5", lw=0.8)
    ax_err.set(xlabel="time (s)", ylabel="distance to the crack (in)", title="tracking error")
    ax_err.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / fig_name, dpi=90)
    print(out / fig_name)
