# Faults, sourced by run_tests.sh (its ok/ko/run, $SD, $PY, $TMP): a disk
# that fills, a file-size limit, a folder that cannot be written, cut short
# and corrupted checkpoints and snapshots, a run killed while it writes.
# Each must end in a clear message and an exit status, never a signal, with
# what was already written still readable (docs/errors.md, "Faults").

echo "== faults: full disk, unwritable folders, damaged files, kills"
F=$TMP/faults
mkdir -p "$F"
H2="cases/hydrostatic2d.json --threads 1 --quiet"

# fault_run NAME DIR WANT_RC TEXT: the run just made into DIR (its exit
# status in $frc, stderr in DIR.err) exited WANT_RC, said TEXT, and left a
# summary that is not "done" and snapshots that read back whole.
fault_run() {
  if [ "$frc" -ne "$3" ]; then ko "$1" "exit $frc, wanted $3: $(cat "$2.err")"
  elif ! grep -qF -- "$4" "$2.err"; then ko "$1" "message: $(cat "$2.err") (wanted: $4)"
  elif ! grep -q '"status":.*"failed"' "$2/summary.json"; then ko "$1" "summary: $(grep status "$2/summary.json")"
  elif [ -f "$2/particles.xdmf" ] && ! out=$("$PY" tests/check_output.py xdmf "$2"); then ko "$1" "snapshots: $out"
  else ok "$1"; fi
}

# A real full disk: a 1 MiB tmpfs (needs the right to mount: root, as CI
# has; said as skipped otherwise).  hydrostatic2d's snapshots take 0.17 MB
# each, so the fifth finds no room.
if mkdir -p "$F/disk" && mount -t tmpfs -o size=1m tmpfs "$F/disk" 2>/dev/null; then
  # shellcheck disable=SC2086
  "$SD" run $H2 --set time.end=5 --out "$F/disk/run" 2>"$F/disk.err"; frc=$?
  cp "$F/disk.err" "$F/disk/run.err" 2>/dev/null
  fault_run "faults: full disk: exit 1, the snapshots before it readable" "$F/disk/run" 1 "No space left on device"
  umount "$F/disk"
  # A folder on a read-only file system.
  mount -t tmpfs -o size=1m tmpfs "$F/disk" && mkdir "$F/disk/ro" && mount -o remount,ro "$F/disk"
  # shellcheck disable=SC2086
  err=$("$SD" run $H2 --set time.end=0.05 --out "$F/disk/ro" 2>&1); frc=$?
  [ $frc -eq 1 ] && printf '%s' "$err" | grep -qF "Read-only file system" &&
    ok "faults: read-only folder: exit 1 naming it" || ko "faults: read-only folder: exit 1 naming it" "$frc $err"
  umount "$F/disk"
else
  echo "SKIP faults: full disk and read-only folder (cannot mount a tmpfs here: needs root)"
fi

# A file-size limit (no root needed): the HDF5 write that would cross it
# is refused before it starts (SIGXFSZ ignored, so the kernel says EFBIG).
# shellcheck disable=SC2086
sh -c "trap '' XFSZ; ulimit -f 600; exec '$SD' run $H2 --set time.end=5 --out '$F/fsize'" 2>"$F/fsize.err"; frc=$?
fault_run "faults: file-size limit on the snapshots: exit 1, earlier ones readable" "$F/fsize" 1 "File too large"
# ... and on the checkpoint (200 KB; no snapshots): no checkpoint.h5, no
# temporary left, and the summary says failed, not stopped.
# shellcheck disable=SC2086
sh -c "trap '' XFSZ; ulimit -f 400; exec '$SD' run $H2 --set time.end=0.2 --set 'pipeline.output[out.hdf5]=null' --max-steps 5 --out '$F/cksize'" 2>"$F/cksize.err"; frc=$?
fault_run "faults: file-size limit on the checkpoint: exit 1" "$F/cksize" 1 "writing the checkpoint failed"
run "faults: ... no checkpoint and no temporary left" sh -c "! ls '$F/cksize' | grep -q checkpoint"

# An --out that cannot be a folder.
: >"$F/afile"
# shellcheck disable=SC2086
err=$("$SD" run $H2 --out "$F/afile/run" 2>&1); frc=$?
[ $frc -eq 1 ] && printf '%s' "$err" | grep -qF "Not a directory" &&
  ok "faults: --out under a file: exit 1 naming it" || ko "faults: --out under a file: exit 1 naming it" "$frc $err"

