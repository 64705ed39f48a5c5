#!/bin/sh
# The fluid section's archive (tools/validate_lib.sh): a KEEP run, once done,
# leaves its summary, log, probes and case hash in the archive; its leak count
# (outside) is kept beside them; a fresh out folder under REUSE=1 then reads
# both from there and runs nothing; a run without KEEP, or of a changed case
# file, runs again.  check_fluid_archive.sh SPHDEM TMP (from the repository root).
set -eu
SD=$1
PY=${PY:-/usr/bin/python3}
OUT=$2/out
FLUID_ARCHIVE=$2/archive
. tools/validate_lib.sh
fail() {
  echo "check_fluid_archive: $*" >&2
  exit 1
}
name=hydrostatic2d_dp0.05
kept=$FLUID_ARCHIVE/$name

REUSE=0
d=$(KEEP=1 run hydrostatic2d 0.05 --set time.end=0.02)
[ "$d" = "$OUT/$name" ] || fail "first run in $d"
for f in summary.json log.txt case.sha256; do [ -f "$kept/$f" ] || fail "archive lacks $f"; done
[ ! -f "$kept/particles.h5" ] || fail "snapshots archived"
n=$(outside "$d" 0.4,0,0.6)
case $n in "" | -) fail "no leak count from the run ($n)" ;; esac
{ [ -f "$kept/measured.json" ] && [ "$(outside "$kept" 0.4,0,0.6)" = "$n" ]; } ||
  fail "leak count not kept beside the archived run"

# A fresh out folder: REUSE=1 reads the archive and runs nothing.
rm -rf "$OUT"
REUSE=1
d=$(KEEP=1 run hydrostatic2d 0.05 --set time.end=0.02)
[ "$d" = "$kept" ] || fail "REUSE=1 did not read the archive ($d)"
[ ! -e "$OUT/$name" ] || fail "ran although archived"
[ "$(outside "$d" 0.4,0,0.6)" = "$n" ] || fail "leak count not read back"
[ "$(wall "$d")" != "" ] || fail "no wall time from the archived summary"

# Without KEEP the archive is not consulted; a changed case's hash runs again.
d=$(run hydrostatic2d 0.05 --set time.end=0.02)
{ [ "$d" = "$OUT/$name" ] && [ -f "$d/particles.h5" ]; } || fail "run without KEEP did not run ($d)"
rm -rf "$OUT"
echo 0000 >"$kept/case.sha256"
d=$(KEEP=1 run hydrostatic2d 0.05 --set time.end=0.02)
[ "$d" = "$OUT/$name" ] || fail "a changed case file read the archive ($d)"
[ "$($PY tools/runs.py find "$FLUID_ARCHIVE" "$name" cases/hydrostatic2d.json)" = "$kept" ] ||
  fail "the rerun was not archived again"
echo "fluid archive ok"
