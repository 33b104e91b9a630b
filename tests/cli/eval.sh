#!/usr/bin/env bash
# flexmill eval, inspect and bench on the shipped models: outputs, numbers
# with analytic values, and bad input
set -u
F=${FM_FLEXMILL:?}
S=${FM_SOURCE_DIR:?}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
export XDG_CACHE_HOME=$T/cache # never the user's cache
TM=$S/models/toolmass.yaml
fails=0
check() { # what expected actual
    if [ "$2" != "$3" ]; then echo "FAIL: $1: expected $2, got $3"; fails=$((fails + 1)); fi
}
has() { # what needle file
    if ! grep -qF -- "$2" "$3"; then echo "FAIL: $1: no '$2' in:"; cat "$3"; fails=$((fails + 1)); fi
}
# the numeric checks need python3 (scripts/setup.sh installs it): a
# missing tool fails the test, it never skips the checks
command -v python3 > /dev/null || { echo "FAIL: python3 not installed (run scripts/setup.sh)"; exit 1; }

#---- eval ----
"$F" eval --help > "$T/help"; check "eval --help" 0 $?
has "help: sign convention" "M(q) qdd + h(q,qd) = F_gravity + F_spring + tau" "$T/help"
has "help: bias" "h - F_gravity" "$T/help"

"$F" eval "$TM" --json > "$T/tm.json" 2> "$T/err"; check "eval --json" 0 $?
for k in ndof M h F_gravity F_spring tcp p R J_tcp Jdqd_tcp dof params; do
    has "json key $k" "\"$k\":" "$T/tm.json"
done
python3 -m json.tool "$T/tm.json" > /dev/null; check "valid JSON" 0 $?
# toolmass at rest: M = [[300,0,200,0],[0,250,0,200],[200,0,200,0],
# [0,200,0,200]] (carriages 50 kg each, tool 200 kg); TCP z down
python3 - "$T/tm.json" <<'PY'; check "toolmass M, TCP" 0 $?
import json, sys
d = json.load(open(sys.argv[1]))
assert d["ndof"] == 4 and d["dof"][2] == "tool_x", d
M = [[300, 0, 200, 0], [0, 250, 0, 200], [200, 0, 200, 0], [0, 200, 0, 200]]
assert all(abs(d["M"][i][j] - M[i][j]) < 1e-9 for i in range(4) for j in range(4)), d["M"]
assert abs(d["tcp"]["R"][2][2] + 1) < 1e-12, d["tcp"]
assert len(d["J_tcp"]) == 6 and len(d["J_tcp"][0]) == 4
PY

# springs: F = -(k q + d qd), with a parameter override
"$F" eval "$TM" --q 0,0,0.01,-0.02 --qd 0,0,0.5,0 --param k_tool_x=2e5 --json > "$T/s.json"
check "eval --q --qd --param" 0 $?
python3 - "$T/s.json" <<'PY'; check "F_spring values" 0 $?
import json, sys
d = json.load(open(sys.argv[1]))
F = d["F_spring"]
assert abs(F[2] - -(2e5 * 0.01 + 4e3 * 0.5)) < 1e-9, F
assert abs(F[3] - 1e5 * 0.02) < 1e-9, F
assert F[0] == 0 and F[1] == 0, F
assert abs(d["tcp"]["p"][0] - 0.01) < 1e-15 and abs(d["tcp"]["p"][1] + 0.02) < 1e-15
PY

