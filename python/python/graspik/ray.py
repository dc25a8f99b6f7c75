"""Batch jobs on Ray: many grasp files (shards: one per object, say), each solved by a Ray task
that writes its own output file, one JSON line per grasp as ``graspik solve`` prints them
(without the timing, so that the same shard always gives the same file).

An output is written to a temporary name and renamed when complete, so a file that exists is
complete: a job that is killed or interrupted resumes where it stopped when run again (the
shards already done are skipped), and its output is the same as an uninterrupted run's.

Locally::

    from graspik.ray import run_job
    run_job(["shard-000.json", ...], "out/", model="rx90-mai", num_cpus=2)

On a cluster, connect first (or pass ``address``)::

    import ray; ray.init(address="ray://head:10001")
    run_job(shards, "/shared/out", model=open("robot.json").read())

or from the command line: ``python -m graspik.ray OUT_DIR SHARD.json ... [--address ADDR]
[--model rx90-mai|MODEL.json] [--method fast|paper|dls] [--num-cpus N]``.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
from typing import Any, Optional, Sequence, Union

import graspik

PathLike = Union[str, "os.PathLike[str]"]


def output_path(shard: PathLike, out_dir: PathLike) -> Path:
    """Where the answers of ``shard`` go: ``out_dir/<shard's name>.jsonl``."""
    return Path(out_dir) / (Path(shard).stem + ".jsonl")


def _model(model: str) -> graspik.Model:
    return graspik.Model.rx90_mai() if model == "rx90-mai" else graspik.Model.from_json(model)


def solve_shard(shard: PathLike, out: PathLike, model: str = "rx90-mai", options: Optional[dict[str, Any]] = None) -> int:
    """Solves one grasp file into ``out`` (atomically: a temporary file renamed when complete);
    returns the number of grasps. ``model`` is ``"rx90-mai"`` or a model's JSON text."""
    lines = _model(model).solve_grasp_file(Path(shard).read_text(), threads=1, **(options or {}))
    out = Path(out)
    tmp = out.with_name(f".{out.name}.{os.getpid()}.part")
    tmp.write_text("".join(line + "\n" for line in lines))
    os.replace(tmp, out)
    return len(lines)


def run_job(
    shards: Sequence[PathLike],
    out_dir: PathLike,
    *,
    model: str = "rx90-mai",
    address: Optional[str] = None,
    num_cpus: Optional[int] = None,
    **options: Any,
) -> dict[str, int]:
    """Solves every shard not already done as a Ray task (one task, one thread, per shard) and
    waits for them; returns ``{"done": …, "skipped": …, "grasps": …}``. Connects to ``address``
    (a cluster) or starts a local Ray with ``num_cpus`` workers unless Ray is already
    initialised. ``options`` go to ``Model.solve_grasp_file`` (``method``, ``epsilon``,
    ``max_iterations``, ``budget_ms``, ``scene``)."""
    import ray

    if len({Path(s).stem for s in shards}) != len(shards):
        raise ValueError("shards: two shards share a file name, so they would share an output")
    if not ray.is_initialized():
        ray.init(address=address, num_cpus=num_cpus, include_dashboard=False, log_to_driver=False)
    Path(out_dir).mkdir(parents=True, exist_ok=True)
    todo = [s for s in shards if not output_path(s, out_dir).exists()]
    task = ray.remote(num_cpus=1, max_retries=3)(solve_shard)
    refs = [task.remote(str(s), str(output_path(s, out_dir)), model, options) for s in todo]
    grasps = sum(ray.get(refs))
    return {"done": len(todo), "skipped": len(shards) - len(todo), "grasps": grasps}


def main(argv: Optional[Sequence[str]] = None) -> None:
    p = argparse.ArgumentParser(prog="python -m graspik.ray", description=__doc__.split("\n\n")[0])
    p.add_argument("out_dir")
    p.add_argument("shards", nargs="+")
    p.add_argument("--address", default=None, help="a Ray cluster (default: a local Ray)")
    p.add_argument("--model", default="rx90-mai", help="rx90-mai or a model JSON file (mm, degrees)")
    p.add_argument("--method", default="fast", choices=["fast", "paper", "dls"])
    p.add_argument("--num-cpus", type=int, default=None, help="workers of a local Ray")
    a = p.parse_args(argv)
    model = a.model if a.model == "rx90-mai" else Path(a.model).read_text()
    print(json.dumps(run_job(a.shards, a.out_dir, model=model, address=a.address, num_cpus=a.num_cpus, method=a.method)))


if __name__ == "__main__":
    main()
