"""graspik.ray on a local Ray with 1 and with 2 workers, the same job of S shards of G seeded
grasps each (the paper's method, so that a shard is worth a task): wall time of the job (Ray
started beforehand), and the speed-up.

    python python/bench_ray.py [S] [G]
"""

import json
import sys
import tempfile
import time
from pathlib import Path

import ray

import graspik
from graspik.ray import run_job


def main() -> None:
    shards_n = int(sys.argv[1]) if len(sys.argv) > 1 else 50
    grasps_n = int(sys.argv[2]) if len(sys.argv) > 2 else 20
    model = graspik.Model.rx90_mai()
    with tempfile.TemporaryDirectory() as d:
        shards = []
        for s in range(shards_n):
            _, targets = model.random_grasps(grasps_n, seed=1000 + s)
            file = {"grasps": [{"fingertips": [{"position": (t[:3, 3] * 1000).tolist(), "rotation": t[:3, :3].tolist()} for t in g]} for g in targets]}
            p = Path(d) / f"shard-{s:03}.json"
            p.write_text(json.dumps(file))
            shards.append(p)
        times = {}
        for workers in (1, 2):
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
            t0 = time.perf_counter()
            summary = run_job(shards, Path(d) / f"out-{workers}", method="paper")
            times[workers] = time.perf_counter() - t0
            ray.shutdown()
            assert summary["done"] == shards_n
        same = all((Path(d) / "out-1" / f"{s.stem}.jsonl").read_text() == (Path(d) / "out-2" / f"{s.stem}.jsonl").read_text() for s in shards)
    print(f"{shards_n} shards × {grasps_n} grasps, the paper's method: 1 worker {times[1]:.2f} s, 2 workers {times[2]:.2f} s, "
          f"{times[1] / times[2]:.2f}× (outputs identical: {same})")


if __name__ == "__main__":
    main()
