#!/usr/bin/python3
"""Figure 9 of Savage (1998) from Python in ten lines: the paper's chute, b = 10d, solved to 1e-8."""
import pathlib, sys
import matplotlib; matplotlib.use("Agg"); import matplotlib.pyplot as plt
import granflow
p = granflow.chute(pathlib.Path(__file__).parents[2] / "scenes/paper-fig9.toml").profile
fig, ax = plt.subplots(1, 3, figsize=(10, 3.5), sharey=True)
for a, (key, label) in zip(ax, [("u_minus_us", "u − u_s [m/s]"), ("T", "T [m²/s²]"), ("nu", "ν [–]")]):
    a.plot(p[key], p["eta_over_d"]), a.set_xlabel(label), a.grid(alpha=0.3)
ax[0].set_ylabel("η/d, from the wall"), ax[0].invert_yaxis()
fig.savefig(sys.argv[1] if len(sys.argv) > 1 else "fig09.png", dpi=120, bbox_inches="tight")
