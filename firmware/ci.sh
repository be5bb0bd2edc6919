#!/usr/bin/env bash
# Firmware CI (issue 4): builds the bench firmware for Cortex-M0 (thumbv6m,
# QEMU microbit) and Cortex-M4F (thumbv7em, QEMU mps2-an386) in every
# format, runs each under QEMU with -icount shift=0, compares each checksum
# with the host's `render --checksum` and the bounds it prints with
# `render --explain`'s, runs the panic-free link proof,
# checks the RAM/flash budgets, builds the display-driver examples and
# prints the footprint table. Issue 13: the same for the lit bench
# (scenes/lit-bench.toml, feature `lit`) in LIT_FORMATS and its
# straightforward lit loops, counted against them. Any failure exits
# non-zero. The builds and runs of the two cores go in two lanes side by
# side (each fat-LTO link takes one CPU): see `lane`.
#
#   bash firmware/ci.sh            # from anywhere
#   FORMATS="i16f16 f32" bash firmware/ci.sh   # a subset
#   LIT_FORMATS="auto" bash firmware/ci.sh     # a subset of the lit formats
set -euo pipefail

FW="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$FW/.." && pwd)"
OUT="$FW/target/ci"
TARGETS=(thumbv6m-none-eabi thumbv7em-none-eabihf)
read -r -a FORMATS <<<"${FORMATS:-f32 i8f8 i16f16 i12f20 i32f32 auto}"
# Whether a format name is fixed point: deterministic integer arithmetic,
# so a build that renders and shades in it (all_fixed, below) must draw
# the host's checksum. f32 is reported, not required.
is_fixed() { [[ "$1" == i*f* ]]; }
# The lit bench (issue 13): every format of the firmware but f64, each
# fixed one required to draw the host's frame in that format (i8f8 draws
# one, though its colour bound is hundreds of levels); then the
# straightforward lit loops its counts are against.
ALL_LIT_FORMATS="f32 i8f8 i16f16 i12f20 i32f32 auto"
read -r -a LIT_FORMATS <<<"${LIT_FORMATS:-$ALL_LIT_FORMATS}"
LIT_BASELINES=(lit_f32 lit_f64)

# Budgets (bytes), i16f16 on thumbv6m with room for 8 spheres, set from
# measured values plus a small margin (see README.md for the numbers):
# - RENDER_RAM: static RAM + the prepared renderer + the draw call's stack:
#   what a board needs while it streams a frame. i16f16 renders on the span
#   path, whose row walk (a row's spans and up to three stepped 256-bit
#   depth tests) takes about 3.1 KiB of stack;
# - PEAK_RAM: static RAM + the firmware's peak stack (the draw's, now);
# - FLASH: .text + .rodata of the whole bench firmware: the span path only
#   (its i128/i256 code), the f64 validation and the report, with the
#   analysis made by build.rs and no per-pixel path (the feature
#   `per-pixel` is off in the span-path formats).
# Issue 10 asks for 32 KB of flash and 2 KiB of stack; the last step prints
# how far the `auto` build is from that. Each budget can be overridden from
# the environment, e.g. BUDGET_RENDER_RAM=800 to see the check fail.
BUDGET_RENDER_RAM=${BUDGET_RENDER_RAM:-3650}
BUDGET_PEAK_RAM=${BUDGET_PEAK_RAM:-3900}
BUDGET_FLASH=${BUDGET_FLASH:-60000}
# Issue 10's targets for the `auto` bench firmware, reported, not enforced.
TARGET_FLASH=32768
TARGET_STACK=2048
# Issue 13's targets on the lit bench, reported, not enforced: `auto`'s
# whole-run instructions per pixel at most this fraction of the
# straightforward f32 lit loop's (soft float on the M0, hard on the M4F).
LIT_TARGET_M0="1/10"
LIT_TARGET_M4F="1/1"

fail() { echo "FAIL: $*" >&2; exit 1; }
machine_of() { case "$1" in thumbv6m*) echo microbit ;; *) echo mps2-an386 ;; esac; }

