#!/usr/bin/env bash
# Builds the firmware for thumbv7em-none-eabihf and runs it under QEMU (mps2-an386, a Cortex-M4F,
# with -icount shift=0: see .cargo/config.toml). Fails when the build fails, when the firmware
# exits non-zero (its f32 trajectory left the tolerance, or a step failed) or when it hangs.
# Needs: rustup target add thumbv7em-none-eabihf; apt-get install qemu-system-arm.
set -euo pipefail
cd "$(dirname "$0")"

cargo build --release --locked --bins
dir=target/thumbv7em-none-eabihf/release

# Flash = .vector_table + .text + .rodata (+ .data's initial values); static RAM = .data + .bss.
sizes() {
  echo "sections of $1:"
  if command -v llvm-size >/dev/null; then
    llvm-size -A "$dir/$1" | grep -E '^\.(vector_table|text|rodata|data|bss) '
  else
    readelf -SW "$dir/$1" | grep -E ' \.(vector_table|text|rodata|data|bss) '
  fi
}
sizes dsmc-cortex-m
sizes footprint

# QEMU as .cargo/config.toml's runner (one place for the command line), started directly so that
# `timeout` stops QEMU itself if the firmware hangs. Semihosting's exit status becomes QEMU's.
runner=$(sed -n 's/^runner = "\(.*\)"$/\1/p' .cargo/config.toml)
[[ $runner == qemu-system-arm* ]] || { echo "run.sh: no QEMU runner in .cargo/config.toml" >&2; exit 1; }
# shellcheck disable=SC2086 # the runner is a command line: split it into words
timeout 60 $runner "$dir/footprint"
echo "footprint: the controller tracked its set point"
# shellcheck disable=SC2086
timeout 300 $runner "$dir/dsmc-cortex-m"
