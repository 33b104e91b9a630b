#!/usr/bin/env bash
# The URDF inertial rotation against a hand computation, not against a
# file the importer wrote: tests/data/models/urdf/inertial_rpy.urdf hangs
# one body (diagonal principal inertia, turned by a general inertial rpy,
# CoM off the joint) on revolute joints about x, y and z at one point.  At
# q = 0 the angular velocity is qd, so the mass matrix of the imported
# model is the body's inertia about that point in world axes:
#     M(0) = R diag(Ixx, Iyy, Izz) R^T + m (|c|^2 1 - c c^T)
# with R = Rz(yaw) Ry(pitch) Rx(roll) (URDF's fixed-axis roll, pitch, yaw)
# built here from the elementary rotations.  R^T in place of R, or another
# angle order, gives a different M (checked below, so the case discriminates).
set -u
F=${FM_FLEXMILL:?}
S=${FM_SOURCE_DIR:?}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
export XDG_CACHE_HOME=$T/cache
command -v python3 > /dev/null || { echo "FAIL: python3 not installed (run scripts/setup.sh)"; exit 1; }
fails=0
check() { # what expected actual
    if [ "$2" != "$3" ]; then echo "FAIL: $1: expected $2, got $3"; fails=$((fails + 1)); fi
}

U=$S/tests/data/models/urdf/inertial_rpy.urdf
"$F" import-urdf "$U" -o "$T/m.yaml" 2> "$T/err"; check "import-urdf" 0 $?
"$F" eval "$T/m.yaml" --json > "$T/e.json"; check "eval at q = 0" 0 $?
python3 - "$T/e.json" <<'PY'; check "M(0) = R I R^T + m (|c|^2 1 - c c^T)" 0 $?
import json, math, sys
d = json.load(open(sys.argv[1]))
assert d["ndof"] == 3 and d["q"] == [0, 0, 0], d["q"]
# the values of inertial_rpy.urdf
m, c = 3.0, [0.02, -0.03, 0.05]
roll, pitch, yaw = 0.4, -0.7, 1.1
D = [[0.02, 0, 0], [0, 0.04, 0], [0, 0, 0.05]]

def mul(A, B):
    return [[sum(A[i][k] * B[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
def tr(A):
    return [[A[j][i] for j in range(3)] for i in range(3)]
def rx(a):
    return [[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]]
def ry(a):
    return [[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]]
def rz(a):
    return [[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]]

R = mul(rz(yaw), mul(ry(pitch), rx(roll)))
cc = sum(x * x for x in c)
P = [[m * ((cc if i == j else 0) - c[i] * c[j]) for j in range(3)] for i in range(3)]
def world(Rot):
    I = mul(Rot, mul(D, tr(Rot)))
    return [[I[i][j] + P[i][j] for j in range(3)] for i in range(3)]
want = world(R)
# the wrong conventions differ from it clearly
for wrong in (tr(R), mul(rx(roll), mul(ry(pitch), rz(yaw)))):
    W = world(wrong)
    assert max(abs(W[i][j] - want[i][j]) for i in range(3) for j in range(3)) > 1e-3
M = d["M"]
for i in range(3):
    for j in range(3):
        assert abs(M[i][j] - want[i][j]) < 1e-14, (i, j, M[i][j], want[i][j])
PY

[ $fails -eq 0 ] && echo "urdf_inertia: all checks passed"
exit $((fails > 0))
