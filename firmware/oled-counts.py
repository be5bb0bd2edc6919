#!/usr/bin/env python3
"""The Cortex-M3 display figures (issue 14): the trade-off report's figures
must be what the firmware counts.

    python3 firmware/oled-counts.py --report          # the report's block carries oled.csv's counts
    python3 firmware/oled-counts.py --check LOG...    # and each LOG's count == oled.csv's

The report (`cargo run --release --features baselines --example tradeoff`)
counts the whole runs of the `oled` firmware's frame-only builds with QEMU's
TCG plugin and writes them to docs/tradeoff/oled.csv and to its block
`oled-frame` in docs/tradeoff/report.md. The README's copy of that block is
docs/tradeoff/quote.py's to check, as every quoted block of the report.

--report fails if the report's block does not carry oled.csv's counts.
--check also reads the logs of `oled-ci.sh`'s counted boots (a `format=`
line and the plugin's `insns=N`) and fails if a count is more than TOLERANCE
off the committed one: the counts are exact and change only with the code or
the compiler.
"""
import csv
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CSV = ROOT / "docs" / "tradeoff" / "oled.csv"
# The report's blocks as quote.py reads them: one reader of the markers.
sys.dont_write_bytecode = True  # no __pycache__ in docs/
sys.path.insert(0, str(ROOT / "docs" / "tradeoff"))
from quote import REPORT, blocks  # noqa: E402

BLOCK = "oled-frame"
# The `format=` a build prints, for the auto build the format auto picked.
BUILD_OF_FORMAT = {"textbook_f32": "textbook_f32", "blank": "blank"}
TOLERANCE = 0.05
REGENERATE = (
    "regenerate: cargo run --release --features baselines --example tradeoff (-- --display-only "
    "for this section alone), then python3 docs/tradeoff/quote.py --update README.md"
)


def block():
    """The report's block BLOCK."""
    body = blocks(REPORT.read_text()).get(BLOCK)
    if body is None:
        sys.exit(f"{REPORT}: no block {BLOCK!r}")
    return body


def grouped(n):
    return f"{n:,}".replace(",", " ")


def committed():
    """build -> instructions, from oled.csv."""
    counts = {}
    with CSV.open() as f:
        for row in csv.DictReader(f):
            if not row["instructions"]:
                sys.exit(f"{CSV}: no count for {row['build']} ({row['note']}); {REGENERATE}")
            counts[row["build"]] = int(row["instructions"])
    return counts


def report_carries(counts):
    report = block()
    for build, n in counts.items():
        if f"| {grouped(n)} |" not in report:
            sys.exit(f"{REPORT.relative_to(ROOT)}'s block lacks {build}'s {grouped(n)} from oled.csv; {REGENERATE}")
    print(f"{REPORT.relative_to(ROOT)}'s M3 display block carries oled.csv's {len(counts)} counts")


def check(counts, logs):
    drifted = False
    for log in logs:
        text = Path(log).read_text(errors="replace")
        fmt = re.search(r"^format=(\S+)", text, re.M)
        insns = re.search(r"^insns=(\d+)$", text, re.M)
        if not fmt or not insns:
            sys.exit(f"{log}: no format= line or no insns= count")
        build = BUILD_OF_FORMAT.get(fmt.group(1), "auto")
        new, old = int(insns.group(1)), counts.get(build)
        if old is None:
            sys.exit(f"{CSV}: no row for {build}")
        off = abs(new - old) / max(new, old)
        state = "equal" if new == old else f"{off:.2%} off"
        print(f"{build}: this run {grouped(new)}, committed {grouped(old)}: {state}")
        drifted |= off > TOLERANCE
    if drifted:
        sys.exit(f"the committed M3 display counts have drifted more than {TOLERANCE:.0%}; {REGENERATE}")


def main():
    if len(sys.argv) < 2 or sys.argv[1] not in ("--report", "--check"):
        sys.exit(__doc__)
    counts = committed()
    report_carries(counts)
    if sys.argv[1] == "--check":
        check(counts, sys.argv[2:])


if __name__ == "__main__":
    main()
