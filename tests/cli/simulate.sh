#!/usr/bin/env bash
# flexmill simulate: a short run's outputs (timeseries.csv columns,
# summary.json keys, deviation statistics recomputed from the CSV),
# determinism, --param, plots; bad input and failing runs exit 1 or 2 with
# their place (file:line:col, or the simulated time) and leave a previous
# result in the output directory byte for byte as it was.
set -euo pipefail
fm=${FM_FLEXMILL:?}
src=${FM_SOURCE_DIR:?}
jobs=$src/tests/data/jobs
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
command -v python3 >/dev/null || fail "python3 is required (scripts/setup.sh)"
command -v gnuplot >/dev/null || fail "gnuplot is required (scripts/setup.sh)"
sim() { "$fm" simulate "$@" --backend tcc; }

# --help on stdout, exit 0; bad usage exits 2
"$fm" simulate --help | grep -q "usage: flexmill simulate" || fail "--help"
set +e
"$fm" simulate >/dev/null 2>&1; [ $? -eq 2 ] || fail "no arguments: exit 2"
sim "$jobs/sim_toolmass_short.yaml" >/dev/null 2>&1
[ $? -eq 2 ] || fail "no -o: exit 2"
sim "$jobs/sim_toolmass_short.yaml" -o "$tmp/x" --bogus >/dev/null 2>&1
[ $? -eq 2 ] || fail "unknown option: exit 2"
set -e

#---- a good run: the tool mass, 10 mm of cut, with plots ----
sim "$jobs/sim_toolmass_short.yaml" -o "$tmp/good" --progress \
    2> "$tmp/progress"
grep -q "^simulate: .* real time" "$tmp/progress" ||
    fail "no closing progress line: $(tail -3 "$tmp/progress")"
for f in timeseries.csv workpiece.stl summary.json deviation.svg \
         deviation.png forces.svg forces.png; do
    [ -s "$tmp/good/$f" ] || fail "$f missing or empty"
done
[ -z "$(find "$tmp/good" -name '*.tmp*')" ] || fail "temporary files left"
head -1 "$tmp/good/timeseries.csv" | grep -qx \
    "t,phi,x_t,y_t,z_t,x,y,z,dx,dy,dz,dn,in_matter,engaged,x_s,y_s,z_s,q0,q1,q2,q3,u0,u1,Fx,Fy,Fz,Mx,My,Mz" ||
    fail "timeseries.csv header: $(head -1 "$tmp/good/timeseries.csv")"
python3 - "$tmp/good" <<'PY'
import csv, json, math, sys
d = sys.argv[1]
s = json.load(open(d + "/summary.json"))
def keys(obj, want, where):
    missing = set(want) - set(obj)
    assert not missing, f"{where}: missing {sorted(missing)}"
keys(s, ["job", "model", "drive", "steps", "steps_in_matter", "dt",
         "duration", "deviation_in_matter", "surface_error", "performance",
         "integrator"], "summary.json")
keys(s["deviation_in_matter"], ["units", "normal", "3d"], "deviation")
for k in ("normal", "3d"):
    keys(s["deviation_in_matter"][k], ["max", "rms", "mean"], k)
keys(s["surface_error"], ["rms", "max_abs", "mean", "points"], "surface")
keys(s["performance"], ["wall_seconds", "real_time_factor", "us_per_step",
                        "dynamics_s", "linear_solver_s", "milling_s",
                        "ik_s"], "performance")
keys(s["integrator"], ["method", "ida_steps", "residuals",
                       "newton_iterations", "setups", "solves",
                       "error_test_failures", "convergence_failures",
                       "ik_calls"], "integrator")
assert s["model"] == "toolmass" and s["drive"] == "prescribed", s
rows = list(csv.DictReader(open(d + "/timeseries.csv")))
assert len(rows) == s["steps"], (len(rows), s["steps"])
dt = 2 / 360 * 60 / 11250                      # 2 deg at 11250 rpm
assert abs(s["dt"] / dt - 1) < 1e-12, s["dt"]
t = [float(r["t"]) for r in rows]
assert t[0] == 0 and all(abs(b - a - dt) < 1e-9 for a, b in zip(t, t[1:]))
assert abs(t[-1] - s["duration"]) <= dt, (t[-1], s["duration"])
# the deviation columns are the TCP minus the ideal path (x_t); with no
# compensation the path sent to the robot (x_s) is the ideal one
for r in rows[::50]:
    for a in "xyz":
        dev = float(r[a]) - float(r[a + "_t"])
        assert abs(dev - float(r["d" + a])) <= 2e-12 + 1e-5 * abs(dev), r
        assert r[a + "_s"] == r[a + "_t"], r
