#!/usr/bin/env bash
# The C examples, end to end (docs/c.md):
#   1. the committed header is what cbindgen generates (crates/dsmc-ffi/tests/header.rs), and it
#      compiles under each C and C++ standard it supports (examples/c/standards.c);
#   2. the reference tables from dsmc-core's own Rust run (crates/dsmc-ffi/examples/c_reference.rs);
#   3. the host C test: libdsmc_ffi.a for the host, host.c built by gcc and run (the paper's loop
#      against Rust's f64 run, bad input from C);
#   4. the C firmware: libdsmc_ffi.a for thumbv7em-none-eabihf, firmware/ built by arm-none-eabi-gcc
#      with newlib, run under QEMU (mps2-an386, -icount shift=0), its sizes and instructions per step;
#   5. the Rust firmware (examples/cortex-m) run the same way, and the C firmware's instructions per
#      step required within 10 % of its own (skipped, saying so, when examples/cortex-m does not build;
#      DSMC_REQUIRE_RUST_FIRMWARE=1 makes that a failure; DSMC_RUST_FIRMWARE=DIR compares with the
#      Rust firmware in DIR instead).
# Fails when any of them fails. Needs: rustup's thumbv7em-none-eabihf target, gcc, and Debian's
# gcc-arm-none-eabi, libnewlib-arm-none-eabi and qemu-system-arm (installed here when missing).
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$PWD
out=$root/target/c-examples
mkdir -p "$out"
step() { printf '\n== %s\n' "$*"; }

