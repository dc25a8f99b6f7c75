"""graspik.ray: a batch job of grasp files as Ray tasks on a local Ray with 2 workers, killed
mid-job and run again: the resumed job completes, skipping what was done, and its output is the
same as solving each shard directly."""

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest

import graspik

ray = pytest.importorskip("ray", reason="pip install ray for the Ray job test")
from graspik.ray import output_path, run_job  # noqa: E402


def write_shards(directory: Path, shards: int, grasps: int) -> list[Path]:
    model = graspik.Model.rx90_mai()
    paths = []
    for s in range(shards):
        _, targets = model.random_grasps(grasps, seed=100 + s)
        file = {"grasps": [{"fingertips": [{"position": (t[:3, 3] * 1000).tolist(), "rotation": t[:3, :3].tolist()} for t in g]} for g in targets]}
        p = directory / f"shard-{s:03}.json"
        p.write_text(json.dumps(file))
        paths.append(p)
    return paths


def test_a_killed_job_resumes_and_gives_the_same_output(tmp_path):
    shards = write_shards(tmp_path, 10, 40)
    out = tmp_path / "out"
    model = graspik.Model.rx90_mai()
    reference = {s.stem: "".join(line + "\n" for line in model.solve_grasp_file(s.read_text(), method="paper", threads=1)) for s in shards}
    # The job in its own process, killed (SIGKILL) once some shards are done.
    job = subprocess.Popen([sys.executable, "-m", "graspik.ray", str(out), *map(str, shards), "--num-cpus", "2", "--method", "paper"],
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    t0 = time.time()
    while time.time() - t0 < 180 and len(list(out.glob("*.jsonl"))) < 2:
        time.sleep(0.05)
    job.kill()
    job.wait()
    # And its Ray with it (the workers would otherwise finish the tasks they hold).
    subprocess.run([sys.executable, "-m", "ray.scripts.scripts", "stop", "--force"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    done_before = sorted(p.stem for p in out.glob("*.jsonl"))
    assert 2 <= len(done_before) < len(shards), done_before
    for stem in done_before:  # an output that exists is complete
        assert (out / f"{stem}.jsonl").read_text() == reference[stem]
    # Run again: what was done is skipped, the rest completed.
    try:
        summary = run_job(shards, out, model="rx90-mai", num_cpus=2, method="paper")
    finally:
        ray.shutdown()
    assert summary["skipped"] == len(done_before) and summary["done"] == len(shards) - len(done_before)
    for s in shards:
        assert output_path(s, out).read_text() == reference[s.stem], s
    assert sorted(p.name for p in out.iterdir()) == sorted(f"{s.stem}.jsonl" for s in shards)


def test_the_lines_are_the_command_lines(tmp_path):
    exe = Path(__file__).resolve().parents[2] / "target/release/graspik"
    if not exe.exists():
        pytest.skip("no graspik command line")
    [shard] = write_shards(tmp_path, 1, 5)
    theirs = [json.loads(line) for line in subprocess.run([str(exe), "solve", str(shard)], check=True, capture_output=True, text=True).stdout.splitlines()]
    ours = [json.loads(line) for line in graspik.Model.rx90_mai().solve_grasp_file(shard.read_text())]
    for t in theirs:
        t.pop("micros", None)
    assert ours == theirs
