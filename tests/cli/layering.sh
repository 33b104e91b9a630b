#!/usr/bin/env bash
# The layer order of docs/architecture.md, checked on the sources: every
# #include "..." of a stage names a header of the same stage or of a stage
# it may depend on, path-qualified; and the milling library links without
# the generator, libxml2 or LAPACK.
set -euo pipefail
src=${FM_SOURCE_DIR:?}
bin=${FM_BINARY_DIR:?}
cd "$src"

# stage -> the stages its files may include (besides itself)
declare -A allow=(
  [base]=""
  [generator]="base"
  [load]="base generator api"
  [api]="base"
  [mill]="base"
  [job]="base mill"
  [millrun]="base mill job"
  [traj]="base mill job"
  [ctrl]="base generator api load traj"
  [sim]="base generator api load mill job traj ctrl"
  [comp]="base generator api load mill job traj ctrl sim"
  [cli]="base generator api load mill job millrun traj ctrl sim comp cli"
)

stage_of() { # path of a file or an include -> its stage
  case $1 in
    base/*) echo base ;;
    generator/*) echo generator ;;
    flexmill.h|runtime/flexmill.h) echo api ;;
    runtime/*/*) local s=${1#runtime/}; echo "${s%%/*}" ;;
    */*) echo "${1%%/*}" ;;
    *) echo "?" ;;
  esac
}

bad=0 n=0
while IFS= read -r f; do
  from=$(stage_of "$f")
  [ -n "${allow[$from]+x}" ] || { echo "layering: $f: stage '$from' is not in the layer table"; bad=1; continue; }
  while IFS=: read -r line inc; do
    inc=${inc#*\"}; inc=${inc%%\"*}
    n=$((n + 1))
    if [[ $inc != */* && $inc != flexmill.h ]]; then
      echo "$f:$line: #include \"$inc\" is not path-qualified"; bad=1; continue
    fi
    to=$(stage_of "$inc")
    [ "$to" = "$from" ] && continue
    case " ${allow[$from]} " in
      *" $to "*) ;;
      *) echo "$f:$line: stage '$from' includes '$inc' of stage '$to', which is above it or beside it"; bad=1 ;;
    esac
  done < <(grep -n '^#include "' "$f" | sed 's/:#include/:#include/' || true)
done < <(git ls-files -co --exclude-standard 'base/*.[ch]' 'generator/*.[ch]' 'runtime/*.[ch]' 'runtime/*/*.[ch]')

# the milling library and its benchmark link neither the generator nor
# libxml2 nor LAPACK
link=$(find "$bin" -path '*bench_stock.dir/link.txt' | head -1)
[ -n "$link" ] || { echo "layering: no link line for bench_stock"; exit 1; }
if grep -Eq 'fmgen|fmload|xml2|lapack|blas|tcc' "$link"; then
  echo "layering: the milling library pulls in more than base:"; cat "$link"; bad=1
fi
[ $n -gt 50 ] || { echo "layering: only $n includes seen: the scan is broken"; exit 1; }
echo "layering: $n includes checked"
exit $bad
