#!/usr/bin/env bash
# The core on a Cortex-M4F: builds the firmware for thumbv7em-none-eabihf, runs it on
# QEMU's mps2-an386 and compares what it prints with the desktop (compare.py): Catch's
# frame digests with the golden files of the parity suite, the nips2013 network's
# Q-values with `std-host infer` on the same weights and states. Ends with one line.
#
#   bash examples/firmware/check.sh
#
# Needs qemu-system-arm (Debian's package; installed here when missing and we are root).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
fail() { echo "firmware: FAIL: $*" >&2; exit 1; }

if ! command -v qemu-system-arm >/dev/null 2>&1; then
    echo "firmware: installing qemu-system-arm from Debian's packages" >&2
    { apt-get install -y --no-install-recommends qemu-system-arm >/dev/null 2>&1 ||
      { apt-get update >/dev/null 2>&1 &&
        apt-get install -y --no-install-recommends qemu-system-arm >/dev/null 2>&1; }; } || true
fi
command -v qemu-system-arm >/dev/null 2>&1 ||
    fail "qemu-system-arm is missing and could not be installed (apt-get install qemu-system-arm)"
if command -v rustup >/dev/null 2>&1; then
    rustup target add thumbv7em-none-eabihf >/dev/null 2>&1 || true
fi

# The desktop's Q-values of the fixture states, in f32 as the firmware computes them
# (the default is bf16 on a CPU with bf16 arithmetic).
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
(cd "$root" && cargo build --release --quiet -p std-host)
"$root/target/release/std-host" infer --weights "$root/fixtures/torch/infer_nips2013.safetensors" \
    --states "$root/fixtures/torch/infer_states.u8" --out "$out/desktop_q.f32" --precision f32

(cd "$here/.." && cargo fmt --check -p dqn-firmware &&
    cargo build --release --locked --quiet -p dqn-firmware --target thumbv7em-none-eabihf)
elf="$here/../target/thumbv7em-none-eabihf/release/dqn-firmware"

# -icount shift=0: one instruction per virtual nanosecond, so SysTick counts instructions.
run() {
    timeout 300 qemu-system-arm -M mps2-an386 -nographic -icount shift=0 \
        -semihosting-config enable=on,target=native -kernel "$1" >"$2" 2>"$2.stderr"
}
status=0
run "$elf" "$out/report.txt" || status=$?
grep -vE '^(d|q) ' "$out/report.txt" | sed 's/^/  qemu: /'
[ "$status" -eq 0 ] || { echo "firmware: the firmware exited with status $status" >&2; cat "$out/report.txt.stderr" >&2; }
summary="$(python3 "$here/compare.py" "$out/report.txt" "$out/desktop_q.f32")" || status=1
echo "$summary" | grep -v '^firmware:' || true

# The same firmware reporting through defmt: the core built with its `defmt` feature
# (`defmt::Format` on its errors and small value types), the report as defmt frames.
# It checks itself as the text build does, so its exit status is the check; the frames
# are decoded and compared again when `defmt-print` is installed
# (`cargo install defmt-print`).
(cd "$root" && cargo build --quiet -p dqn-core --features defmt --target thumbv7em-none-eabihf)
(cd "$here/.." && cargo build --release --locked --quiet -p dqn-firmware --target thumbv7em-none-eabihf --features defmt)
defmt_status=0
run "$elf" "$out/defmt.bin" || defmt_status=$?
if [ "$defmt_status" -ne 0 ]; then
    echo "firmware: the defmt build exited with status $defmt_status" >&2
    cat "$out/defmt.bin.stderr" >&2
    status=1
    defmt="the defmt build FAILED"
elif command -v defmt-print >/dev/null 2>&1; then
    defmt-print -e "$elf" <"$out/defmt.bin" >"$out/defmt.txt" 2>&1 || true
    if python3 "$here/compare.py" "$out/defmt.txt" "$out/desktop_q.f32" >/dev/null; then
        defmt="the defmt build passed too (its $(wc -c <"$out/defmt.bin") bytes of frames decoded and compared)"
    else
        status=1
        defmt="the defmt build's decoded report does NOT match"
    fi
else
    defmt="the defmt build passed too (exit status; install defmt-print to decode its report)"
fi
echo "${summary%; 0 mismatches}; $defmt"
exit "$status"
