#!/bin/sh
# All tests of `make test`: the CMocka unit tests, then the case-level
# tests (bad cases, every shipped case checks, ballistic trajectories,
# output read back by h5py, restart equivalence, signals, the guard,
# faults: tests/faults.sh).
# Ends with the line "N passed, M failed"; exits 1 if any failed.
# Environment: BUILD (build folder, default build), PY (python with h5py).
set -u
BUILD=${BUILD:-build}
PY=${PY:-/usr/bin/python3}
SD=$BUILD/sphdem
PLUGIN=$(pwd)/$BUILD/tests/libsdtest.so
TMP=$(mktemp -d "${TMPDIR:-/tmp}/sphdem-test.XXXXXX")
trap 'rm -rf "$TMP"' EXIT
pass=0
failn=0
failed=""

ok() { pass=$((pass + 1)); echo "PASS $1"; }
ko() { failn=$((failn + 1)); failed="$failed $1"; echo "FAIL $1${2:+: $2}"; }
# run NAME CMD...: the command must exit 0
run() {
  name=$1; shift
  if out=$("$@" 2>&1); then ok "$name"; else ko "$name" "$(printf '%s' "$out" | tail -n 5)"; fi
}

# stop_continue NAME DIR STEPS ARGS...: `sphdem run ARGS` into DIR stopped
# after STEPS steps, then continued there from its checkpoint (two tests;
# the caller compares DIR's outputs with an uninterrupted run's)
stop_continue() {
  sc_name=$1 sc_dir=$2 sc_steps=$3; shift 3
  run "$sc_name: stop at step $sc_steps" "$SD" run "$@" --out "$sc_dir" --quiet --max-steps "$sc_steps"
  run "$sc_name: continue" "$SD" run --restart "$sc_dir/checkpoint.h5" --out "$sc_dir" --quiet
}

echo "== unit tests (CMocka)"
for t in "$BUILD"/tests/test_*; do
  [ -x "$t" ] || continue
  if out=$(SD_TEST_PLUGIN=$PLUGIN "$t" 2>&1); then ok "unit/$(basename "$t")"
  else ko "unit/$(basename "$t")" "$(printf '%s' "$out" | grep -E 'FAIL|ERROR|LINE' | head -n 5)"; fi
done

echo "== malformed cases: exit 2 and one line naming the JSON path"
tab=$(printf '\t')
while IFS="$tab" read -r file expect; do
  case "$file" in \#*|"") continue ;; esac
  err=$(cd tests/cases_bad && timeout 60 "../../$SD" check "$file" 2>&1 >/dev/null)
  rc=$?
  lines=$(printf '%s\n' "$err" | wc -l)
  if [ "$rc" -eq 2 ] && [ "$lines" -eq 1 ] && printf '%s' "$err" | grep -qF -- "$expect"; then
    ok "bad/$file"
  else
    ko "bad/$file" "exit $rc, $lines line(s): $err (wanted: $expect)"
  fi
done < tests/cases_bad/EXPECT.tsv
# Bodies with fluid and no coupling stage: allowed (a DEM test in water may
# want it) but warned of, since the water will not move them.
run "check warns: bodies in fluid, no coupling" sh -c "'$SD' check cases/floating_box.json --set dp=0.03 --set 'pipeline.rates[fsi.boundary_particles]=null' --set 'pipeline.rates[boundary.mdbc]=null' 2>&1 >/dev/null | grep -q 'no stage couples them'"
run "check warns: bodies do not see a mesh obstacle" sh -c "'$SD' check cases/canelas1.json --set 'particles[2]={\"type\":\"mesh_obstacle\",\"name\":\"pier\",\"file\":\"meshes/pier.stl\",\"offset\":[6.5,0.35,0],\"scale\":0.5}' 2>&1 >/dev/null | grep -q 'particles.2. is a mesh obstacle: the fluid sees it, the 1 bodies do not'"
run "check: a coupled case is not warned" sh -c "! '$SD' check cases/floating_box.json --set dp=0.03 2>&1 >/dev/null | grep -q 'couples'"
# A folder holding a run is refused (exit 2, saying how to replace or
# continue it), replaced with --overwrite (the old summary gone first), and
# continued by --restart from its own checkpoint.
"$SD" run cases/ballistic.json --set time.end=0.01 --out "$TMP/occupied" --quiet --max-steps 3 >/dev/null 2>&1
run "run: an occupied --out is refused with exit 2" sh -c "'$SD' run cases/ballistic.json --out '$TMP/occupied' --quiet 2>'$TMP/occupied.err'; [ \$? -eq 2 ] && grep -q 'holds an earlier run.s output (summary.json, checkpoint.h5, log.txt): add --overwrite to replace it, continue it with --restart $TMP/occupied/checkpoint.h5' '$TMP/occupied.err'"
run "run: --overwrite replaces it" sh -c "'$SD' run cases/ballistic.json --set time.end=0.02 --out '$TMP/occupied' --quiet --overwrite && grep -q '\"status\":.*\"done\"' '$TMP/occupied/summary.json'"
run "run: --restart continues in its own folder" sh -c "'$SD' run cases/ballistic.json --set time.end=0.02 --out '$TMP/occupied2' --quiet --max-steps 2 && '$SD' run --restart '$TMP/occupied2/checkpoint.h5' --out '$TMP/occupied2' --quiet"
"$SD" check cases/floating_box.json --set dp=0.03 > "$TMP/check_fields.txt" 2>/dev/null
run "check: its fields line adds up" "$PY" tests/check_output.py fields "$TMP/check_fields.txt"
# Bad command lines too.
err=$("$SD" run cases/ballistic.json --set 'time.end' 2>&1); rc=$?
[ $rc -eq 2 ] && printf '%s' "$err" | grep -qF "expected KEY=VALUE" && ok "bad/--set without =" || ko "bad/--set without =" "$rc $err"
err=$("$SD" run cases/ballistic.json --threads zero 2>&1); rc=$?
[ $rc -eq 2 ] && printf '%s' "$err" | grep -qF -- "--threads zero" && ok "bad/--threads zero" || ko "bad/--threads zero" "$rc $err"
for cmd in run check; do
  err=$("$SD" $cmd --out "$TMP/nocase" 2>&1); rc=$?
  [ $rc -eq 2 ] && printf '%s' "$err" | grep -qF "$cmd: no case file given" && ok "bad/$cmd without a case" ||
    ko "bad/$cmd without a case" "$rc $err"
done
err=$("$SD" run --restart "$TMP/none.h5" --out "$TMP/none" 2>&1); rc=$?
[ $rc -eq 2 ] && printf '%s' "$err" | grep -qF "no such file" && ok "bad/--restart missing" || ko "bad/--restart missing" "$rc $err"

echo "== every shipped case passes sphdem check"
for c in cases/*.json cases/*/*.json; do
  [ -f "$c" ] || continue
  run "check/$c" "$SD" check "$c"
