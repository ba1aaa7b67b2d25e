#!/usr/bin/env python3
"""Summary of `bench/sets.sh run` outputs (python3, standard library only).

    sets_summary.py OUT_DIR [OUT_DIR2]

Per set: the inputs meeting every target (status success), the mean worst
hex corner, the negative hex + quad corners left, the largest condition
number, the mean interface dihedral angle after, the summed run time; then
why the others miss (against the default targets: worst hex corner 0.2,
condition number 100, volume 0.5 %, boundary distance 1 h / mean 0.3 h, a
staircase's boundary dihedral angle reduced threefold, as the pipeline
judges it; "other": none of these, e.g. a fallback's status). With two directories, the
inputs whose outcome or worst corner differs, and the counts won and lost.
"""
import glob
import json
import os
import sys

SETS = [("gen", ("vox_", "p3_", "p35_")), ("snap", ("snap_",)), ("fx", ("f_",)), ("s20", ("s20_",))]
LABELS = {"gen": "generated", "snap": "snapped 12^3", "fx": "snapped 12^3 (more)", "s20": "snapped 20^3",
          "sd": "../shared/data"}


def set_of(name):
    for key, prefixes in SETS:
        if name.startswith(prefixes):
            return key
    return "sd"


def load(out):
    runs = {}
    for rc_file in glob.glob(os.path.join(out, "*.rc")):
        name = os.path.basename(rc_file)[:-3]
        rc = int(open(rc_file).read().strip() or -1)
        report = None
        try:
            with open(os.path.join(out, name + ".json")) as f:
                report = json.load(f)
        except (OSError, ValueError):
            pass
        runs[name] = (rc, report)
    return runs


def reasons(report):
    a, g = report["after"], report["guarantees"]
    why = []
    if a["hex_min_scaled_jacobian"] < 0.2:
        why.append("worst corner")
    if a["hex_negative_corners"] + a["quad_negative_corners"] > 0:
        why.append("negative corners")
    if a["condition_max"] > 100:
        why.append("condition number")
    if g["max_volume_change"] > 0.005:
        why.append("volume")
    if g["max_distance_to_input_interface_h"] > 1 or g["mean_distance_to_input_interface_h"] > 0.3:
        why.append("distance")
    if g["staircase_input"] and 3 * g["boundary_dihedral_after_deg"] > g["boundary_dihedral_before_deg"]:
        why.append("smoothing")
    return why or ["other"]


def summary(out, runs):
    print(f"{out}: {len(runs)} runs")
    print(f"  {'set':22} {'every target':>12} {'mean worst':>10} {'negative':>8} {'max cond':>9} {'dihedral':>8} {'time s':>7}")
    total = [0, 0, 0.0]
    causes = {}
    for key in [k for k, _ in SETS] + ["sd"]:
        names = sorted(n for n in runs if set_of(n) == key)
        if not names:
            continue
        reports = [runs[n][1] for n in names if runs[n][1] is not None]
        ok = sum(1 for n in names if runs[n][0] == 0)
        worst = [r["after"]["hex_min_scaled_jacobian"] for r in reports]
        negative = sum(r["after"]["hex_negative_corners"] + r["after"]["quad_negative_corners"] for r in reports)
        cond = max((r["after"]["condition_max"] for r in reports), default=0)
        dihedral = [r["guarantees"]["interface_dihedral_after_deg"] for r in reports]
        seconds = sum(r["seconds"] for r in reports)
        print(f"  {LABELS[key]:22} {f'{ok} of {len(names)}':>12} {sum(worst) / max(1, len(worst)):10.4f} "
              f"{negative:8d} {cond:9.1f} {sum(dihedral) / max(1, len(dihedral)):7.2f}° {seconds:7.0f}")
        total[0] += ok
        total[1] += len(names)
        total[2] += seconds
        for n in names:
            rc, r = runs[n]
            if rc == 0:
                continue
            for c in (reasons(r) if r is not None else [f"exit {rc}, no report"]):
                causes.setdefault(c, []).append(n)
    print(f"  {'all':22} {f'{total[0]} of {total[1]}':>12} {'':>10} {'':>8} {'':>9} {'':>8} {total[2]:7.0f}")
    for c, names in sorted(causes.items(), key=lambda x: -len(x[1])):
        shown = ", ".join(names[:8]) + (", ..." if len(names) > 8 else "")
        print(f"  missed, {c}: {len(names)} ({shown})")


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    results = []
    for out in sys.argv[1:]:
        runs = load(out)
        if not runs:
            sys.exit(f"sets_summary.py: no runs in {out}")
        summary(out, runs)
        results.append(runs)
    if len(results) == 2:
        a, b = results
        won = lost = 0
        for n in sorted(set(a) & set(b)):
            (rca, ra), (rcb, rb) = a[n], b[n]
            wa = ra["after"]["hex_min_scaled_jacobian"] if ra else None
            wb = rb["after"]["hex_min_scaled_jacobian"] if rb else None
            if rca != rcb or wa != wb:
                print(f"  {n}: exit {rca}, worst {wa} -> exit {rcb}, worst {wb}")
            won += rca != 0 and rcb == 0
            lost += rca == 0 and rcb != 0
        print(f"won {won}, lost {lost} (of {len(set(a) & set(b))} inputs in both)")


if __name__ == "__main__":
    main()
