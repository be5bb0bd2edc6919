#!/usr/bin/env python3
"""Folds the icount plugin's per-address histogram into functions.

    python3 firmware/profile.py ELF HIST [--top N]

HIST is the file the plugin's `hist=FILE` argument wrote. Prints each
function's instructions, its share of the run and the running total, most
first. Symbols come from `arm-none-eabi-nm` (binutils-arm-none-eabi).
"""
import bisect
import subprocess
import sys


def main():
    args = sys.argv[1:]
    top = 25
    if "--top" in args:
        i = args.index("--top")
        top = int(args[i + 1])
        del args[i : i + 2]
    if len(args) != 2:
        sys.exit(__doc__)
    elf, hist = args
    nm = subprocess.run(
        ["arm-none-eabi-nm", "-n", "-C", "--defined-only", elf],
        check=True, capture_output=True, text=True,
    ).stdout
    starts, names = [], []
    for line in nm.splitlines():
        parts = line.split(" ", 2)
        if len(parts) == 3 and parts[1] in "tTwW":
            # Thumb symbols carry bit 0; instructions are at even addresses.
            starts.append(int(parts[0], 16) & ~1)
            names.append(parts[2])
    counts = {}
    total = 0
    with open(hist) as f:
        for line in f:
            address, count = line.split()
            address, count = int(address, 16), int(count)
            total += count
            i = bisect.bisect_right(starts, address) - 1
            name = names[i] if i >= 0 else "?"
            counts[name] = counts.get(name, 0) + count
    running = 0
    print(f"{total} instructions")
    for name, count in sorted(counts.items(), key=lambda kv: -kv[1])[:top]:
        running += count
        print(f"{count:>10} {100 * count / total:5.1f}% {100 * running / total:5.1f}%  {name[:110]}")


if __name__ == "__main__":
    main()
