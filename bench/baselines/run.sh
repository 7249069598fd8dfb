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
# bench/baselines/RESULTS.md, then refreshes section 4 of BENCHMARKS.md
# from it (the `baselines_section` binary; `report` copies the same text).
#
# Re-runs rebuild only what changed: each object file keeps a hash of its
# inputs and compiler command (the CasADi C of the larger models and the
# header-only Pinocchio units take minutes at -O3), and the generated
# kernels are a cargo build. After a change to `generated/` only the Rust
# static library and the link are redone.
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

log() { printf '== %s (%ds)\n' "$*" "$SECONDS" >&2; }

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

# Copies the files of build/fresh/ that differ into build/ (unchanged files
# keep their contents, so the hashes below still match).
sync_fresh() {
  local f
  for f in "$build"/fresh/*; do
    cmp -s "$f" "$build/$(basename "$f")" || cp "$f" "$build/"
  done
  rm -f "$build"/fresh/*
}

# --- 2. export the models, trace them in CasADi, generate C
cd "$root"
cargo build -q -p bench --bin export_model
specs=()
for spec in "${models[@]}"; do
  m="${spec%%:*}"
  flag=""; [[ "$spec" == *:derivatives ]] && flag="--derivatives"
  log "export and trace $m"
  "$root/target/debug/export_model" "models/$m.toml" > "$build/fresh/$m.json"
  python3 "$here/casadi_gen.py" "$build/fresh/$m.json" "$build/fresh" $flag
  specs+=("$spec")
done
python3 "$here/models_hpp.py" "$build/fresh" "${specs[@]}"
sync_fresh

# cached <out> <inputs...> -- <command...>: runs `<command> -o <out>` in the
# background (at most $njobs at once) unless <out> was made by the same
# command from inputs with the same contents.
pids=()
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
  ( rm -f "$out.key"; "$@" -o "$out" && printf '%s\n' "$key" > "$out.key" ) &
  pids+=($!)
}
wait_all() {
  local p
  for p in "${pids[@]}"; do wait "$p"; done
  pids=()
}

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
  local pinflags=(-std=c++17 $cflags
    -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30
    -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12
    -I"$eigen" -I"$prefix/include" -I"$build")
  local deps=("$here/harness.cpp" "$build/models.hpp")
  for spec in "${specs[@]}"; do deps+=("$build/${spec%%:*}_data.hpp"); done
  for part in 64 32 0; do
    cached "$build/harness-$part-$tag.o" "${deps[@]}" -- g++ "${pinflags[@]}" -DPRECISION=$part -c "$here/harness.cpp"
  done
  log "cargo build --release (bench/baselines/ffi, $tag)"
  (cd "$here/ffi" && CARGO_TARGET_DIR="$build/target-$tag" RUSTFLAGS="$rustflags" cargo build -q --release)
  wait_all
  log "link ($tag)"
  g++ "$build/harness-0-$tag.o" "$build/harness-64-$tag.o" "$build/harness-32-$tag.o" "${objs[@]}" \
    "$build/target-$tag/release/libmodelc_baselines_ffi.a" -lpthread -ldl -lm -o "$build/harness-$tag"
  log "run ($tag): $rounds interleaved rounds"
  "$build/harness-$tag" "$rounds" > "$build/table-$tag.md"
  printf '%s\n' "$cflags" > "$build/flags-$tag.txt"
}

rm -f "$build/table-native.md" "$build/flags-native.txt"
run_once "" "" default
[[ $native == 1 ]] && run_once "-march=native" "-C target-cpu=native" native

# --- 3. RESULTS.md
log "op counts and RESULTS.md"
WALL_SECONDS="$SECONDS" BUILT_OBJECTS="$built" python3 "$here/results_md.py" "$build" "$here/RESULTS.md" "${specs[@]}"
log "wrote $here/RESULTS.md"
cargo run -q -p bench --bin baselines_section
log "refreshed section 4 of $root/BENCHMARKS.md"