step "toolchain"
rustup target list --installed | grep -qx thumbv7em-none-eabihf || rustup target add thumbv7em-none-eabihf
missing=()
command -v arm-none-eabi-gcc >/dev/null || missing+=(gcc-arm-none-eabi)
[[ -e /usr/lib/arm-none-eabi/newlib/thumb/v7e-m+fp/hard/librdimon.a ]] || missing+=(libnewlib-arm-none-eabi)
command -v qemu-system-arm >/dev/null || missing+=(qemu-system-arm)
command -v gcc >/dev/null || missing+=(gcc)
command -v g++ >/dev/null || missing+=(g++)
if ((${#missing[@]})); then
  echo "installing ${missing[*]}"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
fi
gcc --version | head -1
arm-none-eabi-gcc --version | head -1
qemu-system-arm --version | head -1

step "header: include/dsmc.h is what cbindgen generates"
cargo test -q --locked -p dsmc-ffi --test header

step "header: clean under each standard it supports (C99, C11, C17; C++11, C++17, C++20), -pedantic-errors"
for std in c99 c11 c17; do
  gcc -std=$std -pedantic-errors -Wall -Wextra -Werror -I crates/dsmc-ffi/include -fsyntax-only examples/c/standards.c
done
for std in c++11 c++17 c++20; do
  g++ -std=$std -pedantic-errors -Wall -Wextra -Werror -I crates/dsmc-ffi/include -fsyntax-only -x c++ examples/c/standards.c
done
echo "the header compiles as C99, C11, C17, C++11, C++17 and C++20"

step "reference tables from dsmc-core's Rust run"
cargo run -q --locked --release -p dsmc-ffi --example c_reference -- "$out"

warnings=(-std=c11 -Wall -Wextra -Werror -Wno-unused-function)
# -ffp-contract=off: Rust never fuses a * b + c, and the C plant must round as dsmc-core's does.
common=(-O2 -ffp-contract=off -I crates/dsmc-ffi/include -I "$out" -I examples/c)

step "host C test (gcc, libdsmc_ffi.a for the host)"
cargo build -q --locked --release -p dsmc-ffi
# The system libraries are what `cargo rustc -p dsmc-ffi --release --crate-type staticlib --
# --print native-static-libs` lists (std is linked on a hosted target).
gcc "${warnings[@]}" "${common[@]}" examples/c/host.c target/release/libdsmc_ffi.a \
  -lm -lpthread -ldl -o "$out/host"
"$out/host"

step "C firmware for the Cortex-M4F (arm-none-eabi-gcc, newlib), under QEMU"
cargo build -q --locked --release -p dsmc-ffi --target thumbv7em-none-eabihf
cpu=(-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard)
# -lm before the library: libdsmc_ffi.a carries compiler_builtins, whose weak sinf, cosf, memcpy, ...
# would otherwise satisfy the C code's calls before newlib is searched (docs/c.md).
arm-none-eabi-gcc "${cpu[@]}" "${warnings[@]}" "${common[@]}" -ffunction-sections -fdata-sections \
  examples/c/firmware/firmware.c examples/c/firmware/startup.c \
  --specs=rdimon.specs -nostartfiles -T examples/c/firmware/mps2.ld \
  -Wl,--gc-sections -Wl,--no-warn-execstack -Wl,-Map="$out/firmware.map" \
  -lm target/thumbv7em-none-eabihf/release/libdsmc_ffi.a -o "$out/firmware.elf"
# Flash = .vector_table + .text + .rodata + .ARM.exidx (+ .data's initial values); static RAM = .data + .bss.
echo "sections of the C firmware:"
arm-none-eabi-size -A "$out/firmware.elf" | grep -E '^\.(vector_table|text|rodata|ARM\.exidx|data|bss) '
qemu=(qemu-system-arm -cpu cortex-m4 -machine mps2-an386 -nographic -icount shift=0
  -semihosting-config enable=on,target=native -kernel)
timeout 300 "${qemu[@]}" "$out/firmware.elf" | tee "$out/firmware.log"
# The smallest C firmware: what libdsmc_ffi.a itself costs (no C library, no printing).
arm-none-eabi-gcc "${cpu[@]}" "${warnings[@]}" -O2 -ffunction-sections -fdata-sections -DNO_NEWLIB \
  -I crates/dsmc-ffi/include examples/c/firmware/footprint.c examples/c/firmware/startup.c \
  -nostdlib -T examples/c/firmware/mps2.ld -Wl,--gc-sections -Wl,--no-warn-execstack \
  target/thumbv7em-none-eabihf/release/libdsmc_ffi.a -lgcc -o "$out/footprint.elf"
echo "sections of the C footprint firmware:"
arm-none-eabi-size -A "$out/footprint.elf" | grep -E '^\.(vector_table|text|rodata|ARM\.exidx|data|bss) '
timeout 60 "${qemu[@]}" "$out/footprint.elf"
echo "C footprint firmware: the controller tracked its set point"
c_steps=$(sed -n 's/^  \(eta = .*\) (t = .*: step \([0-9]*\),.*/\1: \2/p' "$out/firmware.log")
[[ -n $c_steps ]] || { echo "run.sh: the C firmware printed no instruction counts" >&2; exit 1; }
echo "C firmware: PASS"

step "Rust firmware (${DSMC_RUST_FIRMWARE:-examples/cortex-m}): instructions per step, C against Rust"
rust_firmware=${DSMC_RUST_FIRMWARE:-examples/cortex-m}
if (cd "$rust_firmware" && cargo build -q --release --locked --bins) >"$out/rust-firmware-build.log" 2>&1; then
  rust_dir=$rust_firmware/target/thumbv7em-none-eabihf/release
  echo "sections of the Rust firmware:"
  if command -v llvm-size >/dev/null; then
    llvm-size -A "$rust_dir/dsmc-cortex-m" | grep -E '^\.(vector_table|text|rodata|data|bss) '
  else
    arm-none-eabi-size -A "$rust_dir/dsmc-cortex-m" | grep -E '^\.(vector_table|text|rodata|data|bss) '
  fi
  timeout 300 "${qemu[@]}" "$rust_dir/dsmc-cortex-m" >"$out/rust-firmware.log"
  rust_steps=$(sed -n 's/^  \(eta = .*\) (t = .*: step \([0-9]*\),.*/\1: \2/p' "$out/rust-firmware.log")
  failed=0
  while IFS= read -r line; do
    label=${line%: *}
    c=${line##*: }
    r=$(grep -F "$label: " <<<"$rust_steps" | sed 's/.*: //')
    [[ -n $r ]] || { echo "  $label: no Rust count"; failed=1; continue; }
    verdict=$(awk -v c="$c" -v r="$r" 'BEGIN { d = (c - r) / r; printf "%+.1f %%", 100 * d; exit (d > 0.1 || d < -0.1) }') ||
      failed=1
    echo "  $label: C $c, Rust $r instructions per step ($verdict)"
  done <<<"$c_steps"
  ((failed == 0)) || { echo "run.sh: the C firmware's step is not within 10 % of the Rust firmware's" >&2; exit 1; }
  echo "instructions per step: C within 10 % of Rust"
else
  echo "SKIPPED: $rust_firmware does not build at this commit (its log: $out/rust-firmware-build.log):"
  grep -m3 -E '^error' "$out/rust-firmware-build.log" | sed 's/^/  /' || true
  echo "  The C firmware's counts above stand alone; docs/c.md has both firmwares' counts as last measured."
  [[ ${DSMC_REQUIRE_RUST_FIRMWARE:-0} == 0 ]] || exit 1
fi

step "examples/c: host C test PASS, C firmware PASS"
