#!/usr/bin/env bash
# Builds the page's two WebAssembly modules into examples/web/pkg/ (play.wasm for the
# page, train.wasm for the training worker), with WASM SIMD (simd128) on
# (.cargo/config.toml): the core then multiplies with its simd128 GEMM kernel and takes
# the optimizer's square roots with f32x4.sqrt. pack.py drops the zero runs rustc
# writes into the data.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
cd "$here/.."
mkdir -p "$here/pkg"
for module in play train; do
    cargo build --release --locked --quiet -p dqn-web --target wasm32-unknown-unknown --features "$module"
    python3 "$here/pack.py" target/wasm32-unknown-unknown/release/dqn_web.wasm "$here/pkg/$module.wasm" >/dev/null
done
ls -l "$here/pkg"
