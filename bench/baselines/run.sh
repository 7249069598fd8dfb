#!/usr/bin/env bash
# Optional baselines: the generated kernels against native Pinocchio and
# CasADi-generated C, in one interleaved C++ harness. Not part of CI.
#
#   bash bench/baselines/run.sh            # -O3, no -march flags
#   bash bench/baselines/run.sh --native   # also a second run with -march=native
#
# Models: the shipped model files puma560, chain7 and barrett_finger, and
# four published arms whose URDFs `example-robot-data` ships, imported
# unedited: the Franka Emika Panda (with its hand; the second finger mimics
# the first), the Kinova Jaco 2 (j2s6s200, the package's only Kinova arm),
# the Universal Robots UR5 and the UFactory xArm7.
#
# Installs what is missing into a venv under bench/baselines/build/ (ignored
# by git): `pip install pin==4.1.0 casadi==3.8.2 example-robot-data==6.0.0
# cmeel-urdfdom-headers==3.0.0` (Pinocchio's wheel ships its C++ headers,
# Boost and its URDF parser library; CasADi its code generator, C++ headers
# and library; example-robot-data the URDFs; the urdfdom headers are needed
# by Pinocchio's parser header and not in its wheel), and Debian's
# `libeigen3-dev` when no Eigen headers are found (the wheels have none).
#
# Builds everything in bench/baselines/build/. A shipped model: `export_model`
# writes its joint tree, casadi_gen.py traces textbook algorithms on it in
# CasADi, and the harness builds Pinocchio's model from it. A URDF:
# `modelc import` (the URDF unedited; urdf_models.py sets the outputs) and
# `modelc generate` give the generated kernels, the harness builds
# Pinocchio's model from the same file with Pinocchio's URDF parser, and
# trace_urdf (C++) traces Pinocchio's own algorithms on that model in
# CasADi. Then the harness checks every competitor's values against the
# generated kernels, times them, and this script writes
# bench/baselines/RESULTS.md, then refreshes section 4 of BENCHMARKS.md from
# it (the `baselines_section` binary; `report` copies the same text).
#
# Re-runs rebuild only what changed: each object file keeps a hash of its
# inputs and compiler command (the CasADi C of the larger models and the
# header-only Pinocchio units take minutes at -O3), the URDF models are
# generated again only when their model files or modelc change, and the
# generated kernels are a cargo build. After a change to `generated/` only
# the Rust static library and the link are redone.
#
# From an empty build folder a run took about an hour on the project's
# 2-core VM while other builds ran beside it (the CasADi C of chain7's
# Lagrangian, the four header-only Pinocchio units, two of them with
# Pinocchio's default joint collection at about 5 GB each, and the static
# library of the generated kernels); a run with everything cached, well
# under a minute (the timing itself takes seconds).
#
# ROUNDS=<k> sets the number of interleaved rounds (default 201);
# JOBS=<k> the number of compilers run at once (default: the CPUs online).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
build="$here/build"
mkdir -p "$build/fresh"
native=0
[[ "${1:-}" == "--native" ]] && native=1
rounds="${ROUNDS:-201}"
njobs="${JOBS:-$(nproc)}"

# models: file stem and whether its generated crate has the derivative kernels
# (the whole Barrett hand, barrett_bh282, is not here: its spread joint J41
# drives two bodies, for which Pinocchio has no joint; barrett_finger is
# its finger 3)
models=(puma560:derivatives chain7:derivatives barrett_finger:derivatives)
# URDF-derived models: label=<URDF under the package's robots/>@<frame timed
# for FK and J> (a link of the URDF: the arm's tool or flange)
urdfs=(
  "panda=panda_description/urdf/panda.urdf@panda_hand_tcp"
  "kinova=kinova_description/robots/kinova.urdf@j2s6s200_end_effector"
  "ur5=ur_description/urdf/ur5_robot.urdf@tool0"
  "xarm7=xarm_description/urdf/xarm7.urdf@link_eef"
)

log() { printf '== %s (%ds)\n' "$*" "$SECONDS" >&2; }

