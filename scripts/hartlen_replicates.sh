#!/bin/sh
# Prediction intervals for another specimen of the Hartlen series (docs/composites.md, step 5):
# the joint law's prediction on each series config with a band that holds the scatter of the
# per-record fits (`simulate --band --replicates`: each run with its own law and its own
# calibrated arm modulus, Student's t at their degrees of freedom), on the SSPH model and on
# the beam model the laws were fitted with (-beam):
#   results/hartlen_joint/replicates-NN[-beam]/   the law of the other two records predicting
#                                                 DCB-NN, the band from their two per-record fits
#                                                 (out of sample)
#   results/hartlen_joint/series-band-NN[-beam]/  the law of all three on DCB-NN's config, the band
#                                                 from the three per-record fits (the interval a
#                                                 fourth specimen of the series is given; DCB-NN is
#                                                 one of them)
# Needs the fits of scripts/hartlen_fits.sh and scripts/hartlen_joint.sh.
# Usage: [MODELS="ssph beam"] sh scripts/hartlen_replicates.sh [czm-fit binary]
# (the beam model in a minute; the SSPH model in about 7 min on 2 cores, docs/composites.md)
set -e
BIN=${1:-target/release/czm-fit}
R=../shared/data/real/hartlen_dcb
C=opening=Disp,load=Force,crack=CrackExt
OUT=results/hartlen_joint
FITS=results/hartlen_fits
[ -d "$R" ] || { echo "skipped: $R is absent"; exit 0; }
config() { echo configs/hartlen_dcb$1.toml; }
rec() { echo $R/DCB-$1_Toughness.csv; }
fit() { echo $FITS/fit-beam-DCB-$1/fit.json; }
log() { echo "$(date -u +%T) $*"; }
predict() { # out config law record replicates...
  out=$1 cfg=$2 law=$3 record=$4; shift 4
  for model in ${MODELS:-ssph beam}; do
    suffix=""
    [ $model = beam ] && suffix=-beam
    log "$out$suffix"
    "$BIN" -q simulate --model $model --config "$cfg" --params "$law" --reference "$(rec "$record")" \
      --columns $C --skip-plausibility --band --replicates "$@" --out "$out$suffix" > "$out$suffix.txt" 2>&1 \
      || log "$out$suffix failed: $out$suffix.txt"
  done
}
for held in 01 06 09; do
  set -- 01 06 09
  others=""
  for n in "$@"; do [ "$n" = "$held" ] || others="$others $(fit $n)"; done
  # shellcheck disable=SC2086
  predict $OUT/replicates-$held "$(config $held)" $OUT/without-$held/fit.json $held $others
  predict $OUT/series-band-$held "$(config $held)" results/hartlen_dcb-joint/fit.json $held \
    "$(fit 01)" "$(fit 06)" "$(fit 09)"
done
