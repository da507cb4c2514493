#!/usr/bin/env python3
"""Synthetic mode II record for `czm-fit fit-mode2` (standard library only).

Reads the curve.csv of `czm-fit simulate --config configs/mode2_a80.toml` (the paper's
τ_II = 40 MPa, K₀_II = 1105 N/mm³, G_IIc = 1.897 N/mm), keeps the rising branch up to the
peak, resamples it at N equally spaced δ₁ and multiplies the load by 1 + 0.015·n with n
standard normal (fixed seed). It is made by czm-fit's own model, so a fit to it checks the
identification (recovery of a known τ_II under noise), not the model against the world.

usage: scripts/make_mode2_experiment.py CURVE.csv OUT.csv
"""
import csv
import random
import sys

N, NOISE, SEED = 120, 0.015, 2014


def main(src, dst):
    rows = list(csv.DictReader(open(src)))
    pts = [(float(r["delta1_mm"]), float(r["load1_N"])) for r in rows]
    peak = max(range(len(pts)), key=lambda k: pts[k][1])
    rising = pts[: peak + 1]
    end = rising[-1][0]
    rng = random.Random(SEED)
    out = []
    j = 0
    for i in range(1, N + 1):
        d = end * i / N
        while rising[j + 1][0] < d:
            j += 1
        (d0, f0), (d1, f1) = rising[j], rising[j + 1]
        f = f0 + (d - d0) / (d1 - d0) * (f1 - f0)
        out.append((d, f * (1.0 + NOISE * rng.gauss(0.0, 1.0))))
    with open(dst, "w") as fh:
        fh.write(
            "# synthetic mode II record (czm-fit's own SSPH model, configs/mode2_a80.toml, "
            f"tau_II 40, K0_II 1105, G_IIc 1.897; rising branch to the peak, {N} points, "
            f"{100 * NOISE:.1f} % Gaussian load noise, seed {SEED}); made by scripts/make_mode2_experiment.py\n"
        )
        fh.write("delta1_mm,delta2_mm,load1_N,load2_N\n")
        for d, f in out:
            fh.write(f"{d:.6e},{-d:.6e},{f:.6e},{-f:.6e}\n")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
