#!/bin/sh
# Per-record trilinear fits of the three shared Hartlen records (../shared/data/real/hartlen_dcb),
# their check on the product's SSPH model, the predictions of each fit on the other two records
# from the series configs (only a0 differs), and the series-modulus study of docs/composites.md
# ("Worked example", steps 2-4).
# Usage: sh scripts/hartlen_fits.sh [czm-fit binary]   (writes results/hartlen_fits/)
# About 16 min on 2 cores with a cold run cache (four beam fits of 0.2-1 min, 22 SSPH runs of
# 20-80 s); with the persistent run cache warm the fits are read back in seconds.
set -e
BIN=${1:-target/release/czm-fit}
R=../shared/data/real/hartlen_dcb
C=opening=Disp,load=Force,crack=CrackExt
OUT=results/hartlen_fits
[ -d "$R" ] || { echo "skipped: $R is absent"; exit 0; }
mkdir -p $OUT/configs
config() { echo configs/hartlen_dcb$1.toml; }
rec() { echo $R/DCB-$1_Toughness.csv; }
log() { echo "$(date -u +%T) $*"; }

for n in 01 06 09; do
  # G along the crack: initiation (first growth, 5 %/Max) and plateau, the toe compensated as
  # the series configs' [record] does it
  "$BIN" -q reduce --exp "$(rec $n)" --columns $C --toe steepest --config configs/hartlen_dcb_specimen.toml \
    --out $OUT/reduce-DCB-$n > $OUT/reduce-DCB-$n.txt
  # the product's model calibrated to the record's initial slope (E1, E2, G12 scaled together)
  "$BIN" -q calibrate --exp "$(rec $n)" --columns $C --config "$(config $n)" \
    --out $OUT/calibrate-DCB-$n > $OUT/calibrate-DCB-$n.txt
done

# Trilinear fits on the beam model, the modulus calibrated to each record's initial slope
# (beam), three factors (g_tip, tau_bridge, g_bridge; k0 = 1e4 and tau_tip = 35 MPa fixed, as in
# the joint fits of scripts/hartlen_joint.sh; with tau_tip a fourth factor the fits land at
# 17-21 MPa with E_f 0.024-0.040, docs/composites.md), lambda 0.5, the same ranges for every
# record, on the series configs (each record's toe compensated by the steepest line, their
# [record] table), each record whole.
fit() {
  n=$1; exp=$2; cfg=$3; shift 3
  log "fit DCB-$n"
  "$BIN" -q --exp "$exp" --columns $C --config "$cfg" --model beam --calibrate modulus \
    --skip-plausibility --out $OUT/fit-beam-DCB-$n "$@" > $OUT/fit-beam-DCB-$n.txt 2>&1
}
FACTORS="--design face-centred --fix tau_tip=35 --factor g_tip=0.25,0.6 \
  --factor tau_bridge=0.3,1.4,log --factor g_bridge=0.4,0.8"
for n in 01 06 09; do
  # shellcheck disable=SC2086
  fit $n "$(rec $n)" "$(config $n)" $FACTORS
done
# DCB-09 with both G's read off the record (G1 = 5 %/Max initiation 0.376, G1 + G2 = plateau
# 0.907, both with the steepest toe line), tau_tip and tau_bridge fitted
sed -e 's/^g_ic_n_per_mm = .*/g_ic_n_per_mm = 0.376/' -e 's/^g_bridge_n_per_mm = .*/g_bridge_n_per_mm = 0.531/' \
  "$(config 09)" > $OUT/configs/fit_dcb09_fixedG.toml
fit 09-fixedG "$(rec 09)" $OUT/configs/fit_dcb09_fixedG.toml --factor tau_tip=4,40,log --factor tau_bridge=0.3,1.5,log

simulate() { # out config params record
  "$BIN" -q simulate --config "$2" --params "$3" --reference "$(rec $4)" --columns $C --skip-plausibility \
    --out "$1" > "$1.txt" 2>&1
}
for f in 01 06 09; do
  # each fit on the SSPH model of its own record (calibrated to the record's initial slope)
  log "SSPH check of fit DCB-$f"
  simulate $OUT/ssph-fit$f-on-DCB-$f $OUT/calibrate-DCB-$f/calibrated.toml $OUT/fit-beam-DCB-$f/fit.json $f ||
    log "the SSPH model did not run the law of DCB-$f: $OUT/ssph-fit$f-on-DCB-$f.txt"
  if [ $f = 09 ]; then # fit.json lists only the fitted factors: the fixed G's come from the config
    sed -e 's/^g_ic_n_per_mm = .*/g_ic_n_per_mm = 0.376/' -e 's/^g_bridge_n_per_mm = .*/g_bridge_n_per_mm = 0.531/' \
      $OUT/calibrate-DCB-09/calibrated.toml > $OUT/configs/ssph_dcb09_fixedG.toml
    simulate $OUT/ssph-fit09-fixedG-on-DCB-09 $OUT/configs/ssph_dcb09_fixedG.toml $OUT/fit-beam-DCB-09-fixedG/fit.json 09
  fi
  # out of sample: the fit of DCB-f predicts every record from the series configs
  for n in 01 06 09; do
    log "prediction of DCB-$n by fit DCB-$f"
    simulate $OUT/predict-fit$f-on-DCB-$n "$(config $n)" $OUT/fit-beam-DCB-$f/fit.json $n ||
      log "the SSPH model did not run the law of DCB-$f on DCB-$n"
  done
done

# The series modulus: the fit of DCB-06 on the three records at E1 from each record's SSPH
# calibration to its steepest toe line (DCB-06's, 41741, is the configs'), E2 and G12 scaled
# with E1 (the nominal anisotropy). The C^(1/3)-against-a modulus of the crack growth,
# 36.8-40.2 GPa (mean 38 720), lies near DCB-01's.
for e1 in 38548 41741 44134; do
  for n in 01 06 09; do
    cfg=$OUT/configs/dcb$n-e$e1.toml
    awk -v e1=$e1 -F' = ' '
      $1 == "e1_mpa" { e = $2 + 0 }
      { lines[NR] = $0; keys[NR] = $1; vals[NR] = $2 }
      END {
        s = e1 / e
        for (i = 1; i <= NR; i++) {
          if (keys[i] == "e1_mpa" || keys[i] == "e2_mpa" || keys[i] == "g12_mpa")
            printf "%s = %.1f\n", keys[i], vals[i] * s
          else print lines[i]
        }
      }' "$(config $n)" > $cfg
    log "E1 $e1 on DCB-$n"
    simulate $OUT/modulus-e$e1-DCB-$n $cfg $OUT/fit-beam-DCB-06/fit.json $n
  done
done
python3 scripts/hartlen_fits_table.py $OUT
