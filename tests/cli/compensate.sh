#!/usr/bin/env bash
# flexmill compensate on a short tool-mass job (tests/data/jobs/
# comp_toolmass_short.yaml, libtcc):
#  - a run with every stage (short limits: one L-BFGS evaluation, which
#    keeps its input) and --evaluate-on on a model 20% softer: every
#    output, no temporaries left; summary.json (each stage never worse
#    than its input, the error in matter reduced: the figures are
#    printed); trajectories.csv (columns, time grid, and its error
#    statistics recomputed against summary.json's for the initial,
#    repositioned and final nodes); path.nc; the plots; report.html
#    (self-contained: SVG inlined, no outside reference, unique ids);
#  - bad settings (negative threshold, empty bounds, unknown stage or
#    method, malformed numbers, unknown parameters) exit 2 with a message
#    that names them, and a missing gnuplot exits 1 before any
#    simulation; each leaves the previous result byte for byte;
#  - a run killed (SIGKILL, 3 s in) leaves the previous results byte for
#    byte.
set -euo pipefail
fm=${FM_FLEXMILL:?}
src=${FM_SOURCE_DIR:?}
job=$src/tests/data/jobs/comp_toolmass_short.yaml
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
command -v python3 >/dev/null || fail "python3 is required (scripts/setup.sh)"
command -v gnuplot >/dev/null || fail "gnuplot is required (scripts/setup.sh)"
comp() { "$fm" compensate "$@" --backend tcc; }

# --help on stdout, exit 0; bad usage exits 2
"$fm" compensate --help > "$tmp/help"
for w in "usage: flexmill compensate" path.nc trajectories.csv report.html \
         --chord-tol --evaluate-on; do
    grep -q -- "$w" "$tmp/help" || fail "--help does not mention $w"
done
set +e
"$fm" compensate >/dev/null 2>&1; [ $? -eq 2 ] || fail "no arguments: exit 2"
comp "$job" >/dev/null 2>&1; [ $? -eq 2 ] || fail "no -o: exit 2"
set -e

#---- a run with every stage ----
t0=$(date +%s.%N)
# L-BFGS with one evaluation: the optimiser's code path, and a stage that
# is not kept (its only point is its input; tests/test_comp.c runs a
# Gauss-Newton step that is)
comp "$job" -o "$tmp/good" --max-reposition 3 --threshold 0 --max-insert 1 \
    --method lbfgs --max-iter 1 \
    --evaluate-on "$src/models/toolmass.yaml" \
    --eval-param k_tool_x=8e4 --eval-param k_tool_y=8e4 --progress \
    2> "$tmp/progress" || fail "compensate: $(tail -3 "$tmp/progress")"
t1=$(date +%s.%N)
grep -q "^compensate: max |error| in matter .* report: $tmp/good/report.html" \
    "$tmp/progress" || fail "no closing line: $(tail -2 "$tmp/progress")"
outputs="nodes.yaml path.nc trajectories.csv summary.json report.html"
for p in deviation entry exit cost; do outputs="$outputs $p.svg $p.png"; done
for f in $outputs; do
    [ -s "$tmp/good/$f" ] || fail "$f missing or empty"
done
[ "$(ls -A "$tmp/good" | wc -l)" -eq "$(echo $outputs | wc -w)" ] ||
    fail "unexpected files left: $(ls -A "$tmp/good")"
for p in deviation entry exit cost; do
    head -c 8 "$tmp/good/$p.png" | od -An -c | grep -q "P   N   G" ||
        fail "$p.png is no PNG"
    grep -q "<svg" "$tmp/good/$p.svg" || fail "$p.svg is no SVG"
done
python3 - "$tmp/good" "$(python3 -c "print(round($t1 - $t0, 1))")" <<'PY'
import csv, json, math, re, sys
d, wall = sys.argv[1], sys.argv[2]
s = json.load(open(d + "/summary.json"))

# every stage ran, in order; none is worse than its input; one not kept
# leaves its input exactly
names = [st["name"] for st in s["stages"]]
assert names == ["initial", "mirror", "reposition", "insert", "optimise"], \
    names
for a, b in zip(s["stages"], s["stages"][1:]):
    ca, cb = a["error_in_matter"]["cost_eq8"], b["error_in_matter"]["cost_eq8"]
    assert cb <= ca, (b["name"], cb, ca)
    if not b["accepted"]:
        assert cb == ca and b["nodes"] == a["nodes"], (b["name"], cb, ca)
