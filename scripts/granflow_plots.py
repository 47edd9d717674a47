"""The figures of granflow (Debian's /usr/bin/python3 with matplotlib), shared by plot-figures,
plot-shear and plot-chute. Each function reads the CSV the C++ code wrote and writes one PNG
in place: granflow runs them in its staging folder, which it moves in only when every file is whole."""
import csv
import os
import textwrap

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"granflow plots: {path} has no rows")
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def save(fig, path, caption=""):
    if caption:
        width = int(fig.get_size_inches()[0] * 16)  # characters of 7-pt text per line
        fig.text(0.01, -0.01, textwrap.fill(caption, width), fontsize=7, va="top")
    # granflow stages its outputs and moves them in together, so the PNG is written in place.
    fig.savefig(path, dpi=130, bbox_inches="tight", metadata={"Software": None})
    plt.close(fig)
    return path


LABELS = {
    "A": ("shear-viscosity coefficient A [–]", True),
    "zeta_over_mu": ("viscosity ratio ζ/μ = B/A [–]", True),
    "D": ("dissipation coefficient D [–]", False),
}


def coefficient(csv_path, png, quantity, title="", caption=""):
    """Figures 4-6: (a) the coefficient against phi, from the table (cubature) with the exact
    Carlson values and Monte Carlo points; (b) how far cubature and Monte Carlo are from exact."""
    d = read(csv_path)
    phi, v, ex = d["phi_deg"], d[quantity], d[quantity + "_exact"]
    mc, se = d[quantity + "_mc"], d[quantity + "_mc_stderr"]
    label, logy = LABELS[quantity]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    ax[0].plot(phi, ex, "-", lw=3, color="0.75", label="exact (Carlson reduction)")
    ax[0].plot(phi, v, "-", lw=1.2, color="C0", label="table: adaptive cubature")
    pick = [i for i in range(len(phi)) if phi[i] >= 1.0][::12]
    ax[0].errorbar([phi[i] for i in pick], [mc[i] for i in pick], yerr=[se[i] for i in pick], fmt="o", ms=3,
                   color="C3", label="Monte Carlo (±1σ)")
    if logy:
        ax[0].set_yscale("log")
    ax[0].set_xlim(0, 90)
    ax[0].set_xlabel("critical-state friction angle φ [deg]")
    ax[0].set_ylabel(label)
    ax[0].set_title(f"(a) {label.split(' [')[0]} against φ", fontsize=9)
    ax[0].legend(fontsize=8)
    ax[0].grid(alpha=0.3, which="both")
    rel = [abs(a - b) / abs(b) if b else 0.0 for a, b in zip(v, ex)]
    relmc = [abs(a - b) / abs(b) for a, b in zip(mc, ex)]
    relse = [s / abs(b) for s, b in zip(se, ex)]
    floor = 1e-17
    ax[1].semilogy(phi, [max(r, floor) for r in relmc], ".", ms=2, color="C3", label="|Monte Carlo − exact| / exact")
    ax[1].semilogy(phi, relse, "-", lw=1, color="C3", alpha=0.6, label="Monte Carlo standard error / exact")
    ax[1].semilogy(phi, [max(r, floor) for r in rel], ".", ms=2, color="C0", label="|cubature − exact| / exact")
    ax[1].set_xscale("log")
    ax[1].set_xlabel("critical-state friction angle φ [deg]")
    ax[1].set_ylabel("relative difference from exact [–]")
    ax[1].set_title(f"(b) accuracy (zeros drawn at {floor:g})", fontsize=9)
    ax[1].legend(fontsize=7)
    ax[1].grid(alpha=0.3, which="both")
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return save(fig, png, caption)


def stress_ratio(csv_path, png, title="Figure 7: stress ratio in simple shear", caption=""):
    d = read(csv_path)
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for k in d:
        if k.startswith("savage_phi"):
            ax.plot(d["nu"], d[k], "-", lw=2, label=f"(3.5), φ = {k[len('savage_phi'):]}°")
    for k in d:
        if k.startswith("kinetic_e"):
            ax.plot(d["nu"], d[k], "--", lw=2, label=f"kinetic theory, e_r = {k[len('kinetic_e'):]}")
    ax.set_xlabel("solids fraction ν [–]")
    ax.set_ylabel("shear / normal stress  τ/p [–]")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return save(fig, png, caption)


def chute(csv_path, png, title="", caption=""):
    """Figures 9-12: the paper's three panels against the distance from the wall."""
    d = read(csv_path)
    eta = d["eta_over_d"]
    fig, ax = plt.subplots(1, 3, figsize=(12, 3.8))
    for a, key, label in zip(ax, ("u_minus_us", "T", "nu"),
                             ("u − u_s [m/s]", "granular temperature T [m²/s²]", "solids fraction ν [–]")):
        a.plot(eta, d[key], "-", lw=2)
        a.set_xlabel("distance from the wall (b − y)/d [–]")
        a.set_ylabel(label)
        a.grid(alpha=0.3)
    ax[0].set_title("(a) velocity")
    ax[1].set_title("(b) temperature")
    ax[2].set_title("(c) solids fraction")
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return save(fig, png, caption)


def _stresses(csv_path, png, x, logx, title, caption):
    """|sigma_xy| and -sigma_yy = a against x (the shear rate or nu) from a granflow shear sweep."""
    d = read(csv_path)
    fig, ax = plt.subplots(figsize=(6, 4.2))
    ax.plot(d[x], d["shear_stress_Pa"], "-", lw=2, label="|σ_xy| (3.3)")
    ax.plot(d[x], d["normal_stress_Pa"], "--", lw=2, label="−σ_yy = a (3.4)")
    if logx:
        ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("shear rate du/dy [1/s]" if x == "shear_rate" else "solids fraction ν [–]")
    ax.set_ylabel("stress [Pa]")
    ax.set_title(title(d), fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    return save(fig, png, caption)


def shear_sweep_rate(csv_path, png, caption=""):
    return _stresses(csv_path, png, "shear_rate", True,
                     lambda d: f"Simple shear at ν = {d['nu'][0]:g}: quasi-static plateau, then Bagnold (du/dy)²",
                     caption)


def shear_sweep_nu(csv_path, png, caption=""):
    return _stresses(csv_path, png, "nu", False, lambda d: f"Simple shear at du/dy = {d['shear_rate'][0]:g} 1/s",
                     caption)