done
run "plugins/lists stages" sh -c "'$SD' plugins | grep -q '^out.hdf5' && '$SD' plugins | grep -q 'axis'"

echo "== ballistic trajectories (3D and 2D) and the output read back by h5py"
run "ballistic/3d run" "$SD" run cases/ballistic.json --out "$TMP/b3" --quiet
run "ballistic/3d check" "$PY" tests/check_output.py ballistic "$TMP/b3" cases/ballistic.json
# probe.energy on a tumbling cube in flight (bodies' translation and
# rotation, gravity) against dem.bodies' own energy probe, written apart:
# the two agree and neither drifts (no contact while it flies).
run "dem/probe.energy matches dem.bodies' energy in flight" sh -c "'$SD' run cases/dem/cube_rest.json --out '$TMP/cube_energy' --quiet --set time.end=0.3 --set 'bodies[cube].position=[0,0,0.5]' --set 'bodies[cube].velocity=[1,0,2]' --set 'bodies[cube].omega=[1,2,3]' --set 'pipeline.output[1]={\"stage\":\"probe.energy\",\"name\":\"E_total\",\"part\":\"total\"}' --set 'pipeline.output[2]={\"stage\":\"out.probes\",\"every\":0.01}' && '$PY' -c \"
import csv
r = list(csv.DictReader(open('$TMP/cube_energy/probes.csv')))
e0 = float(r[0]['energy'])
assert len(r) == 31 and e0 > 1, (len(r), e0)
for x in r:
    a, b = float(x['energy']), float(x['E_total'])
    assert abs(a - b) <= 1e-9 * e0 and abs(b - e0) <= 1e-9 * e0, x
\""
# The energy and speed probes on the same block: kinetic energy and speed
# as the trajectory gives them, the total (kinetic + potential) constant.
run "ballistic/energy and speed probes" sh -c "'$SD' run cases/ballistic.json --out '$TMP/be' --quiet --set 'pipeline.output[2]={\"stage\":\"probe.energy\",\"name\":\"E_total\",\"part\":\"total\"}' --set 'pipeline.output[3]={\"stage\":\"probe.energy\",\"name\":\"E_kinetic\"}' --set 'pipeline.output[4]={\"stage\":\"probe.speed\",\"name\":\"speed_max\"}' --set 'pipeline.output[5]=out.probes' && '$PY' tests/check_output.py energy '$TMP/be' cases/ballistic.json"
run "ballistic/2d run" "$SD" run cases/ballistic2d.json --out "$TMP/b2" --quiet
run "ballistic/2d check" "$PY" tests/check_output.py ballistic "$TMP/b2" cases/ballistic2d.json
run "summary.json contract" "$PY" - "$TMP/b3/summary.json" <<'PYEOF'
import json, sys
s = json.load(open(sys.argv[1]))
need = ["status", "steps", "t_end", "wall_s", "threads", "n_fluid", "n_boundary",
        "n_bodies", "particle_steps_per_s", "peak_rss_mb", "bodies"]
miss = [k for k in need if k not in s]
assert not miss, f"missing keys {miss}"
assert s["status"] == "done" and s["steps"] == 1000 and s["t_end"] == 1.0, s
assert s["n_fluid"] == 1000 and s["n_boundary"] == 0 and s["n_bodies"] == 0, s
# time by stage: symplectic evaluates the rates twice a step; 1 s of output
# every 0.01 s is 101 probe rows (t = 0 included), every 0.1 s 11 snapshots;
# no part counted twice: what is left of the wall time is not negative
calls = {x["stage"]: x["calls"] for x in s["stages"]}
assert calls == {"gravity": 2000, "probe.position@z_mean": 101, "probe.position@x_max": 101,
                 "out.probes": 101, "out.hdf5": 11}, calls
parts = [x["wall_s"] for x in s["stages"]] + [s["sort_wall_s"]]
assert min(parts) >= 0 and s["other_wall_s"] >= 0, s
PYEOF

# A plugin is code that runs: one that anyone could have written or swapped
# is refused (exit 2, the reason), the same file kept safely loads.
mkdir -p "$TMP/ww" && cp "$PLUGIN" "$TMP/ww/p.so" && chmod 777 "$TMP/ww"
WW="plugins=[\"$TMP/ww/p.so\"]"
run "plugins: refused from a folder anyone can write" sh -c "'$SD' check tests/cases/repulsion.json --set '$WW' 2>&1 >/dev/null; [ \$? -eq 2 ] && '$SD' check tests/cases/repulsion.json --set '$WW' 2>&1 | grep -q 'refused: its folder $TMP/ww is writable by anyone'"
chmod 755 "$TMP/ww" && chmod 666 "$TMP/ww/p.so"
run "plugins: refused when anyone can write the file" sh -c "'$SD' check tests/cases/repulsion.json --set '$WW' 2>&1 >/dev/null; [ \$? -eq 2 ] && '$SD' check tests/cases/repulsion.json --set '$WW' 2>&1 | grep -q 'p.so is writable by anyone (a plugin is code that runs'"
chmod 644 "$TMP/ww/p.so"
run "plugins: loaded once only its owner can change it" "$SD" check tests/cases/repulsion.json --set "$WW"

echo "== a mesh obstacle (an STL surface) against the same box obstacle"
# A unit-cube STL scaled to 0.2 m: its particles and mDBC ghost vectors are
# the box obstacle's; the water is carved round it (30 x 30 x 15 less the
# 10 x 10 x 10 inside: 12,500) and stays out of it.
MO=tests/cases/mesh_obstacle.json
BOX='particles[block]={"type":"box_obstacle","name":"block","min":[0.2,0.2,0],"max":[0.4,0.4,0.2]}'
run "mesh obstacle: alone" "$SD" run $MO --set 'particles[water]=null' --set physics.c0=20 --out "$TMP/mo1" --quiet --max-steps 1
run "mesh obstacle: the box alone" "$SD" run $MO --set 'particles[water]=null' --set physics.c0=20 --set "$BOX" --out "$TMP/mo2" --quiet --max-steps 1
run "mesh obstacle: in water" "$SD" run $MO --out "$TMP/mo3" --quiet
run "mesh obstacle: the box's particles and ghosts, the water carved" sh -c "'$SD' check $MO | grep -q '^particles   12500 fluid' && '$PY' tests/check_output.py mesh '$TMP/mo1/checkpoint.h5' '$TMP/mo2/checkpoint.h5' '$TMP/mo3' '[0.2,0.2,0]' '[0.4,0.4,0.2]' 0.02"