assert s["simulations"] == sum(st["simulations"] for st in s["stages"])
assert s["simulations"] == len(s["cost_history"])
assert s["nodes_initial"] == s["stages"][0]["nodes"]
assert s["stages"][-1]["nodes"] == s["nodes_initial"] + s["nodes_added"]
assert s["gcode"]["chord_tolerance"] == 1e-6 and s["gcode"]["moves"] > 10
for k in ("mirror", "reposition", "insert", "optimise", "method",
          "threshold", "bound_pos", "bound_vel", "max_iter"):
    assert k in s["settings"], k
assert s["settings"]["method"] == "lbfgs"

# the compensation reduces the error in matter
e0 = s["stages"][0]["error_in_matter"]
e1 = s["stages"][-1]["error_in_matter"]
r = s["reduction"]
print("compensate.sh: %d simulations, %.1f s wall (%s s with the outputs); "
      "in matter 3D max %.1f -> %.1f um (-%.1f%%), RMS %.1f -> %.1f um "
      "(-%.1f%%); normal max %.1f -> %.1f um (-%.1f%%), RMS -%.1f%%; "
      "surface RMS -%.1f%%" % (s["simulations"], s["seconds"], wall,
      e0["3d"]["max"] * 1e6, e1["3d"]["max"] * 1e6, 100 * r["max_3d"],
      e0["3d"]["rms"] * 1e6, e1["3d"]["rms"] * 1e6, 100 * r["rms_3d"],
      e0["normal"]["max"] * 1e6, e1["normal"]["max"] * 1e6,
      100 * r["max_normal"], 100 * r["rms_normal"], 100 * r["surface_rms"]))
assert r["max_3d"] > 0.5 and r["rms_3d"] > 0.6, r
assert r["max_normal"] > 0.5 and r["rms_normal"] > 0.6, r
assert r["surface_rms"] > 0.3, r

# --evaluate-on: both node sets replayed on the softer model
ev = s["evaluate_on"]
assert ev["model"].endswith("toolmass.yaml"), ev["model"]
u, c = ev["uncompensated"], ev["compensated"]
# 20% softer springs: more deviation before compensation
assert u["3d"]["max"] > e0["3d"]["max"], (u["3d"]["max"], e0["3d"]["max"])
assert c["3d"]["rms"] < u["3d"]["rms"], (c, u)
assert abs(ev["rms_3d_reduction"] - (1 - c["3d"]["rms"] / u["3d"]["rms"])) \
    < 1e-12
print("compensate.sh: on the 20%%-softer model the RMS reduction is "
      "%.1f%% (%.1f%% on the model compensated for), the max %.1f%%"
      % (100 * ev["rms_3d_reduction"], 100 * r["rms_3d"],
         100 * ev["max_3d_reduction"]))

# trajectories.csv: the columns, the time grid, and the same error as the
# stages' simulations: initial, repositioned (the input of stage 4) and
# final
stages3 = ["initial", "repositioned", "final"]
want = ["t", "in_matter", "x_ideal", "y_ideal", "z_ideal"]
for st in stages3:
    want += [f"{a}_{w}_{st}" for w in ("sent", "tcp") for a in "xyz"]
    want.append("dn_" + st)
rows = list(csv.reader(open(d + "/trajectories.csv")))
assert rows[0] == want, rows[0]
col = {n: i for i, n in enumerate(rows[0])}
rows = [[float(v) for v in r] for r in rows[1:]]
dt = 4 / 360 * 60 / 11250                       # 4 deg at 11250 rpm
t = [r[0] for r in rows]
assert t[0] == 0 and all(abs(b - a - dt) < 1e-9 for a, b in zip(t, t[1:]))
cut = [r for r in rows if r[1] == 1]
assert 0.5 * len(rows) < len(cut) < len(rows), (len(cut), len(rows))
ref = {"initial": s["stages"][0], "repositioned": s["stages"][3],
       "final": s["stages"][4]}
for st in stages3:
    d3 = [math.dist([r[col[a + "_tcp_" + st]] for a in "xyz"],
                    [r[col[a + "_ideal"]] for a in "xyz"]) for r in cut]
    # along the normal: the steps with a wall beside the tool (dn is 0
    # at the others: entry and exit)
    dn = [r[col["dn_" + st]] for r in cut if r[col["dn_" + st]] != 0]
    got = ref[st]["error_in_matter"]
    # stage 0's figures are of the path's own nodes, before the entry,
    # exit and middle nodes go in: the same curve to rounding, which the
    # integrator's step choice turns into ~1e-6 of the error
    tol3 = 1e-5 if st == "initial" else 1e-7
    for name, v, tol in (("3d", d3, tol3), ("normal", dn, 1e-5)):
        mx = max(abs(x) for x in v)
        rms = math.sqrt(sum(x * x for x in v) / len(v))
        assert abs(mx - got[name]["max"]) <= tol * got[name]["max"], \
            (st, name, mx, got[name]["max"])
        assert abs(rms - got[name]["rms"]) <= tol * got[name]["rms"], \
            (st, name, rms, got[name]["rms"])
