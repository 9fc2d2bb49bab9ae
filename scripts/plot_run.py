#!/usr/bin/python3
"""Plots of one deploy_sim run directory into DIR/plots/*.png.

usage: scripts/plot_run.py DIR

compartment_pressures.png  gauge pressure of every compartment against time
fold_angles.png            included angle of every hinge against time
tip_coordinates.png        tip-ring centroid x and z of every tube against time
energy.png                 kinetic, strain, work, dissipated and the balance error
member_measures.png        tube length / torus outer diameter / lens rim diameter
joint_velocities.png       speed of the tracked nodes (antenna joints) against time
"""
import csv
import math
import os
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path, key):
    series = defaultdict(lambda: defaultdict(list))
    if not os.path.exists(path):
        return series
    with open(path) as f:
        for row in csv.DictReader(f):
            try:
                name = row[key] if key else "all"
                for k, v in row.items():
                    if k != key:
                        series[name][k].append(float(v))
            except (ValueError, KeyError, TypeError):
                continue  # a half-written last line of an interrupted run
    return series


def finish(fig, ax, ylabel, title, path, legend=True):
    """Time axis, labels, legend (if asked), grid; writes the figure to path."""
    ax.set_xlabel("time [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    if legend:
        ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(f"  {path}")


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        return 2
    run = sys.argv[1]
    out = os.path.join(run, "plots")
    os.makedirs(out, exist_ok=True)
    ambient = 0.0
    try:
        import json
        with open(os.path.join(run, "summary.json")) as f:
            summary = json.load(f)
        comps = summary.get("compartments", {})
        for c in comps.values():
            ambient = c["final_pressure_pa"] - c["final_gauge_pressure_pa"]
            break
        title = summary.get("scenario", "")
    except (OSError, ValueError, KeyError):
        title = ""

    comp = read_csv(os.path.join(run, "compartments.csv"), "compartment")
    if comp:
        fig, ax = plt.subplots(figsize=(7, 4))
        for name, s in sorted(comp.items())[:30]:
            ax.plot(s["time_s"], [(p - ambient) / 1e3 for p in s["pressure_pa"]], label=name)
        finish(fig, ax, "gauge pressure [kPa]", f"{title}: compartment pressures", os.path.join(out, "compartment_pressures.png"), legend=len(comp) <= 12)

    hinges = read_csv(os.path.join(run, "hinges.csv"), "hinge")
    if hinges:
        fig, ax = plt.subplots(figsize=(7, 4))
        for name, s in sorted(hinges.items())[:30]:
            ax.plot(s["time_s"], s["included_angle_deg"], label=name)
        ax.set_ylim(0, 185)
        finish(fig, ax, "included angle [deg]", f"{title}: fold angles", os.path.join(out, "fold_angles.png"), legend=len(hinges) <= 12)

    tips = read_csv(os.path.join(run, "tips.csv"), "member")
    if tips:
        fig, ax = plt.subplots(figsize=(7, 4))
        for name, s in sorted(tips.items()):
            ax.plot(s["time_s"], [1e3 * v for v in s["x_m"]], label=f"{name} x")
            ax.plot(s["time_s"], [1e3 * v for v in s["y_m"]], ":", label=f"{name} y")
            ax.plot(s["time_s"], [1e3 * v for v in s["z_m"]], "--", label=f"{name} z")
        finish(fig, ax, "tip coordinate [mm]", f"{title}: tip-ring centroid", os.path.join(out, "tip_coordinates.png"))

    energy = read_csv(os.path.join(run, "energy.csv"), None).get("all")
    if energy:
        fig, ax = plt.subplots(figsize=(7, 4))
        for k in ("kinetic_j", "strain_j", "contact_j", "external_work_j", "dissipated_j"):
            ax.plot(energy["time_s"], energy[k], label=k[:-2])
        finish(fig, ax, "energy [J]", f"{title}: energy balance", os.path.join(out, "energy.png"))

    members = read_csv(os.path.join(run, "members.csv"), "member")
    if members:
        fig, ax = plt.subplots(figsize=(7, 4))
        for name, s in sorted(members.items()):
            ax.plot(s["time_s"], s["measure"], label=name)
        # Keep the axis on the members' own scale (twice the largest final measure).
        finals = [s["measure"][-1] for s in members.values() if len(s["measure"]) and math.isfinite(s["measure"][-1])]
        if finals:
            ax.set_ylim(0.0, 2.0 * max(finals))
        finish(fig, ax, "measure [m]", f"{title}: tube length / torus outer diameter / lens rim diameter", os.path.join(out, "member_measures.png"))

    nodes_path = os.path.join(run, "nodes.txt")
    speeds = defaultdict(lambda: ([], []))
    if os.path.exists(nodes_path):
        with open(nodes_path) as f:
            for line in f:
                if line.startswith("#"):
                    continue
                parts = line.split()
                if len(parts) != 8:
                    continue
                t, node = float(parts[0]), parts[1]
                vx, vy, vz = map(float, parts[5:8])
                speeds[node][0].append(t)
                speeds[node][1].append((vx * vx + vy * vy + vz * vz) ** 0.5)
    if speeds:
        fig, ax = plt.subplots(figsize=(7, 4))
        for node, (t, v) in sorted(speeds.items(), key=lambda kv: int(kv[0]))[:24]:
            ax.plot(t, v, label=f"node {node}")
        finish(fig, ax, "speed [m/s]", f"{title}: tracked node (joint) velocities", os.path.join(out, "joint_velocities.png"), legend=len(speeds) <= 12)
    return 0


if __name__ == "__main__":
    sys.exit(main())
