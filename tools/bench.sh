#!/bin/sh
# make bench: runs the benchmarks, prints their figures and regenerates
# docs/benchmarks.md from them (never edit that file by hand).
set -eu
BUILD=${BUILD:-build}
CC_BENCH=${CC:-gcc}
PY=${PY:-/usr/bin/python3}
REPS=${REPS:-5}
N=${N:-1000000}
out=docs/benchmarks.md
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')
# which vector path the build takes (core/grid_filter.h, -march=native)
if grep -m1 '^flags' /proc/cpuinfo | grep -qw avx512vl; then
  cpu="$cpu (AVX-512 F/VL: the AVX-512 paths)"
elif grep -m1 '^flags' /proc/cpuinfo | grep -qw avx2; then
  cpu="$cpu (AVX2, no AVX-512: core/simd.h's AVX2 path, 8 floats or 4 doubles a vector; the filter's portable path)"
fi
echo "neighbour search: $N random particles in 3D, radius 2h = 3.4641 dp, median of $REPS"
for t in 1 2; do
  cmd="$BUILD/bench_neighbours $N 3.4641 $t $REPS"
  line=$($cmd)
  echo "  $line"
  echo "$t|$cmd|$line" >>"$tmp"
done
# The same case on the core as it was before the bodies and the coupling
# came (commit BASE, built in a worktree): a case without bodies must cost
# the same.  Runs alternate (base, current) so that drift of the shared
# machine hits both alike.
# worktree_bin COMMIT DIR: sphdem built at COMMIT in the worktree DIR (its
# path printed), or nothing when the commit or the build is missing.
worktree_bin() {
  git cat-file -e "$1^{commit}" 2>/dev/null || return 0
  rm -rf "$2" && mkdir -p "$(dirname "$2")"
  if git worktree add -f --detach "$2" "$1" >/dev/null 2>&1 &&
    make -C "$2" build/sphdem >/dev/null 2>&1; then
    echo "$2/build/sphdem"
  fi
}
# wall DIR: a run's wall time from its summary.json
wall() { sed -n 's/^[[:space:]]"wall_s":[[:space:]]*\([0-9.]*\).*/\1/p' "$1/summary.json"; }
BASE=${BASE:-0ca60d3}
basebin=$(worktree_bin "$BASE" out/bench/base)
# The pair loop as issue 35 found it (commit BEFORE): the same case, alternated
# with the base and current runs below, for the speed-up of that work and the
# stage shares before and after.
BEFORE=${BEFORE:-a11fc5d}
beforebin=$(worktree_bin "$BEFORE" out/bench/before)
# The pair loop of commit PREV (neighbours gathered into a tile, shares
# scattered one by one), alternated too: the contiguous-range lever alone.
PREV=${PREV:-347042d}
prevbin=$(worktree_bin "$PREV" out/bench/prev)
# This machine built for AVX2 (x86-64-v3) where it has AVX-512: the other
# vector path, timed on the same cores.
v3bin=""
if grep -m1 '^flags' /proc/cpuinfo | grep -qw avx512vl &&
  make BUILD=out/bench/v3 OPT="-O3 -g -march=x86-64-v3" out/bench/v3/sphdem >/dev/null 2>&1; then
  v3bin=out/bench/v3/sphdem