echo "== restart equivalence (neighbour interactions from the dlopen'd test plugin)"
REP="tests/cases/repulsion.json"
PSET="plugins=[\"$PLUGIN\"]"
run "restart/reference run" "$SD" run "$REP" --set "$PSET" --out "$TMP/ref" --quiet
run "restart/stop after 37 steps" "$SD" run "$REP" --set "$PSET" --out "$TMP/rs" --max-steps 37 --quiet
cp "$TMP/rs/summary.json" "$TMP/rs_first.json" 2>/dev/null
run "restart/continue" "$SD" run --restart "$TMP/rs/checkpoint.h5" --out "$TMP/rs" --quiet
# The whole run's wall time adds the stopped part (recorded in the
# checkpoint, taken just before its summary) to the continued part.
run "restart/wall_s_total adds up" "$PY" - "$TMP/rs_first.json" "$TMP/rs/summary.json" <<'PYEOF'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
assert a["status"] == "stopped" and a["t_start"] == 0 and a["wall_s_total"] == a["wall_s"], a
assert b["status"] == "done" and b["t_start"] > 0, b
assert abs(b["wall_s_total"] - (a["wall_s"] + b["wall_s"])) <= 0.05 * b["wall_s_total"] + 0.01, (a, b)
PYEOF
run "restart/bitwise equal" "$PY" tests/compare_runs.py "$TMP/ref" "$TMP/rs"
run "restart/1 vs 2 threads equal" sh -c "'$SD' run '$REP' --set '$PSET' --out '$TMP/t1' --threads 1 --quiet && '$PY' tests/compare_runs.py '$TMP/ref' '$TMP/t1'"

echo "== SIGINT writes a checkpoint that restarts to the same result"
# The run must outlast the wait below on any machine: 5000 short steps
# (about 2 s here), not the case's 1000 (0.4 s on a fast spell: it ended
# before the signal came).
BIGDOM="--set domain.min=[-60,-60,-60] --set domain.max=[60,60,60] --set time.dt_max=0.0004"
"$SD" run "$REP" --set "$PSET" --set time.end=2 --set 'pipeline.output[0].every=0.5' $BIGDOM \
  --out "$TMP/sig" --quiet >"$TMP/sig.log" 2>&1 &
pid=$!
i=0
while [ ! -f "$TMP/sig/particles.xdmf" ] && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
sleep 0.5
kill -INT $pid
wait $pid
rc=$?
if [ $rc -eq 1 ] && [ -f "$TMP/sig/checkpoint.h5" ] && grep -q "interrupted by signal 2" "$TMP/sig.log" &&
  grep -q '"status":[[:space:]]*"interrupted"' "$TMP/sig/summary.json"; then
  ok "signal/checkpoint on SIGINT"
else
  ko "signal/checkpoint on SIGINT" "exit $rc: $(cat "$TMP/sig.log")"
fi
run "signal/restart" "$SD" run --restart "$TMP/sig/checkpoint.h5" --out "$TMP/sig" --quiet
run "signal/reference" "$SD" run "$REP" --set "$PSET" --set time.end=2 --set 'pipeline.output[0].every=0.5' $BIGDOM --out "$TMP/sigref" --quiet
run "signal/bitwise equal" "$PY" tests/compare_runs.py "$TMP/sigref" "$TMP/sig"

echo "== --checkpoint-every writes restartable checkpoints"
run "checkpoint-every/run" "$SD" run "$REP" --set "$PSET" --checkpoint-every 0.05 --out "$TMP/ce" --quiet
run "checkpoint-every/restartable" sh -c "test -f '$TMP/ce/checkpoint.h5' && '$SD' run --restart '$TMP/ce/checkpoint.h5' --out '$TMP/ce' --quiet && '$PY' tests/compare_runs.py '$TMP/ref' '$TMP/ce'"

echo "== the guard: exit 3 with a message and the last good state"
"$SD" run "$REP" --set "$PSET" --set 'pipeline.rates[1].poison_at=0.1' --set guard.good_every=5 \
  --out "$TMP/nan" --quiet >"$TMP/nan.log" 2>&1
rc=$?
if [ $rc -eq 3 ] && grep -q "non-finite state of fluid particle" "$TMP/nan.log" &&
  grep -q "last good state" "$TMP/nan.log" && [ -f "$TMP/nan/checkpoint.h5" ]; then
  ok "guard/NaN gives exit 3"
else
  ko "guard/NaN gives exit 3" "exit $rc: $(cat "$TMP/nan.log")"
fi
run "guard/last good state restarts" "$PY" - "$TMP/nan/checkpoint.h5" <<'PYEOF'
import sys, h5py, numpy as np
with h5py.File(sys.argv[1], "r") as f:
    t = f.attrs["t"]
    assert 0.05 < t < 0.1 + 1e-12, t
    for k in f["fields"]:
        for c in f["fields"][k]:
            a = f["fields"][k][c][:]
            if a.dtype.kind == "f":
                assert np.all(np.isfinite(a)), k
PYEOF
"$SD" run cases/ballistic.json --set 'domain.max=[2,1,10]' --out "$TMP/lost" --quiet >"$TMP/lost.log" 2>&1
rc=$?
[ $rc -eq 3 ] && grep -q "100 of 1000 fluid particles lost by t = .*: 100 left the domain \[-1,2\]x\[-1,1\]x\[-10,10\], 0 moved faster than guard.max_mach c0, 0 fell to a density"  "$TMP/lost.log" && ok "guard/particles lost in bulk" || ko "guard/particles lost in bulk" "exit $rc: $(cat "$TMP/lost.log")"
# Fluid faster than sound (here a block thrown at 5 m/s with c0 set to 2 m/s)
# is removed like fluid out of the domain, all of it here, so the run stops;
# with guard.max_mach = 0 it runs to the end.
"$SD" run cases/ballistic.json --set physics.c0=2 --out "$TMP/mach" --quiet >"$TMP/mach.log" 2>&1
rc=$?
[ $rc -eq 3 ] && grep -q "moved faster than guard.max_mach = 1 times the sound speed c0 = 2 m/s and were removed" "$TMP/mach.log" &&
  grep -q "moved faster than guard.max_mach c0" "$TMP/mach.log" && ok "guard/faster than sound" ||
  ko "guard/faster than sound" "exit $rc: $(cat "$TMP/mach.log")"
run "guard/max_mach 0: no bound" "$SD" run cases/ballistic.json --set physics.c0=2 --set guard.max_mach=0 \
  --out "$TMP/mach0" --quiet
# A fluid density at or below guard.min_density_ratio rho0 (0 unless set:
# a density <= 0, which no state may have) removes the particle likewise.
# test.thin sets the first stored particle's density from t = 0.1 s on:
# one removed per step, past 1 % of the 1000 in 11 steps.
THIN='pipeline.after_step=[{"stage":"test.thin","at":0.1,"rho":%s}]'
"$SD" run tests/cases/repulsion.json --set "$(printf "$THIN" -1)" --out "$TMP/thin" --quiet >"$TMP/thin.log" 2>&1
rc=$?
[ $rc -eq 3 ] && grep -q "fell to a density at or below guard.min_density_ratio = 0 times rho0 = 1000 kg/m^3 and were removed.*rho = -1 kg/m^3" "$TMP/thin.log" &&
  grep -q "11 of 1000 fluid particles lost by t = .*: 0 left the domain .*, 0 moved faster than guard.max_mach c0, 11 fell to a density at or below guard.min_density_ratio rho0" "$TMP/thin.log" && ok "guard/a density <= 0" ||
  ko "guard/a density <= 0" "exit $rc: $(cat "$TMP/thin.log")"
