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

step "the tuner's browser test: Debian's chromium (Playwright, from PyPI, drives it; no browser download)"
if ! command -v chromium >/dev/null; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
fi

step "Rust: format, lints, tests"
cargo fmt --all -- --check
cargo clippy --workspace --all-targets -- -D warnings
cargo test --workspace

step "dsmc-core as no_std for Cortex-M4F"
cargo build -p dsmc-core --no-default-features --features libm --target thumbv7em-none-eabihf
# Without a math backend the build fails with the crate's compile_error! and nothing else.
if no_backend=$(cargo build -p dsmc-core --no-default-features --target thumbv7em-none-eabihf 2>&1); then
  echo "dsmc-core built without std or libm" >&2; exit 1
fi
if ! grep -q 'dsmc-core needs a math backend' <<<"$no_backend" || ! grep -q 'due to 1 previous error' <<<"$no_backend"; then
  printf '%s\n' "$no_backend" >&2; echo "more errors than the compile_error! without a math backend" >&2; exit 1
fi

step "Cortex-M4F firmware under QEMU: the paper's loop in f32 on the chip, checked against f64"
(cd examples/cortex-m && cargo fmt -- --check && cargo clippy --release --locked -- -D warnings)
bash examples/cortex-m/run.sh

step "C API: the header, the host C test and the C firmware under QEMU, within 10 % of Rust's step"
cargo clippy -p dsmc-ffi --release --target thumbv7em-none-eabihf -- -D warnings
DSMC_REQUIRE_RUST_FIRMWARE=1 bash examples/c/run.sh

step "benches: each criterion bench once, so they cannot rot (speed is measured, never asserted)"
cargo test -p dsmc-benches --benches

step "Python: build the abi3 manylinux wheel once (maturin, zig and auditwheel from PyPI, crates from crates.io)"
# zig links against glibc 2.17's symbols, so the wheel is manylinux2014 (manylinux_2_17): it installs
# on any x86-64 Linux of the last decade, not only on one whose glibc is as new as this machine's.
rm -rf dist
python3 -m venv .venv-build
.venv-build/bin/python -m pip install --quiet --disable-pip-version-check "maturin>=1.9,<2" ziglang auditwheel
PATH="$PWD/.venv-build/bin:$PATH" maturin build --release --zig --compatibility manylinux2014 --out dist
wheel=$(ls dist/dsmc-*.whl)
audit=$(.venv-build/bin/auditwheel show "$wheel")
printf '%s\n' "$audit"
if ! tr -s ' \n' ' ' <<<"$audit" | grep -q 'consistent with the following platform tag: "manylinux_2_17_x86_64"'; then
  echo "auditwheel does not accept $wheel as manylinux_2_17" >&2; exit 1
fi

step "Python: install the wheel into a fresh virtualenv with no cargo on PATH, pytest"
# As on a machine without Rust: cargo's directory off PATH, maturin told never to fetch a
# toolchain, and pip allowed no source build of dsmc. The marker tells tests/test_wheel.py.
no_cargo_path=$(printf '%s' "$PATH" | tr ':' '\n' | grep -v -e '/\.cargo/bin' -e '/\.rustup/' | paste -sd: -)
python3 -m venv --clear .venv
env PATH="$no_cargo_path" MATURIN_NO_INSTALL_RUST=1 sh -c '
  if command -v cargo >/dev/null; then echo "cargo is still on PATH: $(command -v cargo)" >&2; exit 1; fi
  .venv/bin/python -m pip install --quiet --disable-pip-version-check --only-binary dsmc "$1[test,plot]"
  printf "wheel=%s\ncargo=none\n" "$(basename "$1")" > .venv/dsmc-installed-without-cargo
' sh "$wheel"

step "API reference: cargo doc (dsmc-core, dsmc-ffi) and pdoc (dsmc), warnings as errors"
bash docs/build-api.sh .venv/bin/python

step "Python: the type stubs against the installed extension (mypy.stubtest)"
.venv/bin/python -m mypy.stubtest dsmc._dsmc

step "Python: pytest on the installed wheel"
DSMC_EXPECT_WHEEL=1 DSMC_REQUIRE_BROWSER=1 .venv/bin/python -m pytest tests/
