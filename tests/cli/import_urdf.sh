#!/usr/bin/env bash
# flexmill import-urdf: usage, exit codes, messages, and the written model
set -u
F=${FM_FLEXMILL:?}
S=${FM_SOURCE_DIR:?}
D=$S/tests/data/models/urdf
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fails=0
check() { # what expected actual
    if [ "$2" != "$3" ]; then echo "FAIL: $1: expected $2, got $3"; fails=$((fails + 1)); fi
}
has() { # what needle file
    if ! grep -qF -- "$2" "$3"; then echo "FAIL: $1: no '$2' in:"; cat "$3"; fails=$((fails + 1)); fi
}

"$F" import-urdf --help > "$T/help" 2>&1; check help 0 $?
has help "usage: flexmill import-urdf" "$T/help"
for o in "--freeze JOINT[=V]" --fix-inertia --strict --no-check --overlay --tcp \
         "--density RHO" "--package-path DIR" --inertia-from-geometry; do
    has "help $o" "$o" "$T/help"
done
"$F" import-urdf > /dev/null 2>&1; check "no arguments" 2 $?
"$F" import-urdf "$D/tree.urdf" 2> "$T/err"; check "no -o" 2 $?
has "no -o" "no output given" "$T/err"
"$F" import-urdf "$D/tree.urdf" --frobnicate -o "$T/m.yaml" 2> /dev/null; check "bad option" 2 $?
"$F" import-urdf "$D/tree.urdf" -o 2> /dev/null; check "-o without value" 2 $?

# success: a model that reads back, progress on stderr, nothing on stdout
"$F" import-urdf "$D/tree.urdf" --overlay "$D/overlay.yaml" --tcp tool \
    -o "$T/m.yaml" > "$T/out" 2> "$T/err"; check import 0 $?
check "stdout empty" 0 "$(wc -c < "$T/out")"
has import "7 DOFs (2 actuated), 10 parameters" "$T/err"
has yaml "tcp: {body: tool" "$T/m.yaml"
has yaml "flex: {triaxial: {kz: 100000" "$T/m.yaml"
ls "$T" | grep -q tmp && { echo "FAIL: temporary file left"; fails=$((fails + 1)); }

# bad input: exit 2, file:line:col, the previous output untouched
cp "$T/m.yaml" "$T/before"
"$F" import-urdf "$D/bad_floating.urdf" -o "$T/m.yaml" 2> "$T/err"; check "bad urdf" 2 $?
has "bad urdf" "bad_floating.urdf:27:1: joint 'rail' is floating: flexmill models fixed-base machines (the root link is the base); weld it at its origin with --freeze rail" "$T/err"
cmp -s "$T/m.yaml" "$T/before"; check "output kept" 0 $?
"$F" import-urdf "$D/tree.urdf" --overlay "$D/bad_overlay_joint.yaml" -o "$T/m.yaml" 2> "$T/err"
check "bad overlay" 2 $?
has "bad overlay" "bad_overlay_joint.yaml:2:1: no joint 'wrist'" "$T/err"
"$F" import-urdf "$T/missing.urdf" -o "$T/m.yaml" 2> "$T/err"; check "missing file" 2 $?
has "missing file" "cannot open" "$T/err"