# the initial path sent is the job's own (nodes inserted on the curve)
assert max(abs(r[col[a + "_sent_initial"]] - r[col[a + "_ideal"]])
           for r in rows for a in "xyz") < 1e-9
# the final one is not
assert max(abs(r[col["x_sent_final"]] - r[col["x_ideal"]])
           for r in rows) > 50e-6

# path.nc: the header states the tolerance; as many G1 as summary says
nc = open(d + "/path.nc").read().splitlines()
assert nc[0] == "%" and nc[-1] == "%", (nc[0], nc[-1])
assert any("chord tolerance 0.001 mm" in l for l in nc)
assert sum(l.startswith("G1 ") for l in nc) == s["gcode"]["moves"]
assert "S11250 M3" in nc and "M5" in nc

# report.html: self-contained, every stage, the settings, --evaluate-on
h = open(d + "/report.html").read()
assert h.startswith("<!DOCTYPE html>") and h.rstrip().endswith("</html>")
assert h.count("<svg") == 4 and h.count("</svg>") == 4
assert "<?xml" not in h and "<img" not in h and "src=" not in h.lower()
for ref_ in re.findall(r"""href=["']([^"']*)["']""", h):
    assert ref_.startswith("#") or re.fullmatch(r"[a-z]+\.(yaml|nc|csv|json)",
                                                ref_), ref_
ids = re.findall(r"""\bid=["']([^"']+)["']""", h)
assert len(ids) == len(set(ids)) and len(ids) > 20, "duplicate ids"
for w in names + ["Settings", "evaluate-on", "L-BFGS", "toolmass",
                  "k_tool_x", "chord tolerance"]:
    assert w.lower() in h.lower(), w
# the figures of the stage table, as the summary has them
assert "%.2f" % (e1["3d"]["max"] * 1e6) in h
PY

#---- motor torques: none for a prescribed motion; under computed torque,
# the three paths' peaks against the effort limits, a warning above one ----
python3 - "$tmp/good/summary.json" <<'PY'
import json, sys
assert json.load(open(sys.argv[1]))["motor_torque"] is None
PY
sed 's|armature: 5}|armature: 5, limits: {effort: 10}}|' \
    "$src/models/planar2r_flex.yaml" > "$tmp/limited.yaml"
sed -e "s|\.\./\.\./\.\./models/materials/|$src/models/materials/|" \
    -e "s|\.\./\.\./\.\./models/planar2r_flex.yaml|$tmp/limited.yaml|" \
    -e "s|to: \[0, 250, -2\]|to: [0, 20, -2]|" \
    "$src/tests/data/jobs/sim_planar2r_reach.yaml" > "$tmp/limited-job.yaml"
printf 'compensation:\n  stages: [mirror]\n' >> "$tmp/limited-job.yaml"
comp "$tmp/limited-job.yaml" -o "$tmp/limited" --no-plots 2> "$tmp/lim.err"
grep -q "compensate: warning: the compensated path: joint 's1' needs .* above its effort limit 10" "$tmp/lim.err" ||
    fail "no effort warning: $(cat "$tmp/lim.err")"
python3 - "$tmp/limited" <<'PY'
import csv, json, sys
d = sys.argv[1]
mt = json.load(open(d + "/summary.json"))["motor_torque"]
assert sorted(mt) == ["final", "initial", "repositioned"], mt
for k, v in mt.items():
    assert [j["joint"] for j in v] == ["s1", "s2"], v
    assert v[0]["limit"] == 10 and v[0]["exceeded"] is True, v
    assert v[1]["limit"] is None and not v[1]["exceeded"], v
    assert all(j["peak"] > 0 and j["t_peak"] >= 0 for j in v), v
# the mirror moves the path, and so what the motors must give
assert mt["final"][0]["peak"] != mt["initial"][0]["peak"], mt
PY

#---- the job's compensation section sets the defaults, options win ----
comp "$src/tests/data/jobs/comp_section.yaml" -o "$tmp/section" --no-plots \
    --method gauss-newton 2> /dev/null
