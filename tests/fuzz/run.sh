#!/bin/sh
# tests/fuzz/run.sh TARGET...: each fuzz target (BUILD/fuzz/fuzz_TARGET)
# first replays the reproducers kept in tests/fuzz/crashes/TARGET-* (each
# a crash once found and fixed), then fuzzes for FUZZ_SECONDS from the
# seed corpus tests/fuzz/corpus/TARGET (the shipped cases too, for the
# case reader), new inputs into out/fuzz/TARGET.  A crash, a hang (20 s),
# a leak or a sanitizer report ends it with status 1, the input saved as
# out/fuzz/TARGET-crash-* (keep it in tests/fuzz/crashes/ once fixed).
set -u
BUILD=${BUILD:-build-fuzz}
S=${FUZZ_SECONDS:-60}
status=0
for t in "$@"; do
  bin="$BUILD/fuzz/fuzz_$t"
  mkdir -p "out/fuzz/$t"
  seeds="tests/fuzz/corpus/$t"
  [ "$t" = case ] && seeds="$seeds cases"
  kept=$(ls tests/fuzz/crashes/"$t"-* 2>/dev/null || true)
  if [ -n "$kept" ]; then
    # shellcheck disable=SC2086
    if ! "$bin" -timeout=20 $kept >"out/fuzz/$t.replay.log" 2>&1; then
      echo "FAIL fuzz/$t: a kept reproducer crashes again (out/fuzz/$t.replay.log)"
      status=1
      continue
    fi
  fi
  # shellcheck disable=SC2086
  if "$bin" -max_total_time="$S" -timeout=20 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="out/fuzz/$t-" "out/fuzz/$t" $seeds >"out/fuzz/$t.log" 2>&1; then
    echo "PASS fuzz/$t: $(grep -m1 'stat::number_of_executed_units' "out/fuzz/$t.log" | sed 's/.*: *//') inputs in $S s, no crash"
  else
    echo "FAIL fuzz/$t: see out/fuzz/$t.log; the input: $(ls out/fuzz/"$t"-* 2>/dev/null | head -n 1)"
    status=1
  fi
done
exit $status