run "guard/a density of rho0/2 stays by default" "$SD" run tests/cases/repulsion.json --set "$(printf "$THIN" 500)" \
  --out "$TMP/thin500" --quiet
"$SD" run tests/cases/repulsion.json --set "$(printf "$THIN" 500)" --set guard.min_density_ratio=0.6 \
  --out "$TMP/thin06" --quiet >"$TMP/thin06.log" 2>&1
rc=$?
[ $rc -eq 3 ] && grep -q "guard.min_density_ratio = 0.6 times rho0 = 1000 kg/m^3 and were removed.*rho = 500 kg/m^3" "$TMP/thin06.log" &&
  ok "guard/min_density_ratio 0.6 removes rho0/2" || ko "guard/min_density_ratio 0.6 removes rho0/2" "exit $rc: $(cat "$TMP/thin06.log")"
# Each removal names where the first particle went out: outside the domain.
run "guard/removal names a particle outside the domain" "$PY" - "$TMP/lost.log" <<'PYEOF'
import re, sys
lines = [l for l in open(sys.argv[1]) if "were removed" in l]
assert lines, "no removal warning"
for l in lines:
    m = re.search(r"the first, id (\d+), at x = \(([^)]*)\) with v = \(([^)]*)\)", l)
    assert m, l
    x = [float(v) for v in m.group(2).split(",")]
    lo, hi = (-1, -1, -10), (2, 1, 10)  # ballistic.json's domain, max as set above
    assert any(x[d] < lo[d] or x[d] > hi[d] for d in range(3)), l
PYEOF


echo "== the fluid: a coarse tank at rest and a coarse dam break"
# Hydrostatic criteria of the fluid issue (interior layer pressure within 2%
# of rho0 g H, surface within dp, nothing through the walls, KE/(m g H) <
# 1e-4), on a 2D tank 20 particles deep, 1 s.  at_rest DIR [ARGS...]: run
# DIR meets them at t = 1 s (ARGS to tools/check_hydrostatic.py).
at_rest() {
  "$PY" - "$@" <<'PYEOF'
import json, subprocess, sys
r = json.loads(subprocess.check_output(["/usr/bin/python3", "tools/check_hydrostatic.py", sys.argv[1],
                                        "cases/hydrostatic2d.json"] + sys.argv[2:]))
assert r["t"] == 1.0, r
assert r["p_layer_err"] < 0.02, r
assert r["surface_err"] < 1.0, r
assert r["escaped"] == 0, r
assert r["ke_ratio"] < 1e-4, r
PYEOF
}
run "fluid/hydrostatic2d run" "$SD" run cases/hydrostatic2d.json --set dp=0.02 --set time.end=1 --out "$TMP/hs" --quiet
run "fluid/hydrostatic2d criteria" at_rest "$TMP/hs"

# Walls by summation (boundary.dry_walls): the tank at rest meets the same
# criteria (the stage's sums: tests/unit/test_dry_walls.c).  No penetration
# (boundary.no_penetration) touches nothing the walls hold: the same bytes.
DRY="pipeline.rates=[\"gravity\",\"boundary.dry_walls\",{\"stage\":\"sph.eos\",\"hydrostatic\":true},{\"stage\":\"sph.forces\",\"alpha\":0.1,\"diffusion\":\"fourtakas\",\"delta\":0.1}]"
run "boundary/dry walls: tank run" "$SD" run cases/hydrostatic2d.json --set dp=0.02 --set time.end=1 --set "$DRY" --out "$TMP/hsd" --quiet
run "boundary/dry walls: tank at rest" at_rest "$TMP/hsd"
# The reference R_b is state (checkpointed, not recomputed on a restart).
stop_continue "boundary/dry walls" "$TMP/hsr" 300 cases/hydrostatic2d.json --set dp=0.02 --set time.end=1 --set "$DRY"
run "boundary/dry walls: restart, probes.csv equal" cmp "$TMP/hsd/probes.csv" "$TMP/hsr/probes.csv"
run "boundary/no_penetration: tank run" "$SD" run cases/hydrostatic2d.json --set dp=0.02 --set time.end=1 --set 'pipeline.after_step=["boundary.no_penetration"]' --out "$TMP/hsn" --quiet
run "boundary/no_penetration: nothing crossed, nothing changed" cmp "$TMP/hs/probes.csv" "$TMP/hsn/probes.csv"
# Its count is state: a checkpoint holds it and a restart reads it back.
stop_continue "boundary/no_penetration" "$TMP/hsnr" 300 cases/hydrostatic2d.json --set dp=0.02 --set time.end=1 \
  --set 'pipeline.after_step=["boundary.no_penetration"]'
run "boundary/no_penetration: restart, probes.csv equal" cmp "$TMP/hsn/probes.csv" "$TMP/hsnr/probes.csv"

# Moving walls (boundary.motion): the same tank carried at 0.5 m/s with its
# water must meet the same criteria in its own frame (walls given the wrong
# velocity blow this up within 0.2 s); a sine law places the walls exactly.
MOVE="--set dp=0.02 --set time.end=1 --set domain.max=[1.4,0,0.8] --set particles[1].velocity=[0.5,0,0]"
run "boundary/moving tank run" "$SD" run cases/hydrostatic2d.json $MOVE --set 'pipeline.after_step=[{"stage":"boundary.motion","target":"tank","velocity":[0.5,0,0]}]' --out "$TMP/mt" --quiet
run "boundary/moving tank at rest in its frame" at_rest "$TMP/mt" --frame-velocity 0.5,0,0
run "boundary/sine motion run" "$SD" run cases/hydrostatic2d.json --set dp=0.02 --set time.end=0.35 --set 'pipeline.after_step=[{"stage":"boundary.motion","target":"tank","law":"sine","amplitude":[0.01,0,0.004],"period":0.5,"phase_deg":30,"start":0.05}]' --out "$TMP/ms" --quiet
run "boundary/sine motion law" "$PY" - "$TMP/ms" <<'PYEOF'
import sys
import h5py, numpy as np
f = h5py.File(sys.argv[1] + "/particles.h5", "r")
steps = sorted((k for k in f if k.startswith("step_")), key=lambda k: int(k.split("_")[1]))
def walls(g):
    k = g["kind"][:] == 1
    o = np.argsort(g["id"][:][k])
    return g["position"][:][k][o], g["velocity"][:][k][o]
