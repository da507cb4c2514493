"""Tables of scripts/hartlen_fits.sh: the fits, their SSPH checks, the predictions out of
sample and the series-modulus study, from the fit.json and summary.json files it wrote.

Usage: python3 scripts/hartlen_fits_table.py results/hartlen_fits (or results/hartlen_bridging)
Writes fits.csv, predictions.csv, modulus.csv there and prints them as Markdown tables.
"""
import glob
import json
import os
import re
import sys

RECORDS = ("01", "06", "09")


def load(path):
    with open(path) as f:
        return json.load(f)


def reference(summary_path):
    s = load(summary_path)
    ref = s["reference"]
    r = ref.get("r_curve") or {}
    rec, sim = r.get("record", {}), r.get("simulated", {})
    return {
        "peak_rel_error": ref["peak_rel_error"],
        "e_f": ref["e_f"],
        "g_plateau_record": rec.get("plateau_g_n_per_mm"),
        "g_plateau_simulated": sim.get("plateau_g_n_per_mm"),
        "rise_record_mm": rec.get("plateau_start_extension_mm"),
        "rise_simulated_mm": sim.get("plateau_start_extension_mm"),
        "seconds": s["seconds_setup"] + s["seconds_run"],
    }


NAMES = ("tau_tip", "g_tip", "tau_bridge", "g_bridge")


def interval(result, name):
    """The 95 % profile interval of a fitted parameter as "lo..hi" (a side left empty where the
    data do not bound it), "fixed" for a parameter the fit did not fit."""
    u = (result.get("uncertainty") or {}).get(name)
    if not u or "profile_95" not in u:
        return "fixed" if name not in result["refined"]["parameters"] else ""
    lo, hi = u["profile_95"]
    show = lambda v: "" if v is None else f"{v:.4g}"
    return f"{show(lo)}..{show(hi)}"


def write(out, name, header, rows):
    if not rows:  # a study the script did not run (scripts/hartlen_bridging.sh: the fits only)
        return
    with open(os.path.join(out, name), "w") as f:
        f.write(",".join(header) + "\n")
        for r in rows:
            f.write(",".join(fmt(v) for v in r) + "\n")
    print(f"\n{name}\n")
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for r in rows:
        print("| " + " | ".join(fmt(v) for v in r) + " |")


def fmt(v):
    if isinstance(v, float):
        return f"{v:.4g}"
    return "" if v is None else str(v)


def main(out):
    fits = []
    for n, tag in [(n, n) for n in RECORDS] + [("09", "09-fixedG")]:
        path = os.path.join(out, f"fit-beam-DCB-{tag}", "fit.json")
        if not os.path.exists(path):
            continue
        d = load(path)
        if "result" not in d:  # a fit that stopped at its design (design.csv keeps its runs)
            continue
        res = d["result"]
        # every parameter of the law, the fixed ones included
        p = {**d["fitted_law"]["parameters"], **res["refined"]["parameters"]}
        own = os.path.join(out, f"ssph-fit{tag}-on-DCB-{n}", "summary.json")
        ssph = reference(own) if os.path.exists(own) else {}
        fits.append([
            f"DCB-{tag}", d["inputs"]["adherend_modulus_mpa"], p["tau_tip"], p["g_tip"], p["tau_bridge"],
            p["g_bridge"], p["g_tip"] + p["g_bridge"], res["refined"]["e_f"], res["refined"]["e_p"],
            res["forward_runs"], res["seconds"], res["extrapolated"], ssph.get("e_f"),
            ssph.get("peak_rel_error"),
        ] + [interval(res, name) for name in NAMES])
    write(out, "fits.csv", [
        "record", "beam_E1_MPa", "tau_tip", "g_tip", "tau_bridge", "g_bridge", "g_total", "beam_E_f",
        "beam_peak_rel_error", "runs", "seconds", "extrapolated", "ssph_E_f", "ssph_peak_rel_error",
    ] + [f"{name}_95" for name in NAMES], fits)
    preds = []
    for f in RECORDS:
        for n in RECORDS:
            path = os.path.join(out, f"predict-fit{f}-on-DCB-{n}", "summary.json")
            if os.path.exists(path):
                r = reference(path)
                preds.append([f"DCB-{f}", f"DCB-{n}", "held out" if f != n else "own", r["e_f"],
                              r["peak_rel_error"], r["g_plateau_record"], r["g_plateau_simulated"],
                              r["rise_record_mm"], r["rise_simulated_mm"], r["seconds"]])
    write(out, "predictions.csv", [
        "fitted_on", "predicted", "kind", "E_f", "peak_rel_error", "G_plateau_record",
        "G_plateau_simulated", "rise_record_mm", "rise_simulated_mm", "seconds",
    ], preds)
    study = {}
    for path in glob.glob(os.path.join(out, "modulus-e*-DCB-*", "summary.json")):
        m = re.search(r"modulus-e(\d+)-DCB-(\d+)", path)
        study.setdefault(int(m.group(1)), {})[m.group(2)] = reference(path)
    rows = []
    for e1 in sorted(study):
        r = study[e1]
        if len(r) != len(RECORDS):
            continue
        e_f = [r[n]["e_f"] for n in RECORDS]
        peak = [r[n]["peak_rel_error"] for n in RECORDS]
        rows.append([e1] + e_f + [sum(e_f) / len(e_f), max(e_f)] + peak)
    write(out, "modulus.csv", ["E1_MPa"] + [f"E_f_DCB-{n}" for n in RECORDS] + ["E_f_mean", "E_f_max"]
          + [f"peak_DCB-{n}" for n in RECORDS], rows)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "results/hartlen_fits")
