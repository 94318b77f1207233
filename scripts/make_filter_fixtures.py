"""Reference low-pass designs from scipy.signal, for crates/acsm-core/tests/scipy_filters.rs.

Run from the repository root:  python3 scripts/make_filter_fixtures.py
Writes fixtures/filters.json: for each case the SOS matrix of scipy's cheby1/butter
(output='sos') and the first 64 samples of its step and impulse responses (sosfilt).
"""
import json
import numpy as np
import scipy
from scipy import signal

FS = 33.0  # the LSS update rate, §3.2
cases = []
for kind in ("cheby1", "butter"):
    for order in range(1, 9):
        for cutoff in (0.5, 2.0, 4.0, 8.0, 13.0, 16.0):
            for ripple in ((0.1, 0.5, 1.0, 3.0) if kind == "cheby1" else (None,)):
                wn = cutoff / (FS / 2)
                if kind == "cheby1":
                    sos = signal.cheby1(order, ripple, wn, output="sos")
                else:
                    sos = signal.butter(order, wn, output="sos")
                n = 64
                step = signal.sosfilt(sos, np.ones(n))
                imp = np.zeros(n)
                imp[0] = 1.0
                impulse = signal.sosfilt(sos, imp)
                cases.append(dict(kind=kind, order=order, ripple_db=ripple, cutoff_hz=cutoff, fs=FS,
                                  sos=sos.tolist(), step=step.tolist(), impulse=impulse.tolist()))
out = dict(generator="scripts/make_filter_fixtures.py", scipy=scipy.__version__, cases=cases)
with open("fixtures/filters.json", "w") as f:
    json.dump(out, f, indent=0)
print(f"{len(cases)} cases written to fixtures/filters.json (scipy {scipy.__version__})")