# --- 1. dependencies
venv="$build/venv"
[[ -x "$venv/bin/python" ]] || { log "python3 -m venv $venv"; python3 -m venv "$venv"; }
py="$venv/bin/python"
pins=("pin==4.1.0" "casadi==3.8.2" "example-robot-data==6.0.0" "cmeel-urdfdom-headers==3.0.0")
"$py" -c "import pinocchio, casadi" 2>/dev/null \
  && "$py" -m pip show -q example-robot-data cmeel-urdfdom-headers >/dev/null 2>&1 || {
  log "pip install ${pins[*]}"
  "$py" -m pip install -q "${pins[@]}"
}
site="$("$py" -c 'import cmeel, os; print(os.path.dirname(os.path.dirname(cmeel.__file__)))')"
prefix="$site/cmeel.prefix"
casadi_dir="$site/casadi"
robots="$prefix/share/example-robot-data/robots"
[[ -d "$prefix/include/pinocchio" ]] || { echo "no Pinocchio headers under $prefix" >&2; exit 1; }
[[ -f "$casadi_dir/include/casadi/casadi.hpp" ]] || { echo "no CasADi headers under $casadi_dir" >&2; exit 1; }
[[ -d "$robots" ]] || { echo "no example-robot-data under $robots" >&2; exit 1; }
eigen=""
for d in "$prefix/include/eigen3" /usr/include/eigen3; do [[ -f "$d/Eigen/Core" ]] && { eigen="$d"; break; }; done
if [[ -z "$eigen" ]]; then
  log "apt-get install -y libeigen3-dev"
  apt-get install -y libeigen3-dev >&2
  eigen=/usr/include/eigen3
fi
urdf_specs=()
for u in "${urdfs[@]}"; do urdf_specs+=("${u%%=*}=$robots/${u#*=}"); done

# Copies the files of build/fresh/ that differ into build/ (unchanged files
# keep their contents, so the hashes below still match).
sync_fresh() {
  local f
  for f in "$build"/fresh/*; do
    cmp -s "$f" "$build/$(basename "$f")" || cp "$f" "$build/"
  done
  rm -f "$build"/fresh/*
}

# --- 2. export the shipped models, trace them in CasADi, generate C
cd "$root"
cargo build -q -p bench --bin export_model
specs=()
for spec in "${models[@]}"; do
  m="${spec%%:*}"
  flag=""; [[ "$spec" == *:derivatives ]] && flag="--derivatives"
  log "export and trace $m"
  "$root/target/debug/export_model" "models/$m.toml" > "$build/fresh/$m.json"
  "$py" "$here/casadi_gen.py" "$build/fresh/$m.json" "$build/fresh" $flag
  specs+=("$spec")
done

# cached <out> <inputs...> -- <command...>: runs `<command> -o <out>` in the
# background (at most $njobs at once) unless <out> was made by the same
# command from inputs with the same contents.
outs=()
built=0
cached() {
  local out="$1" inputs=() key
  shift
  while [[ "$1" != "--" ]]; do inputs+=("$1"); shift; done
  shift
  key="$( { printf '%s\n' "$*"; cat "${inputs[@]}"; } | sha1sum | cut -d' ' -f1)"
  if [[ -f "$out" && "$(cat "$out.key" 2>/dev/null)" == "$key" ]]; then return 0; fi
  while (( $(jobs -rp | wc -l) >= njobs )); do sleep 1; done
  log "${1##*/} ... -o ${out##*/}"
  built=$((built + 1))
  outs+=("$out")
  ( rm -f "$out.key"; "$@" -o "$out" && printf '%s\n' "$key" > "$out.key" ) &
}
# waits for every job `cached` started; fails unless each wrote its key
# (which it does only when its command succeeded)
wait_all() {
  local o
  wait
  for o in "${outs[@]}"; do [[ -f "$o.key" ]] || { echo "failed to build ${o##*/}" >&2; exit 1; }; done
  outs=()
}

# --- 3. the URDF-derived models: import, generate, trace
log "cargo build --release -p codegen --bin modelc"
cargo build -q --release -p codegen --bin modelc
modelc="$root/target/release/modelc"
"$py" "$here/urdf_models.py" import "$modelc" "$build" "${urdf_specs[@]}"
genkey="$( { cat "$build"/urdf/models/*.toml "$modelc"; } | sha1sum | cut -d' ' -f1)"
if [[ "$(cat "$build/urdf/gen.key" 2>/dev/null)" != "$genkey" ]]; then
  log "modelc generate (${#urdfs[@]} URDF models)"
  rm -f "$build/urdf/gen.key"
  "$modelc" --quiet generate --out "$build/urdf/gen" "$build/urdf/models"
  printf '%s\n' "$genkey" > "$build/urdf/gen.key"
fi
"$py" "$here/urdf_models.py" glue "$build" "${urdf_specs[@]}"
pinflags=(-std=c++17
  -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30
  -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12
  -I"$eigen" -I"$prefix/include" -I"$prefix/include/urdfdom_headers" -I"$prefix/include/urdfdom")
