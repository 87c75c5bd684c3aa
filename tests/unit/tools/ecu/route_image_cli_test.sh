#!/usr/bin/env bash
# The route image from the outside (firmware/estimator/route_image.hpp): `busrange route --image`
# writes it from a route CSV; busrange-ecu predicts from it exactly as from the CSV (the same
# output frames, bit for bit), and from the CSV written back from it; damage is refused at its
# byte with exit 3; the command line's misuses exit 2, an output over the input exit 4.
set -u
ecu=$1 busrange=$2 data=$3 route=$4 work=$5
fail() { echo "FAIL: $*"; exit 1; }
mkdir -p "$work" && cd "$work" || fail "no work folder $work"
zcat "$data/logs/drive_cbd_seed1.log.gz" | head -60000 > short.log

"$busrange" route --from "$route" --image -o r.brrt || fail "busrange route --image: exit $?"
points=$(grep -c '^[0-9]' "$route")
size=$(stat -c %s r.brrt)
[ "$size" -eq $((8 + 12 * points + 4)) ] || fail "image of $points points is $size B, expected $((8 + 12 * points + 4))"
[ "$(head -c 4 r.brrt)" = BRRT ] || fail "no BRRT magic"

"$ecu" --replay short.log --route "$route" --out csv.log >/dev/null || fail "busrange-ecu --route CSV: exit $?"
"$ecu" --replay short.log --route r.brrt --out image.log >/dev/null || fail "busrange-ecu --route IMAGE: exit $?"
"$ecu" --replay short.log --out none.log >/dev/null || fail "busrange-ecu without a route: exit $?"
cmp -s csv.log image.log || fail "the image predicts differently from its CSV: $(cmp csv.log image.log)"
# The route is used at all: without it Est_Route (18FF2580) says nothing valid.
cmp -s csv.log none.log && fail "the outputs with the route equal those without one"

"$busrange" route --from r.brrt -o back.csv || fail "busrange route --from IMAGE: exit $?"
"$ecu" --replay short.log --route back.csv --out back.log >/dev/null || fail "busrange-ecu --route back.csv: exit $?"
cmp -s csv.log back.log || fail "the CSV written back from the image predicts differently"

cp r.brrt torn.brrt && printf '\x00' | dd of=torn.brrt bs=1 seek=$((size - 1)) conv=notrunc status=none
"$ecu" --replay short.log --route torn.brrt --out torn.log 2>err.txt; code=$?
[ $code -eq 3 ] || fail "torn image: exit $code, expected 3"
grep -q "torn.brrt: byte $((size - 4)): CRC mismatch" err.txt || fail "torn image: $(cat err.txt)"
head -c 20 r.brrt > short.brrt
"$ecu" --replay short.log --route short.brrt 2>err.txt; code=$?
[ $code -eq 3 ] || fail "truncated image: exit $code, expected 3"
grep -q "short.brrt: byte 20: truncated" err.txt || fail "truncated image: $(cat err.txt)"

"$busrange" route --from "$route" --image -o - 2>err.txt; code=$?
[ $code -eq 2 ] || fail "--image to standard output: exit $code, expected 2"
"$busrange" route --from "$route" --cycle "$data/cycles/advisor/CYC_OCC.csv" -o x.csv 2>/dev/null; code=$?
[ $code -eq 2 ] || fail "--from with --cycle: exit $code, expected 2"
"$busrange" route -o x.csv 2>/dev/null; code=$?
[ $code -eq 2 ] || fail "neither --from nor --cycle: exit $code, expected 2"
cp r.brrt keep.brrt
"$busrange" route --from r.brrt --image -o r.brrt 2>err.txt; code=$?
[ $code -eq 4 ] || fail "output over the input: exit $code, expected 4"
cmp -s r.brrt keep.brrt || fail "the input was changed"
echo "route_image_cli: ok"
