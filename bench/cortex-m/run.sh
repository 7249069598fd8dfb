#!/usr/bin/env bash
# Cortex-M benchmark of the committed generated f32 kernels under QEMU.
#
#   bash bench/cortex-m/run.sh
#
# Builds bench/cortex-m (a standalone harness crate) with Debian's rustc/cargo
# (1.63, -Zbuild-std=core) for Cortex-M4F, M7 and M33, runs each image under
# qemu-system-arm with semihosting, counts executed instructions per kernel
# call from a one-instruction-per-block exec trace, and compares the output
# bits with the same harness built for the host. Prints the table and writes
# bench/cortex-m/results.md. Not part of CI; see README.md.
#
# Environment: CM_WORK (build directories, default bench/cortex-m/target),
# CM_CORES (subset of "m4 m7 m33", default all).
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
WORK=${CM_WORK:-$HERE/target}
CORES=${CM_CORES:-"m4 m7 m33"}
mkdir -p "$WORK"
WORK=$(cd "$WORK" && pwd)

# Debian's toolchain, not rustup's shims (rustup's toolchains here have no
# thumbv7em/thumbv8m standard library).
export PATH=/usr/bin:/bin:$PATH
export CARGO_HOME=$WORK/cargo-home
export RUSTC_BOOTSTRAP=1
unset RUSTUP_TOOLCHAIN CARGO_BUILD_TARGET RUSTFLAGS CARGO_ENCODED_RUSTFLAGS || true

need_install=0
for f in /usr/bin/rustc /usr/bin/cargo /usr/lib/rustlib/src/rust/library/core/Cargo.toml \
         /usr/bin/qemu-system-arm /usr/bin/arm-none-eabi-ld /usr/bin/arm-none-eabi-objdump \
         /usr/bin/arm-none-eabi-nm /usr/bin/python3; do
    [ -e "$f" ] || need_install=1
done
if [ "$need_install" = 1 ]; then
    SUDO=""
    [ "$(id -u)" = 0 ] || SUDO=sudo
    echo "== installing tools with apt-get"
    $SUDO apt-get update
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends \
        rustc cargo rust-src qemu-system-arm gcc-arm-none-eabi binutils-arm-none-eabi python3
fi
echo "== $(/usr/bin/rustc -V), $(/usr/bin/cargo -V), $(qemu-system-arm --version | head -1)"

# The standard library's sources with a lock file (Debian's rust-src ships
# none): a copy of library/ under a small workspace, locked with the
# compiler_builtins version that std's manifest asks for.
SRC=$WORK/rust-src
if [ ! -f "$SRC/Cargo.lock" ]; then
    echo "== preparing $SRC (library sources + Cargo.lock)"
    rm -rf "$SRC" && mkdir -p "$SRC"
    cp -r /usr/lib/rustlib/src/rust/library "$SRC/"
    cat > "$SRC/Cargo.toml" <<'EOF'
[workspace]
members = ["library/std", "library/test"]
exclude = ["library/stdarch"]

[patch.crates-io]
rustc-std-workspace-core = { path = 'library/rustc-std-workspace-core' }
rustc-std-workspace-alloc = { path = 'library/rustc-std-workspace-alloc' }
rustc-std-workspace-std = { path = 'library/rustc-std-workspace-std' }
EOF
    cb=$(sed -n 's/^compiler_builtins = { version = "\([0-9.]*\)".*/\1/p' "$SRC/library/std/Cargo.toml")
    (cd "$SRC" && cargo -Zsparse-registry generate-lockfile \
        && cargo -Zsparse-registry update -p compiler_builtins --precise "$cb")
fi
export __CARGO_TESTS_ONLY_SRC_ROOT=$SRC

cd "$HERE"
BUILD_STD=(-Zsparse-registry -Zbuild-std=core,compiler_builtins -Zbuild-std-features=compiler-builtins-mem)

echo "== host build (x86_64, f32 as on the host)"
CARGO_TARGET_DIR=$WORK/host cargo -Zsparse-registry build --release -q
"$WORK/host/release/cm-bench" > "$WORK/host.out"

jsons=()
for c in $CORES; do
    case $c in
        m4)  label="Cortex-M4F"; target=thumbv7em-none-eabihf; flags="-C target-cpu=cortex-m4"
             board=mps2-an386; cpu=cortex-m4 ;;
        m7)  label="Cortex-M7 (FPv5-D16)"; target=thumbv7em-none-eabihf
             flags="-C target-cpu=cortex-m7 -C target-feature=+fp64"; board=mps2-an500; cpu=cortex-m7 ;;
        m33) label="Cortex-M33"; target=thumbv8m.main-none-eabihf; flags="-C target-cpu=cortex-m33"
             board=mps2-an505; cpu=cortex-m33 ;;
        *) echo "unknown core $c" >&2; exit 2 ;;
    esac
    echo "== $label: build ($target $flags)"
    export RUSTFLAGS="$flags -C linker=arm-none-eabi-ld -C linker-flavor=ld -C link-arg=-L$HERE/link -C link-arg=-T$board.x"
    CARGO_TARGET_DIR=$WORK/$c cargo "${BUILD_STD[@]}" build --release -q --target $target
    unset RUSTFLAGS
    elf=$WORK/$c/$target/release/cm-bench
    cp "$elf" "$WORK/$c.elf"
    arm-none-eabi-objdump -d "$elf" > "$WORK/$c.dis"
    echo "== $label: run on QEMU $board ($cpu)"
    Q=(qemu-system-arm -M $board -cpu $cpu -nographic -monitor none -serial none
       -semihosting-config enable=on,target=native -kernel "$elf")
    timeout 300 "${Q[@]}" > "$WORK/$c.out" 2>&1
    timeout 900 "${Q[@]}" -singlestep -d exec,nochain -D "$WORK/$c.trace" > /dev/null 2>&1
    python3 "$HERE/analyze.py" core "$label" "$elf" "$WORK/$c.trace" "$WORK/$c.out" \
        "$WORK/host.out" "$WORK/$c.json"
    rm -f "$WORK/$c.trace"
    jsons+=("$WORK/$c.json")
done

{
    echo "# Cortex-M results (QEMU)"
    echo
    echo "Written by \`bash bench/cortex-m/run.sh\` on $(date -u '+%Y-%m-%d %H:%M UTC'); $(/usr/bin/rustc -V), \`opt-level = 3\`, fat LTO, one codegen unit; $(qemu-system-arm --version | head -1)."
    echo "Instructions are executed guest instructions counted by QEMU (not cycles); see README.md."
    echo
} > "$WORK/results.head"
python3 "$HERE/analyze.py" report "${jsons[@]}" "$WORK/results.body" > /dev/null
cat "$WORK/results.head" "$WORK/results.body" > "$HERE/results.md"
cat "$HERE/results.md"
