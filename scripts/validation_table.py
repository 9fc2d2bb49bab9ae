#!/usr/bin/python3
"""Tables of docs/VALIDATION.md from the runs under out/validation/ (scripts/validate)."""
import csv
import json
import os
import sys


def first_time(path, key, column, predicate):
    try:
        with open(path) as f:
            for row in csv.DictReader(f):
                if key(row) and predicate(float(row[column])):
                    return float(row["time_s"])
    except (OSError, ValueError, KeyError):
        pass
    return None


def fmt(v, spec=".4g"):
    return "n/a" if v is None else format(v, spec)


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else "out/validation"
    runs = sorted(d for d in os.listdir(root) if os.path.exists(os.path.join(root, d, "summary.json")))
    print("| run | nodes | triangles | dt [s] | steps | wall [s] | included angle [deg] | t(175 deg) [s] | passage opened [s] | P bottom / top [kPa gauge] | tip z final [mm] | crossings | fold-overs | energy balance |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for run in runs:
        d = os.path.join(root, run)
        s = json.load(open(os.path.join(d, "summary.json")))
        if not s["scenario"].startswith("tube"):
            continue
        h = next(iter(s["hinges"].values()))
        t175 = first_time(os.path.join(d, "hinges.csv"), lambda r: True, "included_angle_deg", lambda a: a >= 175.0)
        opened = next(iter(s["passages"].values()))["opened_at_s"]
        comps = list(s["compartments"].values())
        tip = None
        with open(os.path.join(d, "tips.csv")) as f:
            for row in csv.DictReader(f):
                tip = float(row["z_m"]) * 1e3
        print(f"| {run} | {s['nodes']} | {s['triangles']} | {s['time_step_s']:.3g} | {s['steps']} | {s['wall_time_s']:.1f} | "
              f"{h['initial_included_angle_deg']:.1f} -> {h['final_included_angle_deg']:.1f} | {fmt(t175)} | {fmt(opened)} | "
              f"{comps[0]['final_gauge_pressure_pa'] / 1e3:.2f} / {comps[1]['final_gauge_pressure_pa'] / 1e3:.2f} | {fmt(tip, '.1f')} | "
              f"{s['crossings']} | {s.get('fold_overs', 0)} | {100 * s['energy_balance_relative_error']:.2f} % |")
    for run in runs:
        d = os.path.join(root, run)
        s = json.load(open(os.path.join(d, "summary.json")))
        if s["scenario"] != "iae_antenna":
            continue
        print(f"\nantenna ({run}): {s['status']}, {s['simulated_time_s']:.3f} s simulated in {s['wall_time_s']:.1f} s wall, "
              f"{s['steps']} steps, energy balance {100 * s['energy_balance_relative_error']:.2f} %, crossings {s['crossings']}, fold-overs {s.get('fold_overs', 0)}\n")
        print("| member | measure | design | deployed at [s] |")
        print("|---|---|---|---|")
        for name, m in s["members"].items():
            if m["type"] == "tube":
                print(f"| {name} | length {m['deployed_length_m']:.4f} m | {m['design_length_m']:.4f} m | {fmt(m['deployed_at_s'])} |")
            elif m["type"] == "torus":
                print(f"| {name} | outer / inner diameter {m['outer_diameter_m']:.4f} / {m['inner_diameter_m']:.4f} m | "
                      f"{m['design_outer_diameter_m']:.4f} / {m['design_inner_diameter_m']:.4f} m | {fmt(m['deployed_at_s'])} |")
            else:
                # The best-fit focal length is null while the lens is folded (no paraboloid to fit).
                print(f"| {name} | RMS error {fmt(m['rms_surface_error_m'])} m, best-fit f {fmt(m['best_fit_focal_length_m'])} m | "
                      f"f {m['design_focal_length_m']:.4g} m | {fmt(m['deployed_at_s'])} |")
    ensemble_table(root, runs)
    return 0


def ensemble_label(run):
    """The ensemble a run belongs to: its name without the sample's suffix (scripts/validate)."""
    for marker in ("_closing_", "_relaxation_"):
        if marker in run:
            return run.split(marker)[0]
    return run


def ensemble_table(root, runs):
    """Per ensemble of scripts/validate (ensemble_*, a variant's ensemble_<values>_*): one line per
    run, then how many deployed."""
    groups = {}
    for run in runs:
        s = json.load(open(os.path.join(root, run, "summary.json")))
        if s["scenario"] != "iae_antenna" or not run.startswith("ensemble_"):
            continue
        members = s["members"].values()
        tubes = [m for m in members if m["type"] == "tube"]
        torus = next(m for m in members if m["type"] == "torus")
        lens = next(m for m in members if m["type"] == "lens")
        # Deployed: the run finished, every tube within 1 % of its length, the torus within 1 % of
        # both diameters.
        deployed = s.get("finished", False) and all(
            abs(t["deployed_length_m"] / t["design_length_m"] - 1.0) < 0.01 for t in tubes) and all(
            abs(torus[k] / torus["design_" + k] - 1.0) < 0.01 for k in ("outer_diameter_m", "inner_diameter_m"))
        groups.setdefault(ensemble_label(run), []).append((run, s, tubes, torus, lens, deployed))
    for label, rows in sorted(groups.items()):
        if len(rows) < 2:
            continue
        print(f"\nantenna {label} (deployed: finished, every tube within 1 % of its length, the torus within 1 % of "
              "both diameters)\n")
        print("| run | status | wall [s] | tubes [m] | torus outer / inner [m] | lens RMS [m] | lens rim [m] | energy balance | deployed |")
        print("|---|---|---|---|---|---|---|---|---|")
        for run, s, tubes, torus, lens, deployed in rows:
            lengths = " / ".join(format(t["deployed_length_m"], ".3f") for t in tubes)
            print(f"| {run} | {s['status'].split(':')[0]} at {s['simulated_time_s']:.2f} s | {s['wall_time_s']:.1f} | {lengths} | "
                  f"{torus['outer_diameter_m']:.3f} / {torus['inner_diameter_m']:.3f} | {lens['rms_surface_error_m']:.3f} | "
                  f"{lens['rim_diameter_m']:.3f} | {100 * s['energy_balance_relative_error']:.1f} % | {'yes' if deployed else 'no'} |")
        print(f"\n{sum(r[5] for r in rows)} of {len(rows)} runs deployed")


if __name__ == "__main__":
    sys.exit(main())
