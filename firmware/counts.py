#!/usr/bin/env python3
"""The instruction-count tables of issues 10 and 13, from what ci.sh left in target/ci.

    python3 firmware/counts.py                  # Markdown, to stdout
    python3 firmware/counts.py --check FILE...  # fail if a FILE's figures drifted
    python3 firmware/counts.py --update FILE... # write this run's table into each FILE

A FILE holding the markers `<!-- counts:begin -->` and `<!-- counts:end -->`
(the README) has the table between them; any other FILE is the table.

Every figure is the whole run of a frame-only build (setup, one frame, the
checksum line), counted instruction by instruction by QEMU's TCG plugin
(`firmware/qemu-plugin/icount.c`), divided by the frame's 16384 pixels.
Baselines and fixray are measured by the same ci.sh run, so every ratio is
a same-run ratio. The second table is the lit bench (scenes/lit-bench.toml,
the firmware's feature `lit`) against the straightforward lit loops. The counts are exact; they change only with the code or
the compiler, so --check allows TOLERANCE for a compiler update.
"""
import re
import subprocess
import sys
from pathlib import Path

OUT = Path(__file__).resolve().parent / "target" / "ci"
TARGETS = [("thumbv6m-none-eabi", "Cortex-M0"), ("thumbv7em-none-eabihf", "Cortex-M4F")]
BASELINES = [
    ("textbook_f32", "straightforward f32 loop"),
    ("textbook_q16", "straightforward Q16.16 loop"),
]
FORMATS = ["auto", "f32", "i8f8", "i16f16", "i12f20", "i32f32"]
# Issue 10's targets: (build, baseline, largest allowed ratio build/baseline).
TARGETS_OF_ISSUE = [
    ("auto", "textbook_f32", {"Cortex-M0": 1 / 33, "Cortex-M4F": 1 / 1.5}),
    ("f32", "textbook_f32", {"Cortex-M0": 1.5, "Cortex-M4F": 1.5}),
    ("i8f8", "textbook_q16", {"Cortex-M0": 1.0, "Cortex-M4F": 1.0}),
    ("i16f16", "textbook_q16", {"Cortex-M0": 1.0, "Cortex-M4F": 1.0}),
    ("i12f20", "textbook_q16", {"Cortex-M0": 1.0, "Cortex-M4F": 1.0}),
    ("i32f32", "textbook_q16", {"Cortex-M0": 2.0, "Cortex-M4F": 2.0}),
]
# The lit bench (issue 13): its builds are `lit,BUILD`, logged as `lit-BUILD`.
LIT_BASELINES = [
    ("lit_f32", "straightforward f32 lit loop"),
    ("lit_f64", "straightforward f64 lit loop"),
]
LIT_FORMATS = FORMATS
# Issue 13's targets: `auto` at most 1/10 of the soft-float f32 lit loop on
# the M0, at most the hard-float one on the M4F.
LIT_TARGETS_OF_ISSUE = [("auto", "lit_f32", {"Cortex-M0": 1 / 10, "Cortex-M4F": 1.0})]
TOLERANCE = 0.05


def run(target, build):
    log = OUT / f"count-{target}-{build}.log"
    if not log.is_file():
        return None
    text = log.read_text()
    insns = re.search(r"^insns=(\d+)$", text, re.M)
    pixels = re.search(r"^checksum=(0x[0-9a-f]{8}) pixels=(\d+)$", text, re.M)
    if not insns or not pixels:
        return None
    fmt = re.search(r"format=(\S+)", text)
    elf = OUT / f"frame-{target}-{build}.elf"
    flash = None
    if elf.is_file():
        size = subprocess.run(["arm-none-eabi-size", "-A", str(elf)], capture_output=True, text=True).stdout
        flash = sum(int(l.split()[1]) for l in size.splitlines() if l.split()[:1] in ([".text"], [".rodata"]))
    return {
        "per_pixel": int(insns.group(1)) / int(pixels.group(2)),
        "checksum": pixels.group(1),
        "flash": flash,
    }


