#!/usr/bin/env python3
"""The README quotes the trade-off report's tables verbatim; this keeps the
copies equal to the committed report, so that they cannot drift.

    python3 docs/tradeoff/quote.py --check README.md    # CI: fails on any difference
    python3 docs/tradeoff/quote.py --update README.md   # after a new report run

The report (`cargo run --release --features baselines --example tradeoff`)
writes each quotable block of docs/tradeoff/report.md between the markers
`<!-- report:NAME:begin -->` and `<!-- report:NAME:end -->`. Every such block
in FILE must be the report's block of the same name, and FILE must quote the
blocks in REQUIRED.
"""
import re
import sys
from pathlib import Path

REPORT = Path(__file__).resolve().parent / "report.md"
# The performance targets, the bench and lit bench tables, and the scaling
# curves: what the README's "Speed against accuracy" section shows; and the
# M3 display's counts (firmware/oled-counts.py checks them against oled.csv
# and the firmware's runs).
REQUIRED = (
    "targets",
    "scene-bench",
    "scene-lit-bench",
    "scaling-spheres",
    "scaling-resolution",
    "oled-frame",
)
BLOCK = re.compile(r"<!-- report:([a-z0-9-]+):begin -->\n(.*?)<!-- report:\1:end -->", re.S)
REGENERATE = (
    "regenerate the report (cargo run --release --features baselines --example tradeoff), "
    "then run python3 docs/tradeoff/quote.py --update README.md"
)


def blocks(text):
    return {m.group(1): m.group(2) for m in BLOCK.finditer(text)}


def main(argv):
    if len(argv) < 2 or argv[0] not in ("--check", "--update"):
        sys.exit(__doc__)
    update = argv[0] == "--update"
    report = blocks(REPORT.read_text())
    failed = []
    for name in argv[1:]:
        path = Path(name)
        text = path.read_text()
        quoted = blocks(text)
        failed += [f"{path}: no block {n!r} (add its markers)" for n in REQUIRED if n not in quoted]
        for block, body in quoted.items():
            if block not in report:
                failed.append(f"{path}: block {block!r} is not in {REPORT}")
            elif body != report[block] and not update:
                failed.append(f"{path}: block {block!r} differs from {REPORT}'s; {REGENERATE}")
        if update:
            text = BLOCK.sub(
                lambda m: m.group(0) if m.group(1) not in report else
                f"<!-- report:{m.group(1)}:begin -->\n{report[m.group(1)]}<!-- report:{m.group(1)}:end -->",
                text,
            )
            path.write_text(text)
    if failed:
        sys.exit("\n".join(failed))
    print(f"{', '.join(argv[1:])}: the report's blocks {'copied' if update else 'quoted verbatim'}")


if __name__ == "__main__":
    main(sys.argv[1:])
