#!/usr/bin/env bash
# flexmill mill's geometry outputs, read back by independent readers:
#  - workpiece.vtp through VTK's own XML reader (Debian's python3-vtk9:
#    scripts/setup.sh installs it; a missing reader is a failure): point
#    and triangle counts as summary.json says, the block's bounds, and the
#    deviation field's range on a pass milled 0.04 mm too deep
#    (tests/data/jobs/straight.yaml with a job offset, as mill_stats.sh):
#    -0.04 mm on the floor, 0 elsewhere;
#  - deviations.csv: the moved ends only (the 50 x 300 floor z-rays), and
#    every end with --all-points;
#  - workpiece.stl: the size its header says, and small: flat faces merged;
#  - the shipped face-milling job: STL under 5 MB, outputs faster than the
#    milling itself.
set -euo pipefail
fm=${FM_FLEXMILL:?}
src=${FM_SOURCE_DIR:?}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# Debian's python, where python3-vtk9 installs (a python3 earlier on PATH,
# e.g. pyenv's, does not see it)
py=/usr/bin/python3
[ -x "$py" ] || fail "$py missing (scripts/setup.sh installs python3)"
"$py" -c 'import vtkmodules.vtkIOXML' 2>/dev/null ||
    fail "VTK's Python reader missing: install python3-vtk9 (scripts/setup.sh)"

sed -e "s|\.\./\.\./\.\./models|$src/models|" \
    -e 's|^  step: 2$|  step: 2\n  offset: [0, 0, -0.04]|' \
    "$src/tests/data/jobs/straight.yaml" > "$tmp/deeper.yaml"
grep -q '^  offset: \[0, 0, -0.04\]$' "$tmp/deeper.yaml" || fail "job with an offset"
"$fm" mill "$tmp/deeper.yaml" -o "$tmp/moved" 2> "$tmp/err" || { cat "$tmp/err"; fail "mill"; }
"$fm" mill "$tmp/deeper.yaml" -o "$tmp/all" --all-points 2> "$tmp/err" || { cat "$tmp/err"; fail "mill --all-points"; }

"$py" - "$tmp/moved" "$tmp/all" <<'PY'
import csv, json, math, os, struct, sys
from vtkmodules.vtkCommonCore import vtkCommand, vtkOutputWindow
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

moved, alld = sys.argv[1], sys.argv[2]
s = json.load(open(os.path.join(moved, "summary.json")))
o = s["outputs"]
delta = 0.04e-3

# the .vtp through VTK's reader; any error it reports fails the test
errors = []
r = vtkXMLPolyDataReader()
r.AddObserver(vtkCommand.ErrorEvent, lambda *a: errors.append(a))
r.GetExecutive().AddObserver(vtkCommand.ErrorEvent, lambda *a: errors.append(a))
r.SetFileName(os.path.join(moved, "workpiece.vtp"))
assert r.CanReadFile(os.path.join(moved, "workpiece.vtp")), "VTK cannot read the .vtp"
r.Update()
assert not errors, errors
pd = r.GetOutput()
assert pd.GetNumberOfPoints() == o["vtp_points"] > 1000, (pd.GetNumberOfPoints(), o)
assert pd.GetNumberOfPolys() == o["stl_triangles"], (pd.GetNumberOfPolys(), o)
assert pd.GetNumberOfCells() == pd.GetNumberOfPolys()
b = pd.GetBounds()  # the block 15 x 30 x 5 mm, in m
want = (0, 15e-3, 0, 30e-3, -5e-3, 0)
assert all(abs(x - y) < 1e-6 for x, y in zip(b, want)), b
dev = pd.GetPointData().GetArray("deviation")
assert dev is not None and dev.GetNumberOfTuples() == pd.GetNumberOfPoints()
assert pd.GetPointData().GetScalars().GetName() == "deviation"
vals = [dev.GetValue(i) for i in range(dev.GetNumberOfTuples())]
fin = [v for v in vals if not math.isnan(v)]
lo, hi = min(fin), max(fin)
assert abs(lo + delta) < 1e-9 and 0 <= hi < 1e-9, (lo, hi)
floor = sum(1 for v in fin if abs(v + delta) < 1e-9)
zero = sum(1 for v in fin if v == 0)
assert floor > 100 and zero > 100, (floor, zero)
print("vtp: %d points, %d triangles, deviation in [%.3g, %.3g] m, %d floor "
      "points at -delta" % (pd.GetNumberOfPoints(), pd.GetNumberOfPolys(), lo, hi, floor))

# deviations.csv: the moved ends, or all of them
rows = list(csv.DictReader(open(os.path.join(moved, "deviations.csv"))))
assert len(rows) == o["csv_rows"] == 50 * 300, (len(rows), o["csv_rows"])
assert all(r["axis"] == "z" and abs(float(r["deviation"]) + delta) < 1e-9 for r in rows)
assert o["moved_threshold"] == 1e-7 and o["csv_all_points"] is False
sa = json.load(open(os.path.join(alld, "summary.json")))
rows = list(csv.DictReader(open(os.path.join(alld, "deviations.csv"))))
assert len(rows) == sa["outputs"]["csv_rows"] == sa["surface_error"]["all"]["points"], len(rows)
assert sa["outputs"]["csv_all_points"] is True

# the STL: 84 + 50 n bytes, n as summary.json says, and compact
stl = os.path.join(moved, "workpiece.stl")
with open(stl, "rb") as f:
    f.seek(80)
    n = struct.unpack("<I", f.read(4))[0]
size = os.path.getsize(stl)
assert size == 84 + 50 * n and n == o["stl_triangles"], (size, n)
assert o["lattice_quads_merged"] > 0.8 * o["lattice_quads"], o
assert n < 0.2 * 2 * o["lattice_quads"], (n, o["lattice_quads"])
print("stl: %d triangles (%d bytes) for %d lattice quads" % (n, size, o["lattice_quads"]))
PY

# the shipped job: what a user gets by default
"$fm" mill "$src/jobs/face-milling.yaml" -o "$tmp/face" 2> "$tmp/err" || { cat "$tmp/err"; fail "face-milling"; }
"$py" - "$tmp/face" <<'PY'
import json, os, sys
d = sys.argv[1]
s = json.load(open(os.path.join(d, "summary.json")))
stl = os.path.getsize(os.path.join(d, "workpiece.stl"))
vtp = os.path.getsize(os.path.join(d, "workpiece.vtp"))
csv = os.path.getsize(os.path.join(d, "deviations.csv"))
sec = s["seconds"]
print("face-milling: stl %.2f MB, vtp %.2f MB, deviations.csv %d bytes; "
      "outputs %.3f s, milling %.3f s" % (stl / 1e6, vtp / 1e6, csv, sec["outputs"], sec["mill"]))
assert stl < 5e6, stl
assert vtp < 5e6, vtp
assert sec["outputs"] < sec["mill"], sec
PY
echo "geometry.sh: ok"
