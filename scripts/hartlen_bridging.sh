#!/bin/sh
# The power-law bridging part (cohesive.bridge_exponent, docs/composites.md) on the three shared
# Hartlen records (../shared/data/real/hartlen_dcb): the series configs with the exponent n set,
# every other line as shipped (their linear bridging part's law is only the fits' start).
#   results/hartlen_bridging/configs/      the series configs with bridge_exponent = $N
#   results/hartlen_bridging/fit-beam-DCB-NN/        per-record fits at n = $N, as scripts/hartlen_fits.sh
#   results/hartlen_bridging/ssph-fitNN-on-DCB-NN/   each on the SSPH model calibrated to its record
#   results/hartlen_bridging/exponent-DCB-01/        DCB-01 with n a fourth factor (1-5, log)
#   results/hartlen_bridging/joint/, without-NN/     the joint law of the three and of each two, and
#   results/hartlen_bridging/predict-NN-beam/, -ssph/ each two's law on the held-out record's config:
#                                                    scripts/hartlen_joint.sh on these configs
# Usage: sh scripts/hartlen_bridging.sh [czm-fit binary] [n]   (n = 4 by default)
# About 35 min on 2 cores with a cold run cache: the SSPH runs of the power law take 2.5-3.5 min
# each (the long bridging tail keeps more points softening), the beam fits 1-4 min.
set -e
BIN=${1:-target/release/czm-fit}
N=${2:-4.0}
R=../shared/data/real/hartlen_dcb
C=opening=Disp,load=Force,crack=CrackExt
OUT=results/hartlen_bridging
[ -d "$R" ] || { echo "skipped: $R is absent"; exit 0; }
mkdir -p $OUT/configs
rec() { echo $R/DCB-$1_Toughness.csv; }
log() { echo "$(date -u +%T) $*"; }
# the names of the shipped series configs (scripts/hartlen_joint.sh finds them by them)
config() { echo $OUT/configs/hartlen_dcb$1.toml; }
for n in 01 06 09; do
  sed "s/^g_bridge_n_per_mm = .*/&\nbridge_exponent = $N/" "configs/$(basename "$(config $n)")" > "$(config $n)"
done
# the factors of scripts/hartlen_fits.sh (tau_tip 35 MPa and K0 fixed)
PER_RECORD="--design face-centred --fix tau_tip=35 --factor g_tip=0.25,0.6 \
  --factor tau_bridge=0.3,1.4,log --factor g_bridge=0.4,0.8"
fit() { # out, record, extra arguments (the modulus calibrated to the record's initial slope)
  out=$1; n=$2; shift 2
  log "fit DCB-$n -> $out"
  # shellcheck disable=SC2086
  "$BIN" -q --exp "$(rec $n)" --columns $C --config "$(config $n)" --model beam --calibrate modulus \
    --skip-plausibility --out "$out" "$@" > "$out.txt" 2>&1
}
simulate() { # out config params record [options]
  out=$1; cfg=$2; params=$3; n=$4; shift 4
  "$BIN" -q simulate --config "$cfg" --params "$params" --reference "$(rec $n)" --columns $C \
    --skip-plausibility --out "$out" "$@" > "$out.txt" 2>&1 || log "the run of $out failed: $out.txt"
}
for n in 01 06 09; do
  # shellcheck disable=SC2086
  fit $OUT/fit-beam-DCB-$n $n $PER_RECORD
  # the fitted law on the SSPH model calibrated to the same line: calibrated.toml of the fit's
  # modulus is written by `calibrate`
  "$BIN" -q calibrate --exp "$(rec $n)" --columns $C --config "$(config $n)" --out $OUT/calibrate-DCB-$n \
    > $OUT/calibrate-DCB-$n.txt
  log "SSPH check of fit DCB-$n"
  simulate $OUT/ssph-fit$n-on-DCB-$n $OUT/calibrate-DCB-$n/calibrated.toml $OUT/fit-beam-DCB-$n/fit.json $n
done
# the exponent as a fourth factor on the record the linear part fits worst: the records bound it
# from below only (its profile), which is why the configs fix it
# shellcheck disable=SC2086
fit $OUT/exponent-DCB-01 01 $PER_RECORD --factor bridge_exponent=1,5,log
# the joint law of the three and of each two, and each two's prediction of the third, on these
# configs (the SSPH predictions without a band: three runs each of 2.5-3.5 min)
CONFIGS=$OUT/configs OUT=$OUT JOINT_OUT=$OUT/joint BAND="" sh scripts/hartlen_joint.sh "$BIN"
python3 scripts/hartlen_fits_table.py $OUT > $OUT/fits.md
cat $OUT/fits.md
