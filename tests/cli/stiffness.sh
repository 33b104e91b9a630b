#!/usr/bin/env bash
# flexmill inspect --stiffness against an independent computation: the
# static translational TCP compliance C = sum_u J_u J_u^T / k_u over the
# unactuated DOFs u of a group (joint springs, link springs, all), built
# here from `flexmill eval --json` (J_tcp, the parameters) and the DOF
# table of `flexmill inspect`, then the directional stiffness 1/C_ii and
# the full K = C^-1 (off-diagonal terms included) compared with what
# --stiffness prints.  TX200 at the milling pose (x-z coupling) and at a
# generic pose (every term coupled), with a stiffness parameter overridden.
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

M=$S/models/tx200.yaml
"$F" inspect "$M" > "$T/dofs.txt"; check "inspect DOF table" 0 $?
n=0
for state in "--pose milling" "--q 0.3,-0.4,0.5,0.7,-0.6,0.9 --param k_link2_x=5e6 --param k_link4_z=7e5"; do
    n=$((n + 1))
    # shellcheck disable=SC2086 # the state is several words on purpose
    "$F" eval "$M" $state --json > "$T/e$n.json"; check "eval $state" 0 $?
    # shellcheck disable=SC2086
    "$F" inspect "$M" $state --stiffness > "$T/s$n.txt"; check "inspect --stiffness $state" 0 $?
    python3 - "$T/dofs.txt" "$T/e$n.json" "$T/s$n.txt" <<'PY'; check "stiffness $state" 0 $?
import json, re, sys
dofs, ev, out = open(sys.argv[1]).read(), json.load(open(sys.argv[2])), open(sys.argv[3]).read()
n = ev["ndof"]
J = ev["J_tcp"]
assert len(J) == 6 and all(len(r) == n for r in J)
# the DOF table: index, name, joint type, actuated/unactuated, flex group,
# stiffness parameter name=default
springs = []
for m in re.finditer(r"^(\d+)\s+(\S+)\s+\S+\s+unactuated\s+(joint|link)\s+(\w+)=\S+", dofs, re.M):
    i, name, group, k = int(m.group(1)), m.group(2), m.group(3), m.group(4)
    assert ev["dof"][i] == name, (i, name)
    springs.append((i, group, ev["params"][k]))  # the value eval used
assert len(springs) == n - 6, springs
assert {g for _, g, _ in springs} == {"joint", "link"}

def compliance(group):
    C = [[0.0] * 3 for _ in range(3)]
    for i, g, k in springs:
        if group and g != group:
            continue
        for r in range(3):
            for c in range(3):
                C[r][c] += J[r][i] * J[c][i] / k
    return C

def inverse(A):  # 3x3 by cofactors
    a, b, c = A[0]; d, e, f = A[1]; g, h, i = A[2]
    co = [[e * i - f * h, c * h - b * i, b * f - c * e],
          [f * g - d * i, a * i - c * g, c * d - a * f],
          [d * h - e * g, b * g - a * h, a * e - b * d]]
    det = a * co[0][0] + b * co[1][0] + c * co[2][0]
    return [[co[r][s] / det for s in range(3)] for r in range(3)]

def near(what, got, want, scale):
    assert abs(got - want) <= 2e-5 * scale, (what, got, want, scale)

labels = {"joints only": "joint", "links only": "link", "all": None}
coupled = 0
for label, group in labels.items():
    C = compliance(group)
    # the directional row: 1/C_ii in N/um
    m = re.search(r"^  %s\s+(\S+)\s+(\S+)\s+(\S+)$" % re.escape(label), out, re.M)
    assert m, (label, out)
    for a in range(3):
        want = 1e-6 / C[a][a]
        near("%s k%s" % (label, "xyz"[a]), float(m.group(a + 1)), want, want)
    # K = C^-1, every entry
    m = re.search(r"K = C\^-1, %s \[N/um\]:\n(.*)\n(.*)\n(.*)\n" % re.escape(label), out)
    assert m, (label, out)
    got = [[float(x) for x in m.group(r + 1).split()] for r in range(3)]
    K = [[1e-6 * x for x in row] for row in inverse(C)]
    scale = max(abs(x) for row in K for x in row)
    for r in range(3):
        for c in range(3):
            near("%s K[%d][%d]" % (label, r, c), got[r][c], K[r][c], scale)
    coupled = max(coupled, abs(K[0][2]) / scale)
# the off-diagonal terms are large here: dropping one would show
assert coupled > 0.1, coupled
PY
done

[ $fails -eq 0 ] && echo "stiffness: all checks passed"
exit $((fails > 0))
