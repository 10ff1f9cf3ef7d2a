#!/usr/bin/env python3
"""Hostile input: seeded mutations of prm/quickstart.prm (numbers replaced by extremes,
NaN, negative and huge values; entries deleted, duplicated, misspelt; sections dropped or
unbalanced; truncations; byte flips and insertions; INCLUDE lines; lines of a file that is
no scene, never to be quoted, and a byte-order mark), each checked as by
`plydem --check`, and a subset run for a few steps on one thread. Every case must exit
0, 2 or 3, never by a signal, never with a deal.II internal error, and on exit 2 (and
for every check) write nothing.

Starting plydem costs about half a second of the dynamic loader on this machine (its
deal.II dependencies bind some 320 000 symbols at load), so the cases go through
test_fuzz_check (tests/fuzz_check.cc), which forks a child per case that does what
plydem's command line does; one case in ten is also given to the plydem binary itself,
which must exit with the same code.

usage: fuzz_scene.py PLYDEM FUZZ_CHECK SOURCE_DIR WORK_DIR [SEED] [N_MUTATIONS]"""
import collections
import concurrent.futures
import os
import random
import re
import shutil
import subprocess
import sys
import time

plydem, fuzz_check, source, work = (os.path.abspath(a) for a in sys.argv[1:5])
seed = int(sys.argv[5]) if len(sys.argv) > 5 else 20240611
n_mutations = int(sys.argv[6]) if len(sys.argv) > 6 else 240
# One in this many cases is also given to the plydem binary.
binary_every = 10
# One in this many cases is run (End time of a few steps) whatever its check said.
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


# A line no parameter file has, which no message may quote.
SECRET = b"fuzz-secret-7f3a"


def foreign_lines(rng, text):
    """Lines of a file that is no scene (a shell script's head, an export, a 'set' without
    '='), or a UTF-8 byte-order mark in front."""
    op = rng.randrange(4)
    if op == 0:
        return b"#!/bin/sh\nset -euo pipefail\nexport TOKEN=" + SECRET + b"\n" + text
    if op == 3:
        return b"\xef\xbb\xbf" + text
    line = b"export TOKEN=" + SECRET if op == 1 else b"  set " + SECRET
    k = rng.randrange(len(lines) + 1)
    return b"\n".join(lines[:k] + [line] + lines[k:])


MUTATIONS = [numeric_extreme, numeric_extreme, value_replace, delete_entry, duplicate_entry,
             misspell_entry, drop_section, unbalance, truncate, flip_bytes, insert_bytes, include_line,
             foreign_lines]


def write_case(d, name, out, text, more=b""):
    """@p name in the case's directory @p d: the mutated scene with its output to @p out
    (appended last, it overrides what the scene says), and @p more."""
    with open(os.path.join(d, name), "wb") as f:
        f.write(text + b"\nsubsection Output\n  set Directory = " + os.path.join(d, out).encode() + b"\nend\n" + more)


def forked(jobs):
    """Runs (mode, directory, scene, log) jobs in one test_fuzz_check; their exit codes
    and signals."""
    lines = "".join(f"{m} {d} {s} {log}\n" for m, d, s, log in jobs)
    p = subprocess.run([fuzz_check], input=lines, capture_output=True, text=True)
    return [tuple(int(v) for v in l.split()) for l in p.stdout.splitlines()]


def judge(mode, directory, code, signal, err):
    """What is wrong with one result."""
    problems = []
    if signal != 0 or code not in (0, 2, 3):
        problems.append(f"exit {code}, signal {signal}" + (" (time limit)" if signal == 14 else ""))
    if "contact the" in err or "internal error" in err:
        problems.append("internal error text")
    if SECRET.decode() in err:
        problems.append("a line of a file that is no parameter file quoted")
    out = "out" if mode == "check" else "run_out"
    if (code == 2 or mode == "check") and os.path.exists(os.path.join(directory, out)):
        problems.append(f"wrote {out}/")
    stray = set(os.listdir(directory)) - {"scene.prm", "run.prm", "out", "run_out", "logs"}
    if stray:
        problems.append(f"wrote {sorted(stray)}")
    return problems


