#!/usr/bin/env bash
# Every test of dsmc from a fresh clone: installs what the tests need (the Cortex-M target, QEMU,
# arm-none-eabi-gcc and newlib for the C firmware, a virtualenv with the Python package), then runs
# the Rust, C, firmware and Python suites. Used by .ci/run.
set -euo pipefail
cd "$(dirname "$0")/.."
step() { printf '\n== %s\n' "$*"; }

step "toolchain: thumbv7em-none-eabihf target and QEMU"
rustup target add thumbv7em-none-eabihf
if ! command -v qemu-system-arm >/dev/null; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq qemu-system-arm >/dev/null
fi

step "Rust: format, lints, tests"
cargo fmt --all -- --check
cargo clippy --workspace --all-targets -- -D warnings
cargo test --workspace
RUSTDOCFLAGS="-D warnings" cargo doc -p dsmc-core --no-deps

step "dsmc-core as no_std for Cortex-M4F"
cargo build -p dsmc-core --no-default-features --features libm --target thumbv7em-none-eabihf

step "Cortex-M4F firmware under QEMU: the paper's loop in f32 on the chip, checked against f64"
(cd examples/cortex-m && cargo fmt -- --check && cargo clippy --release --locked -- -D warnings)
bash examples/cortex-m/run.sh

step "C API: the header, the host C test and the C firmware under QEMU, within 10 % of Rust's step"
cargo clippy -p dsmc-ffi --release --target thumbv7em-none-eabihf -- -D warnings
DSMC_REQUIRE_RUST_FIRMWARE=1 bash examples/c/run.sh

step "benches: each criterion bench once, so they cannot rot (speed is measured, never asserted)"
cargo test -p dsmc-benches --benches

step "Python: build the abi3 wheel once (maturin from PyPI, crates from crates.io)"
rm -rf dist
python3 -m venv .venv-build
.venv-build/bin/python -m pip wheel --quiet --disable-pip-version-check --no-deps -w dist/ .

step "Python: install the wheel into a fresh virtualenv with no cargo on PATH, pytest"
# As on a machine without Rust: cargo's directory off PATH, maturin told never to fetch a
# toolchain, and pip allowed no source build of dsmc. The marker tells tests/test_wheel.py.
no_cargo_path=$(printf '%s' "$PATH" | tr ':' '\n' | grep -v -e '/\.cargo/bin' -e '/\.rustup/' | paste -sd: -)
python3 -m venv --clear .venv
wheel=$(ls dist/dsmc-*.whl)
env PATH="$no_cargo_path" MATURIN_NO_INSTALL_RUST=1 sh -c '
  if command -v cargo >/dev/null; then echo "cargo is still on PATH: $(command -v cargo)" >&2; exit 1; fi
  .venv/bin/python -m pip install --quiet --disable-pip-version-check --only-binary dsmc "$1[test,plot]"
  printf "wheel=%s\ncargo=none\n" "$(basename "$1")" > .venv/dsmc-installed-without-cargo
' sh "$wheel"
step "Python: the type stubs against the installed extension (mypy.stubtest)"
.venv/bin/python -m mypy.stubtest dsmc._dsmc

DSMC_EXPECT_WHEEL=1 .venv/bin/python -m pytest tests/
