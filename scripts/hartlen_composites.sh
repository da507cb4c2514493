#!/bin/sh
# The measurements of docs/composites.md on the three shared Hartlen records
# (../shared/data/real/hartlen_dcb): calibration of the isotropic and the orthotropic arm to
# each record's initial slope, then forward runs with one bilinear law on both arms (what the
# orthotropic arm changes at the same initial slope) and with a trilinear law.
# Usage: sh scripts/hartlen_composites.sh [czm-fit binary]   (writes results/composites/)
set -e
BIN=${1:-target/release/czm-fit}
R=../shared/data/real/hartlen_dcb
C=opening=Disp,load=Force,crack=CrackExt
OUT=results/composites
[ -d "$R" ] || { echo "skipped: $R is absent"; exit 0; }
mkdir -p $OUT/configs
for n in 01 06 09; do
  case $n in 01) a=37.64;; 06) a=41.53;; 09) a=41.25;; esac
  series=configs/hartlen_dcb$n.toml
  # the series config with the bilinear law of these measurements (the series configs carry the
  # fitted trilinear law and open to 31 mm since scripts/hartlen_fits.sh; these runs open to 20;
  # tau 29.17 MPa, the series configs' tau when they were measured)
  ortho=$OUT/configs/orthotropic_dcb$n.toml
  sed -e '/^law = /d' -e '/^tau_bridge_mpa/d' -e '/^g_bridge_n_per_mm/d' -e 's/^tau_mpa = .*/tau_mpa = 29.17/' \
    -e 's/^max_opening_mm = .*/max_opening_mm = 20.0/' -e 's/^steps = .*/steps = 400/' $series > $ortho
  iso=$OUT/configs/isotropic_dcb$n.toml
  sed "s/^crack_length_mm = .*/crack_length_mm = $a/" configs/hartlen_dcb06_isotropic.toml > $iso
  for kind in iso ortho; do
    eval cfg=\$$kind
    "$BIN" -q calibrate --exp $R/DCB-${n}_Toughness.csv --columns $C --config $cfg \
      --out $OUT/calibrate-$kind-DCB-$n > $OUT/calibrate-$kind-DCB-$n.txt
    # one bilinear law (the plateau G of the record, the config's τ and K₀) on the calibrated arm
    "$BIN" -q simulate --config $OUT/calibrate-$kind-DCB-$n/calibrated.toml --gic 1.0 \
      --reference $R/DCB-${n}_Toughness.csv --columns $C --skip-plausibility \
      --out $OUT/bilinear-$kind-DCB-$n > $OUT/bilinear-$kind-DCB-$n.txt 2>&1
  done
done
