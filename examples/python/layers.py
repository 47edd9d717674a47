#!/usr/bin/python3
"""Task 3 from Python: the boundary-layer thicknesses against the half-width b, 5d to 200d,
a sweep of the paper's chute on every core, plotted. Usage: layers.py [OUT.png]"""
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import granflow  # noqa: E402

scene = pathlib.Path(__file__).parents[2] / "scenes/paper-fig9.toml"
w = granflow.sweep(scene, vary={"chute.half_width_d": "5:200:30:log"})
ok = w["status"] == "ok"
b = w["chute.half_width_d"][ok]
fig, ax = plt.subplots(figsize=(6, 4))
for key, label in [("delta_u_d", "u"), ("delta_nu_d", "ν"), ("delta_T_d", "T")]:
    ax.semilogx(b, w[key][ok], marker=".", label=f"δ of {label}")
ax.set_xlabel("half-width b/d"), ax.set_ylabel("boundary-layer thickness δ/d"), ax.legend(), ax.grid(alpha=0.3)
fig.savefig(sys.argv[1] if len(sys.argv) > 1 else "layers.png", dpi=120, bbox_inches="tight")
print(f"{ok.sum()} of {len(ok)} cases; at b = {b[-1]:g}d: delta_u = {w['delta_u_d'][ok][-1]:.2f} d")