# a cutting force exactly when a tooth cuts; teeth cut only in matter
force = lambda r: any(float(r[f]) != 0 for f in ("Fx", "Fy", "Fz"))
assert all(force(r) == (int(r["engaged"]) > 0) for r in rows)
eng = sum(int(r["engaged"]) > 0 for r in rows)
assert eng > 0.3 * len(rows), (eng, len(rows))
assert all(r["in_matter"] == "1" for r in rows if int(r["engaged"]) > 0)
# the statistics of summary.json from the rows in matter
cut = [r for r in rows if r["in_matter"] == "1"]
assert len(cut) == s["steps_in_matter"] and len(cut) > 0.8 * len(rows), \
    (len(cut), s["steps_in_matter"], len(rows))
# (along the normal only where there is a wall: the ideal workpiece has
# material beside the tool, which in this job (block y from 0 to 30 mm in
# the stock frame, placed at y = -15 mm) is where y_t >= -15 mm; before,
# at the start, the tool is in matter but has no wall, and dn is 0; so is
# it at the last step, where the tool stops and the feed gives no normal)
assert cut[-1] is rows[-1] and float(rows[-1]["dn"]) == 0
wall = [r for r in cut[:-1] if float(r["y_t"]) >= -0.015]
assert 0.5 * len(cut) < len(wall) < len(cut), (len(wall), len(cut))
assert all(float(r["dn"]) == 0 for r in cut if float(r["y_t"]) < -0.015)
assert all(float(r["dn"]) == float(r["dx"]) for r in wall)  # normal +x
dn = [float(r["dn"]) for r in wall]
d3 = [math.sqrt(sum(float(r[c]) ** 2 for c in ("dx", "dy", "dz")))
      for r in cut]
for name, v in (("normal", dn), ("3d", d3)):
    want = {"max": max(abs(x) for x in v),
            "rms": math.sqrt(sum(x * x for x in v) / len(v)),
            "mean": sum(v) / len(v)}
    got = s["deviation_in_matter"][name]
    for k in want:   # the CSV holds 6 digits
        assert abs(got[k] - want[k]) <= 1e-5 * abs(want[k]) + 1e-12, \
            (name, k, got[k], want[k])
# the tool mass is pushed off the wall (down milling, feed +y): the
# deviation along the wall normal is a sizeable fraction of a mm, negative
m = s["deviation_in_matter"]["normal"]
assert 50e-6 < m["max"] < 2e-3 and m["mean"] < 0, m
# a prescribed motion has no motor torque
assert s["motor_torque"] is None, s["motor_torque"]
PY
# computed torque: the peaks are those of the CSV's u columns, against
# the model's effort limits: one given below the peak warns
sed 's|armature: 5}|armature: 5, limits: {effort: 10}}|' \
    "$src/models/planar2r_flex.yaml" > "$tmp/limited.yaml"
grep -q "effort: 10" "$tmp/limited.yaml" || fail "no effort limit written"
sed -e "s|\.\./\.\./\.\./models/materials/|$src/models/materials/|" \
    -e "s|\.\./\.\./\.\./models/planar2r_flex.yaml|$tmp/limited.yaml|" \
    -e "s|to: \[0, 250, -2\]|to: [0, 20, -2]|" \
    "$jobs/sim_planar2r_reach.yaml" > "$tmp/limited-job.yaml"
sim "$tmp/limited-job.yaml" -o "$tmp/limited" --no-plots 2> "$tmp/lim.err"
grep -q "warning: joint 's1' needs .* above its effort limit 10: its drive would saturate" "$tmp/lim.err" ||
    fail "no effort warning: $(cat "$tmp/lim.err")"
python3 - "$tmp/limited" <<'PY'
import csv, json, sys
d = sys.argv[1]
mt = json.load(open(d + "/summary.json"))["motor_torque"]
rows = list(csv.DictReader(open(d + "/timeseries.csv")))
assert len(mt) == 2, mt
for i, j in enumerate(mt):
    u = [abs(float(r["u%d" % i])) for r in rows]
    k = max(range(len(u)), key=u.__getitem__)
    assert abs(j["peak"] - u[k]) <= 1e-5 * u[k] and j["peak"] > 0, (j, u[k])
    assert abs(j["t_peak"] - float(rows[k]["t"])) < 1e-9, (j, rows[k]["t"])
assert mt[0]["limit"] == 10 and mt[0]["exceeded"] is True, mt
assert mt[1]["limit"] is None and mt[1]["exceeded"] is False, mt
PY
grep -q "<svg" "$tmp/good/deviation.svg" || fail "deviation.svg is no SVG"
# the same run again, without plots: the same bytes
sim "$jobs/sim_toolmass_short.yaml" -o "$tmp/again" --no-plots
for f in timeseries.csv workpiece.stl; do
    cmp -s "$tmp/good/$f" "$tmp/again/$f" || fail "$f differs between runs"