fi
# Side by side with the peer (../shared/peers/dualsphysics, DualSPHysics 5.4's
# CPU solver on its own CaseDambreak): three pairs, alternated, medians.
PEER=${PEER:-../shared/peers/dualsphysics}
echo "dam break 3D beside the peer (DualSPHysics 5.4 CPU, CaseDambreak): dp = 0.02 m to t = 0.5 s, 2 threads, 3 pairs alternated"
$PY tools/bench_peer.py "$BUILD/sphdem" "$PEER" out/bench/peer 3 0.02 0.5 2 | tee "$tmp.peer"
peer_json=$(tail -n 1 "$tmp.peer")
# Per-particle storage: peak RSS of both at two resolutions (short runs).
mem_json=$($PY tools/bench_peer.py --memory "$BUILD/sphdem" "$PEER" out/bench/peer 0.02 0.012 0.01)
echo "memory: $mem_json"
# The precision the case's sph.forces runs in, and the other one (the
# single-precision lever alone, alternated below).
prec=$($PY -c "import json; c = json.load(open('cases/bench_dambreak3d.json')); print(next(s.get('precision', 'double') for s in c['pipeline']['rates'] if isinstance(s, dict) and s.get('stage') == 'sph.forces'))")
other=$([ "$prec" = single ] && echo double || echo single)
# The no-body cost: the core at commit BASE (before DEM and coupling),
# alternated with the current one.
echo "dam break 3D against the core at $BASE (before the bodies), 2 threads, median of 3"
for k in 1 2 3; do
  if [ -n "$basebin" ]; then
    $basebin run out/bench/base/cases/bench_dambreak3d.json --set time.end=0.5 --threads 2 --quiet --out out/bench/base_$k
    wall out/bench/base_$k >>"$tmp.base"
    echo "  base ($BASE) run $k: $(tail -n 1 "$tmp.base") s wall"
    "$BUILD/sphdem" run cases/bench_dambreak3d.json --set time.end=0.5 --threads 2 --quiet --overwrite --out out/bench/dambreak3d_$k
    wall out/bench/dambreak3d_$k >>"$tmp.db"
    echo "  current run $k: $(tail -n 1 "$tmp.db") s wall"
  fi
  # the same binary with each pair evaluated from both sides: the
  # Newton's-third-law lever alone (sph.forces' option pairs)
  "$BUILD/sphdem" run cases/bench_dambreak3d.json --set time.end=0.5 --set 'pipeline.rates[sph.forces].pairs=both' \
    --threads 2 --quiet --overwrite --out out/bench/pairs_both_$k
  wall out/bench/pairs_both_$k >>"$tmp.both"
  echo "  pairs both run $k: $(tail -n 1 "$tmp.both") s wall"
  # the pair arithmetic in the other precision: that lever alone
  "$BUILD/sphdem" run cases/bench_dambreak3d.json --set time.end=0.5 --set "pipeline.rates[sph.forces].precision=$other" \
    --threads 2 --quiet --overwrite --out out/bench/precision_$k
  wall out/bench/precision_$k >>"$tmp.prec"
  echo "  precision $other run $k: $(tail -n 1 "$tmp.prec") s wall"
  # the same case on 1 thread, alternated too: the speed-up from 1 to 2 threads
  "$BUILD/sphdem" run cases/bench_dambreak3d.json --set time.end=0.5 --threads 1 --quiet --overwrite --out out/bench/dambreak3d_t1_$k
  wall out/bench/dambreak3d_t1_$k >>"$tmp.t1"
  echo "  1 thread run $k: $(tail -n 1 "$tmp.t1") s wall"
  if [ -n "$beforebin" ]; then
    $beforebin run out/bench/before/cases/bench_dambreak3d.json --set time.end=0.5 --threads 2 --quiet --out out/bench/before_$k
    wall out/bench/before_$k >>"$tmp.before"
    echo "  before ($BEFORE) run $k: $(tail -n 1 "$tmp.before") s wall"
  fi
  if [ -n "$prevbin" ]; then
    $prevbin run out/bench/prev/cases/bench_dambreak3d.json --set time.end=0.5 --threads 2 --quiet --out out/bench/prev_$k
    wall out/bench/prev_$k >>"$tmp.prev"
    echo "  gathered tile ($PREV) run $k: $(tail -n 1 "$tmp.prev") s wall"
  fi
  if [ -n "$v3bin" ]; then
    $v3bin run cases/bench_dambreak3d.json --set time.end=0.5 --threads 2 --quiet --overwrite --out out/bench/v3_$k
    wall out/bench/v3_$k >>"$tmp.v3"
    echo "  built for x86-64-v3 (AVX2) run $k: $(tail -n 1 "$tmp.v3") s wall"
  fi
done
prev_med=""
[ -f "$tmp.prev" ] && prev_med=$(sort -n "$tmp.prev" | sed -n 2p)
[ -n "$prevbin" ] && { git worktree remove --force out/bench/prev >/dev/null 2>&1 || true; }
v3_med=""
[ -f "$tmp.v3" ] && v3_med=$(sort -n "$tmp.v3" | sed -n 2p)
before_med=""
before_shares=""
now_shares=""
if [ -f "$tmp.before" ]; then
  before_med=$(sort -n "$tmp.before" | sed -n 2p)
  before_shares=$($PY tools/bench_peer.py --shares out/bench/before_1 out/bench/before_2 out/bench/before_3)
  now_shares=$($PY tools/bench_peer.py --shares out/bench/dambreak3d_1 out/bench/dambreak3d_2 out/bench/dambreak3d_3)
  git worktree remove --force out/bench/before >/dev/null 2>&1 || true
fi
both_med=$(sort -n "$tmp.both" | sed -n 2p)
prec_med=$(sort -n "$tmp.prec" | sed -n 2p)
w1=$(sort -n "$tmp.t1" | sed -n 2p)
echo "  sphdem on 1 thread: median $w1 s wall"
base_med=""
db_med=""
if [ -f "$tmp.base" ]; then
  base_med=$(sort -n "$tmp.base" | sed -n 2p)
  db_med=$(sort -n "$tmp.db" | sed -n 2p)
  git worktree remove --force out/bench/base >/dev/null 2>&1 || true
