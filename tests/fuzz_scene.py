#!/usr/bin/env python3
"""Hostile input: seeded mutations of prm/quickstart.prm (numbers replaced by extremes,
NaN, negative and huge values; entries deleted, duplicated, misspelt; sections dropped or
unbalanced; truncations; byte flips and insertions; INCLUDE lines) each checked with
`plydem --check`, and a subset run for a few steps on one thread. Every case must exit
0, 2 or 3, never by a signal, never with a deal.II internal error, and on exit 2 (and
for every --check) write nothing.

usage: fuzz_scene.py PLYDEM SOURCE_DIR WORK_DIR [SEED] [N_MUTATIONS]"""
import collections
import concurrent.futures
import os
import random
import re
import shutil
import subprocess
import sys
import time

plydem, source, work = sys.argv[1], sys.argv[2], sys.argv[3]
seed = int(sys.argv[4]) if len(sys.argv) > 4 else 20240611
n_mutations = int(sys.argv[5]) if len(sys.argv) > 5 else 240
# One in this many cases is also run (End time of a few steps).
run_every = 6
timeout = 30

base = open(os.path.join(source, "prm", "quickstart.prm"), "rb").read()
lines = base.split(b"\n")
set_lines = [i for i, l in enumerate(lines) if l.strip().startswith(b"set ")]
sections = [i for i, l in enumerate(lines) if l.strip().startswith(b"subsection ")]
NUMBER = re.compile(rb"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")
EXTREMES = [b"0", b"-0", b"-1", b"-1e-3", b"1e-300", b"1e-30", b"1e30", b"1e300", b"1e308", b"-1e308",
            b"1e999", b"nan", b"NaN", b"inf", b"-inf", b"2147483647", b"2147483648", b"4294967296",
            b"18446744073709551616", b"0x10", b"1e", b".", b"", b"1,2", b"1/0"]
VALUES = [b"", b"nan", b"{x}", b"sqrt(-1)", b"1/0", b"x <<< 2", b"(((((", b"\\", b"#", b"=", b"none",
          b"A" * 5000, "\u00b1\u00e9".encode(), b"\x00\x01\xff", b"expr(1/0)", b"expr(sqrt(-1))",
          b"table(1:1, 0:2)", b"triangle(2, 1)", b"ramp(-1)", b"[0/90]4294967296", b"0_99999999",
          b"nan/90", b"[+-45/0_2]s", b"-inf, 0, 0", b"0, 0", b"1, 2, 3, 4", b"p: 1e9, 0, 0"]
INSERTS = [b"\x00", b"\xff", b"\xc3", b"\\", b"#", b"=", b"\n", b"\r", b"\t", b" ", b"[", b"]", b"/",
           b"subsection ", b"end\n", b"set ", b"INCLUDE ", b"e", b"-", b"."]


def numeric_extreme(rng, text):
    i = rng.choice(set_lines)
    line = lines[i]
    eq = line.find(b"=")
    hits = [m for m in NUMBER.finditer(line, eq + 1)] if eq >= 0 else []
    if not hits:
        return value_replace(rng, text)
    m = rng.choice(hits)
    new = lines[:i] + [line[:m.start()] + rng.choice(EXTREMES) + line[m.end():]] + lines[i + 1:]
    return b"\n".join(new)


def value_replace(rng, text):
    i = rng.choice(set_lines)
    line = lines[i]
    eq = line.find(b"=")
    return b"\n".join(lines[:i] + [line[:eq + 1] + b" " + rng.choice(VALUES)] + lines[i + 1:])


def delete_entry(rng, text):
    i = rng.choice(set_lines)
    return b"\n".join(lines[:i] + lines[i + 1:])


def duplicate_entry(rng, text):
    i = rng.choice(set_lines)
    twin = lines[i]
    if rng.random() < 0.5:
        eq = twin.find(b"=")
        twin = twin[:eq + 1] + b" " + rng.choice(EXTREMES + VALUES[:8])
    return b"\n".join(lines[:i + 1] + [twin] + lines[i + 1:])


def misspell_entry(rng, text):
    i = rng.choice(set_lines)
    line = bytearray(lines[i])
    eq = line.find(b"=")
    k = rng.randrange(line.find(b"set ") + 4, max(eq - 1, line.find(b"set ") + 5))
    op = rng.randrange(3)
    if op == 0:
        del line[k]
    elif op == 1:
        line[k:k + 2] = line[k + 1:k + 2] + line[k:k + 1]
    else:
        line.insert(k, rng.choice(b"xqz"))
    return b"\n".join(lines[:i] + [bytes(line)] + lines[i + 1:])


def drop_section(rng, text):
    i = rng.choice(sections)
    j = next(k for k in range(i, len(lines)) if lines[k].strip() == b"end")
    return b"\n".join(lines[:i] + lines[j + 1:])


