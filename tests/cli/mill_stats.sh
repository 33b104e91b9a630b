#!/usr/bin/env bash
# The statistics in summary.json of `flexmill mill`, against independent
# values: the force statistics recomputed from forces.csv (mean, rms as the
# root of the mean of squares, min, max, over all steps and over the
# cutting ones), the surface errors from deviations.csv, and both against
# a closed form on a job whose answer is known: tests/data/jobs/straight.yaml
# (a_e = 5 mm, a_p = 2 mm along y through a 15 x 30 x 5 mm block, rays
# every 0.1 mm) with the tool 0.04 mm deeper than the path (job offset).
# The floor of the pass, under the 50 x 300 z-rays with x < 5 mm, is then
# 0.04 mm too low and nothing else changes: on the +z face (45000 ray
# ends) the deviation is -delta at 15000 of them and 0 elsewhere, so its
# mean is -delta/3, its rms delta/sqrt(3) and its max |d| delta.
set -u
F=${FM_FLEXMILL:?}
S=${FM_SOURCE_DIR:?}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
command -v python3 > /dev/null || { echo "FAIL: python3 not installed (run scripts/setup.sh)"; exit 1; }
fails=0
check() { # what expected actual
    if [ "$2" != "$3" ]; then echo "FAIL: $1: expected $2, got $3"; fails=$((fails + 1)); fi
}

sed -e "s|\.\./\.\./\.\./models|$S/models|" \
    -e 's|^  step: 2$|  step: 2\n  offset: [0, 0, -0.04]|' \
    "$S/tests/data/jobs/straight.yaml" > "$T/deeper.yaml"
grep -q '^  offset: \[0, 0, -0.04\]$' "$T/deeper.yaml"; check "job with an offset" 0 $?
"$F" mill "$T/deeper.yaml" -o "$T/out" --all-points 2> "$T/err"; check "flexmill mill" 0 $?
python3 - "$T/out" <<'PY'; check "summary statistics" 0 $?
import csv, json, math, os, sys
d = sys.argv[1]
s = json.load(open(os.path.join(d, "summary.json")))

def close(what, got, want, rel, floor=0.0):
    assert abs(got - want) <= rel * max(abs(want), floor), (what, got, want)

#---- forces: what forces.csv says, step by step ----
rows = list(csv.DictReader(open(os.path.join(d, "forces.csv"))))
assert len(rows) == s["steps"] and len(rows) > 1000, (len(rows), s["steps"])
cut = [r for r in rows if int(r["engaged"]) > 0]
assert s["steps_cutting"] == len(cut) and 0 < len(cut) < len(rows)
for key, sel in (("force", rows), ("force_cutting", cut)):
    for ax in "xyz":
        v = [float(r["F" + ax]) for r in sel]
        mean = sum(v) / len(v)
        rms = math.sqrt(sum(x * x for x in v) / len(v))
        st = s[key][ax]
        peak = max(abs(x) for x in v)
        assert peak > 10, (key, ax, peak)          # a real cut
        # forces.csv has 9 significant digits
        close(key + " mean " + ax, st["mean"], mean, 1e-6, peak)
        close(key + " rms " + ax, st["rms"], rms, 1e-6)
        close(key + " min " + ax, st["min"], min(v), 1e-7, peak)
        close(key + " max " + ax, st["max"], max(v), 1e-7, peak)
        assert st["rms"] >= abs(st["mean"]), st

#---- surface: what deviations.csv says, ray end by ray end ----
faces = {f: [] for f in ("-x", "+x", "-y", "+y", "-z", "+z")}
last, m = None, 0
for r in csv.DictReader(open(os.path.join(d, "deviations.csv"))):
    ray = (r["axis"], r["i"], r["j"])
    m = m + 1 if ray == last else 0            # ends alternate: start, end
    last = ray
    faces[("-" if m % 2 == 0 else "+") + r["axis"]].append(float(r["deviation"]))
se = s["surface_error"]
alld = [x for v in faces.values() for x in v]
for name, v in list(faces.items()) + [("all", alld)]:
    e = se[name]
    assert e["points"] == len(v), (name, e["points"], len(v))
    close(name + " mean", e["mean"], sum(v) / len(v), 1e-9, 1e-12)
    close(name + " rms", e["rms"], math.sqrt(sum(x * x for x in v) / len(v)), 1e-9, 1e-12)
    close(name + " max_abs", e["max_abs"], max(abs(x) for x in v), 1e-9, 1e-12)

#---- and the closed form of the deeper pass ----
delta = 0.04e-3
low = [x for x in faces["+z"] if abs(x) > 1e-9]
assert len(low) == 50 * 300 and len(faces["+z"]) == 150 * 300, (len(low), len(faces["+z"]))
assert all(abs(x + delta) < 1e-9 for x in low), (min(low), max(low))
assert all(abs(x) < 1e-9 for f in faces if f != "+z" for x in faces[f])
z = se["+z"]
close("+z mean", z["mean"], -delta / 3, 1e-6)
close("+z rms", z["rms"], delta / math.sqrt(3), 1e-6)
close("+z max_abs", z["max_abs"], delta, 1e-6)
n = len(alld)
close("all rms", se["all"]["rms"], delta * math.sqrt(15000 / n), 1e-6)
close("all mean", se["all"]["mean"], -delta * 15000 / n, 1e-6)
PY

[ $fails -eq 0 ] && echo "mill_stats: all checks passed"
exit $((fails > 0))