# what real files need: renames and warnings on stderr, stdout empty
"$F" import-urdf "$D/names.urdf" -o "$T/n.yaml" > "$T/out" 2> "$T/err"; check names 0 $?
check "names stdout" 0 "$(wc -c < "$T/out")"
has names "names.urdf:5:1: note: link 'base' is body 'base_2' ('base' names the world frame of flexmill models)" "$T/err"
has names "M positive definite at the states checked" "$T/err"
has "names yaml" "# renamed: link 'arm-1' is body 'arm_1_2'" "$T/n.yaml"
"$F" import-urdf "$D/no_name.urdf" -o "$T/n.yaml" 2> "$T/err"; check "no name" 0 $?
has "no name" "no_name.urdf:3:1: warning: the <robot> has no name: named 'no_name' after the file" "$T/err"
"$F" import-urdf "$D/inertia.urdf" -o "$T/n.yaml" 2> "$T/err"; check inertia 0 $?
has inertia "inertia.urdf:15:1: warning: link 'plate': principal moments 0.01, 0.01, 0.021 violate the triangle inequality" "$T/err"
"$F" import-urdf "$D/inertia.urdf" --fix-inertia -o "$T/n.yaml" 2> "$T/err"; check fix 0 $?
has fix "corrected to 0.01, 0.01, 0.02 (--fix-inertia)" "$T/err"
"$F" import-urdf "$D/inertia.urdf" --strict -o "$T/n.yaml" 2> "$T/err"; check strict 2 $?
has strict "inertia.urdf:11:1: link 'rod': inertia is not positive definite (--strict)" "$T/err"
"$F" import-urdf "$D/inertia.urdf" --strict --fix-inertia -o "$T/n.yaml" 2> /dev/null; check "fix and strict" 2 $?

# mimic and --freeze: the fingers of a gripper
"$F" import-urdf "$D/gripper.urdf" -o "$T/g.yaml" 2> "$T/err"; check mimic 0 $?
has mimic "3 DOFs (3 actuated)" "$T/err"
has "mimic yaml" "mimic: {leader: leftfinger, multiplier: 1, offset: 0}" "$T/g.yaml"
"$F" import-urdf "$D/gripper.urdf" --freeze finger_joint1=0.02 -o "$T/g.yaml" 2> "$T/err"; check freeze 0 $?
has freeze "2 DOFs (2 actuated)" "$T/err"
has freeze "note: joint 'finger_joint2' mimics frozen 'finger_joint1': frozen at 0.02" "$T/err"
"$F" import-urdf "$D/gripper.urdf" --freeze finger_joint1=wide -o "$T/g.yaml" 2> "$T/err"; check "freeze value" 2 $?
has "freeze value" "--freeze finger_joint1=wide: expected JOINT or JOINT=VALUE" "$T/err"
"$F" import-urdf "$D/gripper.urdf" --freeze nope -o "$T/g.yaml" 2> "$T/err"; check "freeze joint" 2 $?
has "freeze joint" "--freeze nope: no joint 'nope' in the file" "$T/err"

