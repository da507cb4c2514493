#!/usr/bin/env python3
"""Markdown tables of scripts/hartlen_joint.sh: the joint law of the three Hartlen records with
its intervals, and each leave-one-out law's prediction of the held-out record.
Usage: python3 scripts/hartlen_joint_table.py results/hartlen_joint [joint fit.json]
(the joint law of the three: results/hartlen_dcb-joint/fit.json beside the folder by default)"""
import json
import os
import sys

OUT = sys.argv[1] if len(sys.argv) > 1 else "results/hartlen_joint"
JOINT = sys.argv[2] if len(sys.argv) > 2 else os.path.join(os.path.dirname(OUT.rstrip("/")), "hartlen_dcb-joint", "fit.json")
NAMES = ["tau_tip", "g_tip", "tau_bridge", "g_bridge"]


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def interval(fit, name):
    u = (fit["result"].get("uncertainty") or {}).get(name)
    if not u:
        return "—"
    lo, hi = u["profile_95"]
    show = lambda v: "∞" if v is None else f"{v:.3g}"
    return f"[{show(lo)}, {show(hi)}]" if lo is not None or hi is not None else "unbounded"


def law_row(label, fit):
    r = fit["result"]
    p = r["refined"]["parameters"]
    cells = [f"{p[n]:.4g} {interval(fit, n)}" if n in p else "fixed" for n in NAMES]
    per = [f"{x['e_f']:.3f}" for x in r["refined"].get("per_record", [])]
    # a fit whose runs all came from the persistent run cache says so, not "0 runs"
    cost = f"{r['forward_runs']}, {r['seconds']:.0f} s" if r["forward_runs"] > 0 else f"read from the run cache, {r['seconds']:.0f} s"
    return f"| {label} | " + " | ".join(cells) + f" | {r['refined']['e_f']:.4f} ({', '.join(per)}) | {cost} |"


print("| law fitted on | τ₁ [MPa] (95 %) | G₁ [N/mm] | τ₂ [MPa] | G₂ [N/mm] | mean E_f (per record) | runs, time |")
print("|---|---|---|---|---|---|---|")
joint = load(JOINT)
if joint:
    print(law_row("DCB-01 + 06 + 09", joint))
for held in ["01", "06", "09"]:
    fit = load(os.path.join(OUT, f"without-{held}", "fit.json"))
    if fit:
        others = " + ".join(n for n in ["01", "06", "09"] if n != held)
        print(law_row(f"DCB-{others}", fit))
print()
print("| held-out record | law fitted on | beam: E_f, peak error | SSPH: E_f, peak error | SSPH 95 % band: peak [N], record inside |")
print("|---|---|---|---|---|")
for held in ["01", "06", "09"]:
    others = " + ".join(n for n in ["01", "06", "09"] if n != held)
    cells = []
    band = "—"
    for model in ["beam", "ssph"]:
        s = load(os.path.join(OUT, f"predict-{held}-{model}", "summary.json"))
        ref = s.get("reference") if s else None
        cells.append(f"{ref['e_f']:.3f}, {100 * ref['peak_rel_error']:+.1f} %" if ref else "did not run to the end")
        b = s.get("band") if s else None
        if b:
            lo, hi = b["peak_95_n"]
            inside = b.get("reference_inside")
            band = f"{b['peak_n']:.1f} [{lo:.1f}, {hi:.1f}], " + (f"{100 * inside:.0f} %" if inside is not None else "—")
    print(f"| DCB-{held} | DCB-{others} | {cells[0]} | {cells[1]} | {band} |")
