#!/usr/bin/env bash
# Display in the loop (issue 14): builds the `oled` firmware, boots it on
# QEMU's LM3S6965EVB, waits for `oled: frame drawn`, takes the monitor's
# `screendump` of the SSD0323 panel, reduces it to 128x64 grey levels and
# compares it pixel for pixel with the host's Gray4 render of
# scenes/oled.toml (`cargo run --example gray4`). Before it trusts the
# comparison, it checks that the comparison fails on a blank panel, on the
# host image shifted by one column and by one row, and on the host image with
# one pixel changed. It also checks that the trade-off report's M3 display
# block carries the committed counts (firmware/oled-counts.py; the README's
# copy of the block is docs/tradeoff/quote.py's to check). Any failure exits
# non-zero.
#
# With OLED_BASELINE=1 (CI) it then boots the three frame-only builds that
# the trade-off report counts (fixray's frame, the straightforward f32 loop's
# through the same driver, and a blank frame), each under QEMU's counting
# plugin: their pictures are checked too, and their whole-run counts must be
# the committed ones in docs/tradeoff/oled.csv.
#
#   bash firmware/oled-ci.sh                  # from anywhere
#   OLED_DOCS=1 bash firmware/oled-ci.sh      # also writes docs/oled-*.png
#   OLED_BASELINE=1 bash firmware/oled-ci.sh  # also the counted frames
set -euo pipefail

FW="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$FW/.." && pwd)"
OUT="$FW/target/oled-ci"
TARGET=thumbv7m-none-eabi
# Seconds to wait for the firmware's line: the frame takes about 2 million
# instructions, well under a second of QEMU time; the rest is slack for a
# loaded machine.
WAIT_SECONDS=${WAIT_SECONDS:-120}

fail() { echo "FAIL: $*" >&2; exit 1; }

