"""The Python batch solve against the command line on the same seeded grasps, in one run:
throughput (grasps/s, median of R repetitions) of `graspik solve --threads T` and of
`Model.solve(threads=T)`, and the Python solve on 1 and 2 threads.

    python python/bench.py [N] [R]        (build the CLI first: cargo build --release --features cli)
"""

import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import graspik

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 1000
    reps = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    exe = os.environ.get("GRASPIK_CLI", str(ROOT / "target/release/graspik"))
    model = graspik.Model.rx90_mai()
    _, targets = model.random_grasps(n, seed=1)
    with tempfile.TemporaryDirectory() as d:
        grasps = Path(d) / "grasps.json"
        subprocess.run([exe, "gen", "--n", str(n), "--seed", "1", "-o", str(grasps)], check=True)
        rows = []
        for threads in (1, 2):
            cli, py = [], []
            found = 0
            for _ in range(reps):
                t0 = time.perf_counter()
                subprocess.run([exe, "solve", "--threads", str(threads), str(grasps)], check=True, stdout=subprocess.DEVNULL)
                cli.append(n / (time.perf_counter() - t0))
                t0 = time.perf_counter()
                sol = model.solve(targets, threads=threads)
                py.append(n / (time.perf_counter() - t0))
                found = int(sol.found.sum())
            rows.append((threads, statistics.median(cli), statistics.median(py), found))
    print(f"{n} seeded RX90 + MA-I grasps (seed 1), fast solver, median of {reps}:")
    print("threads | CLI grasps/s | Python grasps/s | Python/CLI | found")
    for threads, c, p, f in rows:
        print(f"{threads:7} | {c:12.0f} | {p:15.0f} | {p / c:10.2f} | {f}/{n}")
    print(f"Python, 2 threads / 1 thread: {rows[1][2] / rows[0][2]:.2f}×")


if __name__ == "__main__":
    main()
