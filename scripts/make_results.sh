#!/usr/bin/env bash
# Regenerates docs/results.md: for every simulator scenario, sim -> setup -> track (supervised and
# --no-supervision) -> eval, then one table. Usage:
#   scripts/make_results.sh [BIN_DIR] [WORK_DIR]
# BIN_DIR defaults to build/bin, WORK_DIR (datasets, store, results) to a temporary folder.
# PM_SIM=BINARY renders with another panelmark binary. Set SCENARIOS="door-clean door-robot" to run a subset; DRIFT=0 skips the door-all 10 fps run.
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
    "${PM_SIM:-$pm}" sim --scenario "$scenario" --out "$ds" --seed "$seed" --quiet "$@"
  fi
  local store="$work/store-$name" panel
  panel="$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['panel_type'])" "$ds/station.json")"
  rm -rf "$store"
  echo "$name" >> "$work/runs.txt"
  if ! "$pm" setup --store "$store" --dataset "$ds" --panel-type "$panel" \
      --json "$work/$name.setup.json" >&2; then
    echo "$name: set-up failed" >&2
    echo "$name" >> "$work/setup_failed.txt"
    return 0
  fi
  # Detection decides where tracking starts. If it never fires, the tracker is still measured:
  # re-initialization is forced at the frame nearest the truth's init time. The SCRIPT reads the
  # truth for that choice (the engine never does) and the table marks such rows "forced".
  local start=""
  "$pm" track --store "$store" --panel-type "$panel" --dataset "$ds" \
    --json "$work/$name.detect.track.json" >&2
  if python3 -c "import json,sys; sys.exit(json.load(open(sys.argv[1]))['detected_frame'] is not None)" \
      "$work/$name.detect.track.json"; then
    start="$(python3 - "$ds" <<'PY'
import json, sys
ds = sys.argv[1]
t0 = json.load(open(ds + "/truth/init.json")).get("t", 0.0)
frames = json.load(open(ds + "/frames/frames.json"))["frames"]
print(min(frames, key=lambda f: abs(f["t"] - t0))["index"])
PY
)"
    echo "$name: detection did not fire; forcing re-initialization at frame $start" >&2
    echo "$name $start" >> "$work/forced.txt"
  fi
  for mode in supervised plain; do
    local flag=""
    [ "$mode" = plain ] && flag="--no-supervision"
    [ -n "$start" ] && flag="$flag --start-frame $start"
    "$pm" track --store "$store" --panel-type "$panel" --dataset "$ds" $flag \
      --json "$work/$name.$mode.track.json" >&2
    rm -f "$work/$name.$mode.eval.json"
    "$pm" eval --dataset "$ds" --result "$work/$name.$mode.track.json" \
      --json "$work/$name.$mode.eval.json" >&2 || echo "$name $mode: nothing to score" >&2
  done
}

: > "$work/runs.txt"
: > "$work/forced.txt"
: > "$work/setup_failed.txt"
for s in $scenarios; do run_one "$s" "$s"; done
if [ "${DRIFT:-1}" != 0 ]; then run_one "door-all-10fps" door-all --fps 10; fi

python3 "$here/scripts/results_table.py" "$work" > "$here/docs/results.md"
echo "wrote $here/docs/results.md" >&2
