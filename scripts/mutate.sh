#!/usr/bin/env bash
# mutate.sh [NAME...]: a small mutation check of the tests.  Each mutation
# below is one small change to the source (a fixed string replaced by sed
# in a copy of the work tree, in a temporary directory); the copy is
# rebuilt and the tests that should notice are run.  A mutation is KILLED
# when one of them fails, SURVIVED when all pass (a gap in the tests),
# INVALID when the mutant does not build, NOT-APPLIED when its string is no
# longer in the file (the list needs updating).  The unmutated copy must
# pass the same tests first.  Run by hand, not in the timed suite (about
# 3 minutes on 2 cores); exit 0 only if every mutation was applied and killed.
#   BUILD_TYPE (default RelWithDebInfo), KEEP=1 keeps the temporary tree.
set -euo pipefail
cd "$(dirname "$0")/.."
src=$PWD

# name @@ file @@ tests (ctest -R regex) @@ original text @@ mutated text
mutations=$(cat <<'EOF'
moment-arm-axial @@ runtime/mill/mill.c @@ ^test_cutforce$ @@ r[i] = z * a[i] + m->radius * u[i]; @@ r[i] = m->radius * u[i];
moment-arm-radial @@ runtime/mill/mill.c @@ ^test_cutforce$ @@ r[i] = z * a[i] + m->radius * u[i]; @@ r[i] = z * a[i];
tangential-ignores-dir @@ runtime/mill/mill.c @@ ^test_cutforce$ @@ df[i] = -ft * m->cfg.dir * tt[i] @@ df[i] = ft * tt[i]
radial-force-sign @@ runtime/mill/mill.c @@ ^test_cutforce$ @@ - fr * u[i] - fa * a[i]; @@ + fr * u[i] - fa * a[i];
force-rms-no-sqrt @@ runtime/millrun/millrun.c @@ ^cli_mill_stats$ @@ s.rms = sqrt(a->sq / a->n); @@ s.rms = a->sq / a->n;
force-min-wrong @@ runtime/millrun/millrun.c @@ ^cli_mill_stats$ @@ if (a->n == 0 || v < a->min) @@ if (a->n == 0 || v > a->min)
surface-rms-no-sqrt @@ runtime/mill/stock_compare.c @@ ^cli_mill_stats$ @@ e->rms = a->n ? sqrt(a->sum2 / a->n) : 0; @@ e->rms = a->n ? a->sum2 / a->n : 0;
surface-mean-of-squares @@ runtime/mill/stock_compare.c @@ ^cli_mill_stats$ @@ e->mean = a->n ? a->sum / a->n : 0; @@ e->mean = a->n ? a->sum2 / a->n : 0;
stiffness-no-xz @@ runtime/cli/cmd_inspect.c @@ ^cli_stiffness$ @@ C[r * 3 + c] += J[r * n + u] * J[c * n + u] / k; @@ C[r * 3 + c] += (r != c && r + c == 2) ? 0 : J[r * n + u] * J[c * n + u] / k;
stiffness-defaults-only @@ runtime/cli/cmd_inspect.c @@ ^cli_stiffness$ @@ double k = p[y->k_param]; @@ double k = t->param[y->k_param].value; (void)p;
eval-h-is-gravity @@ runtime/cli/cmd_eval.c @@ ^cli_eval$ @@ fm_json_nums(&j, "h", d->out[FM_H], n); @@ fm_json_nums(&j, "h", d->out[FM_F_GRAVITY], n);
eval-gravity-is-h @@ runtime/cli/cmd_eval.c @@ ^cli_eval$ @@ fm_json_nums(&j, "F_gravity", d->out[FM_F_GRAVITY], n); @@ fm_json_nums(&j, "F_gravity", d->out[FM_H], n);
eval-jdqd-wrong @@ runtime/cli/cmd_eval.c @@ ^cli_eval$ @@ fm_json_nums(&j, "Jdqd_tcp", d->out[FM_JDQD_TCP], 6); @@ fm_json_nums(&j, "Jdqd_tcp", d->out[FM_TCP_POSE], 6);
urdf-inertia-transposed @@ generator/urdf.c @@ ^cli_urdf_inertia$ @@ s += R[3 * i + k] * A[3 * k + m] * R[3 * j + m]; @@ s += R[3 * k + i] * A[3 * k + m] * R[3 * m + j];
eigen-rotation-wrong @@ generator/dyn_mass.c @@ ^(test_dyn|test_generated)$ @@ a[k][q] = s * akp + c * akq; @@ a[k][q] = s * akp - c * akq;
generated-constant @@ generated/tx200.c @@ ^test_generated$ @@ const double t35 = @@ const double t35 = 1e-3 +
EOF
)