x0, _ = walls(f[steps[0]])
A, w, phi = np.array([0.01, 0, 0.004]), 2 * np.pi / 0.5, np.radians(30)
assert len(steps) >= 4
for s in steps[1:]:
    t = f[s].attrs["time"]
    x, v = walls(f[s])
    tau = max(t - 0.05, 0)
    d = A * (np.sin(w * tau + phi) - np.sin(phi)) if tau > 0 else 0 * A
    u = A * w * np.cos(w * tau + phi) if tau > 0 else 0 * A
    assert np.abs(x - x0 - d).max() < 1e-12, (t, np.abs(x - x0 - d).max())
    assert np.abs(v - u).max() < 1e-12, (t, np.abs(v - u).max())
PYEOF

# The 2D dam break at dp = 0.04 m: front RMS against Koshizuka & Oka. The
# convergence study (docs/validation.md) measured 7.6% at 0.04 m and 10.0%
# at 0.02 m; a change of more than half that resolution effect (1.2 points)
# is a regression. Nothing may cross the walls.
run "fluid/dambreak2d run" "$SD" run cases/dambreak2d_koshizuka.json --set dp=0.04 --out "$TMP/db" --quiet
run "fluid/dambreak2d front" sh -c "'$PY' tools/compare_front.py tests/data/dambreak-2d/koshizuka_oka_1996_front.csv 1 1 '$TMP/db.png' dp0.04='$TMP/db' > '$TMP/db.json'"
run "fluid/dambreak2d criteria" "$PY" - "$TMP/db" <<'PYEOF'
import json, sys
r = json.load(open(sys.argv[1] + ".json"))
assert abs(r["rms_rel"] - 0.076) <= 0.012, r
s = json.load(open(sys.argv[1] + "/summary.json"))
assert s["status"] == "done" and s["n_lost"] == 0 and s["n_fluid"] == 1250, s
PYEOF

echo "== DEM bodies (no fluid): Chung & Ooi 1-4, rest, incline, momentum"
# Tolerances are the issue's (1 % Hertz; 1 % restitution; 2 deg, 0.03 for
# the oblique impact); the runs here are the same cases as make validate,
# some shortened in time.  Physical targets, not measured figures.
CHECK="$PY tools/dem_check.py"
run "dem/T1 glass run" "$SD" run cases/dem/chung_ooi_t1.json --out "$TMP/t1g" --quiet
run "dem/T1 glass vs Hertz" $CHECK hertz "$TMP/t1g" 274e-6 10.7e3 40.3e-6 0.01
run "dem/T1 limestone run" "$SD" run cases/dem/chung_ooi_t1.json --out "$TMP/t1l" --quiet \
  --set materials.glass.E=20e9 --set materials.glass.nu=0.25 --set materials.glass.density=2500
run "dem/T1 limestone vs Hertz" $CHECK hertz "$TMP/t1l" 368e-6 7.11e3 54.2e-6 0.01
run "dem/T2 Al alloy run" "$SD" run cases/dem/chung_ooi_t2.json --out "$TMP/t2a" --quiet
run "dem/T2 Al alloy vs Hertz" $CHECK hertz "$TMP/t2a" 49.7e-6 11.4e3 732e-6 0.01
run "dem/T2 Mg alloy run" "$SD" run cases/dem/chung_ooi_t2.json --out "$TMP/t2m" --quiet \
  --set materials.alloy.E=40e9 --set materials.alloy.nu=0.35 --set materials.alloy.density=1800
run "dem/T2 Mg alloy vs Hertz" $CHECK hertz "$TMP/t2m" 52.1e-6 7.23e3 767e-6 0.01
run "dem/T3 restitution sweep" sh -c "'$PY' tools/dem_sweep.py t3 '$SD' '$TMP/t3' > '$TMP/t3.json' && '$PY' -c \"import json,sys; r=json.load(open('$TMP/t3.json')); print(r['max_rel_err']); sys.exit(r['max_rel_err'] > 0.01)\""
run "dem/T4 oblique impact" sh -c "'$PY' tools/dem_sweep.py t4 '$SD' '$TMP/t4' tests/data/chung-ooi-2011 --angles 5,10,20,30,45,60,80 > '$TMP/t4.json'; '$PY' -c \"import json,sys; r=json.load(open('$TMP/t4.json')); print(r['rms_rebound_deg'], r['rms_e_t']); sys.exit(not (r['rms_rebound_deg'] <= 2 and r['rms_e_t'] <= 0.03))\""
run "dem/cube at rest run (2 s)" "$SD" run cases/dem/cube_rest.json --set time.end=2 --out "$TMP/cr" --quiet
run "dem/cube at rest stays put" $CHECK rest "$TMP/cr" 1e-4 0.01
run "dem/stack of 3 run (1 s)" "$SD" run cases/dem/stack3_rest.json --set time.end=1 --out "$TMP/s3" --quiet
run "dem/stack of 3 stays put" $CHECK rest "$TMP/s3" 1e-4 0.01
run "dem/incline 20 deg run" "$SD" run cases/dem/incline.json --out "$TMP/i20" --quiet
run "dem/incline 20 deg: static (tan < mu)" $CHECK rest "$TMP/i20" 1e-4 0.01
# 30 deg: g = 9.81 (sin, 0, -cos); slides at g (sin - mu cos) = 1.08194 m/s^2
run "dem/incline 30 deg run" "$SD" run cases/dem/incline.json --out "$TMP/i30" --quiet --set 'physics.gravity=[4.905,0,-8.49571]'
run "dem/incline 30 deg: a = g (sin - mu cos)" $CHECK accel "$TMP/i30" 1.08194 0.02
# a sphere (tan 30 < 7/2 mu) rolls at 5/7 g sin = 3.50357 m/s^2
run "dem/sphere rolls down 30 deg" "$SD" run cases/dem/incline.json --out "$TMP/r30" --quiet --set 'physics.gravity=[4.905,0,-8.49571]' \
  --set bodies[0].shape=sphere --set bodies[0].radius=0.075 --set bodies[0].dim=1
run "dem/sphere: a = 5/7 g sin" $CHECK accel "$TMP/r30" 3.50357 0.02
# Hard cases: no contact may add energy (the probe counts kinetic,
# gravitational and contact elastic energy: it may only fall, to round-off).
run "dem/nudged cube run" "$SD" run cases/dem/cube_rest.json --set time.end=0.5 --out "$TMP/nu" --quiet --set 'bodies[0].velocity=[0.1,0,0]'
# friction always opposes slip: it stops after v^2 / (2 mu g) = 1.2742 mm (mu 0.4)
run "dem/nudged cube stops" $CHECK stops "$TMP/nu" 1.2742e-3 0.02
run "dem/nudged cube: energy never rises" $CHECK energy "$TMP/nu" 1e-12
run "dem/egg-box slide run" "$SD" run tests/cases/dem_slide_over.json --out "$TMP/so" --quiet
run "dem/egg-box slide: energy never rises" $CHECK energy "$TMP/so" 1e-12
run "dem/egg-box slide: no hop (< 1 mm)" $CHECK nohop "$TMP/so" 1 1e-3
run "dem/misaligned stack run" "$SD" run cases/dem/stack3_rest.json --set time.end=1 --out "$TMP/misaligned" --quiet \
  --set 'bodies[1].axis=[0,0,1]' --set bodies[1].angle_deg=10