def unbalance(rng, text):
    ends = [k for k, l in enumerate(lines) if l.strip() == b"end"]
    op = rng.randrange(4)
    if op == 0:
        k = rng.choice(ends)
        return b"\n".join(lines[:k] + lines[k + 1:])
    if op == 1:
        k = rng.choice(ends)
        return b"\n".join(lines[:k] + [b"end"] + lines[k:])
    if op == 2:
        k = rng.choice(sections)
        return b"\n".join(lines[:k] + [b"subsection Laminate"] + lines[k:])
    return text + b"\nsubsection Nowhere\n  set x = 1\nend\n"


def truncate(rng, text):
    return text[:rng.randrange(len(text))]


def flip_bytes(rng, text):
    b = bytearray(text)
    for _ in range(rng.randint(1, 5)):
        k = rng.randrange(len(b))
        b[k] ^= 1 << rng.randrange(8)
    return bytes(b)


def insert_bytes(rng, text):
    b = bytearray(text)
    for _ in range(rng.randint(1, 4)):
        k = rng.randrange(len(b) + 1)
        b[k:k] = rng.choice(INSERTS)
    return bytes(b)


def include_line(rng, text):
    target = rng.choice([b"/etc/passwd", b"/etc/shadow", b"scene.prm", b"missing.prm", b"../scene.prm",
                         b"/dev/zero", b"/", b"", b"/proc/self/environ.prm", b"sub/../../x.prm"])
    k = rng.randrange(len(lines) + 1)
    return b"\n".join(lines[:k] + [b"INCLUDE " + target] + lines[k:])


MUTATIONS = [numeric_extreme, numeric_extreme, value_replace, delete_entry, duplicate_entry,
             misspell_entry, drop_section, unbalance, truncate, flip_bytes, insert_bytes, include_line]


def run_case(index, kind, text, do_run):
    d = os.path.join(work, f"case{index:03d}")
    os.makedirs(d)
    # Output goes to a fresh directory of the case; appended last, it overrides the scene's.
    tail = b"\nsubsection Output\n  set Directory = " + os.path.join(d, "out").encode() + b"\nend\n"
    with open(os.path.join(d, "scene.prm"), "wb") as f:
        f.write(text + tail)
    results = []
    modes = [["--check"]]
    if do_run:
        with open(os.path.join(d, "run.prm"), "wb") as f:
            f.write(text + tail + b"\nsubsection Time\n  set End time = 3e-7\nend\n")
        modes.append(["--quiet", "--threads", "1"])
    for args in modes:
        scene = "run.prm" if args[0] == "--quiet" else "scene.prm"
        try:
            p = subprocess.run([plydem] + args + [scene], cwd=d, capture_output=True, timeout=timeout)
            code, err = p.returncode, p.stderr.decode("utf-8", "replace")
        except subprocess.TimeoutExpired:
            code, err = "timeout", ""
        written = sorted(set(os.listdir(d)) - {"scene.prm", "run.prm"})
        problems = []
        if code not in (0, 2, 3):
            problems.append(f"exit {code}")
        if "contact the" in err or "internal error" in err:
            problems.append("internal error text")
        if (code == 2 or args[0] == "--check") and written:
            problems.append(f"wrote {written}")
        results.append((args[0], code, problems, err))
        shutil.rmtree(os.path.join(d, "out"), ignore_errors=True)
    return index, kind, text, results


def main():
    rng = random.Random(seed)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    cases = []
    for i in range(n_mutations):
        mutate = rng.choice(MUTATIONS)
        cases.append((i, mutate.__name__, mutate(rng, base), i % run_every == 0))
    start = time.time()
    histogram = collections.Counter()
    kinds = collections.Counter()
    failures = 0
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        for index, kind, text, results in pool.map(lambda c: run_case(*c), cases):
            kinds[kind] += 1
            for mode, code, problems, err in results:
                histogram[("check" if mode == "--check" else "run", code)] += 1
                if problems:
                    failures += 1
                    print(f"FAIL: case {index} ({kind}, {mode}): {', '.join(problems)}\n  scene: "
                          f"{os.path.join(work, f'case{index:03d}')}\n  stderr: {err.strip()[:800]!r}", flush=True)
    wall = time.time() - start
    n_runs = sum(v for (m, _), v in histogram.items() if m == "run")
    print(f"fuzz_scene: seed {seed}, {n_mutations} mutations of prm/quickstart.prm, {n_runs} of them also run, "
          f"{wall:.1f} s")
    print("  mutations: " + ", ".join(f"{k} {v}" for k, v in sorted(kinds.items())))
    for mode in ("check", "run"):
        codes = sorted((c for m, c in histogram if m == mode), key=str)
        print(f"  {mode:5s} exit codes: " + ", ".join(f"{c}: {histogram[(mode, c)]}" for c in codes))
    total = sum(histogram.values())
    print(f"{total - failures} passed, {failures} failed")
    if failures == 0:
        shutil.rmtree(work, ignore_errors=True)
    return 1 if failures else 0


sys.exit(main())