# Damaged checkpoints: cut short (three lengths) or with 8 bytes of a field
# overwritten (caught by its checksum): exit 2, nothing run.
# shellcheck disable=SC2086
"$SD" run $H2 --set time.end=0.2 --max-steps 50 --out "$F/ck" 2>/dev/null
sz=$(wc -c <"$F/ck/checkpoint.h5")
for part in 2 5 9; do
  cp "$F/ck/checkpoint.h5" "$F/cut.h5"
  truncate -s $((sz * part / 10)) "$F/cut.h5"
  err=$("$SD" run --restart "$F/cut.h5" --out "$F/cut" --quiet 2>&1); frc=$?
  [ $frc -eq 2 ] && printf '%s' "$err" | grep -qF "cut short" && [ ! -e "$F/cut" ] &&
    ok "faults: checkpoint cut to $part/10: exit 2" || ko "faults: checkpoint cut to $part/10: exit 2" "$frc $err"
done
cp -r "$F/ck" "$F/bad"
"$PY" tests/check_output.py corrupt "$F/bad/checkpoint.h5" >/dev/null
err=$("$SD" run --restart "$F/bad/checkpoint.h5" --out "$F/bad" --quiet 2>&1); frc=$?
[ $frc -eq 2 ] && printf '%s' "$err" | grep -qF "bytes do not match its checksum" &&
  ok "faults: corrupted checkpoint data: exit 2 (checksum)" || ko "faults: corrupted checkpoint data: exit 2 (checksum)" "$frc $err"
# A checkpoint without the header (an earlier sphdem's: the same HDF5 file
# without its user block) is refused, since libhdf5 would parse it unchecked.
dd if="$F/ck/checkpoint.h5" of="$F/old.h5" bs=512 skip=1 2>/dev/null
err=$("$SD" run --restart "$F/old.h5" --out "$F/old" --quiet 2>&1); frc=$?
[ $frc -eq 2 ] && printf '%s' "$err" | grep -qF "written by an earlier sphdem, without the checksum header" &&
  ok "faults: a checkpoint without the header: exit 2" || ko "faults: a checkpoint without the header: exit 2" "$frc $err"
# A cut-short snapshot file: restart says how to go on; moved aside, a
# new series starts and the run ends.
cp -r "$F/ck" "$F/snap"
truncate -s 30000 "$F/snap/particles.h5"
err=$("$SD" run --restart "$F/snap/checkpoint.h5" --out "$F/snap" --quiet 2>&1); frc=$?
[ $frc -eq 1 ] && printf '%s' "$err" | grep -qF "move it aside and the run starts a new series" &&
  ok "faults: cut-short particles.h5 on restart: exit 1 saying what to do" || ko "faults: cut-short particles.h5 on restart: exit 1 saying what to do" "$frc $err"
mv "$F/snap/particles.h5" "$F/snap/particles.damaged.h5"
run "faults: ... moved aside, the restart ends done" sh -c "'$SD' run --restart '$F/snap/checkpoint.h5' --out '$F/snap' --quiet && '$PY' tests/check_output.py xdmf '$F/snap'"

# Killed (SIGKILL, no handler) at three moments of a run writing a snapshot
# every step and a checkpoint every 0.05 s: the snapshots read back and the
# run continues from its checkpoint to the end.  The writers close their
# files after each write and replace checkpoints and indexes by rename.
# The moments count from its first checkpoint, so a slow start (a loaded
# machine) does not leave nothing to continue from.
for at in 0.2 0.6 1.1; do
  d=$F/kill$at
  # shellcheck disable=SC2086
  "$SD" run $H2 --set time.end=0.5 --set 'pipeline.output[out.hdf5].every=0.002' --checkpoint-every 0.05 --out "$d" 2>/dev/null &
  kpid=$!
  w=0
  while [ ! -f "$d/checkpoint.h5" ] && [ $w -lt 200 ]; do sleep 0.1; w=$((w + 1)); done
  sleep "$at"
  kill -KILL $kpid 2>/dev/null
  wait $kpid 2>/dev/null
  if [ ! -f "$d/checkpoint.h5" ]; then ko "faults: killed $at s after its first checkpoint" "no checkpoint written by then"
  elif ! out=$("$PY" tests/check_output.py xdmf "$d"); then ko "faults: killed $at s after its first checkpoint" "snapshots: $out"
  elif ! out=$("$SD" run --restart "$d/checkpoint.h5" --out "$d" --quiet 2>&1); then ko "faults: killed $at s after its first checkpoint" "restart: $out"
  else ok "faults: killed $at s after its first checkpoint: snapshots readable, restarted to the end"; fi
done
