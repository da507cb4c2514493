#!/bin/sh
# Joint trilinear fits of the shared Hartlen records (../shared/data/real/hartlen_dcb) at the
# series modulus of the configs, each record's toe compensated by the steepest line (the
# configs' [record] table) (no per-record calibration: a law belongs to the modulus it is
# fitted at, docs/composites.md), and the predictions out of sample:
#   results/hartlen_dcb-joint/         one law fitted to DCB-01, DCB-06 and DCB-09 (shipped,
#                                      usable as --params with any Hartlen config)
#   results/hartlen_joint/without-NN/  the law fitted jointly to the two other records
#   results/hartlen_joint/predict-NN-beam/, -ssph/  that law on DCB-NN's series config, on the beam
#                                      model of the fits and on the SSPH model, against the record
# Usage: sh scripts/hartlen_joint.sh [czm-fit binary]
# Environment (scripts/hartlen_bridging.sh runs it on other configs): CONFIGS (the folder of the
# series configs, default configs), OUT (default results/hartlen_joint), JOINT_OUT (the law of the
# three, default results/hartlen_dcb-joint), BAND (the SSPH predictions' band options; empty: none)
set -e
BIN=${1:-target/release/czm-fit}
R=../shared/data/real/hartlen_dcb
C=opening=Disp,load=Force,crack=CrackExt
CONFIGS=${CONFIGS:-configs}
OUT=${OUT:-results/hartlen_joint}
JOINT_OUT=${JOINT_OUT:-results/hartlen_dcb-joint}
# the law's covariance and the series modulus' spread (the three calibrations 38548 / 41741 /
# 44134 MPa: standard deviation 6.8 %)
BAND=${BAND-"--band --modulus-sd 0.068"}
[ -d "$R" ] || { echo "skipped: $R is absent"; exit 0; }
mkdir -p $OUT
config() { echo $CONFIGS/hartlen_dcb$1.toml; }
rec() { echo $R/DCB-$1_Toughness.csv; }
log() { echo "$(date -u +%T) $*"; }
# three factors: the tip part's toughness g_tip and the bridging part (tau_bridge, g_bridge) of
# the trilinear law; K0 = 1e4 N/mm3 of the configs fixed (the modulus sets the initial slope) and
# tau_tip fixed at 35 MPa. The records are read as the configs' [record] says: their toe
# compensated by the steepest line. With tau_tip a fourth factor the three records together
# bound it ([10.7, 23.1] MPa at 16.3), but DCB-06 + DCB-09 alone do not (79.5 MPa, >= 31 MPa, a
# law the SSPH model does not run), and the fits lose nothing at 35 MPa (docs/composites.md)
FACTORS="--design face-centred --fix tau_tip=35 --factor g_tip=0.3,0.55 \
  --factor tau_bridge=0.4,1.6,log --factor g_bridge=0.4,0.75"
joint() { # out, records...
  out=$1; shift
  args=""
  for n in "$@"; do args="$args --exp $(rec $n) --config $(config $n)"; done
  log "joint fit of DCB $* -> $out"
  # shellcheck disable=SC2086
  "$BIN" -q $args --columns $C --model beam --skip-plausibility --lambda 0.5 $FACTORS --out "$out" \
    > "$out.txt" 2>&1 || { log "fit $out failed: $out.txt"; return 1; }
}
joint $JOINT_OUT 01 06 09
for held in 01 06 09; do
  set -- 01 06 09
  others=""
  for n in "$@"; do [ "$n" = "$held" ] || others="$others $n"; done
  # shellcheck disable=SC2086
  joint $OUT/without-$held $others
  # the prediction on the model the law was fitted with (beam), and on the SSPH model, which
  # may not converge for the strong, brittle tip parts these fits reach (docs/composites.md)
  log "prediction of DCB-$held"
  for model in beam ssph; do
    # on the SSPH model with its 95 % band
    band=""
    [ $model = ssph ] && band="$BAND"
    # shellcheck disable=SC2086
    "$BIN" -q simulate --model $model --config "$(config $held)" --params $OUT/without-$held/fit.json \
      --reference "$(rec $held)" --columns $C --skip-plausibility $band --out $OUT/predict-$held-$model \
      > $OUT/predict-$held-$model.txt 2>&1 || log "the $model prediction of DCB-$held failed: $OUT/predict-$held-$model.txt"
  done
done
python3 scripts/hartlen_joint_table.py $OUT $JOINT_OUT/fit.json > $OUT/predictions.md
cat $OUT/predictions.md