def forked_pair(jobs):
    """Two test_fuzz_check processes side by side, each with every other case (a
    case's jobs stay together); the results by (case, mode), failures printed and
    counted."""
    halves = [[j for j in jobs if j[0] % 2 == h] for h in (0, 1)]
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(lambda h: forked([j[1:] for j in h]), halves))
    codes, failures = {}, 0
    for half, result in zip(halves, results):
        if len(result) != len(half):
            print(f"FAIL: test_fuzz_check answered {len(result)} of {len(half)} cases")
            failures += 1
        for (i, mode, d, scene, log), (code, signal) in zip(half, result):
            err = open(log + ".err", errors="replace").read()
            codes[(i, mode)] = code if signal == 0 else f"signal {signal}"
            problems = judge(mode, d, code, signal, err)
            if problems:
                failures += 1
                print(f"FAIL: case {i} ({mode}): {', '.join(problems)}\n  scene: {os.path.join(d, scene)}\n"
                      f"  stderr: {err.strip()[:800]!r}", flush=True)
    return codes, failures


def main():
    rng = random.Random(seed)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    kinds = collections.Counter()
    texts, jobs = [], []
    for i in range(n_mutations):
        mutate = rng.choice(MUTATIONS)
        kinds[mutate.__name__] += 1
        texts.append(mutate(rng, base))
        d = os.path.join(work, f"case{i:03d}")
        os.makedirs(os.path.join(d, "logs"))
        write_case(d, "scene.prm", "out", texts[-1])
        jobs.append((i, "check", d, "scene.prm", os.path.join(d, "logs", "check")))
    start = time.time()
    codes, failures = forked_pair(jobs)
    # Runs of a few steps: every other case that passed the check, and one in six of all
    # (most of them refused: a run must write nothing either).
    runs = []
    for i, _, d, _, _ in jobs:
        if (codes[(i, "check")] == 0 and i % 2 == 0) or i % run_every == 0:
            write_case(d, "run.prm", "run_out", texts[i], b"\nsubsection Time\n  set End time = 3e-7\nend\n")
            runs.append((i, "run", d, "run.prm", os.path.join(d, "logs", "run")))
    run_codes, run_failures = forked_pair(runs)
    codes.update(run_codes)
    failures += run_failures
    jobs += runs
    histogram = collections.Counter((mode, code) for (i, mode), code in codes.items())
    # The binary itself on one case in ten: the same exit code, nothing written on exit 2.
    binary = [j for j in jobs if j[0] % binary_every == 0]
    agree = 0
    for i, mode, d, scene, log in binary:
        shutil.rmtree(os.path.join(d, "out" if mode == "check" else "run_out"), ignore_errors=True)
        args = ["--check"] if mode == "check" else ["--quiet", "--threads", "1"]
        p = subprocess.run([plydem] + args + [scene], cwd=d, capture_output=True, timeout=60)
        problems = judge(mode, d, p.returncode, 0, p.stderr.decode("utf-8", "replace"))
        if p.returncode != codes[(i, mode)]:
            problems.append(f"plydem exits {p.returncode}, test_fuzz_check {codes[(i, mode)]}")
        if problems:
            failures += 1
            print(f"FAIL: case {i} ({mode}, plydem): {', '.join(problems)}", flush=True)
        else:
            agree += 1
    wall = time.time() - start
    n_runs = sum(v for (m, _), v in histogram.items() if m == "run")
    print(f"fuzz_scene: seed {seed}, {n_mutations} mutations of prm/quickstart.prm checked, {n_runs} of them also "
          f"run (End time 3e-7 s, one thread), {len(binary)} of these cases also through the plydem binary "
          f"({agree} agree); {wall:.1f} s")
    print("  mutations: " + ", ".join(f"{k} {v}" for k, v in sorted(kinds.items())))
    for mode in ("check", "run"):
        keys = sorted((c for m, c in histogram if m == mode), key=str)
        print(f"  {mode:5s} exit codes: " + ", ".join(f"{c}: {histogram[(mode, c)]}" for c in keys))
    total = sum(histogram.values()) + len(binary)
    print(f"{total - failures} passed, {failures} failed")
    if failures == 0:
        shutil.rmtree(work, ignore_errors=True)
    return 1 if failures else 0


sys.exit(main())
