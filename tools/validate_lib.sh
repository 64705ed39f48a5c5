# Helpers of tools/validate.sh's fluid section (sourced; the caller sets PY,
# SD, OUT and REUSE; tests/check_fluid_archive.sh exercises the archive).

# The fluid section's runs whose figures come from probes.csv and the summary
# (KEEP=1 in run's environment) keep those, their log and their case's hash in
# FLUID_ARCHIVE once done; under REUSE=1 a run out/ lacks is read from there
# while its case file is unchanged (tools/runs.py find), so that a fresh
# checkout does not run SPHERIC Test 2 at dp 0.02 m (hours) again.
FLUID_ARCHIVE=${FLUID_ARCHIVE:-docs/runs/fluid}
# run CASE DP [extra --set...]: run into $OUT/<case>_dp<dp>$TAG (TAG: a
# variant's suffix, empty by default), print the dir
run() {
  c=$1 dp=$2
  shift 2
  name="${c}_dp$dp${TAG:-}"
  dir="$OUT/$name"
  cf=$($PY tools/runs.py case "$c") # the case as the page validated it (studies/base/)
  if [ "$REUSE" = 1 ] && [ "$dir/summary.json" -nt "$cf" ] &&
    grep -qE '"status":[[:space:]]*"(done|interrupted)"' "$dir/summary.json" 2>/dev/null; then
    echo "$dir"
    return
  fi
  if [ "$REUSE" = 1 ] && [ -n "${KEEP:-}" ] && [ ! -f "$dir/summary.json" ] &&
    $PY tools/runs.py find "$FLUID_ARCHIVE" "$name" "$cf" >/dev/null; then
    echo "  $name: archived run in $FLUID_ARCHIVE/$name" >&2
    echo "$FLUID_ARCHIVE/$name"
    return
  fi
  echo "  $SD run $cf --set dp=$dp $* --out $dir --quiet" >&2
  "$SD" run "$cf" --set "dp=$dp" "$@" --out "$dir" --quiet --overwrite >&2 || true
  # runs.py archive keeps only a finished run (it says why it refuses another)
  if [ -n "${KEEP:-}" ]; then $PY tools/runs.py archive "$FLUID_ARCHIVE" "$dir" >&2 || true; fi
  echo "$dir"
}
val() { printf '%s' "$1" | sed -n "s/.*\"$2\": \([-0-9.e+]*\).*/\1/p"; }
pct() { awk "BEGIN{printf \"%.1f\", 100*$1}"; }
fmt() { awk "BEGIN{printf \"%.3g\", $1}"; }
# front_rows DATA SCALE_X SCALE_T PNG RUN...: one table row per run
# (dp, RMS front error, wall s) from tools/compare_front.py.
front_rows() {
  data=$1 sx=$2 st=$3 png=$4
  shift 4
  $PY tools/compare_front.py "$data" "$sx" "$st" "$png" "$@" |
    while read -r line; do
      lab=$(printf '%s' "$line" | sed 's/.*"run": "dp\([0-9.]*\)".*/\1/')
      d=$(printf '%s' "$line" | sed 's/.*"out": "\([^"]*\)".*/\1/')
      echo "| $lab | $(pct "$(val "$line" rms_rel)")% | $(wall "$d") |"
    done
}
# fluid particles past the first wall layer of the tank [0, MAX], last snapshot;
# measured once and kept beside the archived run, which has no snapshots
# (tools/runs.py outside_once, as the fsi page's long runs)
outside() { $PY tools/runs.py outside "$1" 0,0,0 "$2" "$FLUID_ARCHIVE"; }
wall() { sed -n 's/^[[:space:]]"wall_s":[[:space:]]*\([0-9.]*\).*/\1/p' "$1/summary.json" | awk '{printf "%.0f", $1}'; }
# target WHAT GOAL FIGURE STATUS: one acceptance target of the fluid section
# (the other sections write theirs through tools/fragment.py), for the table
# at the top of docs/validation.md.
target() { printf '%s\t%s\t%s\t%s\n' "$1" "$2" "$3" "$4" >>docs/validation/fluid.targets.tsv; }
# yes when awk's condition holds
holds() { awk "BEGIN{exit !($1)}"; }
