#!/usr/bin/env bash
# Footprint table of the bench firmware, from what ci.sh left in
# target/ci: per target and format, flash (.text + .rodata), static RAM
# (.data + .bss), peak stack (painted, measured in QEMU), instructions per
# pixel (-icount shift=0), the checksum and whether it matches the host.
#
#   firmware/footprint.sh                 # Markdown table (after ci.sh)
#   firmware/footprint.sh --sizes ELF     # "FLASH STATIC" of one ELF
set -euo pipefail

FW="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
OUT="$FW/target/ci"
SIZE="${SIZE:-arm-none-eabi-size}"

# sizes ELF: flash and static RAM in bytes, from the section table.
sizes() {
    "$SIZE" -A "$1" | awk '
        $1 == ".text" || $1 == ".rodata" { flash += $2 }
        $1 == ".data" || $1 == ".bss" { ram += $2 }
        END { print flash + 0, ram + 0 }'
}

if [[ "${1:-}" == "--sizes" ]]; then
    sizes "$2"
    exit 0
fi

field() { grep -o "\b$1=[^ ]*" "$2" | head -1 | cut -d= -f2; }

echo "| target (QEMU machine) | format | flash B | static RAM B | peak stack B | render stack B | draw stack B | instructions/pixel | checksum | host |"
echo "|---|---|---:|---:|---:|---:|---:|---:|---|---|"
shopt -s nullglob
for log in "$OUT"/thumb*.log; do
    name="$(basename "$log" .log)"
    target="${name%-*}"
    format="${name##*-}"
    elf="$OUT/bench-$name.elf"
    [[ -f "$elf" ]] || continue
    read -r flash static < <(sizes "$elf")
    shown="$format"
    [[ "$format" == auto ]] && shown="auto = $(field format "$log")"
    host="n/a"
    if [[ -f "$OUT/host-$format.txt" ]]; then
        host_sum="$(grep -o '^checksum=0x[0-9a-f]*' "$OUT/host-$format.txt" | cut -d= -f2 || true)"
        if [[ "$host_sum" == "$(field checksum "$log")" ]]; then host="match"; else host="differs ($host_sum)"; fi
    fi
    echo "| $target ($(field machine "$log")) | $shown | $flash | $static | $(field stack "$log") | $(field render_stack "$log") | $(field draw_stack "$log") | $(field per_pixel "$log") | $(field checksum "$log") | $host |"
done
