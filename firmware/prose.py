#!/usr/bin/env python3
"""The READMEs' sentences on the firmware's RAM and flash, from what ci.sh left in target/ci.

    python3 firmware/prose.py                    # the sentences, to stdout
    python3 firmware/prose.py --check FILE...    # fail if a FILE's copy drifted
    python3 firmware/prose.py --update FILE...   # write this run's sentences into each FILE

The flash sentence groups the symbols of the counted `auto` ELF
(`arm-none-eabi-nm`, or $NM) by name: SOFT_FLOAT, SPAN_PATH, SETUP.

Each sentence sits between markers `<!-- NAME:begin -->` and
`<!-- NAME:end -->` in one of the FILEs (README.md, firmware/README.md),
and every sentence must have its markers in one. Their figures are the
painted stacks and the sizes the bench firmware prints (`stack=`,
`setup_stack=`, `draw_stack=`, `renderer_bytes=`), the static RAM of the
footprint table and the ELF's symbols: exact for a build, so --check
wants them equal, as ci.sh's check of the footprint table does.
"""
import os
import re
import subprocess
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


# How flash_split() groups the symbols of `nm`, by name, first match wins:
# soft-float f64 and libm, the span path (its walk and its 128- and 256-bit
# products, the renderer around it), validation and preparation.
SOFT_FLOAT = re.compile(r"compiler_builtins::float::|libm::|__aeabi_(d|f2d|ui2d|ul2d|i2d|l2d)|__float|fmax$|fmin$")
SPAN_PATH = ("fixray::span", "fixray::render", "fixray::product")
SETUP = ("fixray::validate", "fixray::camera", "fixray::scene", "fixray::format",
         "bench::validate", "bench::prepare", "core::array::<impl [T; N]>::try_map")


def flash_split(elf):
    """Bytes of code and read-only data in `elf` per SOFT_FLOAT, SPAN_PATH, SETUP."""
    nm = os.environ.get("NM", "arm-none-eabi-nm")
    listing = subprocess.run([nm, "--size-sort", "-S", "-C", str(elf)], check=True,
                             capture_output=True, text=True).stdout
    groups = {"float": 0, "span": 0, "setup": 0, "rest": 0}
    for line in listing.splitlines():
        parts = line.split(None, 3)
        if len(parts) < 4 or parts[2].lower() not in ("t", "r"):
            continue
        size, name = int(parts[1], 16), parts[3]
        if SOFT_FLOAT.match(name) or "float::" in name:
            group = "float"
        elif name.startswith(SPAN_PATH):
            group = "span"
        elif name.startswith(SETUP) or "checked_from_f64" in name:
            group = "setup"
        else:
            group = "rest"
        groups[group] += size
    return groups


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
    elf = OUT / f"frame-{M0}-auto.elf"
    if not elf.is_file():
        sys.exit(f"prose.py: {elf} is missing (run bash firmware/ci.sh first)")
    split = flash_split(elf)
    sizes = subprocess.run([str(Path(__file__).resolve().parent / "footprint.sh"), "--sizes", str(elf)],
                           check=True, capture_output=True, text=True).stdout.split()
    flash = (
        f"of the Cortex-M0 `auto` build's {sizes[0]} B (the first table's), its named "
        f"symbols take {sum(split.values())} B: the span path's 128- and 256-bit code (with the renderer "
        f"around it) takes {split['span']} B, the validation and preparation {split['setup']} B "
        f"and their soft-float f64 routines and libm {split['float']} B (`firmware/prose.py` "
        "groups `arm-none-eabi-nm --size-sort` of the counted ELF by symbol)"
    )
    return {"ram": ram, "lit-setup": lit_setup, "lit-stack": lit_stack, "flash-split": flash}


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
                f"prose.py: {file}'s footprint sentences differ from this run's; "
                f"regenerate: python3 firmware/prose.py --update {' '.join(files)}"
            )
    if unplaced:
        sys.exit(f"prose.py: no FILE has the markers of {', '.join(sorted(unplaced))}")


if __name__ == "__main__":
    main()
