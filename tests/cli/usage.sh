#!/usr/bin/env bash
# every subcommand listed by `flexmill --help`: --help works, bad usage
# exits 2; and the dispatcher's own exit codes
set -u
F=${FM_FLEXMILL:?}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fails=0
check() { # what expected actual
    if [ "$2" != "$3" ]; then echo "FAIL: $1: expected $2, got $3"; fails=$((fails + 1)); fi
}

"$F" --help > "$T/help"; check "flexmill --help" 0 $?
"$F" > /dev/null 2>&1; check "no command" 2 $?
"$F" frobnicate > /dev/null 2>&1; check "unknown command" 2 $?
"$F" --version > "$T/v"; check "--version" 0 $?
grep -q '^flexmill [0-9]' "$T/v" || { echo "FAIL: --version prints '$(cat "$T/v")'"; fails=$((fails + 1)); }

# the command list: the indented lines after "commands:"
cmds=$(sed -n '/^commands:/,/^$/p' "$T/help" | awk 'NF && $1 != "commands:" {print $1}')
n=$(echo "$cmds" | wc -w)
[ "$n" -ge 6 ] || { echo "FAIL: only $n commands listed"; fails=$((fails + 1)); }
for c in $cmds; do
    "$F" "$c" --help > "$T/out" 2> "$T/err"; check "$c --help" 0 $?
    grep -q "usage: flexmill $c" "$T/out" || { echo "FAIL: $c --help has no usage line"; fails=$((fails + 1)); }
    [ -s "$T/err" ] && { echo "FAIL: $c --help writes to stderr"; fails=$((fails + 1)); }
    "$F" "$c" -h > /dev/null 2>&1; check "$c -h" 0 $?
    "$F" "$c" --no-such-option > /dev/null 2> "$T/err"; check "$c --no-such-option" 2 $?
    [ -s "$T/err" ] || { echo "FAIL: $c: bad usage without a message"; fails=$((fails + 1)); }
    "$F" "$c" > /dev/null 2>&1; check "$c without arguments" 2 $?
done

# `flexmill help` is --help; `flexmill help CMD` is `CMD --help`; --version
# names the version, the build and the same commands; docs/cli.md has a
# row for each command
"$F" help > "$T/help2"; check "flexmill help" 0 $?
cmp -s "$T/help" "$T/help2" || { echo "FAIL: flexmill help differs from --help"; fails=$((fails + 1)); }
grep -q '^build: [A-Za-z]' "$T/v" || { echo "FAIL: --version names no build"; fails=$((fails + 1)); }
vcmds=$(sed -n 's/^commands: //p' "$T/v")
[ "$(echo $vcmds)" = "$(echo $cmds)" ] ||
    { echo "FAIL: --version lists '$vcmds', --help '$(echo $cmds)'"; fails=$((fails + 1)); }
src=${FM_SOURCE_DIR:-}
for c in $cmds; do
    "$F" help "$c" > "$T/h1"; check "help $c" 0 $?
    "$F" "$c" --help > "$T/h2"
    cmp -s "$T/h1" "$T/h2" || { echo "FAIL: help $c differs from $c --help"; fails=$((fails + 1)); }
    if [ -n "$src" ]; then
        grep -q "^| \`$c\` |" "$src/docs/cli.md" ||
            { echo "FAIL: docs/cli.md has no row for $c"; fails=$((fails + 1)); }
    fi
done
"$F" help frobnicate > /dev/null 2>&1; check "help of an unknown command" 2 $?

[ $fails -eq 0 ] && echo "usage: all checks passed"
exit $((fails > 0))
