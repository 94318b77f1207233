"""Reproduces the report's Fig 4.12 and Fig 5.1–5.3 on the App. A plant, from the Rust core
via `acsm`:

- fig4-12.png: the LSS (relative proximity) loop's trajectory on y = x from (0, 1) (a) and on
  y = x then slope 0.5 from x = 4 (b);
- fig5-1.png: force sensing against the LSS on y = x, started 1 in off (§5.1);
- fig5-2.png: the end-effector's orientation error with the LSS (§5.1.2);
- fig5-3.png: the offset error histories of the two.

    pip install ./crates/acsm-py matplotlib
    python3 examples/fig5_force_vs_lss.py [OUT_DIR]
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
LABEL = {"force": "force", "relative": "LSS (relative proximity)"}
COLOUR = {"force": "tab:blue", "relative": "tab:red"}
xs = np.linspace(-0.5, 12, 200)
PATHS = {"yx": xs, "kink": np.where(xs <= 4, xs, 4 + 0.5 * (xs - 4))}
runs = {(s, p): acsm.compare_sensor(s, p) for s in ("force", "relative") for p in PATHS}


def save(fig, name):
    fig.tight_layout()
    fig.savefig(out / name, dpi=90)
    plt.close(fig)
    print(out / name)


def path_axes(ax, path, title):
    ax.plot(xs, PATHS[path], "--", color="0.5", lw=1.2, label="sensed path")
    ax.set(xlabel="x (in)", ylabel="y (in)", title=title, xlim=(-0.5, 12), ylim=(-0.5, 9))
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)


# Fig 4.12 (a) and (b): the LSS loop's trajectory.
fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
for ax, path, title in zip(axes, PATHS, ("(a) y = x from (0, 1)", "(b) y = x, then slope 0.5 from x = 4")):
    path_axes(ax, path, f"Fig 4.12{title}")
    r = runs[("relative", path)]
    keep = (r["x_in"] <= 12) & (r["y_in"] <= 9)
    ax.plot(r["x_in"][keep], r["y_in"][keep], color="k", lw=1.4, label="end-effector")
    ax.legend(loc="lower right", fontsize=8)
save(fig, "fig4-12.png")

# Fig 5.1: force against the LSS on y = x.
fig, ax = plt.subplots(figsize=(6, 4.8))
path_axes(ax, "yx", "Fig 5.1: force sensing and the LSS, 1 in offset at the start")
for sensor in ("force", "relative"):
    r = runs[(sensor, "yx")]
    keep = (r["x_in"] <= 12) & (r["y_in"] <= 9)
    ax.plot(r["x_in"][keep], r["y_in"][keep], color=COLOUR[sensor], lw=1.4,
            label=f"{LABEL[sensor]}: overshoot {100 * r['overshoot']:.0f}%")
ax.legend(loc="lower right", fontsize=8)
save(fig, "fig5-1.png")

# Fig 5.2: the orientation error with the LSS.
fig, ax = plt.subplots(figsize=(7, 3.8))
r = runs[("relative", "yx")]
ax.plot(r["t_s"], np.degrees(r["heading_error_rad"]), color=COLOUR["relative"], lw=1.4)
ax.axhline(0, color="0.5", lw=0.8)
ax.set(xlabel="time (s)", ylabel="orientation error (deg)",
       title="Fig 5.2: end-effector orientation error with the LSS (y = x)")
ax.grid(alpha=0.3)
save(fig, "fig5-2.png")

# Fig 5.3: the offset error histories.
fig, ax = plt.subplots(figsize=(7, 3.8))
for sensor in ("force", "relative"):
    r = runs[(sensor, "yx")]
    ax.plot(r["t_s"], r["error_in"], color=COLOUR[sensor], lw=1.4,
            label=f"{LABEL[sensor]}: overshoot {100 * r['overshoot']:.0f}%, RMS {r['rms_in']:.3f} in")
ax.axhline(0, color="0.5", lw=0.8)
ax.set(xlabel="time (s)", ylabel="distance to the path (in)",
       title="Fig 5.3: offset error histories, force and LSS (y = x)")
ax.grid(alpha=0.3)
ax.legend(fontsize=8)
save(fig, "fig5-3.png")