pinlibs=(-L"$prefix/lib" -Wl,-rpath,"$prefix/lib" -lpinocchio_parsers -lpinocchio_default -lurdfdom_model)
# the tracer runs once per model: built without optimisation (it only
# records operations; CasADi's library does the differentiation)
cached "$build/trace_urdf" "$here/trace_urdf.cpp" -- g++ "${pinflags[@]}" -O0 -I"$casadi_dir/include" \
  "$here/trace_urdf.cpp" "${pinlibs[@]}" -L"$casadi_dir" -Wl,-rpath,"$casadi_dir" -lcasadi
wait_all
for u in "${urdf_specs[@]}"; do
  label="${u%%=*}"; rest="${u#*=}"; urdf="${rest%@*}"; frame="${rest##*@}"
  mapfile -t names < <("$py" -c 'import json, sys; print("\n".join(json.load(open(sys.argv[1]))["names"]))' \
    "$build/fresh/${label}_urdf.json")
  log "trace $label in CasADi (Pinocchio's algorithms on casadi::SX)"
  (cd "$build/fresh" && "$build/trace_urdf" "$urdf" "$label" "$frame" . "${names[@]}")
  specs+=("$label:urdf")
done
"$py" "$here/models_hpp.py" "$build/fresh" "${specs[@]}"
sync_fresh

run_once() {  # $1: extra C/C++ flags ("" or -march=native), $2: rustc flags, $3: tag
  local extra="$1" rustflags="$2" tag="$3"
  local cflags="-O3 -DNDEBUG $extra"
  log "build ($tag): gcc/g++ $cflags; rustc -C opt-level=3 $rustflags"
  local objs=()
  for spec in "${specs[@]}"; do
    m="${spec%%:*}"
    for p in f64 f32; do
      cached "$build/${m}_casadi_${p}_$tag.o" "$build/${m}_casadi_$p.c" -- gcc $cflags -c "$build/${m}_casadi_$p.c"
      objs+=("$build/${m}_casadi_${p}_$tag.o")
    done
  done
  # translation units one at a time (Pinocchio header-only for both scalars
  # in one unit needs too much memory): f64 models, f32 models and main
  local hflags=("${pinflags[@]}" $cflags -I"$build")
  local deps=("$here/harness.cpp" "$build/models.hpp")
  for spec in "${specs[@]}"; do deps+=("$build/${spec%%:*}_data.hpp"); done
  # shipped models per precision, URDF-derived ones per precision (their
  # own units: Pinocchio's default joint collection), main
  for part in 64 32 u64 u32 0; do
    local def=(-DPRECISION=${part#u})
    [[ "$part" == u* ]] && def+=(-DURDF_MODELS=1)
    # the URDF units share Pinocchio's model with the wheel's parser
    # library, built without -march flags: keep its Eigen alignment (16
    # bytes; AVX would make it 32, and the two halves would disagree on the
    # model's layout)
    [[ "$part" == u* && -n "$extra" ]] && def+=(-DEIGEN_MAX_ALIGN_BYTES=16)
    cached "$build/harness-$part-$tag.o" "${deps[@]}" -- g++ "${hflags[@]}" "${def[@]}" -c "$here/harness.cpp"
  done
  log "cargo build --release (bench/baselines/ffi, $tag)"
  (cd "$here/ffi" && CARGO_TARGET_DIR="$build/target-$tag" RUSTFLAGS="$rustflags" cargo build -q --release)
  wait_all
  log "link ($tag)"
  g++ "$build"/harness-{0,64,32,u64,u32}-"$tag".o "${objs[@]}" \
    "$build/target-$tag/release/libmodelc_baselines_ffi.a" "${pinlibs[@]}" -lpthread -ldl -lm -o "$build/harness-$tag"
  log "run ($tag): $rounds interleaved rounds"
  "$build/harness-$tag" "$rounds" "$build/checks-$tag.tsv" > "$build/table-$tag.md"
  printf '%s\n' "$cflags" > "$build/flags-$tag.txt"
}

rm -f "$build/table-native.md" "$build/flags-native.txt" "$build/checks-native.tsv"
run_once "" "" default
[[ $native == 1 ]] && run_once "-march=native" "-C target-cpu=native" native

# --- 4. RESULTS.md
log "op counts and RESULTS.md"
WALL_SECONDS="$SECONDS" BUILT_OBJECTS="$built" "$py" "$here/results_md.py" "$build" "$here/RESULTS.md" "${specs[@]}"
log "wrote $here/RESULTS.md"
cargo run -q -p bench --bin baselines_section
log "refreshed section 4 of $root/BENCHMARKS.md"