# h, F_gravity, J and Jdot*qd against the closed form of the two-link arm
# (models/planar2r_flex.yaml, turned into a vertical plane: gravity along
# -y, plus a z part that must do no work), at a state with every velocity
# non-zero and h1 != h2.  Absolute link angles a = q0+q1 (s1 and its
# spring), a+b with b = q2+q3; link 2 carries the 30 kg tool at its tip.
# M = P^T M2 P + armatures (5 on s1, 2 on s2), P = [[1,1,0,0],[0,0,1,1]]
sed 's/^gravity: .*/gravity: [0, -9.81, -3]/' "$S/models/planar2r_flex.yaml" > "$T/p2v.yaml"
grep -q '^gravity: \[0, -9.81, -3\]$' "$T/p2v.yaml"; check "vertical planar2r" 0 $?
"$F" eval "$T/p2v.yaml" --q 0.3,0.01,-0.7,-0.02 --qd 0.5,0.1,-1.3,0.2 --json > "$T/p2v.json"
check "eval planar2r vertical" 0 $?
python3 - "$T/p2v.json" <<'PY'; check "planar2r h, F_gravity, J, Jdqd closed form" 0 $?
import json, math, sys
d = json.load(open(sys.argv[1]))
q, qd = d["q"], d["qd"]
a, b = q[0] + q[1], q[2] + q[3]
ad, bd = qd[0] + qd[1], qd[2] + qd[3]
l1, l2, g = 1.0, 0.8, 9.81
m1, c1, I1 = 100, 0.5, 8.3958333333333339       # link 1 (cylinder)
m2 = 60 + 30                                     # link 2 and the tool
c2 = (60 * 0.4 + 30 * 0.8) / m2
I2 = 3.2375 + 60 * (0.4 - c2) ** 2 + 30 * (0.8 - c2) ** 2
A = I1 + m1 * c1 ** 2 + m2 * l1 ** 2
B = I2 + m2 * c2 ** 2
C = m2 * l1 * c2
cb, sb = math.cos(b), math.sin(b)
M11, M12, M22 = A + B + 2 * C * cb, B + C * cb, B
M = [[M11, M11, M12, M12], [M11, M11, M12, M12],
     [M12, M12, M22, M22], [M12, M12, M22, M22]]
M[0][0] += 5
M[2][2] += 2
h1 = -C * sb * (2 * ad * bd + bd * bd)
h2 = C * sb * ad * ad
Fa = -g * ((m1 * c1 + m2 * l1) * math.cos(a) + m2 * c2 * math.cos(a + b))
Fb = -g * m2 * c2 * math.cos(a + b)
s1, co1, s12, c12 = math.sin(a), math.cos(a), math.sin(a + b), math.cos(a + b)
w2 = (ad + bd) ** 2
Jdqd = [-l1 * ad ** 2 * co1 - l2 * w2 * c12, -l1 * ad ** 2 * s1 - l2 * w2 * s12, 0, 0, 0, 0]
Ja = [-l1 * s1 - l2 * s12, l1 * co1 + l2 * c12, 0, 0, 0, 1]
Jb = [-l2 * s12, l2 * c12, 0, 0, 0, 1]
J = [[Ja[r], Ja[r], Jb[r], Jb[r]] for r in range(6)]
def near(what, got, want, tol):
    assert len(got) == len(want), (what, got, want)
    for x, y in zip(got, want):
        assert abs(x - y) <= tol, (what, got, want)
assert abs(h1 - h2) > 1, (h1, h2)                # the two rows differ
near("h", d["h"], [h1, h1, h2, h2], 1e-9)
near("F_gravity", d["F_gravity"], [Fa, Fa, Fb, Fb], 1e-9)
near("Jdqd_tcp", d["Jdqd_tcp"], Jdqd, 1e-12)
for r in range(6):
    near("J_tcp row %d" % r, d["J_tcp"][r], J[r], 1e-12)
for i in range(4):
    near("M row %d" % i, d["M"][i], M[i], 1e-9)
PY

# the rigid model: actuated DOFs only; two values on the flexible model
# mean the actuated ones
"$F" eval "$TM" --rigid --q 0.1,0.2 --json > "$T/r.json"; check "eval --rigid" 0 $?
has "rigid ndof" '"ndof": 2' "$T/r.json"
"$F" eval "$TM" --q 0.1,0.2 > "$T/f.txt"; check "eval actuated q" 0 $?
has "text mode" "TCP position p: 0.1 0.2 0" "$T/f.txt"
"$F" eval "$S/models/tx200.yaml" --rigid --pose milling > "$T/tx.txt"; check "tx200 rigid pose" 0 $?
has "tx200 text" "model tx200 (rigid, 6 DOF), pose milling" "$T/tx.txt"

# the system compiler, into the test's cache
"$F" eval "$TM" --backend cc --json > "$T/cc.json" 2> "$T/err"; check "eval --backend cc" 0 $?
has "cc progress" "compiling" "$T/err"
python3 - "$T/tm.json" "$T/cc.json" <<'PY'; check "cc = tcc" 0 $?
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
assert a["M"] == b["M"] and a["tcp"] == b["tcp"], (a, b)
PY