want=("$@")
selected() { # name
    [ ${#want[@]} -eq 0 ] && return 0
    local w
    for w in "${want[@]}"; do [ "$w" = "$1" ] && return 0; done
    return 1
}
for w in "${want[@]}"; do
    grep -q "^$w @@ " <<<"$mutations" || { echo "mutate: no mutation named '$w'" >&2; exit 2; }
done
trim() { local s=$1; s=${s#"${s%%[![:space:]]*}"}; echo "${s%"${s##*[![:space:]]}"}"; }
# a fixed string as a sed pattern, and as its replacement
sed_pat() { printf '%s' "$1" | sed -e 's/[]\/$*.^[]/\\&/g'; }
sed_rep() { printf '%s' "$1" | sed -e 's/[\/&]/\\&/g'; }

tmp=$(mktemp -d /tmp/fm-mutate.XXXXXX)
[ "${KEEP:-0}" = 1 ] || trap 'rm -rf "$tmp"' EXIT
echo "mutate: copying the work tree to $tmp/src" >&2
mkdir -p "$tmp/src"
# tracked and untracked files as they are now (not those deleted since)
git ls-files -z -co --exclude-standard |
    while IFS= read -r -d '' f; do [ -e "$f" ] && printf '%s\0' "$f"; done |
    tar --null -T - -cf - | tar -xf - -C "$tmp/src"
b=$tmp/build
log=$tmp/log
echo "mutate: building the copy (no -Werror: a mutant may leave a variable unused)" >&2
cmake -S "$tmp/src" -B "$b" -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-RelWithDebInfo}" \
      -DFM_WERROR=OFF >"$log" 2>&1 || { cat "$log" >&2; exit 1; }
cmake --build "$b" -j"$(nproc)" >"$log" 2>&1 || { tail -30 "$log" >&2; echo "mutate: the unmutated copy does not build" >&2; exit 1; }

runtests() { # regex -> 0 if all pass
    (cd "$b" && ctest -R "$1" -j"$(nproc)" --timeout 300) >"$log" 2>&1
}

# the baseline: every test named below passes on the unmutated copy
regexes=$(while IFS= read -r line; do
    [ -n "$line" ] || continue
    name=$(trim "$(echo "$line" | awk -F' @@ ' '{print $1}')")
    if selected "$name"; then trim "$(echo "$line" | awk -F' @@ ' '{print $3}')"; fi
done <<<"$mutations" | sort -u)
for r in $regexes; do
    if ! runtests "$r"; then
        grep -E "Failed|Not Run" "$log" >&2 || true
        echo "mutate: the unmutated copy fails $r: fix that first" >&2
        exit 1
    fi
done
echo "mutate: baseline passes: $(echo $regexes | tr ' ' ' ')" >&2

killed=0 survived=0 other=0
printf '%-26s %-28s %s\n' "mutation" "file" "result"
while IFS= read -r line; do
    [ -n "$line" ] || continue
    IFS=$'\x1f' read -r name file tests from to \
        <<<"$(echo "$line" | awk -F' @@ ' -v OFS=$'\x1f' '{print $1, $2, $3, $4, $5}')"
    name=$(trim "$name"); file=$(trim "$file"); tests=$(trim "$tests")
    from=$(trim "$from"); to=$(trim "$to")
    selected "$name" || continue
    f=$tmp/src/$file
    cp "$f" "$tmp/orig"
    sed -i "s/$(sed_pat "$from")/$(sed_rep "$to")/" "$f"
    if cmp -s "$f" "$tmp/orig"; then
        result="NOT-APPLIED (text not found)"
        other=$((other + 1))
    elif ! cmake --build "$b" -j"$(nproc)" >"$log" 2>&1; then
        result="INVALID (does not build)"
        other=$((other + 1))
    elif runtests "$tests"; then
        result="SURVIVED ($tests all pass)"
        survived=$((survived + 1))
    else
        failed=$(grep -oE '[0-9]+ - [A-Za-z0-9_]+ \(Failed\)' "$log" | awk '{print $3}' | tr '\n' ' ')
        result="killed by ${failed:-$tests}"
        killed=$((killed + 1))
    fi
    printf '%-26s %-28s %s\n' "$name" "$file" "$result"
    cp "$tmp/orig" "$f" # restore (a newer mtime: rebuilt next time)
done <<<"$mutations"
# leave the build as the source is
cmake --build "$b" -j"$(nproc)" >"$log" 2>&1 || true
echo "mutate: $killed killed, $survived survived, $other not applied or invalid"
[ $survived -eq 0 ] && [ $other -eq 0 ]