echo "== setup"
rustup target add "$TARGET" >/dev/null
need_apt=()
command -v qemu-system-arm >/dev/null || need_apt+=(qemu-system-arm)
command -v python3 >/dev/null || need_apt+=(python3)
# arm-none-eabi-size (footprint.sh) measures the ELF the README describes.
command -v arm-none-eabi-size >/dev/null || need_apt+=(binutils-arm-none-eabi)
# gcc builds the counting plugin.
[ -z "${OLED_BASELINE:-}" ] || command -v gcc >/dev/null || need_apt+=(gcc libc6-dev)
if ((${#need_apt[@]})); then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need_apt[@]}" >/dev/null
fi
qemu-system-arm --version | head -1
mkdir -p "$OUT"
rm -f "$OUT"/*.ppm "$OUT"/*.pgm "$OUT"/*.log

echo "== build"
(cd "$FW" && cargo build --quiet --release --target "$TARGET" --bin oled)
# firmware/README.md states this ELF's flash and static RAM: this build's.
read -r flash static < <("$FW/footprint.sh" --sizes "$FW/target/$TARGET/release/oled")
grep -qF "ELF has $flash B of flash (\`.text + .rodata\`) and $static B of static" "$FW/README.md" ||
    fail "firmware/README.md should say the oled ELF has $flash B of flash and $static B of static RAM"
# The host render in the dev profile: a 128×64 frame takes well under a
# second there, and `cargo test` has built it; a release build would
# compile the renderer in all 117 formats once more (over two minutes of
# CPU in CI). Overflow traps in this profile, so it is also the stricter.
(cd "$ROOT" && cargo run --quiet --example gray4 -- scenes/oled.toml "$OUT/host.pgm")

# boot ELF LOG PPM [QEMU ARGS...]: runs the firmware, waits for its line,
# screendumps the panel to PPM and quits QEMU.
boot() {
    local elf="$1" log="$2" ppm="$3" sock
    shift 3
    # A short path: a unix socket's name is limited to 107 bytes, and the
    # checkout may be deep.
    sock="$(mktemp -u /tmp/oled-monitor-XXXXXX.sock)"
    qemu-system-arm -machine lm3s6965evb -display none -serial null \
        -semihosting-config enable=on,target=native -icount shift=0 \
        -monitor "unix:$sock,server,nowait" -kernel "$elf" "$@" >"$log" 2>&1 </dev/null &
    local qemu=$!
    # QEMU 7.2 prints "Timer with period zero, disabling" at this board's
    # reset, before the CPU runs (it shows with -S too): not the firmware's.
    local waited=0
    until grep -q '^oled: frame drawn' "$log"; do
        if ! kill -0 "$qemu" 2>/dev/null; then
            cat "$log" >&2
            fail "QEMU exited before the frame was drawn"
        fi
        ((waited++ < WAIT_SECONDS * 5)) || { kill "$qemu"; cat "$log" >&2; fail "no 'oled: frame drawn' in ${WAIT_SECONDS}s"; }
        sleep 0.2
    done
    python3 "$OUT/monitor.py" "$sock" "$ppm" || { kill "$qemu" 2>/dev/null; rm -f "$sock"; fail "screendump failed"; }
    # `quit` ends QEMU; if it does not within 10 s, end it.
    for _ in $(seq 50); do kill -0 "$qemu" 2>/dev/null || break; sleep 0.2; done
    kill "$qemu" 2>/dev/null || true
    wait "$qemu" 2>/dev/null || true
    rm -f "$sock"
    cat "$log"
}

# The monitor client: HMP over the unix socket, no nc/socat needed.
cat >"$OUT/monitor.py" <<'EOF'
import os, socket, sys, time

sock_path, ppm = sys.argv[1], sys.argv[2]
s = socket.socket(socket.AF_UNIX)
s.connect(sock_path)
s.settimeout(10)

def until_prompt():
    data = b""
    while not data.endswith(b"(qemu) "):
        chunk = s.recv(4096)
        if not chunk:
            break
        data += chunk
    return data

until_prompt()
s.sendall(b"screendump " + ppm.encode() + b"\n")
until_prompt()
# The PPM is 512x256x3 bytes plus the header: wait until it is all there.
for _ in range(100):
    if os.path.exists(ppm) and os.path.getsize(ppm) >= 512 * 256 * 3:
        break
    time.sleep(0.1)
s.sendall(b"quit\n")
EOF

# The comparison, with its self-test.
cat >"$OUT/compare.py" <<'EOF'
import sys, zlib, struct

MAGNIFY = 4          # QEMU's ssd0323.c draws each panel pixel as 4x4
W, H = 128, 64       # the panel

def read_pnm(path):
    """(magic, width, height, maxval, bytes) of a binary PGM/PPM."""
    data = open(path, "rb").read()
    fields, pos = [], 0
    while len(fields) < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            pos = data.index(b"\n", pos)
            continue
        end = pos
        while not data[end:end + 1].isspace():
            end += 1
        fields.append(data[pos:end])
        pos = end
    pos += 1  # the single whitespace after maxval
    return fields[0], int(fields[1]), int(fields[2]), int(fields[3]), data[pos:]

def panel_levels(path):
    """The screendump reduced to 128x64 levels 0..15, checking that every
    4x4 block is one grey of QEMU's palette, (i << 4) | i."""
    magic, w, h, maxval, px = read_pnm(path)
    if (magic, w, h, maxval) != (b"P6", W * MAGNIFY, H * MAGNIFY, 255):
        sys.exit(f"{path}: {magic} {w}x{h} max {maxval}, expected P6 {W*MAGNIFY}x{H*MAGNIFY} 255")
    levels = []
    for y in range(H):
        for x in range(W):
            block = {px[3 * ((y * MAGNIFY + dy) * w + x * MAGNIFY + dx) + c]
                     for dy in range(MAGNIFY) for dx in range(MAGNIFY) for c in range(3)}
            if len(block) != 1 or next(iter(block)) % 17:
                sys.exit(f"{path}: pixel ({x}, {y}) is not one grey level: {sorted(block)}")
            levels.append(next(iter(block)) // 17)
    return levels

def host_levels(path):
    magic, w, h, maxval, px = read_pnm(path)
    if (magic, w, h, maxval) != (b"P5", W, H, 15) or len(px) < W * H:
        sys.exit(f"{path}: {magic} {w}x{h} max {maxval}, expected P5 {W}x{H} 15")
    return list(px[:W * H])

def mismatches(a, b):
    return [(i % W, i // W, x, y) for i, (x, y) in enumerate(zip(a, b)) if x != y]

def write_png(path, w, h, rgb):
    """An 8-bit RGB PNG of w x h pixels (3 bytes each, row-major)."""
    rows = b"".join(b"\x00" + rgb[3 * w * y:3 * w * (y + 1)] for y in range(h))
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b"")
    open(path, "wb").write(png)

def magnified(levels):
    """The levels as QEMU draws them: each pixel 4x4, grey (i << 4) | i."""
    return bytes(17 * levels[(y // MAGNIFY) * W + x // MAGNIFY]
                 for y in range(H * MAGNIFY) for x in range(W * MAGNIFY) for _ in range(3))

if sys.argv[2] == "--blank":
    # The blank-frame build: every pixel must be level 0.
    lit = [i for i, level in enumerate(panel_levels(sys.argv[1])) if level]
    if lit:
        sys.exit(f"blank frame: {len(lit)} pixels lit, the first at ({lit[0] % W}, {lit[0] // W})")
    print(f"panel blank: all {W * H} pixels at level 0")
    sys.exit(0)

panel, host = panel_levels(sys.argv[1]), host_levels(sys.argv[2])

# Self-test: each of these must differ from the host image, or the check
# could not catch that fault.
shifted_x = [host[(i // W) * W + (i % W - 1) % W] for i in range(W * H)]
shifted_y = [host[((i // W - 1) % H) * W + i % W] for i in range(W * H)]
flipped = list(host)
flipped[W * (H // 2) + W // 2] ^= 0x8
for name, image in [("blank panel", [0] * (W * H)), ("host shifted one column", shifted_x),
                    ("host shifted one row", shifted_y), ("host with one pixel changed", flipped)]:
    n = len(mismatches(image, host))
    if n == 0:
        sys.exit(f"self-test: the comparison passes a {name}: it cannot fail")
    print(f"self-test: {name}: {n} pixels differ, rejected")

if len(set(host)) < 4:
    sys.exit(f"host render has only {len(set(host))} grey levels: not a test of the panel")
bad = mismatches(panel, host)
for x, y, p, h in bad[:10]:
    print(f"  ({x}, {y}): panel {p}, host {h}")
if bad:
    sys.exit(f"panel != host render: {len(bad)} of {W * H} pixels differ")
print(f"panel == host render: all {W * H} pixels, {len(set(host))} grey levels {sorted(set(host))}")

if len(sys.argv) > 3:
    # The screendump as QEMU wrote it (only re-encoded), and the host
    # render drawn the way QEMU draws a panel.
    _, w, h, _, rgb = read_pnm(sys.argv[1])
    write_png(f"{sys.argv[3]}/oled-screendump.png", w, h, rgb[:3 * w * h])
    write_png(f"{sys.argv[3]}/oled-host.png", W * MAGNIFY, H * MAGNIFY, magnified(host))
    print(f"wrote {sys.argv[3]}/oled-screendump.png and oled-host.png")
EOF

echo "== boot, screendump and compare"
boot "$FW/target/$TARGET/release/oled" "$OUT/oled.log" "$OUT/panel.ppm"
line="$(grep '^calibration_expected=' "$OUT/oled.log")"
expected="${line#calibration_expected=}"; expected="${expected%% *}"
measured="${line##*calibration_measured=}"
# Within two ticks (160 instructions at 12.5 MHz): the count is trustworthy.
((measured - expected <= 160 && expected - measured <= 160)) ||
    fail "calibration loop of $expected instructions measured $measured (core clock wrong?)"
docs=()
[ -z "${OLED_DOCS:-}" ] || docs=("$ROOT/docs")
python3 "$OUT/compare.py" "$OUT/panel.ppm" "$OUT/host.pgm" "${docs[@]}"

echo "== the report's M3 figures are the committed counts"
python3 "$FW/oled-counts.py" --report

if [ -n "${OLED_BASELINE:-}" ]; then
    echo "== counted frames: the builds the trade-off report counts"
    # An exact per-instruction counter (QEMU's TCG plugin). Each build halts
    # after its line with no interrupt enabled, so the count read when QEMU
    # quits is the whole run: reset, init, setup, the frame and its SPI bytes.
    PLUGIN="$OUT/icount.so"
    gcc -O2 -Wall -Wextra -Werror -shared -fPIC -o "$PLUGIN" "$FW/qemu-plugin/icount.c"
    logs=()
    for build in auto textbook_f32 blank; do
        case "$build" in
            auto) features=frame-only ;;
            textbook_f32) features=textbook_f32,frame-only ;;
            blank) features=blank-frame,frame-only ;;
        esac
        (cd "$FW" && cargo build --quiet --release --target "$TARGET" --bin oled --features "$features")
        log="$OUT/count-$build.log"
        boot "$FW/target/$TARGET/release/oled" "$log" "$OUT/panel-count-$build.ppm" \
            -plugin "$PLUGIN" -d plugin >/dev/null
        grep -q '^insns=[0-9]*$' "$log" || { cat "$log" >&2; fail "$log: the counter printed no count"; }
        echo "$build ($features): $(grep '^format=' "$log") $(grep '^insns=' "$log")"
        if [ "$build" = blank ]; then
            python3 "$OUT/compare.py" "$OUT/panel-count-$build.ppm" --blank
        else
            python3 "$OUT/compare.py" "$OUT/panel-count-$build.ppm" "$OUT/host.pgm" | tail -1
        fi
        logs+=("$log")
    done
    python3 "$FW/oled-counts.py" --check "${logs[@]}"
    # The default build again, so the ELF left behind is the checked one.
    (cd "$FW" && cargo build --quiet --release --target "$TARGET" --bin oled)
fi
echo "oled: OK"