def table():
    return section("", "auto-format.txt", "build", BASELINES, FORMATS, "issue 10", TARGETS_OF_ISSUE) + "\n" + section(
        "lit-", "auto-format-lit.txt", "lit bench build", LIT_BASELINES, LIT_FORMATS, "issue 13", LIT_TARGETS_OF_ISSUE
    )


def section(prefix, auto_file, heading, baselines, formats, issue, targets_of_issue):
    """One table and its targets: builds logged as `count-TARGET-{prefix}BUILD.log`."""
    runs = {(t, b): run(t, prefix + b) for t, _ in TARGETS for b, _ in baselines}
    runs.update({(t, b): run(t, prefix + b) for t, _ in TARGETS for b in formats})
    auto = (OUT / auto_file).read_text().strip() if (OUT / auto_file).is_file() else "?"
    lines = [
        f"| {heading} | " + " | ".join(f"{label} instr/px | flash B" for _, label in TARGETS) + " | checksum |",
        "|---|" + "---:|---:|" * len(TARGETS) + "---|",
    ]
    for build, label in baselines + [(f, f"fixray `{f}`" + (f" (= {auto})" if f == "auto" else "")) for f in formats]:
        cells = []
        sums = set()
        for target, _ in TARGETS:
            r = runs[(target, build)]
            if r is None:
                cells += ["n/a", "n/a"]
            else:
                cells += [f"{r['per_pixel']:.1f}", str(r["flash"])]
                sums.add(r["checksum"])
        name = f"`{build}`: {label}" if build in dict(baselines) else label
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {', '.join(sorted(sums))} |")
    lines += ["", f"| target ({issue}) | " + " | ".join(label for _, label in TARGETS) + " |", "|---|" + "---|" * len(TARGETS)]
    for build, base, limits in targets_of_issue:
        cells = []
        for target, label in TARGETS:
            r, b = runs[(target, build)], runs[(target, base)]
            if r is None or b is None:
                cells.append("n/a")
                continue
            ratio = r["per_pixel"] / b["per_pixel"]
            limit = limits[label]
            met = "met" if ratio <= limit else "**not met**"
            cells.append(f"{ratio:.3g}× `{base}` (≤ {limit:.3g}×): {met}")
        lines.append(f"| `{build}` | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def numbers(text):
    return [float(x) for x in re.findall(r"\|\s*(\d+\.\d)\s*(?=\|)", text)]


BEGIN, END = "<!-- counts:begin -->\n", "<!-- counts:end -->"


def block(text):
    """The table in a file's text, and the text around it."""
    if BEGIN in text and END in text:
        head, rest = text.split(BEGIN, 1)
        body, tail = rest.split(END, 1)
        return head + BEGIN, body, END + tail
    return "", text, ""


def main():
    generated = table()
    mode, files = (sys.argv[1], sys.argv[2:]) if len(sys.argv) > 1 else (None, [])
    if mode == "--update":
        for name in files:
            head, _, tail = block(Path(name).read_text())
            Path(name).write_text(head + generated + tail)
            print(f"{name}: updated")
        return
    if mode == "--check":
        drifted = False
        for name in files:
            committed = block(Path(name).read_text())[1]
            old, new = numbers(committed), numbers(generated)
            if len(old) != len(new) or any(abs(a - b) > TOLERANCE * max(a, b) for a, b in zip(old, new)):
                drifted = True
                sys.stderr.write(
                    f"{name} has drifted from this run's counts (more than {TOLERANCE:.0%}):\n"
                    f"--- committed\n{committed}\n--- this run\n{generated}\n"
                )
            else:
                print(f"{name}: within {TOLERANCE:.0%} of this run's counts")
        if drifted:
            sys.exit("regenerate: bash firmware/ci.sh; python3 firmware/counts.py --update firmware/counts.md README.md")
        return
    if mode is not None:
        sys.exit(__doc__)
    sys.stdout.write(generated)


if __name__ == "__main__":
    main()
