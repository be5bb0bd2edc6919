#!/usr/bin/env bash
# Writes the README's window screenshots headless: the simulator's
# EG_SIMULATOR_DUMP renders the window's first frame to a PNG and exits,
# so no display (X, Wayland, Xvfb) is needed. Needs libsdl2-dev to build.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
cargo build --quiet --example window --features simulator
window=target/debug/examples/window
EG_SIMULATOR_DUMP=docs/window.png "$window" scenes/demo.toml
EG_SIMULATOR_DUMP=docs/window-oled.png "$window" scenes/demo.toml --panel oled
ls -l docs/window.png docs/window-oled.png