# refusals, each with its cause; the previous output stays
cp "$T/g.yaml" "$T/before"
"$F" import-urdf "$D/massless_jaw.urdf" --strict -o "$T/g.yaml" 2> "$T/err"; check massless 2 $?
has massless "massless_jaw.urdf:8:1: joint 'jaw_joint' moves no mass and no inertia" "$T/err"
has massless "weld it with --freeze jaw_joint" "$T/err"
"$F" import-urdf "$D/massless_jaw.urdf" --freeze jaw_joint -o "$T/j.yaml" 2> /dev/null; check "massless frozen" 0 $?
"$F" import-urdf "$D/massless_jaw.urdf" -o "$T/j.yaml" 2> "$T/err"; check "massless default" 0 $?
has "massless default" "warning: joint 'jaw_joint' moves no mass and no inertia" "$T/err"
# a kinematics-only file: inertias from its geometry, found meshes,
# options checked
"$F" import-urdf "$D/kinematic.urdf" --density 2700 -o "$T/k.yaml" 2> "$T/err"; check geometry 0 $?
has geometry "4 links get mass and inertia from their geometry at a uniform 2700 kg/m^3" "$T/err"
has geometry "M positive definite at the states checked" "$T/err"
"$F" import-urdf "$D/kinematic_mesh.urdf" -o "$T/g.yaml" 2> "$T/err"; check "mesh missing" 2 $?
has "mesh missing" "kinematic_mesh.urdf:9:1: link 'arm' has no <inertial>, and its mesh 'package://fm_elsewhere/bar.stl' is not found" "$T/err"
"$F" import-urdf "$D/kinematic_mesh.urdf" --package-path "$D/pkgs" -o "$T/p.yaml" 2> /dev/null; check "package path" 0 $?
ROS_PACKAGE_PATH="$D/pkgs" "$F" import-urdf "$D/kinematic_mesh.urdf" -o "$T/p.yaml" 2> /dev/null; check "ROS_PACKAGE_PATH" 0 $?
"$F" import-urdf "$D/kinematic.urdf" --density -1 -o "$T/g.yaml" 2> "$T/err"; check "density" 2 $?
has density "--density needs a positive number" "$T/err"
"$F" import-urdf "$D/kinematic.urdf" --strict --inertia-from-geometry -o "$T/g.yaml" 2> "$T/err"; check "strict geometry" 2 $?
has "strict geometry" "--strict estimates no inertia from geometry" "$T/err"
"$F" import-urdf "$D/partial_geometry.urdf" --inertia-from-geometry -o "$T/a.yaml" 2> "$T/err"; check "geometry all" 0 $?
has "geometry all" "2 DOFs" "$T/err"
"$F" import-urdf "$D/not_spd.urdf" -o "$T/g.yaml" 2> "$T/err"; check "not spd" 2 $?
has "not spd" "the mass matrix M is not positive definite at q = (0): smallest eigenvalue -1e-05, along the DOFs disc; they move bodies whose inertias were kept as the file has them: disc" "$T/err"
"$F" import-urdf "$D/not_spd.urdf" --no-check -o "$T/s.yaml" 2> /dev/null; check "no check" 0 $?
"$F" import-urdf "$D/bad_only_floating.urdf" -o "$T/g.yaml" 2> "$T/err"; check "only floating" 2 $?
has "only floating" "the only movable joint of the robot is floating ('free')" "$T/err"
"$F" import-urdf "$D/robot.urdf.xacro" -o "$T/g.yaml" 2> "$T/err"; check xacro 2 $?
has xacro "robot.urdf.xacro: a .xacro file is xacro, not URDF: expand it first: xacro ROBOT.urdf.xacro > ROBOT.urdf" "$T/err"
"$F" import-urdf "$D/bad_xacro.urdf" -o "$T/g.yaml" 2> "$T/err"; check "xacro element" 2 $?
has "xacro element" "bad_xacro.urdf:3:1: <xacro:include> is xacro, not URDF" "$T/err"
cmp -s "$T/g.yaml" "$T/before"; check "output kept after refusals" 0 $?

# limits reach inspect
"$F" import-urdf "$D/limits.urdf" -o "$T/l.yaml" 2> /dev/null; check limits 0 $?
"$F" inspect "$T/l.yaml" > "$T/out" 2>&1; check "inspect limits" 0 $?
has "inspect limits" "[-1.7628, 1.7628]" "$T/out"
has "inspect damping" "joint damping damping_l1 = 0.5" "$T/out"
"$F" import-urdf "$D/gripper.urdf" -o "$T/m.yaml" 2> /dev/null
"$F" inspect "$T/m.yaml" > "$T/out" 2>&1; check "inspect mimic" 0 $?
has "inspect mimic" "mimic rightfinger" "$T/out"

# the shipped benchmark chain is what the script makes
bash "$S/scripts/make-chain-urdf.sh" 40 > "$T/chain40.urdf"; check script 0 $?
cmp -s "$T/chain40.urdf" "$S/models/chain40.urdf"; check "chain40.urdf current" 0 $?
bash "$S/scripts/make-chain-urdf.sh" 0 > /dev/null 2>&1; check "script usage" 2 $?
"$F" import-urdf "$T/chain40.urdf" -o "$T/c.yaml" 2> "$T/err"; check chain 0 $?
has chain "40 DOFs (40 actuated)" "$T/err"

[ $fails -eq 0 ] && echo "import_urdf: all checks passed"
exit $((fails > 0))