run "dem/misaligned stack: energy never rises" $CHECK energy "$TMP/misaligned" 1e-12
run "dem/stack of 3: energy never rises" $CHECK energy "$TMP/s3" 1e-12
err=$("$SD" run cases/dem/chung_ooi_t1.json --out "$TMP/esc" --quiet --set 'bodies[0].velocity=[2000,0,0]' 2>&1); rc=$?
[ $rc -eq 3 ] && printf '%s' "$err" | grep -qF "left the domain" && [ -f "$TMP/esc/checkpoint.h5" ] && ok "dem/a body leaving the domain: exit 3" || ko "dem/a body leaving the domain: exit 3" "$rc $err"
run "dem/two bodies collide run" "$SD" run tests/cases/dem_two_cubes.json --out "$TMP/tc" --quiet
run "dem/two bodies: momentum to 1e-10" $CHECK momentum "$TMP/tc" 1e-10
# Restart: contact history (the V2 state hooks) continues bit for bit.
run "dem/restart: reference" "$SD" run cases/dem/stack3_rest.json --set time.end=0.3 --out "$TMP/dr" --quiet
stop_continue "dem/restart" "$TMP/ds" 137 cases/dem/stack3_rest.json --set time.end=0.3
run "dem/restart: bodies.csv equal" cmp "$TMP/dr/bodies.csv" "$TMP/ds/bodies.csv"
run "dem/snapshots with bodies run" "$SD" run cases/dem/stack3_rest.json --set time.end=0.1 --out "$TMP/dh" --quiet \
  --set 'pipeline.output=[{"stage": "out.hdf5", "every": 0.05}]'
run "dem/snapshots: bodies index matches HDF5" "$PY" tests/check_output.py xdmf "$TMP/dh" particles_bodies.xdmf

echo "== coupling: fluid and bodies"
# Newton's third law pair by pair: with the symplectic integrator the
# fluid's and the body's momentum change by the same midpoint force, so
# the total is conserved to round-off (measured 1.5e-15 and 7e-16 of M V0).
# Verlet hands the body the impulse its two-step fluid update implies
# (verlet.c): round-off too (1.9e-15, 7e-16; 1.4e-2 when the body took
# dt F while the fluid took 2 dt F less the last step's).
FM=tests/cases/fsi_momentum.json
run "fsi/momentum: boundary particles run" "$SD" run $FM --out "$TMP/fmb" --quiet
run "fsi/momentum: boundary particles conserved" "$PY" tools/fsi_check.py momentum "$TMP/fmb" 1e-12
# The box is 0.1 m: 4 dp at the case's dp, 3.33 at 0.03 m (3 cells of 1.111 dp).
grep -qF "bodies[0]: boundary particles on 4 x 4 x 4 cells of 1.000 x 1.000 x 1.000 dp" "$TMP/fmb/log.txt" &&
  ! grep -q "would make them" "$TMP/fmb/log.txt" && ok "fsi/body lattice at dp logged" ||
  ko "fsi/body lattice at dp logged" "$(grep "cells of" "$TMP/fmb/log.txt")"
"$SD" run $FM --out "$TMP/fml" --quiet --set dp=0.03 --set time.end=0.001 >/dev/null 2>&1
grep -qF "3 x 3 x 3 cells of 1.111 x 1.111 x 1.111 dp; dp = 0.03333 m would make them dp apart along x" "$TMP/fml/log.txt" &&
  ok "fsi/body lattice off dp logged" || ko "fsi/body lattice off dp logged" "$(grep "cells of" "$TMP/fml/log.txt")"
# Where the fluid starts at each face of a box: the Qiu cube, its centre put at z = 0.131 (faces
# x 0.065, 0.085; y 0.06, 0.08; z 0.121, 0.141) against the fluid's planes at 0.002 + 0.004 i
# (dp 0.004), fluid closer than dp/2 removed: x 0.062 (0.75 dp out) and 0.090 (1.25); y 0.058 and
# 0.082 (0.5 each, kept: exactly dp/2); z 0.118 (0.75) below, no water above (its surface 0.14).
"$SD" run cases/qiu_sinking.json --out "$TMP/qg" --quiet --set dp=0.004 --set time.end=0.0001 \
  --set 'bodies[0].position=[0.075,0.07,0.131]' >/dev/null 2>&1
grep -qF "at its faces the fluid starts 0.75 | 1.25 (x), 0.50 | 0.50 (y), 0.75 | - (z) dp out" "$TMP/qg/log.txt" &&
  ok "fsi/start gap per face logged" || ko "fsi/start gap per face logged" "$(grep "at its faces" "$TMP/qg/log.txt")"
# The x gaps add to 2 dp (a dp without fluid): the warning's move, 0.5 - 0.75 = -0.25 dp, puts the
# fluid's planes at 0.058 and 0.082 (0.5 dp from faces at 0.06 and 0.08); y is aligned: no warning.
grep -qF "along its x axis (faces 0.75 | 1.25 dp from the fluid); moving it -0.25 dp (-0.001 m)" "$TMP/qg/log.txt" &&
  ! grep -q "along its [yz] axis" "$TMP/qg/log.txt" && ok "fsi/empty layer warned with its move" ||
  ko "fsi/empty layer warned with its move" "$(grep "without fluid" "$TMP/qg/log.txt")"
"$SD" run cases/qiu_sinking.json --out "$TMP/qg2" --quiet --set dp=0.004 --set time.end=0.0001 \
  --set 'bodies[0].position=[0.074,0.07,0.131]' >/dev/null 2>&1
grep -qF "at its faces the fluid starts 0.50 | 0.50 (x), 0.50 | 0.50 (y)" "$TMP/qg2/log.txt" &&
  ! grep -q "without fluid" "$TMP/qg2/log.txt" && ok "fsi/the warned move aligns the faces" ||
  ko "fsi/the warned move aligns the faces" "$(grep "at its faces" "$TMP/qg2/log.txt")"
# probe.body_force is the load the body moved under: with one step between outputs, no gravity
# and no contact, M dV/dt over each step is the probed force, to the round-off of differencing
# V, about 1e-16 |V| / |dV| (measured 1.1e-14 of the largest force with symplectic and Verlet;
# 3.6e-12 with the contact potential, whose force, and so dV, is 300 times smaller).
BF='pipeline.output=[{"stage":"probe.body_force","name":"fx","body":"box","axis":"x"},{"stage":"probe.body_force","name":"fy","body":"box","axis":"y"},{"stage":"probe.body_force","name":"fz","body":"box","axis":"z"},"out.probes","out.bodies"]'
run "fsi/body force probe: symplectic run" "$SD" run $FM --out "$TMP/bfs" --quiet --set "$BF" \
  --set output.every=0.0002 --set time.end=0.03