echo "== setup"
rustup target add "${TARGETS[@]}" >/dev/null
need_apt=()
command -v qemu-system-arm >/dev/null || need_apt+=(qemu-system-arm)
command -v arm-none-eabi-size >/dev/null || need_apt+=(binutils-arm-none-eabi)
if ((${#need_apt[@]})); then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need_apt[@]}" >/dev/null
fi
qemu-system-arm --version | head -1
mkdir -p "$OUT"
rm -f "$OUT"/*.log "$OUT"/*.elf "$OUT"/host-*.txt

# run_qemu MACHINE ELF LOG: runs the firmware, fails unless it exits 0.
run_qemu() {
    local status=0
    timeout 300 qemu-system-arm -machine "$1" -nographic -monitor none \
        -semihosting-config enable=on,target=native -icount shift=0 -kernel "$2" >"$3" 2>&1 </dev/null || status=$?
    ((status == 0)) || { cat "$3" >&2; fail "$2 on $1 exited $status"; }
}
field() { grep -o "\b$1=[^ ]*" "$2" | head -1 | cut -d= -f2; }
# all_fixed LOG: whether the build renders and shades in fixed point, by
# what it reports (`auto` resolves to its format at build time): then its
# checksum must equal the host's.
all_fixed() { is_fixed "$(field format "$1")" && is_fixed "$(field shading "$1")"; }

echo "== fmt and clippy"
cd "$FW"
cargo fmt --check
cargo clippy --quiet --release --target thumbv6m-none-eabi --features i16f16 --all-targets -- -D warnings

echo "== instruction-counting plugin"
# An exact per-instruction counter (QEMU's TCG plugin API v1, declarations
# written out in the source): the whole run of a frame-only build, setup
# included, as anyone's counter would measure it.
command -v gcc >/dev/null || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq gcc libc6-dev >/dev/null; }
PLUGIN="$OUT/icount.so"
gcc -O2 -Wall -Wextra -Werror -shared -fPIC -o "$PLUGIN" "$FW/qemu-plugin/icount.c"

# count_run MACHINE ELF LOG: runs ELF under the counter, fails unless it
# exits 0; LOG gets the firmware's lines and `insns=N`.
count_run() {
    local status=0
    timeout 300 qemu-system-arm -machine "$1" -nographic -monitor none \
        -semihosting-config enable=on,target=native -kernel "$2" \
        -plugin "$PLUGIN" -d plugin >"$3" 2>&1 </dev/null || status=$?
    ((status == 0)) || { cat "$3" >&2; fail "$2 on $1 exited $status"; }
    grep -q '^insns=[0-9]*$' "$3" || fail "$3: the counter printed no count"
}

# The straightforward loops every ratio is against, then fixray's formats.
BASELINES=(textbook_f32 textbook_q16)

# check_calibration LOG: the counting method against loops of exactly known
# length, within two ticks (≤ 125 instructions) of the expected count.
check_calibration() {
    local expected measured
    while read -r expected measured; do
        ((measured - expected <= 125 && expected - measured <= 125)) ||
            fail "$1: calibration loop of $expected instructions measured $measured"
    done < <(sed -n 's/^calibration_expected=\([0-9]*\) calibration_measured=\([0-9]*\)$/\1 \2/p' "$1")
}

# build_elf TARGET FEATURES ELF: builds the bench with FEATURES and keeps
# it as ELF (the next build overwrites cargo's copy).
build_elf() {
    cargo build --quiet --release --target "$1" --features "$2" --bin bench
    cp "$CARGO_TARGET_DIR/$1/release/bench" "$3"
}

# has_checksum LOG: fails unless the run printed the frame's checksum line.
has_checksum() {
    grep -q '^checksum=0x[0-9a-f]\{8\} pixels=16384$' "$1" || fail "$1: no checksum line"
}

# counted_build TARGET FEATURES NAME: the frame-only build of FEATURES,
# counted whole (the TCG plugin) into $OUT/count-TARGET-NAME.log.
counted_build() {
    local elf="$OUT/frame-$1-$3.elf" log="$OUT/count-$1-$3.log"
    build_elf "$1" "$2,frame-only" "$elf"
    count_run "$(machine_of "$1")" "$elf" "$log"
    has_checksum "$log"
}

# report_build TARGET FEATURES ELF LOG: the build of FEATURES with its
# report, run with -icount shift=0 into LOG, its calibration checked.
report_build() {
    build_elf "$1" "$2" "$3"
    run_qemu "$(machine_of "$1")" "$3" "$4"
    has_checksum "$4"
    check_calibration "$4"
}

# core_builds TARGET: every build and run of one core. A build's fat-LTO
# link runs on one CPU, so the two cores' builds run side by side, each in
# its own target directory (CARGO_TARGET_DIR) so that neither waits on the
# other's lock.
core_builds() {
    local target="$1" machine build format log count line example
    machine="$(machine_of "$target")"
    local built="$CARGO_TARGET_DIR/$target/release"

    echo "== $target: whole-run instruction counts (frame-only builds)"
    for build in "${BASELINES[@]}" "${FORMATS[@]}"; do
        counted_build "$target" "$build" "$build"
        log="$OUT/count-$target-$build.log"
        echo "$target $build: $(grep -o 'insns=[0-9]*' "$log") $(grep '^checksum' "$log")"
    done

    echo "== $target: build and run under QEMU"
    for format in "${FORMATS[@]}"; do
        log="$OUT/$target-$format.log"
        report_build "$target" "$format" "$OUT/bench-$target-$format.elf" "$log"
        echo "$target $format: $(head -1 "$log") $(field per_pixel "$log") instr/px stack=$(field stack "$log")"
    done

    echo "== $target: the animated bench (auto): setup paid every frame"
    log="$OUT/animated-$target.log"
    build_elf "$target" auto,animated "$OUT/animated-$target.elf"
    run_qemu "$machine" "$OUT/animated-$target.elf" "$log"
    line="$(grep '^animation ' "$log")" || fail "$log: no animation line"
    echo "$target: $line"

    echo "== $target: the lit bench (issue 13): whole-run counts and QEMU runs"
    # `--features lit,B`: scenes/lit-bench.toml compiled in. Each build is
    # counted whole and run with its report, as the unlit builds above.
    for build in "${LIT_BASELINES[@]}" "${LIT_FORMATS[@]}"; do
        counted_build "$target" "lit,$build" "lit-$build"
        count="$OUT/count-$target-lit-$build.log"
        log="$OUT/lit-$target-$build.log"
        report_build "$target" "lit,$build" "$OUT/bench-lit-$target-$build.elf" "$log"
        grep -q 'scene=scenes/lit-bench.toml' "$log" || fail "$log: not the lit bench"
        [[ "$(field checksum "$count")" == "$(field checksum "$log")" ]] ||
            fail "$target lit $build: the frame-only build draws another frame"
        echo "$target lit $build: $(grep -o 'insns=[0-9]*' "$count") $(head -1 "$log") $(field per_pixel "$log") instr/px (frame) stack=$(field stack "$log") format=$(field format "$log") color_bound=$(field color_bound "$log")"
    done

    echo "== $target: display-driver examples"
    cargo build --quiet --release --target "$target" --examples
    for example in st7789 ssd1306; do
        log="$OUT/example-$example-$target.log"
        run_qemu "$machine" "$built/examples/$example" "$log"
        echo "$example $target: $(cat "$log")"
    done
}

# panic_proofs [lit]: the panic-free link proof (thumbv6m, release) of every
# format, unlit or lit. A build links only if no panic path survives in
# validation, analysis, render and reporting: the panic handler calls an
# undefined symbol. With `animated`, whose steps analyse at run time: the
# bench itself takes its analysis from build.rs and links none. Each proof
# firmware runs; compare_proofs checks its frame once both cores are done.
panic_proofs() {
    local lit="${1:-}" format name features
    local built="$CARGO_TARGET_DIR/thumbv6m-none-eabi/release"
    local formats=("${FORMATS[@]}")
    [[ -z "$lit" ]] || formats=("${LIT_FORMATS[@]}")
    echo "== panic-free link proof (thumbv6m, release${lit:+, lit})"
    for format in "${formats[@]}"; do
        name="${lit:+lit-}$format"
        features="${lit:+lit,}$format,animated,panic-proof"
        if ! cargo build --quiet --release --target thumbv6m-none-eabi --features "$features" --bin bench 2>"$OUT/proof-$name.err"; then
            cat "$OUT/proof-$name.err" >&2
            grep -q 'undefined symbol: fixray_panic_path_is_reachable' "$OUT/proof-$name.err" &&
                fail "panic-proof build for $name: a panic path is reachable"
            fail "panic-proof build for $name does not compile"
        fi
        cp "$built/bench" "$OUT/proof-thumbv6m-none-eabi-$name.elf"
        run_qemu microbit "$OUT/proof-thumbv6m-none-eabi-$name.elf" "$OUT/proof-$name.log"
        echo "panic-free: $name"
    done
}

# compare_proofs: each proof firmware draws its format's frame.
compare_proofs() {
    local format
    for format in "${FORMATS[@]}"; do
        [[ "$(field checksum "$OUT/proof-$format.log")" == "$(field checksum "$OUT/thumbv6m-none-eabi-$format.log")" ]] ||
            fail "panic-proof firmware for $format renders another checksum"
    done
    for format in "${LIT_FORMATS[@]}"; do
        [[ "$(field checksum "$OUT/proof-lit-$format.log")" == "$(field checksum "$OUT/lit-thumbv6m-none-eabi-$format.log")" ]] ||
            fail "panic-proof lit firmware for $format renders another checksum"
    done
    echo "panic-proof firmware: every frame is its format's"
}

# Two lanes, about even: the Cortex-M0's builds and the lit proofs in
# firmware/target, the Cortex-M4F's and the unlit proofs in
# firmware/target/lane2. Each lane's output is printed when both are done.
lane() {
    # Not `core_builds … && panic_proofs`: inside an && list bash ignores
    # `set -e` in the first function, and a failing build would go on.
    case "$1" in
        1)
            core_builds thumbv6m-none-eabi
            panic_proofs lit
            ;;
        2)
            core_builds thumbv7em-none-eabihf
            panic_proofs
            ;;
    esac
}
lane_pids=()
for lane_number in 1 2; do
    dir="$FW/target"
    ((lane_number == 1)) || dir="$FW/target/lane2"
    (
        export CARGO_TARGET_DIR="$dir"
        lane "$lane_number"
    ) >"$OUT/lane-$lane_number.txt" 2>&1 &
    lane_pids+=($!)
done
lanes_failed=()
for lane_number in 1 2; do
    wait "${lane_pids[$((lane_number - 1))]}" || lanes_failed+=("$lane_number")
done
cat "$OUT/lane-1.txt" "$OUT/lane-2.txt"
((${#lanes_failed[@]} == 0)) || fail "firmware lane(s) ${lanes_failed[*]} failed (their output is above)"
compare_proofs

echo "== the animated bench: both cores draw the same last frame"
# Issue 10's target: setup at most 15 % of a changing scene's frames
# (reported, not enforced).
[[ "$(field last_checksum "$OUT/animated-thumbv6m-none-eabi.log")" == "$(field last_checksum "$OUT/animated-thumbv7em-none-eabihf.log")" ]] ||
    fail "the animated bench's last frame differs between the cores"
# The README quotes both shares: they must be this run's.
shares="$(field setup_share "$OUT/animated-thumbv6m-none-eabi.log" | tr -d %) % on the Cortex-M0 and $(field setup_share "$OUT/animated-thumbv7em-none-eabihf.log" | tr -d %) % on the Cortex-M4F"
grep -q "$shares" "$ROOT/README.md" || fail "README.md should say \"$shares\" (the animated bench)"

echo "== instruction counts against the baselines (firmware/counts.md)"
[[ -f "$OUT/thumbv6m-none-eabi-auto.log" ]] && field format "$OUT/thumbv6m-none-eabi-auto.log" >"$OUT/auto-format.txt"
# The lit auto build shades in its format, but on a core whose FPU makes
# f32 shading cheaper (build.rs): the label names each.
lit_auto_label() {
    local log="$OUT/lit-$1-auto.log"
    if [[ "$(field shading "$log")" == "$(field format "$log")" ]]; then
        field format "$log"
    else
        echo "$(field format "$log") shaded in $(field shading "$log")"
    fi
}
if [[ -f "$OUT/lit-thumbv6m-none-eabi-auto.log" && -f "$OUT/lit-thumbv7em-none-eabihf-auto.log" ]]; then
    m0="$(lit_auto_label thumbv6m-none-eabi)"
    m4f="$(lit_auto_label thumbv7em-none-eabihf)"
    if [[ "$m0" == "$m4f" ]]; then echo "$m0"; else echo "$m0 on the Cortex-M0, $m4f on the Cortex-M4F"; fi >"$OUT/auto-format-lit.txt"
fi
python3 "$FW/counts.py" | tee "$OUT/counts.md"
# The committed table (quoted in the README) must be this run's, within a
# compiler update's drift; a subset of formats cannot check it.
if [[ -z "${FORMATS_SUBSET:-}" && "${FORMATS[*]}" == "f32 i8f8 i16f16 i12f20 i32f32 auto" && "${LIT_FORMATS[*]}" == "$ALL_LIT_FORMATS" ]]; then
    python3 "$FW/counts.py" --check "$FW/counts.md" "$ROOT/README.md"
fi

# check_bounds LOG HOST: the bounds the firmware prints (its build's
# analysis, truncated to six decimals) are the host's (`render --explain`,
# four figures, the first line of HOST): the same analysis of the same file
# in the same format, so they may differ only by those two roundings. An
# unlit scene's colour bound is 0, which `--explain` leaves out.
check_bounds() {
    local explain host_silhouette host_color name firmware host
    explain="$(head -1 "$2")"
    host_silhouette="$(grep -o 'bound [0-9.e+-]* px' <<<"$explain" | head -1 | cut -d' ' -f2 || true)"
    host_color="$(grep -o 'colour bound [0-9.e+-]* levels' <<<"$explain" | cut -d' ' -f3 || true)"
    [[ -n "$host_silhouette" ]] || fail "$2: render --explain gave no silhouette bound"
    while read -r name firmware host; do
        awk -v f="$firmware" -v h="$host" 'BEGIN { t = 1e-6 + 5e-4 * h; exit !(f ~ /^[0-9.]+$/ && f - h <= t && h - f <= t) }' ||
            fail "$1: ${name} bound $firmware, but the host's analysis says $host (render --explain)"
    done <<<"silhouette $(field silhouette_bound "$1") $host_silhouette
colour $(field color_bound "$1") ${host_color:-0}"
    echo "bounds $(basename "$1" .log): silhouette $host_silhouette px, colour ${host_color:-0} levels, as the host's"
}

echo "== host checksums"
cd "$ROOT"
# `cargo run --release --example render -- ...`, built once and then run
# directly: one build, not a fingerprint check per format.
cargo build --quiet --release --example render
render="${CARGO_TARGET_DIR:-$ROOT/target}/release/examples/render"
for format in "${FORMATS[@]}"; do
    host="$OUT/host-$format.txt"
    ppm="$(mktemp --suffix=.ppm)"
    "$render" scenes/bench.toml --format "$format" --checksum --explain --out "$ppm" >"$host"
    rm -f "$ppm"
    host_sum="$(grep -o '^checksum=0x[0-9a-f]*' "$host" | cut -d= -f2)"
    [[ -n "$host_sum" ]] || fail "host render --checksum printed no checksum for $format"
    for target in "${TARGETS[@]}"; do
        log="$OUT/$target-$format.log"
        check_bounds "$log" "$host"
        mcu_sum="$(field checksum "$log")"
        # The frame-only build draws the same frame.
        [[ "$(field checksum "$OUT/count-$target-$format.log")" == "$mcu_sum" ]] ||
            fail "$target $format: the frame-only build draws another frame"
        if [[ "$mcu_sum" == "$host_sum" ]]; then
            echo "match $target $format $mcu_sum"
        elif all_fixed "$log"; then
            fail "$target $format: firmware $mcu_sum, host $host_sum"
        else
            echo "DIFFER $target $format: firmware $mcu_sum, host $host_sum (reported, not required)"
        fi
    done
done

echo "== host checksums of the lit bench"
# The same comparison for scenes/lit-bench.toml: every fixed-point lit
# build must draw the host's frame. The lit loops are compared with the
# host's f64 render, reported, not required (they make no guarantee).
# host_lit FORMAT SHADING: the file of the host's render of the lit bench
# in FORMAT, shaded in SHADING (`render --shading`), with its checksum and
# `--explain`, rendered once for every build and target that asks for it.
host_lit() {
    local host="$OUT/host-lit-$1-$2.txt" ppm
    if [[ ! -f "$host" ]]; then
        ppm="$(mktemp --suffix=.ppm)"
        "$render" scenes/lit-bench.toml --format "$1" --shading "$2" --checksum --explain --out "$ppm" >"$host"
        rm -f "$ppm"
    fi
    echo "$host"
}
for build in "${LIT_FORMATS[@]}" "${LIT_BASELINES[@]}"; do
    for target in "${TARGETS[@]}"; do
        log="$OUT/lit-$target-$build.log"
        if [[ "$build" == lit_* ]]; then
            host_format=f64
            host="$(host_lit f64 same)"
        else
            # The firmware shades in its format, or (auto on the M4F) in f32.
            host_format="$build"
            shading=same
            [[ "$(field shading "$log")" == "$(field format "$log")" ]] || shading="$(field shading "$log")"
            host="$(host_lit "$build" "$shading")"
            [[ "$shading" == same ]] || host_format="$build shaded in $shading"
        fi
        host_sum="$(grep -o '^checksum=0x[0-9a-f]*' "$host" | cut -d= -f2)"
        [[ -n "$host_sum" ]] || fail "host render --checksum printed no checksum for the lit bench in $host_format"
        if [[ "$build" == lit_* ]]; then
            [[ "$(field silhouette_bound "$log")" == none && "$(field color_bound "$log")" == none ]] ||
                fail "$log: a baseline prints bounds, but no analysis bounds its arithmetic"
        else
            check_bounds "$log" "$host"
        fi
        mcu_sum="$(field checksum "$log")"
        if [[ "$mcu_sum" == "$host_sum" ]]; then
            echo "match $target lit $build $mcu_sum"
        elif all_fixed "$log"; then
            fail "$target lit $build: firmware $mcu_sum, host $host_sum"
        else
            echo "DIFFER $target lit $build: firmware $mcu_sum, host $host_format $host_sum (reported, not required)"
        fi
    done
done

echo "== budgets (i16f16, thumbv6m, capacity 8 spheres)"
log="$OUT/thumbv6m-none-eabi-i16f16.log"
elf="$OUT/bench-thumbv6m-none-eabi-i16f16.elf"
if [[ -f "$log" ]]; then
    read -r flash static < <("$FW/footprint.sh" --sizes "$elf")
    render_ram=$((static + $(field renderer_bytes "$log") + $(field draw_stack "$log")))
    peak_ram=$((static + $(field stack "$log")))
    echo "render RAM $render_ram <= $BUDGET_RENDER_RAM; peak RAM $peak_ram <= $BUDGET_PEAK_RAM; flash $flash <= $BUDGET_FLASH"
    ((render_ram <= BUDGET_RENDER_RAM)) || fail "render RAM $render_ram B exceeds the budget of $BUDGET_RENDER_RAM B"
    ((peak_ram <= BUDGET_PEAK_RAM)) || fail "peak RAM $peak_ram B exceeds the budget of $BUDGET_PEAK_RAM B"
    ((flash <= BUDGET_FLASH)) || fail "flash $flash B exceeds the budget of $BUDGET_FLASH B"
fi

echo "== issue 10's footprint targets (auto, reported)"
for target in "${TARGETS[@]}"; do
    log="$OUT/$target-auto.log"
    elf="$OUT/frame-$target-auto.elf"
    [[ -f "$log" && -f "$elf" ]] || continue
    read -r flash _ < <("$FW/footprint.sh" --sizes "$elf")
    stack="$(field stack "$log")"
    verdict() { if (($1 <= $2)); then echo met; else echo "not met"; fi; }
    echo "$target auto: flash $flash B (target $TARGET_FLASH: $(verdict "$flash" "$TARGET_FLASH")), peak stack $stack B (target $TARGET_STACK: $(verdict "$stack" "$TARGET_STACK"))"
done

echo "== issue 13's lit-bench targets (auto against lit_f32, whole runs, reported)"
# per_pixel LOG: the count's instructions over the frame's pixels.
per_pixel() { awk -F= '/^insns=/ { i = $2 } /^checksum=/ { split($0, a, "pixels="); p = a[2] } END { if (p) printf "%.1f", i / p }' "$1"; }
for target in "${TARGETS[@]}"; do
    auto="$OUT/count-$target-lit-auto.log"
    base="$OUT/count-$target-lit-lit_f32.log"
    [[ -f "$auto" && -f "$base" ]] || continue
    case "$target" in thumbv6m*) limit="$LIT_TARGET_M0" core="Cortex-M0, soft-float" ;; *) limit="$LIT_TARGET_M4F" core="Cortex-M4F, hard-float" ;; esac
    a="$(per_pixel "$auto")" b="$(per_pixel "$base")"
    # met iff a / b <= limit, i.e. a * den <= b * num (exact in awk's doubles).
    verdict="$(awk -v a="$a" -v b="$b" -v l="$limit" 'BEGIN { split(l, f, "/"); r = a / b; printf "%.3g× lit_f32 (target ≤ %s): %s", r, l, (a * f[2] <= b * f[1]) ? "met" : "not met" }')"
    echo "$target ($core) lit auto = $(field format "$OUT/lit-$target-auto.log"): $a instr/px, lit_f32 $b instr/px: $verdict"
done

echo "== footprint (the README's copy must be this run's)"
"$FW/footprint.sh" | tee "$OUT/footprint.md"
if [[ "${FORMATS[*]}" == "f32 i8f8 i16f16 i12f20 i32f32 auto" ]]; then
    committed="$(sed -n '/<!-- footprint:begin -->/,/<!-- footprint:end -->/p' "$ROOT/README.md" | sed '1d;$d')"
    if [[ "$committed" != "$(cat "$OUT/footprint.md")" ]]; then
        diff <(echo "$committed") "$OUT/footprint.md" >&2 || true
        fail "README.md's footprint table differs from this run's; copy $OUT/footprint.md between its footprint markers"
    fi
    # And so must the READMEs' sentences on RAM and flash (the table's and
    # the lit runs' stacks, the counted auto ELF's symbols).
    if [[ "${LIT_FORMATS[*]}" == "$ALL_LIT_FORMATS" ]]; then
        python3 "$FW/prose.py" --check "$ROOT/README.md" "$FW/README.md" || fail "the READMEs' footprint sentences are not this run's"
    fi
fi
echo "firmware ci: all passed"
