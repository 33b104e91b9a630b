#!/usr/bin/env bash
# Install what is missing, build, and run the main job on the shipped
# default model and job.  Results go to out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
BUILD_DIR=build bash scripts/build.sh
fm=build/flexmill
mkdir -p out

echo "== generate the TX200 model (flexible and rigid) into out/generated" >&2
$fm gen models/tx200.yaml -o out/generated
echo "== evaluate it at the face-milling pose (out/tx200-eval.json)" >&2
$fm eval models/tx200.yaml --json > out/tx200-eval.json.tmp
mv out/tx200-eval.json.tmp out/tx200-eval.json
echo "== mill the paper's face-milling job (out/face-milling/)" >&2
$fm mill jobs/face-milling.yaml -o out/face-milling
echo "== simulate the flexible TX200 cutting the same pass (out/tx200-face/)" >&2
$fm simulate jobs/tx200-face.yaml -o out/tx200-face --progress
echo "== compensate its toolpath (out/tx200-comp/)" >&2
$fm compensate jobs/tx200-face.yaml -o out/tx200-comp --progress
echo "done: see out/; the compensation's report is $PWD/out/tx200-comp/report.html" >&2