fi
# DEM at rest: the stack of three cubes for 10 s (dem.bodies' broad phase).
stackcmd="$BUILD/sphdem run cases/dem/stack3_rest.json --threads 2 --quiet --overwrite --out out/bench/stack3_rest"
$stackcmd
stack_w=$(wall out/bench/stack3_rest)
stack_drift=$($PY tools/dem_check.py rest out/bench/stack3_rest 1e-4 0.01 | sed -n 's/.*drift \([0-9.e+-]*\) m.*/\1/p' | sort -g | tail -n 1)
echo "stack3_rest (10 s, 2 threads): $stack_w s wall, largest drift $stack_drift m"
# Hardware counters, where the machine gives them.
if perf stat -e instructions true >/dev/null 2>&1 && ! perf stat -e instructions true 2>&1 | grep -q "not supported"; then
  perf stat -e cycles,instructions,cache-misses -x, -o "$tmp.perf" "$BUILD/sphdem" run cases/bench_dambreak3d.json --set time.end=0.1 --threads 2 --quiet --overwrite --out out/bench/perf
  perf_line=$(awk -F, '{printf "%s %s; ", $3, $1}' "$tmp.perf")
else
  perf_line="not supported on this machine (perf stat -e instructions says so): no hardware counters"
fi
echo "perf stat: $perf_line"
# A sampling profile where the machine gives one (the software clock needs
# no hardware counters): bench_dambreak3d to t = 0.1 s on 1 thread, the
# samples by source line, the lines with the most.
profile=""
if command -v perf >/dev/null 2>&1 &&
  perf record -e cpu-clock -q -o "$tmp.prof" "$BUILD/sphdem" run cases/bench_dambreak3d.json \
    --set time.end=0.1 --threads 1 --quiet --overwrite --out out/bench/profile >/dev/null 2>&1; then
  profile=$(perf report -i "$tmp.prof" --no-children --stdio --sort srcline 2>/dev/null |
    sed -n 's/^ *\([0-9.]*\)%  *\(.*[^ ]\) *$/| \2 | \1 |/p' | head -n 12)
fi
rm -f "$tmp.prof"
# The vector path core/simd.h takes for each target: its name and lanes.
vec_report=""
for arch in x86-64 x86-64-v3 x86-64-v4 native; do
  defs=$($CC_BENCH -march=$arch -E -dM -Icore core/simd.h 2>/dev/null)
  name=$(printf '%s\n' "$defs" | sed -n 's/^#define SD_SIMD_NAME "\(.*\)"/\1/p')
  wf=$(printf '%s\n' "$defs" | sed -n 's/^#define SD_WF \([0-9]*\)/\1/p')
  wd=$(printf '%s\n' "$defs" | sed -n 's/^#define SD_WD \([0-9]*\)/\1/p')
  vec_report="$vec_report| $arch | $name | $wf | $wd |