python3 - "$tmp/section/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
c = s["settings"]
assert [st["name"] for st in s["stages"]] == ["initial", "mirror"], s["stages"]
assert c["mirror"] and not c["reposition"] and not c["insert"], c
assert not c["optimise"], c
assert c["method"] == "gauss-newton", c          # the option over the job
assert abs(c["threshold"] - 25e-6) < 1e-18, c    # um in the job
assert abs(c["min_spacing"] - 3e-3) < 1e-15, c   # mm in the job
assert c["opt_vel"] is False and c["max_iter"] == 4, c
PY

#---- failures: exit 2, a message, and the previous result untouched ----
cp -a "$tmp/good" "$tmp/ref"
# expect_fail REGEX ARGS...: run into $tmp/good, check exit 2, stderr
# against REGEX, and the directory against $tmp/ref
expect_fail() {
    local re=$1 rc
    shift
    set +e
    comp "$@" -o "$tmp/good" 2> "$tmp/err"
    rc=$?
    set -e
    [ $rc -eq 2 ] || fail "compensate $*: exit $rc, want 2: $(cat "$tmp/err")"
    grep -Eq -- "$re" "$tmp/err" ||
        fail "compensate $*: message '$(cat "$tmp/err")' does not match '$re'"
    diff -r "$tmp/ref" "$tmp/good" >/dev/null ||
        fail "compensate $*: the previous result changed"
}
# the job's compensation section: bad keys and values at file:line:col
expect_fail "comp_bad_key.yaml:49:3: unknown key 'opt_nodez'" \
    "$src/tests/data/jobs/comp_bad_key.yaml"
expect_fail "comp_bad_value.yaml:49:13: integer '-1' is out of range" \
    "$src/tests/data/jobs/comp_bad_value.yaml"
expect_fail "--cost: tcp or workpiece, not 'wall'" "$job" --cost wall
expect_fail "the workpiece cost has no residuals for Gauss-Newton" "$job" \
    --cost workpiece --method gauss-newton
expect_fail "threshold must be >= 0" "$job" --threshold -1
expect_fail "--threshold: 'x' is not a number" "$job" --threshold x
expect_fail "bounds must be > 0 \(an empty interval" "$job" --bound-pos 0
expect_fail "bounds must be > 0" "$job" --bound-vel -5
expect_fail "finite-difference steps must be > 0 and inside the bounds" \
    "$job" --bound-pos 0.0005
expect_fail "--stages: unknown stage 'foo' \(mirror, reposition, insert, optimise\)" \
    "$job" --stages foo
expect_fail "--stages: unknown stage 'mirrors'" "$job" --stages insert,mirrors
expect_fail "--method: lbfgs or gauss-newton, not 'newton'" "$job" \
    --method newton
expect_fail "--max-iter: '-1' is not a number in \[0, 1000\]" "$job" \
    --max-iter -1
expect_fail "--chord-tol: '0' is not a number" "$job" --chord-tol 0
expect_fail "unknown option '--bogus'" "$job" --bogus
expect_fail "no parameter 'k_bogus'" "$job" --param k_bogus=1
expect_fail "no parameter 'k_bogus'" "$job" \
    --evaluate-on "$src/models/toolmass.yaml" --eval-param k_bogus=2
expect_fail "$tmp/nojob.yaml" "$tmp/nojob.yaml"

# no gnuplot: refused before the simulations (exit 1), unless --no-plots
mkdir "$tmp/nopath"
set +e
PATH=$tmp/nopath "$fm" compensate "$job" -o "$tmp/good" --backend tcc \
    2> "$tmp/err"
rc=$?
set -e
[ $rc -eq 1 ] && grep -q "gnuplot does not run.*--no-plots" "$tmp/err" ||
    fail "no gnuplot: exit $rc, $(cat "$tmp/err")"
diff -r "$tmp/ref" "$tmp/good" >/dev/null ||
    fail "no gnuplot: the previous result changed"

#---- a killed run leaves the previous results intact ----
set +e
# (in a subshell, whose stderr takes the shell's "Killed")
(timeout -s KILL 3 "$fm" compensate "$job" -o "$tmp/good" --backend tcc \
    2> "$tmp/err"; exit $?) 2>/dev/null
rc=$?
set -e
[ $rc -eq 137 ] || fail "the run was not killed (exit $rc): make it longer"
for f in $outputs; do
    cmp -s "$tmp/ref/$f" "$tmp/good/$f" || fail "killed run: $f changed"
done
diff -r "$tmp/ref" "$tmp/good" >/dev/null ||
    fail "killed run left: $(diff -rq "$tmp/ref" "$tmp/good")"
echo "compensate.sh: ok"