# bad usage and bad input: exit 2 with a message
"$F" eval "$TM" --q 1,2,3 2> "$T/err"; check "wrong count" 2 $?
has "wrong count message" "--q has 3 values, the flexible model has 4 DOFs" "$T/err"
"$F" eval "$TM" --q 1,x,3,4 2> "$T/err"; check "bad number" 2 $?
has "bad number message" "expected 4 comma-separated numbers" "$T/err"
"$F" eval "$TM" --qd 1,nan,3,4 2> /dev/null; check "nan" 2 $?
"$F" eval "$TM" --q 2> /dev/null; check "--q without value" 2 $?
"$F" eval "$TM" --pose nowhere 2> "$T/err"; check "unknown pose" 2 $?
has "pose list" "poses: milling" "$T/err"
"$F" eval "$TM" --param k_nope=1 2> "$T/err"; check "unknown param" 2 $?
has "param list" "k_tool_x" "$T/err"
"$F" eval "$TM" --param k_tool_x=abc 2> /dev/null; check "param value" 2 $?
"$F" eval "$TM" --backend gcc 2> /dev/null; check "bad backend" 2 $?
"$F" eval "$TM" --q 0,0 --pose milling 2> /dev/null; check "--q and --pose" 2 $?
"$F" eval "$TM" "$TM" 2> /dev/null; check "two models" 2 $?
printf 'name: broken\nbodies:\n  - {name: a, parent: base, joint: {type: hinge}}\n' > "$T/bad.yaml"
"$F" eval "$T/bad.yaml" 2> "$T/err"; check "bad model" 2 $?
grep -qE "^$T/bad.yaml:[0-9]+:[0-9]+: " "$T/err" || { echo "FAIL: no file:line:col in: $(cat "$T/err")"; fails=$((fails + 1)); }
"$F" eval "$T/missing.yaml" 2> /dev/null; check "missing model" 2 $?

#---- inspect ----
"$F" inspect "$TM" --entry 'M[0][2]' --stiffness > "$T/i.txt"; check "inspect" 0 $?
has "dof list" "tool_x               prismatic unactuated joint k_tool_x=100000" "$T/i.txt"
has "sparsity" "structural zeros: 8 of 16 entries" "$T/i.txt"
has "entry" "mass[0][2] = 200;" "$T/i.txt"
# 100 kN/m springs along x and y: 0.1 N/um; nothing along z
grep -E "^  all +0.1 +0.1 +inf$" "$T/i.txt" > /dev/null; check "toolmass stiffness" 0 $?
"$F" inspect "$S/models/tx200.yaml" --stiffness --pose milling > "$T/tx.txt"; check "tx200 stiffness" 0 $?
has "tx200 joints" "joints only" "$T/tx.txt"
has "tx200 K" "K = C^-1, all [N/um]:" "$T/tx.txt"
"$F" inspect "$TM" --rigid > "$T/ir.txt"; check "inspect --rigid" 0 $?
has "rigid sparsity" "structural zeros: 2 of 4 entries" "$T/ir.txt"
"$F" inspect "$TM" --entry 'M[4][0]' > "$T/o" 2> /dev/null; check "entry out of range" 2 $?
"$F" inspect "$TM" --entry 'X[0]' > "$T/o" 2> /dev/null; check "entry unknown" 2 $?
check "nothing printed before a usage error" 0 "$(wc -c < "$T/o")"
"$F" inspect "$TM" --rigid --stiffness 2> /dev/null; check "rigid stiffness" 2 $?
"$F" inspect "$TM" --pose milling 2> /dev/null; check "pose without stiffness" 2 $?

#---- bench ----
"$F" bench "$TM" --n 50 --repeats 3 --backend tcc > "$T/b.txt"; check "bench" 0 $?
has "bench table" "M+h [ns] med/min" "$T/b.txt"
has "bench fused" "M+h fused med/min" "$T/b.txt"
grep -qE "^tcc +[0-9.]+( +[0-9]+/[0-9]+ *){4}$" "$T/b.txt"; check "bench row" 0 $?
"$F" bench "$TM" --n 0 2> /dev/null; check "bench --n 0" 2 $?
"$F" bench "$TM" --backend xyz 2> /dev/null; check "bench backend" 2 $?

[ $fails -eq 0 ] && echo "eval: all checks passed"
exit $((fails > 0))