done
# --param is applied: twice the spring stiffness, less deviation
sim "$jobs/sim_toolmass_short.yaml" -o "$tmp/stiff" --no-plots \
    --param k_tool_x=2e5 --param k_tool_y=2e5
python3 - "$tmp/good/summary.json" "$tmp/stiff/summary.json" <<'PY'
import json, sys
a, b = (json.load(open(f))["deviation_in_matter"]["normal"]["max"]
        for f in sys.argv[1:])
assert 0.3 < b / a < 0.7, (a, b)
PY

#---- failures: exit code, message, and the previous result untouched ----
cp -a "$tmp/good" "$tmp/ref"
# expect_fail CODES REGEX ARGS...: run into $tmp/good, check the exit code
# (one of CODES), stderr against REGEX, and the directory against $tmp/ref
expect_fail() {
    local codes=$1 re=$2 rc
    shift 2
    set +e
    sim "$@" -o "$tmp/good" --no-plots 2> "$tmp/err"
    rc=$?
    set -e
    [[ " $codes " == *" $rc "* ]] ||
        fail "simulate $*: exit $rc, want $codes: $(cat "$tmp/err")"
    grep -Eq "$re" "$tmp/err" ||
        fail "simulate $*: message '$(cat "$tmp/err")' does not match '$re'"
    diff -r "$tmp/ref" "$tmp/good" >/dev/null ||
        fail "simulate $*: the previous result changed: $(diff -rq "$tmp/ref" "$tmp/good")"
}
# the first target out of reach: the inverse kinematics fails at t = 0
expect_fail "1 2" "t = 0\.0+ s: inverse kinematics failed .*unreachable" \
    "$jobs/sim_tx200_far.yaml"
# out of reach mid-pass (0.16 s): the run stops at that time, after it has
# written thousands of rows to its temporary timeseries.csv
expect_fail "1 2" "^t = 0\.1[56][0-9]* s: " "$jobs/sim_planar2r_reach.yaml"
# gains missing or negative: exit 2 at file:line:col
expect_fail 2 "^$jobs/sim_bad_kd_missing.yaml:27:3: missing 'kd'" \
    "$jobs/sim_bad_kd_missing.yaml"
expect_fail 2 "^$jobs/sim_bad_kp_negative.yaml:29:13: -100 is out of range" \
    "$jobs/sim_bad_kp_negative.yaml"
# a parameter the model lacks: in the job (file:line:col), or --param
expect_fail 2 "^$jobs/sim_bad_param.yaml:26:27: .*no parameter 'k_bogus'" \
    "$jobs/sim_bad_param.yaml"
expect_fail 2 "no parameter 'k_bogus'" "$jobs/sim_toolmass_short.yaml" \
    --param k_bogus=1
expect_fail 2 "want NAME=VALUE" "$jobs/sim_toolmass_short.yaml" \
    --param k_tool_x
expect_fail 2 "'1e5x' is not a number" "$jobs/sim_toolmass_short.yaml" \
    --param k_tool_x=1e5x
expect_fail 2 "every: '0' is not a whole number" \
    "$jobs/sim_toolmass_short.yaml" --every 0
# --every 7: every 7th row of the full run, the same summary figures
sim "$jobs/sim_toolmass_short.yaml" -o "$tmp/every" --every 7 --no-plots
python3 - "$tmp/good" "$tmp/every" <<'PY'
import json, sys
full = open(sys.argv[1] + "/timeseries.csv").read().splitlines()
some = open(sys.argv[2] + "/timeseries.csv").read().splitlines()
assert some[0] == full[0], "header"
assert some[1:] == full[1::7], (len(some), len(full))
a = json.load(open(sys.argv[1] + "/summary.json"))["deviation_in_matter"]
b = json.load(open(sys.argv[2] + "/summary.json"))["deviation_in_matter"]
assert a == b, (a, b)
PY
# a model without a TCP
grep -v '^tcp:' "$src/models/toolmass.yaml" > "$tmp/notcp.yaml"
line=$(grep -n '^tcp:' "$src/models/toolmass.yaml" | cut -d: -f1)
[ -n "$line" ] || fail "models/toolmass.yaml has no tcp line"
expect_fail 2 "^$tmp/notcp.yaml:[0-9]+:[0-9]+: missing 'tcp'" \
    "$jobs/sim_toolmass_short.yaml" --model "$tmp/notcp.yaml"
echo "simulate.sh: ok"
