"""Baseline for bench/ingest_bench: how long pandas.read_csv takes on the same CSV.

Usage: python3 bench/pandas_baseline.py FILE [REPEATS]  -> prints the best time in seconds.
Uses Debian's python3-pandas (run with /usr/bin/python3).
"""
import sys
import time

import pandas as pd


def main() -> None:
    path = sys.argv[1]
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        frame = pd.read_csv(path)
        best = min(best, time.perf_counter() - t0)
        assert len(frame) > 0
    print(f"{best:.6f}")


if __name__ == "__main__":
    main()
