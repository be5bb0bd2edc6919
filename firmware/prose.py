#!/usr/bin/env python3
"""The READMEs' sentences on the firmware's RAM, from what ci.sh left in target/ci.

    python3 firmware/prose.py                    # the sentences, to stdout
    python3 firmware/prose.py --check FILE...    # fail if a FILE's copy drifted
    python3 firmware/prose.py --update FILE...   # write this run's sentences into each FILE

Each sentence sits between markers `<!-- NAME:begin -->` and
`<!-- NAME:end -->` in one of the FILEs (README.md, firmware/README.md),
and every sentence must have its markers in one. Its figures are the painted stacks and
the sizes the bench firmware prints (`stack=`, `setup_stack=`,
`draw_stack=`, `renderer_bytes=`) and the static RAM of the footprint
table: exact for a build, so --check wants them equal, as ci.sh's check
of the footprint table does.
"""
import re
import sys
from pathlib import Path

OUT = Path(__file__).resolve().parent / "target" / "ci"
M0, M4F = "thumbv6m-none-eabi", "thumbv7em-none-eabihf"


def fields(log):
    """The `key=value` fields of a firmware log, as integers where they are."""
    path = OUT / log
    if not path.is_file():
        sys.exit(f"prose.py: {path} is missing (run bash firmware/ci.sh first)")
    values = dict(re.findall(r"\b(\w+)=(\S+)", path.read_text()))
    return {k: int(v) if v.isdigit() else v for k, v in values.items()}


def static_ram(target, shown):
    """The footprint table's static RAM of the bench build `shown` on `target`."""
    table = (OUT / "footprint.md").read_text()
    for line in table.splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) > 4 and cells[0].startswith(target + " ") and cells[1].split(" ")[0] == shown:
            return int(cells[3])
    sys.exit(f"prose.py: no {target} {shown} row in {OUT / 'footprint.md'}")


def kib(n):
    return f"{n / 1024:.1f} KiB"


def sentences():
    auto = fields(f"{M0}-auto.log")
    per_pixel = [fields(f"{t}-{f}.log") for t in (M0, M4F) for f in ("f32", "i32f32")]
    draws = [p["draw_stack"] for p in per_pixel]
    static = static_ram(M0, "auto")
    # The renderer sits on the caller's frame: inside the painted peak.
    ram = (
        "While a frame streams on the span path (every fixed-point format of at\n"
        f"most 32 bits here), the Cortex-M0 `auto` build needs {static + auto['stack']} B of RAM:\n"
        f"{static} B static and a peak stack of {auto['stack']} B, of which {auto['renderer_bytes']} B hold the\n"
        f"prepared renderer and {auto['draw_stack']} B the draw call, which holds one row's\n"
        "spans, each sphere's row range and up to three stepped depth tests of\n"
        "256-bit terms (the setup's peak is lower, "
        f"{auto['setup_stack']} B). That is tight for\n"
        "4 KB parts; issue 10's 2 KiB is not met. `f32` and `i32f32` render per\n"
        f"pixel with {min(draws)} to {max(draws)} B of draw stack on the two cores, and link both\n"
        "paths (the feature `per-pixel`)."
    )
    unlit = max(fields(f"{t}-auto.log")["stack"] for t in (M0, M4F))
    lit_all = {
        (t, f): fields(f"lit-{t}-{f}.log")["setup_stack"]
        for t in (M0, M4F)
        for f in ("auto", "f32", "i8f8", "i16f16", "i12f20", "i32f32")
    }
    narrow = [v for (t, f), v in lit_all.items() if f != "i32f32"]
    wide = [v for (t, f), v in lit_all.items() if f == "i32f32"]
    lit_stack = (
        "A lit build's setup (validation, preparation; the analysis ran at\n"
        f"build time) peaks at {min(narrow)} to {max(narrow)} B of stack on the two cores "
        f"({max(wide)} B in i32f32, of the\nmicro:bit's 16 KiB; the M4F's `auto` also "
        "converts the scene into f32 for its\nshading), against "
        f"{unlit} B at the unlit `auto` build's peak."
    )
    lit = {t: fields(f"lit-{t}-auto.log")["setup_stack"] for t in (M0, M4F)}
    loops = [fields(f"lit-{t}-{b}.log")["stack"] for t in (M0, M4F) for b in ("lit_f32", "lit_f64")]
    lit_setup = (
        f"Its setup takes {lit[M0]} B ({kib(lit[M0])}) of stack on the Cortex-M0 and "
        f"{lit[M4F]} B ({kib(lit[M4F])}) on the Cortex-M4F, whose `auto` converts the "
        "scene into f32 for its lights (`setup_stack=` of firmware/ci.sh's lit runs; "
        f"the lit loops' builds {min(loops)} to {max(loops)} B)."
    )
    return {"ram": ram, "lit-setup": lit_setup, "lit-stack": lit_stack}


def spliced(text, name, body):
    begin, end = f"<!-- {name}:begin -->", f"<!-- {name}:end -->"
    pattern = re.compile(re.escape(begin) + r"(.*?)" + re.escape(end), re.S)
    found = pattern.search(text)
    if not found:
        return text, None
    # A block on lines of its own keeps its newlines; an inline one has none.
    inner = f"\n{body}\n" if found.group(1).startswith("\n") else body
    return text[: found.start(1)] + inner + text[found.end(1) :], found.group(1)


def main():
    mode, files = (sys.argv[1], sys.argv[2:]) if len(sys.argv) > 1 else (None, [])
    generated = sentences()
    if mode is None:
        print("\n\n".join(generated.values()))
        return
    if mode not in ("--check", "--update") or not files:
        sys.exit(__doc__)
    unplaced = set(generated)
    for file in files:
        path = Path(file)
        text = path.read_text()
        new = text
        for name, body in generated.items():
            new, old = spliced(new, name, body)
            if old is not None:
                unplaced.discard(name)
        if mode == "--update":
            path.write_text(new)
        elif new != text:
            sys.exit(
                f"prose.py: {file}'s RAM sentences differ from this run's; "
                f"regenerate: python3 firmware/prose.py --update {' '.join(files)}"
            )
    if unplaced:
        sys.exit(f"prose.py: no FILE has the markers of {', '.join(sorted(unplaced))}")


if __name__ == "__main__":
    main()
