"""A batch job on Ray: S grasp files (one per object, say) solved as Ray tasks, each writing
its own output; run it again after a kill and it resumes where it stopped.

    python python/examples/ray_job.py OUT_DIR [S]            (a local Ray)
    RAY_ADDRESS=ray://head:10001 python python/examples/ray_job.py /shared/out 1000
"""

import json
import os
import sys
from pathlib import Path

import graspik
from graspik.ray import run_job


def main() -> None:
    out = Path(sys.argv[1])
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 20
    model = graspik.Model.rx90_mai()
    shard_dir = out / "shards"
    shard_dir.mkdir(parents=True, exist_ok=True)
    shards = []
    for s in range(n):
        p = shard_dir / f"object-{s:04}.json"
        if not p.exists():
            _, targets = model.random_grasps(50, seed=s)
            grasps = [{"fingertips": [{"position": (t[:3, 3] * 1000).tolist(), "rotation": t[:3, :3].tolist()} for t in g]} for g in targets]
            p.write_text(json.dumps({"grasps": grasps}))
        shards.append(p)
    print(run_job(shards, out / "answers", address=os.environ.get("RAY_ADDRESS")))


if __name__ == "__main__":
    main()
