#!/usr/bin/env python3
"""Races the code `motus codegen` generates for the built-in 40-DOF human against Motus's
generic algorithms (same process, same states, alternating rounds) and prints the ratios,
each generated function's floating-point operation count and its rate against the machine's
measured scalar peak.

Both are built as a user builds them: `cargo build --release`, the baseline x86-64 target.
Needs: a Rust toolchain. Run from the repository root:
    python3 tools/bench/compare_codegen.py [--reps N] [--rounds K]
"""
import argparse
import json
import os
import re
import subprocess
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
RACE = os.path.join(ROOT, "tools", "bench", "codegen_race")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--reps", type=int, default=20000)
    ap.add_argument("--rounds", type=int, default=7)
    args = ap.parse_args()
    print("building motus (cargo build --release)...", file=sys.stderr)
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "motus-cli"], cwd=ROOT, check=True)
    motus = os.path.join(ROOT, "target", "release", "motus")
    out = subprocess.run([motus, "codegen", "builtin:human40", "--lang", "rust", "--out", os.path.join(RACE, "generated"),
                          "--functions", "fk,rnea,crba,aba,rnea_derivatives"], check=True, capture_output=True, text=True).stdout
    flops = {m.group(1): int(m.group(2)) for m in re.finditer(r"^(\w+): (\d+) floating-point operations", out, re.M)}
    print("building the race (cargo build --release)...", file=sys.stderr)
    subprocess.run(["cargo", "build", "--release", "-q"], cwd=RACE, check=True)
    exe = os.path.join(RACE, "target", "release", "codegen-race")
    result = json.loads(subprocess.run([exe, str(args.reps), str(args.rounds)], check=True, capture_output=True, text=True).stdout)
    peak = result["scalar_peak_flops"]
    print(f"built-in human40 (nq = 41, nv = 40), 16 states x {args.reps} repetitions, median (range) of {args.rounds} alternating rounds")
    print(f"measured scalar peak: {peak / 1e9:.2f} Gflop/s (independent double multiply-add chains)")
    print("| function | generic Motus | generated Rust | speed-up | generated flops | generated rate |")
    print("|---|---|---|---|---|---|")
    for name in ["fk", "rnea", "crba", "aba", "rnea_derivatives"]:
        r = result[name]
        g, c = r["generic_ns"], r["generated_ns"]
        rate = flops[name] / (c * 1e-9)
        lo, hi = r["generic_range"], r["generated_range"]
        print(f"| {name} | {g / 1e3:.2f} µs ({lo[0] / 1e3:.2f}–{lo[1] / 1e3:.2f}) | {c / 1e3:.2f} µs ({hi[0] / 1e3:.2f}–{hi[1] / 1e3:.2f}) | "
              f"{g / c:.2f}x | {flops[name]} | {rate / 1e9:.2f} Gflop/s ({100 * rate / peak:.0f} % of peak) |")


if __name__ == "__main__":
    main()
