"""Benchmark: wall time of ``acokit reproduce table1`` (3 datasets x 100 instances x 12
configurations = 3600 runs) into a fresh results store. Not a test.

    python benchmarks/table1.py [--workers N] [--limit N] [--store FILE]

Prints the whole command's wall time, the sweep's own time (from the command's summary line),
the machine's core count and load average (other jobs on the machine slow it down).
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--limit", type=int, default=None, help="instances per dataset")
    parser.add_argument("--store", type=Path, default=None, help="keep the store here")
    args = parser.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="acokit-table1-"))
    store = args.store or tmp / "table1.sqlite"
    if store.exists():
        sys.exit(f"{store} exists: the benchmark needs a fresh store")
    exe = shutil.which("acokit") or str(Path(sys.executable).with_name("acokit"))
    cmd = [exe, "reproduce", "table1", "--store", str(store)]
    if args.workers:
        cmd += ["--workers", str(args.workers)]
    if args.limit:
        cmd += ["--limit", str(args.limit)]
    load_before = os.getloadavg()
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode:
        sys.exit(f"acokit failed ({proc.returncode}): {proc.stderr.strip()}")
    print(proc.stdout)
    from acokit.experiments import load_results

    runs = load_results(store)
    print(f"command: {' '.join(cmd)}")
    print(
        f"runs: {len(runs)}; wall time of the whole command: {wall:.1f} s "
        f"({len(runs) / wall:.1f} runs/s); sum of per-run times: {runs['time_s'].sum():.1f} s"
    )
    print(
        f"cores: {os.cpu_count()}; load average before: {load_before[0]:.2f}, "
        f"after: {os.getloadavg()[0]:.2f}"
    )
    m = re.search(r"; ([0-9.]+) s$", proc.stderr.strip())
    if m:
        print(f"sweep time reported by acokit: {m.group(1)} s")
    if args.store is None:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
