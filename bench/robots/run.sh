#!/usr/bin/env bash
# Published robots: every URDF of the `example-robot-data` package through
# modelc, checked against Pinocchio. Optional, not part of CI.
#
#   bash bench/robots/run.sh               # every URDF of the package
#   bash bench/robots/run.sh panda ur5     # only the URDFs whose path holds one of these words
#
# Installs what is missing into a venv under bench/robots/build/ (ignored by
# git): `pip install pin==4.1.0 example-robot-data==6.0.0` (Pinocchio's
# Python bindings; the package of ~69 published URDFs, about 131 MB). Builds
# `modelc` (release), then for each URDF, smallest first (by movable joints),
# `bench/robots/robot.py`:
#
#   1. `modelc import <urdf>` (the URDF unedited), timed; the imported
#      model's `[outputs]` are set to FK and Jacobians of the leaf links the
#      import lists plus `dynamics = ["mass_matrix", "coriolis", "gravity",
#      "inverse_dynamics"]` (M, C qd and the Coriolis matrix C, G, tau), f64;
#   2. `modelc --time-limit $GEN_TIME_LIMIT generate` into its own crate
#      (bench/robots/build/crates/<robot>), timed (the documented limits:
#      default node limit, a time limit of 900 s unless GEN_TIME_LIMIT says);
#   3. `cargo build --release` of that crate with a small harness binary, one
#      cargo target dir for all robots (bench/robots/build/target), timed;
#   4. the harness evaluates every kernel at $STATES (default 20) random
#      states within the joint limits; Pinocchio's `buildModelFromUrdf`
#      (no root joint: a floating-base robot is the fixed-base tree at its
#      root link, as modelc imports it) gives the reference values (FK,
#      LOCAL_WORLD_ALIGNED frame Jacobians, crba, computeCoriolisMatrix,
#      computeGeneralizedGravity, rnea); mimic joints are reduced to the
#      independent coordinates on Pinocchio's side.
#
# One JSON line per robot goes to bench/robots/build/results.jsonl (a rerun
# of a robot replaces its line); then bench/robots/table.py writes
# bench/robots/RESULTS.md and the section "Published robots" of
# BENCHMARKS.md (other sections kept; `report` keeps this one too).
# ROBOT_TIMEOUT (default 2400 s) bounds one robot's whole run.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
build="$here/build"
venv="$build/venv"
mkdir -p "$build"
log() { printf '== %s (%ds)\n' "$*" "$SECONDS" >&2; }

# --- 1. dependencies
[[ -x "$venv/bin/python" ]] || { log "python3 -m venv $venv"; python3 -m venv "$venv"; }
py="$venv/bin/python"
"$py" -c "import pinocchio, numpy" 2>/dev/null && [[ -n "$("$py" -m pip show example-robot-data 2>/dev/null)" ]] || {
  log "pip install pin==4.1.0 example-robot-data==6.0.0"
  "$py" -m pip install -q "pin==4.1.0" "example-robot-data==6.0.0"
}
data="$("$py" -c 'import cmeel, os; print(os.path.join(os.path.dirname(os.path.dirname(cmeel.__file__)), "cmeel.prefix", "share", "example-robot-data", "robots"))')"
[[ -d "$data" ]] || { echo "no example-robot-data under $data" >&2; exit 1; }

log "cargo build --release -p codegen --bin modelc"
(cd "$root" && cargo build -q --release -p codegen --bin modelc)
modelc="$root/target/release/modelc"

# --- 2. the URDFs, fewest movable joints first
mapfile -t urdfs < <(cd "$data" && find . -name '*.urdf' | sed 's|^\./||' | while read -r f; do
  printf '%s %s\n' "$(grep -cE 'type="(revolute|continuous|prismatic)"' "$f" || true)" "$f"
done | sort -n -k1,1 -k2,2 | cut -d' ' -f2)
if (( $# > 0 )); then
  picked=()
  for f in "${urdfs[@]}"; do
    for w in "$@"; do [[ "$f" == *"$w"* ]] && { picked+=("$f"); break; }; done
  done
  urdfs=("${picked[@]}")
fi
log "${#urdfs[@]} URDFs"

# --- 3. each robot
results="$build/results.jsonl"
touch "$results"
for f in "${urdfs[@]}"; do
  dir="${f%%/*}"; stem="$(basename "$f" .urdf)"
  label="${dir%_description}/$stem"
  slug="$(printf '%s' "$label" | tr -c 'A-Za-z0-9_\n' '_')"
  log "$label"
  line="$(timeout "${ROBOT_TIMEOUT:-2400}" nice -n 10 "$py" "$here/robot.py" "$modelc" "$data/$f" "$slug" "$build" "$root" || true)"
  [[ -n "$line" ]] || line="{\"robot\": \"$slug\", \"stage\": \"timeout\", \"error\": \"no result within ROBOT_TIMEOUT=${ROBOT_TIMEOUT:-2400} s\"}"
  line="$("$py" -c 'import json,sys; r=json.loads(sys.argv[1]); r["label"]=sys.argv[2]; r["file"]=sys.argv[3]; print(json.dumps(r))' "$line" "$label" "$f")"
  grep -vF "\"label\": \"$label\"," "$results" > "$results.new" || true
  printf '%s\n' "$line" >> "$results.new"
  mv "$results.new" "$results"
  printf '%s\n' "$line" | "$py" -c 'import json,sys; r=json.loads(sys.stdin.read()); print("   ", r.get("stage"), r.get("n", ""), {k: "%.1e" % v for k, v in r.get("worst", {}).items()}, (r.get("error") or "")[:300])' >&2
done

# --- 4. tables
PIN_VERSION="$("$py" -c 'import pinocchio; print(pinocchio.__version__)')" \
  "$py" "$here/table.py" "$results" "$here/RESULTS.md" "$root/BENCHMARKS.md"
log "wrote $here/RESULTS.md and its section of BENCHMARKS.md"