"
done
echo "vector paths:"
printf '%s' "$vec_report"
rm -f "$tmp.db" "$tmp.base" "$tmp.perf" "$tmp.before" "$tmp.both" "$tmp.prec" "$tmp.t1" "$tmp.prev" "$tmp.v3"
{
  echo "# Benchmarks"
  echo
  echo "Generated by \`make bench\` (tools/bench.sh) on $(date -u +%Y-%m-%d), commit"
  echo "$(git rev-parse --short HEAD 2>/dev/null || echo unknown), on: $cpu, $(nproc) cores. Do not edit by hand."
  echo "Timings are medians of $REPS runs on a shared machine; compare ratios, not single figures."
  echo
  echo "## Neighbour search (cell grid)"
  echo
  echo "$N particles uniformly at random in the unit cube (dp = N^(-1/3)), radius 2h with"
  echo "h = sqrt(3) dp (about 168 neighbours each), cells of half the radius (reach 2, as the solver uses). *Build*: bounding box, binning, stable"
  echo "counting sort (all fluid first, then the other kinds, each part by cell, each cell by x) and reordering of every core field. *Visit*: every particle loops over"
  echo "the 25 contiguous rows of the 5x5x5 cells around it and tests each candidate, as an SPH pair stage does."
  echo
  echo "| threads | build (s) | visit (s) | build + visit (s) | ordered pairs | command |"
  echo "|---|---|---|---|---|---|"
  while IFS='|' read -r t cmd line; do
    b=$(printf '%s' "$line" | sed 's/.*"build_s": \([0-9.]*\).*/\1/')
    v=$(printf '%s' "$line" | sed 's/.*"visit_s": \([0-9.]*\).*/\1/')
    s=$(printf '%s' "$line" | sed 's/.*"total_s": \([0-9.]*\).*/\1/')
    p=$(printf '%s' "$line" | sed 's/.*"ordered_pairs": \([0-9]*\).*/\1/')
    echo "| $t | $b | $v | $s | $p | \`$cmd\` |"
  done <"$tmp"
  echo
  $PY tools/bench_peer.py --page "$peer_json" "$w1" "$mem_json" "${db_med:-}"
  echo
  echo "## A case without bodies costs what it did before the bodies"
  echo
  if [ -n "$base_med" ]; then
    echo "bench_dambreak3d (dp = 0.02 m to t = 0.5 s, 2 threads), alternated with the core at commit $BASE"
    echo "(before DEM and coupling): median $(printf '%.1f' "$base_med") s there against $(printf '%.1f' "$db_med") s now, ratio"
    echo "$(awk "BEGIN{printf \"%.3f\", $db_med / $base_med}") (1 = the same cost; below 1 where the fluid's pair loop has been made faster since)."
  else
    echo "Not measured (commit $BASE not available)."
  fi
  echo
  echo "## Before and after the pair loop's work (issue 35)"
  echo
  if [ -n "$before_med" ] && [ -n "$db_med" ]; then
    echo "bench_dambreak3d (dp = 0.02 m to t = 0.5 s, 2 threads) with the core at commit $BEFORE (the pair loop as"
    echo "issue 35 found it), alternated with the runs above: median $(printf '%.1f' "$before_med") s there against $(printf '%.1f' "$db_med") s now,"
    echo "speed-up $(awk "BEGIN{printf \"%.2f\", $before_med / $db_med}"). Each stage's share of the median run, before: $before_shares;"
    echo "now: $now_shares."
  else
    echo "Not measured (commit $BEFORE not available)."
  fi
  echo
  echo "## Each pair once (Newton's third law), alone"
  echo
  if [ -n "$db_med" ]; then
    echo "The same build and case with sph.forces' \`pairs\` = both (each pair evaluated by each of its two"
    echo "particles, in parallel over particles), alternated with the runs above (\`pairs\` = auto, here each"
    echo "pair once, threads kept apart by blocks of cells in eight colours, core/blocks.h): median"
    echo "$(printf '%.1f' "$both_med") s against $(printf '%.1f' "$db_med") s, speed-up $(awk "BEGIN{printf \"%.2f\", $both_med / $db_med}")."
  fi
  echo
  echo "## The pair arithmetic in single precision, alone"
  echo
  if [ -n "$db_med" ]; then
    echo "bench_dambreak3d runs sph.forces with \`precision\` = $prec. The same build and case with"
    echo "\`precision\` = $other, alternated with the runs above: median $(printf '%.1f' "$prec_med") s against"
    echo "$(printf '%.1f' "$db_med") s ($prec), so single precision is $(awk "BEGIN{r = $prec_med / $db_med; if (\"$prec\" == \"double\") r = 1 / r; printf \"%.2f\", r}")x the speed of double. In single the arithmetic"
    echo "is float: sixteen lanes per AVX-512 vector instead of eight, and half the bytes read per neighbour"
    echo "for all but its position (dx subtracted in double first, sums over particles in double). What it does to the validated figures:"
    echo "[studies/precision.md](studies/precision.md) (\`python3 tools/study.py studies/precision.json\`)."
  fi
  echo
  echo "## Contiguous ranges against a gathered tile, alone"
  echo
  if [ -n "$prev_med" ] && [ -n "$db_med" ]; then
    echo "The pair loop at commit $PREV copied each particle's neighbours side by side into a tile (compressed"
    echo "from the filter's hits), ran the pair terms over the tile and added each neighbour's share back one by"
    echo "one. Now the terms run straight over each row's contiguous range in whole vectors (core/simd.h), with"
    echo "contiguous loads and adds, a candidate beyond the radius costing a lane, a vector without one skipped."
    echo "bench_dambreak3d alternated with the runs above: median $(printf '%.1f' "$prev_med") s there against"
    echo "$(printf '%.1f' "$db_med") s now, speed-up $(awk "BEGIN{printf \"%.2f\", $prev_med / $db_med}")."
  else
    echo "Not measured (commit $PREV not available)."
  fi
  echo
  echo "## DEM at rest: a stack of three cubes"
  echo
  echo "\`$stackcmd\`: the paper's three 0.15 m cubes stacked on a steel floor for 10 s, sub-stepped"
  echo "at t_H/50. $(printf '%.1f' "$stack_w") s wall (target: at most 20 s); the largest drift of a cube"
  echo "$stack_drift m (bound 1e-4 m, tools/dem_check.py rest). The broad phase keeps candidate lists"
  echo "(sphere pairs and sphere-wall pairs within reach plus a skin of r/5) and makes them again only"
  echo "when two bodies together may have closed the skin; a sub-step places only the listed spheres."
  echo
  echo "## Vector paths"
  echo
  echo "sph.forces' pair terms are written once on core/simd.h's vectors; the path is chosen when the"
  echo "solver is compiled (\`-march=native\` by default, \`make PORTABLE=1\` for none), and the AVX-512"
  echo "neighbour filter (core/grid_filter.h) likewise. Lanes per vector, float and double, per target:"
  echo
  echo "| -march | path | float lanes | double lanes |"
  echo "|---|---|---|---|"
  printf '%s' "$vec_report"
  echo
  if [ -n "$v3_med" ] && [ -n "$db_med" ]; then
    echo "This machine's AVX-512 build against its build for x86-64-v3 (the AVX2 path, as on an AMD EPYC"
    echo "without AVX-512), bench_dambreak3d alternated with the runs above: median $(printf '%.1f' "$v3_med") s"
    echo "(AVX2) against $(printf '%.1f' "$db_med") s (native): the AVX2 path at $(awk "BEGIN{printf \"%.2f\", $db_med / $v3_med}") of the native speed."
    echo "Its ratio to the peer is not measured here; on a machine without AVX-512 \`make bench\` measures it."
    echo
  fi
  echo "## Hardware counters"
  echo
  echo "perf stat (cycles, instructions, cache misses) of bench_dambreak3d to t = 0.1 s: $perf_line."
  echo
  if [ -n "$profile" ]; then
    echo "A sampling profile instead (\`perf record -e cpu-clock\`, software clock) of bench_dambreak3d to"
    echo "t = 0.1 s on 1 thread: the source lines with the most samples (inlined code counts at its own"
    echo "line: the intrinsics' headers, avx512fintrin.h and the like, are core/simd.h's vector operations in"
    echo "the pair terms; a division's or square root's wait is counted at the instruction after it)."
    echo
    echo "| source line | samples (%) |"
    echo "|---|---|"
    printf '%s\n' "$profile"
  fi
  echo
  echo "## Long runs: canelas3 and canelas6 at dp = 0.02 m to t = 2.5 s"
  echo
  echo "Not run by \`make bench\` (hours each): the runs \`make validate\` made (tools/validate_fsi.py,"
  echo "CANELAS_LONG; command \`build/sphdem run cases/CASE.json --set dp=0.02 --checkpoint-every 600"
  echo "--quiet --out out/validate/fsi/CASE_mdbc_dp0.02\`, continued with \`--restart\` where a"
  echo "session ended), read back by tools/bench_long.py. Wall times include whatever else the shared"
  echo "machine ran meanwhile; the median cost of 100 steps (from log.txt) times the steps is the"
  echo "figure robust to that. A run that out/ no longer holds is read from its copy in docs/runs/fsi"
  echo "(summary and log, kept by \`/usr/bin/python3 tools/runs.py archive docs/runs/fsi RUN_DIR\` once it is done)."
  echo
  echo "speed/canelas3_mdbc_dp0.02 is the same case (studies/base/canelas3.json, the settings of"
  echo "validate/fsi's run) made again with the pair loop over contiguous ranges (commit ecff1f4 on, command"
  echo "\`build/sphdem run studies/base/canelas3.json --set dp=0.02 --checkpoint-every 600 --threads 2 --quiet"
  echo "--out out/speed/canelas3_mdbc_dp0.02\`), archived in docs/runs/speed; its cubes against the"
  echo "validate/fsi run: \`python3 tools/fsi_check.py apart\` (the two runs' largest centre distance)."
  echo
  $PY tools/bench_long.py --archive docs/runs/fsi out/validate/fsi/canelas3_mdbc_dp0.02 out/validate/fsi/canelas6_mdbc_dp0.02 \
    --archive docs/runs/speed out/speed/canelas3_mdbc_dp0.02
  if [ -f docs/runs/speed/canelas3_mdbc_dp0.02/bodies.csv ]; then
    echo
    $PY tools/fsi_check.py apart docs/runs/fsi/canelas3_mdbc_dp0.02 docs/runs/speed/canelas3_mdbc_dp0.02 | sed -n 's/^body/- body/p'
  fi
} >"$out"
echo "wrote $out"
sh tools/bench_split.sh
