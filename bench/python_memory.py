#!/usr/bin/env python3
"""Peak memory of reading a large recording into a pandas DataFrame through regard's Python module,
against the regard command reading the same file (`regard inspect`), each in a process of its own.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_memory.py build/app/regard [--gb 1.0]

It simulates a Pupil Core gaze_positions.csv of about --gb gigabytes (or takes --file), then
reports each process's peak resident memory above its own start (the regard command: above
`regard formats`, a start that reads nothing; Python: above its RSS after importing regard and
pandas): the C++ reader alone (regard.read), and with the DataFrame made (to_pandas). The
DataFrame's columns are views of the recording's, so the two should be within 10 %.
"""
from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time

CHILD = r"""
import resource, sys, time
import regard, pandas
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
t = time.perf_counter()
rec = regard.read(sys.argv[1], format="pupil-core")
frame = rec.to_pandas() if sys.argv[2] == "pandas" else rec.columns()
took = time.perf_counter() - t
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(before, peak, len(rec), len(frame.columns) if sys.argv[2] == "pandas" else len(frame), rec.nbytes, took)
"""


def child_peak_kb(cmd: list[str], env: dict) -> int:
    """Peak RSS (KiB) of one child process, from wait4's rusage."""
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    _, status, usage = os.wait4(proc.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"{' '.join(cmd)} failed")
    return usage.ru_maxrss


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("regard")
    ap.add_argument("--gb", type=float, default=1.0, help="size of the simulated file")
    ap.add_argument("--file", help="a Pupil Core gaze_positions.csv to read instead")
    args = ap.parse_args()
    env = dict(os.environ, REGARD_PROGRESS="off", REGARD_HUGEPAGES="0")
    with tempfile.TemporaryDirectory() as tmp:
        path = args.file
        if not path:
            # A simulated Pupil Core row is about 223 bytes: 120 Hz for the duration that fills --gb.
            seconds = args.gb * 1e9 / 223 / 120
            path = os.path.join(tmp, "gaze_positions.csv")
            subprocess.run([args.regard, "simulate", path, "--format", "pupil-core", "--rate", "120", "--duration",
                            f"{seconds:.0f}"], check=True, stdout=subprocess.DEVNULL, env=env)
        size = os.path.getsize(path)
        idle = child_peak_kb([args.regard, "formats"], env)
        cxx = child_peak_kb([args.regard, "inspect", path, "--format", "pupil-core"], env) - idle
        runs = {}
        for mode in ("read", "pandas"):
            out = subprocess.run([sys.executable, "-c", CHILD, path, mode], capture_output=True, text=True, env=env,
                                 check=True)
            before, peak, rows, columns, held, took = out.stdout.split()
            runs[mode] = (int(peak) - int(before), float(took))
        print(f"file                     {size / 1e9:.2f} GB, {int(rows):,} samples, {columns} columns "
              f"({int(held) / 1e6:.0f} MB of columns)")
        print(f"regard inspect           {cxx / 1024:.0f} MB above its start (reads, then measures quality)")
        for mode, label in (("read", "regard.read"), ("pandas", "regard.read + to_pandas")):
            print(f"{label:<24} {runs[mode][0] / 1024:.0f} MB above its start ({runs[mode][1]:.1f} s)")
        print(f"ratio                    {runs['pandas'][0] / runs['read'][0]:.3f} (with the DataFrame / the "
              f"C++ reader's alone; goal <= 1.10)")


if __name__ == "__main__":
    main()