run "fsi/body force probe: symplectic, M dV/dt" "$PY" tools/fsi_check.py load "$TMP/bfs" 1e-12
run "fsi/body force probe: Verlet run" "$SD" run $FM --out "$TMP/bfv" --quiet --set "$BF" \
  --set output.every=0.0002 --set time.end=0.03 --set 'integrator={"type":"verlet","corrective_every":40}'
run "fsi/body force probe: Verlet, M dV/dt" "$PY" tools/fsi_check.py load "$TMP/bfv" 1e-12
run "fsi/body force probe: contact potential run" "$SD" run $FM --out "$TMP/bfc" --quiet --set "$BF" \
  --set output.every=0.0002 --set time.end=0.03 --set 'pipeline.rates[2]=fsi.contact_potential'
run "fsi/body force probe: contact potential, M dV/dt" "$PY" tools/fsi_check.py load "$TMP/bfc" 1e-10
run "fsi/momentum: contact potential run" "$SD" run $FM --out "$TMP/fmc" --quiet --set 'pipeline.rates[2]=fsi.contact_potential'
run "fsi/momentum: contact potential conserved" "$PY" tools/fsi_check.py momentum "$TMP/fmc" 1e-12
FMD='pipeline.rates=["boundary.mdbc",{"stage":"sph.eos","clamp":false},{"stage":"sph.forces","alpha":0.05,"diffusion":"molteni","delta":0.1},"fsi.boundary_particles"]'
run "fsi/momentum: mDBC body particles run" "$SD" run $FM --out "$TMP/fmm" --quiet --set "$FMD"
run "fsi/momentum: mDBC body particles conserved" "$PY" tools/fsi_check.py momentum "$TMP/fmm" 1e-12
run "fsi/mDBC: 1 vs 2 threads equal" sh -c "'$SD' run $FM --out '$TMP/fmm1' --quiet --threads 1 --set '$FMD' && cmp '$TMP/fmm1/bodies.csv' '$TMP/fmm/bodies.csv'"
# sph.forces with each pair once (Newton's third law, blocks of cells in
# colours) and from both sides: momentum conserved either way, the once
# path the same bits on 1 and 2 threads, the two paths the same run up to
# round-off (8e-14 m/s measured on this run; 1e-9 is far below what any
# missing or doubled share would change, ~1e-3)
FMP() { printf 'pipeline.rates=["boundary.mdbc",{"stage":"sph.eos","clamp":false},{"stage":"sph.forces","alpha":0.05,"diffusion":"molteni","delta":0.1,"pairs":"%s"},"fsi.boundary_particles"]' "$1"; }
run "sph.forces/pairs once: runs" "$SD" run $FM --out "$TMP/fpo" --quiet --set "$(FMP once)"
run "sph.forces/pairs both: runs" "$SD" run $FM --out "$TMP/fpb" --quiet --set "$(FMP both)"
run "sph.forces/pairs once: momentum conserved" "$PY" tools/fsi_check.py momentum "$TMP/fpo" 1e-12
run "sph.forces/pairs both: momentum conserved" "$PY" tools/fsi_check.py momentum "$TMP/fpb" 1e-12
run "sph.forces/pairs once: 1 vs 2 threads equal" sh -c "'$SD' run $FM --out '$TMP/fpo1' --quiet --threads 1 --set '$(FMP once)' && cmp '$TMP/fpo1/bodies.csv' '$TMP/fpo/bodies.csv'"
run "sph.forces/pairs once vs both: round-off apart" "$PY" tests/compare_csv.py "$TMP/fpo/bodies.csv" "$TMP/fpb/bodies.csv" 1e-9
# precision single: the pair terms in float (dx and dv taken in double
# first), sums over particles in double.  Each pair's two shares round
# apart, so momentum holds to float's relative precision (2^-24 = 6e-8;
# measured 5e-10 once, 1.2e-9 both ways), and the run stays within float
# round-off of the double one (measured 5.6e-8 m/s on velocities of 0.47
# m/s; a 0.1 % error in one share shows as 9e-4, above).
run "sph.forces/precision single: runs" "$SD" run $FM --out "$TMP/fps" --quiet \
  --set "$(FMP once)" --set 'pipeline.rates[sph.forces].precision=single'
run "sph.forces/precision single: momentum conserved" "$PY" tools/fsi_check.py momentum "$TMP/fps" 6e-8
run "sph.forces/precision single: 1 vs 2 threads equal" sh -c "'$SD' run $FM --out '$TMP/fps1' --quiet --threads 1 --set '$(FMP once)' --set 'pipeline.rates[sph.forces].precision=single' && cmp '$TMP/fps1/bodies.csv' '$TMP/fps/bodies.csv'"
run "sph.forces/precision single vs double: float round-off apart" "$PY" tests/compare_csv.py "$TMP/fpo/bodies.csv" "$TMP/fps/bodies.csv" 1e-6
run "fsi/1 vs 2 threads equal" sh -c "'$SD' run $FM --out '$TMP/fm1' --quiet --threads 1 && cmp '$TMP/fm1/bodies.csv' '$TMP/fmb/bodies.csv'"
stop_continue "fsi/restart" "$TMP/fmr" 60 $FM
run "fsi/restart: bodies.csv equal" cmp "$TMP/fmr/bodies.csv" "$TMP/fmb/bodies.csv"
run "fsi/restart: probes.csv equal" cmp "$TMP/fmr/probes.csv" "$TMP/fmb/probes.csv"
FV='integrator={"type":"verlet","corrective_every":40}'
run "fsi/momentum: Verlet, boundary particles run" "$SD" run $FM --out "$TMP/fvb" --quiet --set "$FV"
run "fsi/momentum: Verlet, boundary particles conserved" "$PY" tools/fsi_check.py momentum "$TMP/fvb" 1e-12
run "fsi/momentum: Verlet, contact potential run" "$SD" run $FM --out "$TMP/fvc" --quiet --set "$FV" \
  --set 'pipeline.rates[2]=fsi.contact_potential'
