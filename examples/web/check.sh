#!/usr/bin/env bash
# The core in a browser: builds the page's WebAssembly modules and drives the page in
# headless Chromium (check.mjs): Catch's first 600 frames against the golden digests of
# the parity suite, the nips2013 network's Q-values against `std-host infer` on the
# desktop, the page's simd128 GEMM against the portable one, a few hundred DQN steps in
# the page's Web Worker, a screenshot. Ends with one line.
#
#   bash examples/web/check.sh                # CI: about a minute
#   bash examples/web/check.sh --learn [N]    # instead of the few hundred steps, N whole
#                                             # training runs (seeds 1..N, default 3) that
#                                             # must each learn Catch: minutes per run
#
# Needs Chromium and Node.js (Debian's packages; installed here when missing and we are
# root) and puppeteer-core from the npm registry (package-lock.json). No browser is
# downloaded: puppeteer-core drives the system's /usr/bin/chromium.
set -euo pipefail
learn=()
case "${1:-}" in
    "") ;;
    --learn) learn=(--learn "${2:-3}") ;;
    *) echo "usage: bash examples/web/check.sh [--learn [N]]" >&2; exit 2 ;;
esac
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
fail() { echo "web: FAIL: $*" >&2; exit 1; }

install() {
    echo "web: installing $* from Debian's packages" >&2
    { apt-get install -y --no-install-recommends "$@" >/dev/null 2>&1 ||
      { apt-get update >/dev/null 2>&1 &&
        apt-get install -y --no-install-recommends "$@" >/dev/null 2>&1; }; } || true
}
command -v chromium >/dev/null 2>&1 || install chromium
command -v node >/dev/null 2>&1 && command -v npm >/dev/null 2>&1 || install nodejs npm
command -v chromium >/dev/null 2>&1 || fail "chromium is missing and could not be installed (apt-get install chromium)"
command -v node >/dev/null 2>&1 || fail "node is missing and could not be installed (apt-get install nodejs npm)"
command -v npm >/dev/null 2>&1 || fail "npm is missing and could not be installed (apt-get install npm)"
if command -v rustup >/dev/null 2>&1; then
    rustup target add wasm32-unknown-unknown >/dev/null 2>&1 || true
fi

out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
# The desktop's Q-values of the fixture states, in f32 as the page computes them
# (the default is bf16 on a CPU with bf16 arithmetic).
(cd "$root" && cargo build --release --quiet -p std-host)
"$root/target/release/std-host" infer --weights "$root/fixtures/torch/infer_nips2013.safetensors" \
    --states "$root/fixtures/torch/infer_states.u8" --out "$out/desktop_q.f32" --precision f32

(cd "$here/.." && cargo fmt --check -p dqn-web)
bash "$here/build.sh" >/dev/null
(cd "$here" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
shot="$(mkdir -p "$here/../target" && cd "$here/../target" && pwd)/web-screenshot.png"
# A learning run takes minutes (more on a loaded machine); the CI check about one.
limit=$((600 + 1800 * ${learn[1]:-0}))
CHROMIUM="$(command -v chromium)" timeout "$limit" node "$here/check.mjs" "$out/desktop_q.f32" \
    "$shot" "${learn[@]}"
