#!/usr/bin/env bash
# Fuzzes the scene parser, validator, analysis and a small render for a
# bounded time (FUZZ_SECONDS, default 60) with nightly and cargo-fuzz,
# installing what is missing. Run from anywhere; fails on any crash.
set -euo pipefail
cd "$(dirname "$0")"

seconds="${FUZZ_SECONDS:-60}"
rustup toolchain list | grep -q '^nightly' || rustup toolchain install nightly --profile minimal
command -v cargo-fuzz >/dev/null 2>&1 || cargo install cargo-fuzz --locked

# The committed seeds stay untouched: new inputs go to a scratch corpus
# that starts from them.
work="target/corpus-scene"
mkdir -p "$work"
cargo +nightly fuzz run scene "$work" corpus/scene -- \
    -max_total_time="$seconds" -max_len=8192 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
