#!/usr/bin/env bash
# Optional baselines: the generated kernels against native Pinocchio and
# CasADi-generated C, in one interleaved C++ harness. Not part of CI.
#
#   bash bench/baselines/run.sh            # -O3, no -march flags
#   bash bench/baselines/run.sh --native   # also a second run with -march=native
#
# Installs what is missing: `pip install pin casadi` (Pinocchio's wheel
# ships its C++ headers and Boost; CasADi the code generator) and Debian's
# `libeigen3-dev` when no Eigen headers are found (the wheel has none).
# Builds everything in bench/baselines/build/ (ignored by git), checks every
# competitor's values against the generated kernels, times them, and writes
# bench/baselines/RESULTS.md (which `report` copies into BENCHMARKS.md).
# ROUNDS=<k> sets the number of interleaved rounds (default 201).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
build="$here/build"
mkdir -p "$build"
native=0
[[ "${1:-}" == "--native" ]] && native=1
rounds="${ROUNDS:-201}"

# models: file stem and whether its generated crate has the derivative kernels
# (chain7 and the Barrett hand export, see the notes in RESULTS.md, but
# have not been run through the harness yet)
models=(puma560:derivatives)

log() { printf '== %s\n' "$*" >&2; }

# --- 1. dependencies
python3 -c "import pinocchio, casadi" 2>/dev/null || { log "pip install pin casadi"; python3 -m pip install pin casadi; }
prefix="$(python3 -c 'import cmeel, os; print(os.path.join(os.path.dirname(os.path.dirname(cmeel.__file__)), "cmeel.prefix"))')"
[[ -d "$prefix/include/pinocchio" ]] || { echo "no Pinocchio headers under $prefix" >&2; exit 1; }
eigen=""
for d in "$prefix/include/eigen3" /usr/include/eigen3; do [[ -f "$d/Eigen/Core" ]] && { eigen="$d"; break; }; done
if [[ -z "$eigen" ]]; then
  log "apt-get install -y libeigen3-dev"
  apt-get install -y libeigen3-dev >&2
  eigen=/usr/include/eigen3
fi

# --- 2. export the models, trace them in CasADi, generate C
cd "$root"
cargo build -q -p bench --bin export_model
specs=()
for spec in "${models[@]}"; do
  m="${spec%%:*}"
  flag=""; [[ "$spec" == *:derivatives ]] && flag="--derivatives"
  log "export and trace $m"
  "$root/target/debug/export_model" "models/$m.toml" > "$build/$m.json"
  python3 "$here/casadi_gen.py" "$build/$m.json" "$build" $flag
  specs+=("$spec")
done
python3 "$here/models_hpp.py" "$build" "${specs[@]}"

run_once() {  # $1: extra C/C++ flags ("" or -march=native), $2: rustc target-cpu flag
  local extra="$1" rustflags="$2" tag="${3:-default}"
  local cflags="-O3 -DNDEBUG $extra"
  log "build ($tag): gcc/g++ $cflags; rustc -C opt-level=3 $rustflags"
  (cd "$here/ffi" && CARGO_TARGET_DIR="$build/target-$tag" RUSTFLAGS="$rustflags" cargo build -q --release)
  local objs=()
  for spec in "${specs[@]}"; do
    m="${spec%%:*}"
    for p in f64 f32; do
      gcc $cflags -c "$build/${m}_casadi_$p.c" -o "$build/${m}_casadi_${p}_$tag.o"
      objs+=("$build/${m}_casadi_${p}_$tag.o")
    done
  done
  # translation units one at a time (Pinocchio header-only for both scalars
  # in one unit needs too much memory): f64 models and main. The f32 unit
  # (-DPRECISION=32, main with -DWITH_F32) is written but not yet run.
  local pinflags=(-std=c++17 $cflags
    -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30
    -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12
    -I"$eigen" -I"$prefix/include" -I"$build")
  for part in 64 0; do
    g++ "${pinflags[@]}" -DPRECISION=$part -c "$here/harness.cpp" -o "$build/harness-$part-$tag.o"
  done
  g++ "$build/harness-0-$tag.o" "$build/harness-64-$tag.o" "${objs[@]}" \
    "$build/target-$tag/release/libmodelc_baselines_ffi.a" -lpthread -ldl -lm -o "$build/harness-$tag"
  log "run ($tag): $rounds interleaved rounds"
  "$build/harness-$tag" "$rounds" > "$build/table-$tag.md"
  printf '%s\n' "$cflags" > "$build/flags-$tag.txt"
}

run_once "" "" default
[[ $native == 1 ]] && run_once "-march=native" "-C target-cpu=native" native

# --- 3. RESULTS.md
python3 "$here/results_md.py" "$build" "$here/RESULTS.md" "${specs[@]}"
log "wrote $here/RESULTS.md"
cat "$here/RESULTS.md"