run "fsi/momentum: Verlet, contact potential conserved" "$PY" tools/fsi_check.py momentum "$TMP/fvc" 1e-12
# The impulse is state: a restart between corrective steps (step 61; a corrective step every 40)
# must carry it, or the chains part.
stop_continue "fsi/restart Verlet" "$TMP/fvr" 61 $FM --set "$FV"
run "fsi/restart Verlet: bodies.csv equal" cmp "$TMP/fvr/bodies.csv" "$TMP/fvb/bodies.csv"
# fsi.seepage: the Qiu block starts on the floor under 52 mm of water and,
# in the experiment, rises 33 mm by t = 0.3 s.  Coarse (dp = 0.01 m): with
# the film under it the block rises (measured 39 mm; the bound, 20 mm, is
# well inside the experiment's rise); without it nothing presses on its
# bottom face and it stays down (measured 0.7 um; bound 1 mm).
QT="--set dp=0.01 --set time.end=0.3 --set pipeline.output[3]=null"
QS='pipeline.rates[5]=null' # the shipped case has fsi.seepage there: removed, no film
run "fsi/seepage: resting block run" "$SD" run cases/qiu_floating.json --out "$TMP/qs" --quiet $QT
run "fsi/seepage: no film run" "$SD" run cases/qiu_floating.json --out "$TMP/qn" --quiet $QT --set "$QS"
run "fsi/seepage: the film lifts the block off the floor" "$PY" - "$TMP/qs" "$TMP/qn" <<'PYEOF'
import csv, sys
def rise(d):
    rows = list(csv.DictReader(open(d + "/bodies.csv")))
    assert abs(float(rows[-1]["t"]) - 0.3) < 1e-9, rows[-1]
    return float(rows[-1]["z"]) - float(rows[0]["z"])
film, none = rise(sys.argv[1]), rise(sys.argv[2])
assert film > 0.02, film
assert abs(none) < 1e-3, none
PYEOF

echo "== the validation tools"
# A page's finished runs are archived (small files and the case's hash) and
# read back from the archive by a fresh checkout, whose out/ is empty.
mkdir -p "$TMP/archive"
run "tools/runs archive" "$PY" tests/check_runs_archive.py "$SD" "$TMP/archive"
# The same for the fluid section (shell): its long runs and their leak count.
mkdir -p "$TMP/fluid_archive"
run "tools/validate_lib fluid archive" env PY="$PY" sh tests/check_fluid_archive.sh "$SD" "$TMP/fluid_archive"
# The stream a canelas cube meets, read from a made-up run whose answer is known.
mkdir -p "$TMP/open_stream"
run "tools/runs open_stream" "$PY" tests/check_open_stream.py "$TMP/open_stream"
# The steady-drag fall model the data section fits to the Qiu cube.
run "tools/fall_model closed form and fits" "$PY" tests/check_fall_model.py
# The convergence guides the canelas1 pages read (a line to the target, a power law's limit).
run "tools/convergence fits" "$PY" tests/check_convergence.py
# tools/study.py: a study written as data runs each case under each
# variant, measures each run and writes its page; run again, it reuses the
# finished runs (runs nothing: no "study:" line) and writes the same page.
run "tools/study runs and writes its page" sh -c "SPHDEM='$SD' '$PY' tools/study.py tests/studies/tiny.json --out '$TMP/study' --page '$TMP/study/tiny.md' --threads 1 2>/dev/null >/dev/null && grep -q '^| fsi momentum | body.s velocity change (m/s) | 0\.00[0-9]* | 0\.00[0-9]* | 0\.00[0-9]* | [0-9.e-]* | [0-9.e-]* |' '$TMP/study/tiny.md'"
run "tools/study reuses finished runs" sh -c "cp '$TMP/study/tiny.md' '$TMP/study/first.md' && SPHDEM='$SD' '$PY' tools/study.py tests/studies/tiny.json --out '$TMP/study' --page '$TMP/study/tiny.md' --threads 1 2>'$TMP/study/err' >/dev/null && ! grep -q '^study:' '$TMP/study/err' && cmp '$TMP/study/first.md' '$TMP/study/tiny.md'"
# tools/stress.py on a suite of three ballistic runs: one holding its bounds
# (a report bound's miss stated, not counted), one the guard must stop, one
# missing a bound: the page has each row and the exit status is 1.
cat > "$TMP/stress.json" <<EOF
{"page": "$TMP/stress.md", "out": "$TMP/stress", "intro": "tiny",
 "cases": [
  {"name": "holds", "case": "cases/ballistic.json", "set": ["time.end=0.2"], "pushes": "p",
   "bounds": [{"what": "lowest mean z", "column": "z_mean", "stat": "min", "min": 0},
              {"what": "x_max under 0.1", "column": "x_max", "stat": "max", "max": 0.1, "report": "it flies"}]},
  {"name": "stops", "case": "cases/ballistic.json", "set": ["domain.max=[2,1,10]"], "pushes": "p",
   "expect": "unphysical", "message": "[1-9][0-9]* left the domain"},
  {"name": "misses", "case": "cases/ballistic.json", "set": ["time.end=0.2"], "pushes": "p",
   "bounds": [{"what": "x_max under 0.1", "column": "x_max", "stat": "max", "max": 0.1}]}]}
EOF
run "tools/stress: rows, the guard's stop, a miss (exit 1)" sh -c "SPHDEM='$SD' '$PY' tools/stress.py '$TMP/stress.json' --threads 1 >/dev/null 2>&1; [ \$? -eq 1 ] && grep -q '^| .holds. | p | lowest mean z [0-9.]* (>= 0); x_max under 0.1 [0-9.]* (<= 0.1) (not met: it flies) | yes |' '$TMP/stress.md' && grep -q '^| .stops. | p | stopped by the guard as expected: 100 of 1000 fluid particles lost' '$TMP/stress.md' && grep -q '^| .misses. | p | x_max under 0.1 [0-9.]* (<= 0.1) \*\*MISSED\*\* | \*\*no\*\* |' '$TMP/stress.md'"
# The accuracy page, speed against error and their metrics (tests/check_pages.py):
# made-up answers, then short real runs made, archived and read back.
mkdir -p "$TMP/pages"
run "tools/accuracy, report and their metrics" "$PY" tests/check_pages.py "$SD" "$TMP/pages"
# The README's table of shipped cases, written between its markers from sphdem check.
run "tools/cases_table writes the shipped cases" sh -c "cp README.md '$TMP/README.md' && '$PY' tools/cases_table.py '$SD' '$TMP/README.md' >/dev/null && grep -q '^| .canelas1. | .* | 3 | 0.02 | 242,324 | ' '$TMP/README.md' && [ \$(grep -c '^| .dem/' '$TMP/README.md') -eq 7 ]"

. tests/faults.sh

echo "== the readers fuzzed, briefly (make fuzz runs them longer)"
# The case reader (text, --set, validation), the STL reader and the
# checkpoint reader under
# libFuzzer with ASan and UBSan, 10 s each, after replaying every kept
# reproducer (tests/fuzz/run.sh); its own build, build-fuzz/.
run "fuzz: case, STL and checkpoint readers, 10 s each" sh -c "make -s FUZZ=1 build-fuzz/fuzz/fuzz_case build-fuzz/fuzz/fuzz_stl build-fuzz/fuzz/fuzz_checkpoint >'$TMP/fuzz_build.log' 2>&1 && BUILD=build-fuzz FUZZ_SECONDS=10 sh tests/fuzz/run.sh case stl checkpoint"

echo
echo "$pass passed, $failn failed"
[ "$failn" -eq 0 ] || { echo "failed:$failed"; exit 1; }
