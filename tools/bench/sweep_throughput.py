#!/usr/bin/env python3
"""Sweep throughput on this machine: a 200-run random sweep of the computed-torque reach on
1 thread and on 2 threads (fresh folders, same design), runs per second and the speed-up.
Needs the motus package (pip install ./crates/motus-py).

    python3 tools/bench/sweep_throughput.py
"""
import os
import tempfile
import time

import motus

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
base = os.path.join(ROOT, "examples", "experiments", "reach_computed_torque.toml")
with tempfile.TemporaryDirectory() as tmp:
    rates = {}
    for threads in (1, 2, 1, 2):
        out = os.path.join(tmp, f"t{threads}_{len(rates)}_{time.monotonic_ns()}")
        path = out + ".toml"
        with open(path, "w") as f:
            f.write(f'base = "{base}"\noutput = "{out}"\n[design]\nkind = "random"\nruns = 200\nseed = 5\n'
                    '[[parameter]]\nname = "controller.omega"\nrange = [4, 16]\n'
                    '[[metric]]\nname = "elbow"\nchannel = "elbow_flexion"\nstatistic = "final"\n')
        t = time.perf_counter()
        result = motus.sweep_local(path, threads)
        elapsed = time.perf_counter() - t
        assert len(result["runs"]) == 200
        rates.setdefault(threads, []).append(200 / elapsed)
    one, two = max(rates[1]), max(rates[2])
    print(f"200-run sweep of reach_computed_torque: 1 thread {one:.0f} runs/s, 2 threads {two:.0f} runs/s, speed-up {two / one:.2f}x (best of 2 each)")
