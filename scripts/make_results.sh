#!/usr/bin/env bash
# Regenerates docs/results.md: for every simulator scenario, sim -> setup -> track (supervised and
# --no-supervision) -> eval, then one table. Usage:
#   scripts/make_results.sh [BIN_DIR] [WORK_DIR]
# BIN_DIR defaults to build/bin, WORK_DIR (datasets, store, results) to a temporary folder.
# Set SCENARIOS="door-clean door-robot" to run a subset; DRIFT=0 skips the door-all 10 fps run.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$here/build/bin}"
work="${2:-$(mktemp -d /tmp/panelmark-results.XXXXXX)}"
pm="$bin/panelmark"
scenarios="${SCENARIOS:-door-clean door-robot door-people door-light door-curved door-rotated fender-people door-all}"
seed="${SEED:-1}"
mkdir -p "$work"
echo "work folder: $work" >&2

run_one() {  # name scenario [sim args...]
  local name="$1" scenario="$2"; shift 2
  local ds="$work/$name"
  if [ ! -f "$ds/station.json" ]; then
    rm -rf "$ds"
    "$pm" sim --scenario "$scenario" --out "$ds" --seed "$seed" --quiet "$@"
  fi
  local store="$work/store-$name" panel
  panel="$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['panel_type'])" "$ds/station.json")"
  rm -rf "$store"
  "$pm" setup --store "$store" --dataset "$ds" --panel-type "$panel" --json "$work/$name.setup.json" >&2
  for mode in supervised plain; do
    local flag=""
    [ "$mode" = plain ] && flag="--no-supervision"
    "$pm" track --store "$store" --panel-type "$panel" --dataset "$ds" $flag \
      --json "$work/$name.$mode.track.json" >&2
    "$pm" eval --dataset "$ds" --result "$work/$name.$mode.track.json" \
      --json "$work/$name.$mode.eval.json" >&2
  done
  echo "$name" >> "$work/runs.txt"
}

: > "$work/runs.txt"
for s in $scenarios; do run_one "$s" "$s"; done
if [ "${DRIFT:-1}" != 0 ]; then run_one "door-all-10fps" door-all --fps 10; fi

python3 "$here/scripts/results_table.py" "$work" > "$here/docs/results.md"
echo "wrote $here/docs/results.md" >&2
