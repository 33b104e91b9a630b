#!/usr/bin/env bash
# `cmake --install` into a temporary prefix, then a program outside the
# repository (tests/consumer/) built against that tree only, in C and in
# C++, once through pkg-config and once through find_package(flexmill): it
# loads the installed tx200.yaml, evaluates M, and must print the M that
# the installed `flexmill eval --json` prints at the same state.
set -euo pipefail
src=${FM_SOURCE_DIR:?}
bin=${FM_BINARY_DIR:?}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
prefix=$tmp/prefix

cmake --install "$bin" --prefix "$prefix" > "$tmp/install.log" ||
    { cat "$tmp/install.log"; fail "cmake --install"; }

# the installed tree
for f in bin/flexmill lib/libflexmill.a include/flexmill/flexmill.h \
         include/flexmill/base/base.h lib/pkgconfig/flexmill.pc \
         lib/cmake/flexmill/flexmillConfig.cmake \
         lib/cmake/flexmill/flexmillConfigVersion.cmake \
         share/flexmill/models/tx200.yaml \
         share/flexmill/models/materials/al6060.yaml \
         share/flexmill/jobs/face-milling.yaml \
         share/doc/flexmill/README.md share/doc/flexmill/docs/cli.md; do
    [ -e "$prefix/$f" ] || fail "$f not installed"
done
# every installed header has extern "C" guards and compiles alone as C
# and as C++ (a header that includes one not installed fails here)
n=0
while IFS= read -r h; do
    rel=${h#"$prefix/include/flexmill/"}
    grep -q 'extern "C"' "$h" || fail "$rel: no extern \"C\" guard"
    printf '#include "%s"\n' "$rel" > "$tmp/one.c"
    cc -std=c11 -Wall -Wextra -Werror -fsyntax-only -I"$prefix/include/flexmill" \
        "$tmp/one.c" || fail "$rel does not compile alone as C"
    c++ -x c++ -Wall -Wextra -Werror -fsyntax-only -I"$prefix/include/flexmill" \
        "$tmp/one.c" || fail "$rel does not compile alone as C++"
    n=$((n + 1))
done < <(find "$prefix/include" -name '*.h')
[ "$n" -ge 2 ] || fail "only $n headers installed"

fm=$prefix/bin/flexmill
model=$prefix/share/flexmill/models/tx200.yaml
# one version everywhere
export PKG_CONFIG_PATH=$prefix/lib/pkgconfig
v=$("$fm" --version | head -1 | awk '{print $2}')
[ "$v" = "$(pkg-config --modversion flexmill)" ] ||
    fail "flexmill --version says $v, flexmill.pc $(pkg-config --modversion flexmill)"

# the state: every DOF of the 40-DOF model, actuated and deflected
q=$(python3 -c 'print(",".join("%.3f" % (0.3 * ((7 * i) % 11 - 5) / 5 if i % 4 == 0 else 1e-3 * (i % 5 - 2)) for i in range(40)))')
"$fm" eval "$model" --q "$q" --json > "$tmp/ref.json"
# the installed executable finds its shipped models by a bare name
(cd "$tmp" && "$fm" eval tx200 --q "$q" --json > "$tmp/bare.json") ||
    fail "flexmill eval tx200 (a shipped model by name)"
cmp -s "$tmp/ref.json" "$tmp/bare.json" || fail "eval tx200 differs from eval $model"
(cd "$tmp" && "$fm" gen tx200.yaml -o "$tmp/gen" > /dev/null 2>&1) ||
    fail "flexmill gen tx200.yaml (a shipped model by name)"

# pkg-config (static: libflexmill exists only as an archive)
cflags=$(pkg-config --cflags flexmill)
libs=$(pkg-config --static --libs flexmill)
case " $cflags " in *" -I$prefix/include/flexmill "*|*"/include/flexmill "*) ;;
    *) fail "pkg-config --cflags: '$cflags'" ;; esac
# shellcheck disable=SC2086
cc -std=c11 -Wall -Wextra -Werror $cflags "$src/tests/consumer/consumer.c" \
    -o "$tmp/pc_c" $libs || fail "C consumer through pkg-config"
# shellcheck disable=SC2086
c++ -std=c++17 -Wall -Wextra -Werror $cflags "$src/tests/consumer/consumer.cpp" \
    -o "$tmp/pc_cxx" $libs || fail "C++ consumer through pkg-config"
# every object of the archive links with what flexmill.pc lists (a stage
# that links a library the .pc does not name fails here)
pclibs=${libs/-lflexmill/-Wl,--whole-archive -lflexmill -Wl,--no-whole-archive}
# shellcheck disable=SC2086
cc -std=c11 $cflags "$src/tests/consumer/consumer.c" -o "$tmp/pc_whole" $pclibs ||
    fail "every object of libflexmill.a with flexmill.pc's libraries ($libs)"

# find_package(flexmill)
cmake -S "$src/tests/consumer" -B "$tmp/cm" -DCMAKE_PREFIX_PATH="$prefix" \
    -DCMAKE_BUILD_TYPE=Release > "$tmp/cm.log" 2>&1 ||
    { cat "$tmp/cm.log"; fail "find_package(flexmill) consumer: configure"; }
cmake --build "$tmp/cm" > "$tmp/cmb.log" 2>&1 ||
    { cat "$tmp/cmb.log"; fail "find_package(flexmill) consumer: build"; }
[ "$(cat "$tmp/cm/datadir.txt")" -ef "$prefix/share/flexmill" ] ||
    fail "flexmill_DATADIR is '$(cat "$tmp/cm/datadir.txt")'"
# a version the package cannot satisfy is refused
mkdir -p "$tmp/v2"
cat > "$tmp/v2/CMakeLists.txt" <<'CM'
cmake_minimum_required(VERSION 3.25)
project(v2 LANGUAGES C)
find_package(flexmill 9.0 REQUIRED)
CM
if cmake -S "$tmp/v2" -B "$tmp/v2/b" -DCMAKE_PREFIX_PATH="$prefix" >/dev/null 2>&1; then
    fail "find_package(flexmill 9.0) accepted version $v"
fi

# the four programs, run away from the source and build trees
cd "$tmp"
for exe in pc_c pc_cxx pc_whole cm/consumer_c cm/consumer_cxx cm/consumer_whole; do
    "./$exe" "$model" "$q" > "$tmp/$(basename "$exe").out" ||
        fail "$exe exited $?"
    python3 - "$tmp/ref.json" "$tmp/$(basename "$exe").out" "$exe" <<'PY'
import json, sys
ref = json.load(open(sys.argv[1]))
lines = open(sys.argv[2]).read().split("\n")
name = sys.argv[3]
assert lines[0] == "model tx200 ndof 40", (name, lines[0])
# the model's value (models/tx200.yaml: spindle_mass 30 kg)
assert lines[1] == "spindle_mass 30", (name, lines[1])
M = [[float(x) for x in l.split()] for l in lines[2:42]]
R = ref["M"]
assert len(M) == 40 and all(len(r) == 40 for r in M), name
worst = max(abs(M[i][j] - R[i][j]) / (1e-12 + abs(R[i][i] * R[j][j]) ** 0.5)
            for i in range(40) for j in range(40))
assert worst < 1e-12, (name, worst)
# and the matrix is what a mass matrix must be at any state
assert all(M[i][j] == M[j][i] for i in range(40) for j in range(40)), name
assert min(M[i][i] for i in range(40)) > 0, name
print("%s: M matches flexmill eval (worst relative %.1e), M[0][0] = %.6g kg m^2"
      % (name, worst, M[0][0]))
PY
done
echo "install.sh: ok"
