#!/usr/bin/env python3
"""graspik against mink (the fastest Python IK peer) on the same seeded grasps, in one run.

    python3 benches/mink/compare.py [--n 200] [--seed 1] [--graspik target/release/graspik]
        [--robot rx90-mai|ur5-allegro]

Installs mink with pip when it is missing. The robot is written as MJCF from graspik's own JSON
model: for the RX90 + MA-I (`graspik model`: DH rows, mm and degrees) one hinge per DH row; for
the UR5 + Allegro (`graspik model --urdf …`: general joints, an origin and an axis each) one
body per joint with the joint's origin and a hinge (or slide) about its axis, the fingertips
as sites. The MJCF is checked against graspik's forward kinematics before any timing. The
grasps are `graspik gen --n N --seed S` (forward kinematics of random configurations, the
paper's Section V protocol; the configurations that made them are not given to either solver).

Both solvers get the same targets and the same success test: the mean fingertip objective
F = (π²/4)(3 − tr(R*ᵀR)) + Δ²/L² (L = 80 mm) below ε = 1e-5, evaluated here for mink from
MuJoCo's site poses and by graspik's own forward kinematics (its "found"). mink runs its
documented loop (`solve_ik` with the DAQP solver and configuration limits, `integrate_inplace`)
with each fingertip a FrameTask weighted as the metric (position 1/L, orientation π/2). A
velocity IK is local, so it gets restarts as graspik's solvers do: TRIAL_ITERS iterations from
mid-range joints, then from seeded random arm configurations (fingers mid-range), up to TRIALS
runs, until F < ε. Run with OMP_NUM_THREADS=1 (the script
sets it) for a single-thread comparison; graspik runs with `--threads 1`.
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from importlib.metadata import version

os.environ.setdefault("OMP_NUM_THREADS", "1")

try:
    import mink  # noqa: F401
except ImportError:
    subprocess.check_call([sys.executable, "-m", "pip", "install", "--quiet", "mink"])
import mink  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402

L_MM = 80.0
EPS = 1e-5
TRIAL_ITERS = 60  # iterations of one mink run before a restart
TRIALS = 20  # runs per grasp: from mid-range, then from seeded random arm configurations
DAMPING = 1e-1  # the best of 1e-1, 1e-3, 1e-6 on a sweep of 10 grasps (dt 1.0 and 0.3 alike)


def rot_z(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def rot_x(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def quat(r):
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, r.flatten())
    return " ".join(f"{v:.12g}" for v in q)


def child(row, theta_deg):
    """pos and quat of the frame after a DH row, in the frame of its joint (θ0 folded in)."""
    rz = rot_z(math.radians(theta_deg))
    pos = rz @ np.array([row["a"], 0.0, row["d"]]) / 1000.0
    return " ".join(f"{v:.12g}" for v in pos), quat(rz @ rot_x(math.radians(row["alpha"])))


def mjcf(spec):
    """MJCF of a graspik model: every DH row a body whose hinge turns about its z axis."""
    out = ['<mujoco model="graspik"><compiler angle="radian"/><option gravity="0 0 0"/><worldbody>']
    depth = 0

    def hinge(name, lo, hi):
        return f'<joint name="{name}" type="hinge" axis="0 0 1" range="{math.radians(lo):.12g} {math.radians(hi):.12g}" limited="true"/>'

    # Shared arm: body j carries joint j; the next body sits after row j.
    for j, row in enumerate(spec["arm"]):
        out.append(f'<body name="arm{j}">{hinge(f"arm{j}", row["min"], row["max"])}<geom type="sphere" size="0.01" mass="1"/>')
        pos, q = child(row, row.get("theta", 0.0))
        out.append(f'<body name="arm{j}_out" pos="{pos}" quat="{q}">')
        depth += 2
    w = spec["wrist"]
    out.append(f'<body name="wrist">{hinge("wrist", w["min"], w["max"])}<geom type="sphere" size="0.01" mass="1"/>')
    depth += 1
    for k, f in enumerate(spec["fingers"]):
        pos, q = child(f["wrist"], f["wrist"].get("theta", 0.0) + f.get("wrist_offset", 0.0))
        out.append(f'<body name="f{k}_base" pos="{pos}" quat="{q}">')
        inner = 1
        for i, row in enumerate(f["joints"]):
            out.append(f'<body name="f{k}_{i}">{hinge(f"f{k}_{i}", row["min"], row["max"])}<geom type="sphere" size="0.005" mass="0.1"/>')
            pos, q = child(row, row.get("theta", 0.0))
            out.append(f'<body name="f{k}_{i}_out" pos="{pos}" quat="{q}">')
            inner += 2
        out.append(f'<site name="tip{k}"/>')
        out.append("</body>" * inner)
    out.append("</body>" * depth)
    out.append("</worldbody></mujoco>")
    return "".join(out)


def rpy_quat(o):
    """MJCF pos and quat of a general-form origin {xyz: mm, rpy: degrees}."""
    if not o:
        return "0 0 0", "1 0 0 0"
    r, p_, y = (math.radians(v) for v in o.get("rpy", [0, 0, 0]))
    cy, sy, cp, sp, cr, sr = math.cos(y), math.sin(y), math.cos(p_), math.sin(p_), math.cos(r), math.sin(r)
    m = np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])
    pos = np.array(o.get("xyz", [0, 0, 0]), dtype=float) / 1000.0
    return " ".join(f"{v:.12g}" for v in pos), quat(m)


def mjcf_general(spec):
    """MJCF of a graspik model in the general form: a body per joint at its origin, a hinge or
    slide about its axis, each finger's mount and end, the fingertips as sites."""
    out = ['<mujoco model="graspik"><compiler angle="radian"/><option gravity="0 0 0"/><worldbody>']

    def joint(name, j):
        kind = j.get("type", "revolute")
        lo, hi = (math.radians(j["min"]), math.radians(j["max"])) if kind == "revolute" else (j["min"] / 1000.0, j["max"] / 1000.0)
        axis = " ".join(f"{v:.12g}" for v in j["axis"])
        mj = "hinge" if kind == "revolute" else "slide"
        return f'<joint name="{name}" type="{mj}" axis="{axis}" range="{lo:.12g} {hi:.12g}" limited="true"/>'

    pos, q = rpy_quat(spec.get("base"))
    out.append(f'<body name="base" pos="{pos}" quat="{q}">')
    depth = 1
    for j, row in enumerate(spec["arm"]):
        pos, q = rpy_quat(row.get("origin"))
        out.append(f'<body name="arm{j}" pos="{pos}" quat="{q}">{joint(f"arm{j}", row)}<geom type="sphere" size="0.01" mass="1"/>')
        depth += 1
    for k, f in enumerate(spec["fingers"]):
        pos, q = rpy_quat(f.get("mount"))
        out.append(f'<body name="f{k}_mount" pos="{pos}" quat="{q}">')
        inner = 1
        for i, row in enumerate(f["joints"]):
            pos, q = rpy_quat(row.get("origin"))
            out.append(f'<body name="f{k}_{i}" pos="{pos}" quat="{q}">{joint(f"f{k}_{i}", row)}<geom type="sphere" size="0.005" mass="0.1"/>')
            inner += 1
        pos, q = rpy_quat(f.get("end"))
        out.append(f'<site name="tip{k}" pos="{pos}" quat="{q}"/>')
        out.append("</body>" * inner)
    out.append("</body>" * depth)
    out.append("</worldbody></mujoco>")
    return "".join(out)


ROBOTS = {
    "rx90-mai": [],
    "ur5-allegro": [
        "--urdf", "robots/ur5/ur5.urdf",
        "--attach", "robots/allegro_hand_right/allegro_hand_description_right.urdf",
        "--at", "ee_link", "--mount", "0,0,95,0,0,0", "--continuous-range", "360",
    ],
}


def objective(data, model, targets):
    f = 0.0
    for k, (p_star, r_star) in enumerate(targets):
        sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"tip{k}")
        p = data.site_xpos[sid] * 1000.0
        r = data.site_xmat[sid].reshape(3, 3)
        f += (math.pi ** 2 / 4) * 0.5 * float(np.sum((r - r_star) ** 2)) + float(np.sum((p - p_star) ** 2)) / L_MM ** 2
    return f / len(targets)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--graspik", default="target/release/graspik")
    ap.add_argument("--robot", default="rx90-mai", choices=sorted(ROBOTS))
    a = ap.parse_args()
    if a.n < 1:
        sys.exit("--n must be at least 1")
    spec = json.loads(subprocess.check_output([a.graspik, "model", *ROBOTS[a.robot]], stderr=subprocess.DEVNULL))
    general = "wrist" not in spec
    with tempfile.TemporaryDirectory() as tmp:
        mfile = os.path.join(tmp, "model.json")
        json.dump(spec, open(mfile, "w"))
        gfile = os.path.join(tmp, "grasps.json")
        subprocess.check_call([a.graspik, "gen", "--model", mfile, "--n", str(a.n), "--seed", str(a.seed), "-o", gfile])
        grasps = json.load(open(gfile))["grasps"]
        truth = [g.pop("joints_deg") for g in grasps]  # kept from both solvers; checks the MJCF
        json.dump({"grasps": grasps}, open(gfile, "w"))
        ours = [json.loads(l) for l in subprocess.check_output([a.graspik, "solve", "--model", mfile, "--solver", "fast", "--threads", "1", gfile], text=True).splitlines()]

    model = mujoco.MjModel.from_xml_string(mjcf_general(spec) if general else mjcf(spec))
    # graspik's joint values are degrees, or mm for a prismatic joint; MuJoCo's radians or m.
    kinds = [j.get("type", "revolute") for j in spec["arm"]] + [j.get("type", "revolute") for f in spec["fingers"] for j in f["joints"]] if general else []
    to_qpos = lambda q: np.array([v / 1000.0 if k == "prismatic" else math.radians(v) for v, k in zip(q, kinds)]) if general else np.radians(q)
    data = mujoco.MjData(model)
    q_mid = 0.5 * (model.jnt_range[:, 0] + model.jnt_range[:, 1])
    # The MJCF against graspik's FK: at the configuration that made each grasp, MuJoCo's
    # fingertip sites must sit on the grasp's targets.
    for g, q_deg in zip(grasps[:20], truth):
        data.qpos[:] = to_qpos(q_deg)
        mujoco.mj_kinematics(model, data)
        t = [(np.array(tp["position"]), np.array(tp["rotation"])) for tp in g["fingertips"]]
        f = objective(data, model, t)
        if f > 1e-8:
            sys.exit(f"the MJCF does not reproduce graspik's forward kinematics (F = {f:.3e})")
    tasks = [mink.FrameTask(frame_name=f"tip{k}", frame_type="site", position_cost=1000.0 / L_MM, orientation_cost=math.pi / 2) for k in range(len(spec["fingers"]))]
    limits = [mink.ConfigurationLimit(model)]
    theirs = []
    rng = np.random.default_rng(a.seed)
    for g in grasps:
        targets = []
        for k, tip in enumerate(g["fingertips"]):
            p = np.array(tip["position"], dtype=float)
            r = np.array(tip["rotation"], dtype=float)
            targets.append((p, r))
            tasks[k].set_target(mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(r), p / 1000.0))
        t0 = time.perf_counter()
        found, its = False, 0
        arm = len(spec["arm"]) + (0 if general else 1)
        for trial in range(TRIALS):
            q0 = q_mid.copy()
            if trial > 0:
                lo, hi = model.jnt_range[:arm, 0], model.jnt_range[:arm, 1]
                q0[:arm] = lo + (hi - lo) * rng.random(arm)
            cfg = mink.Configuration(model, q0)
            for _ in range(TRIAL_ITERS):
                v = mink.solve_ik(cfg, tasks, 1.0, solver="daqp", damping=DAMPING, limits=limits)
                cfg.integrate_inplace(v, 1.0)
                its += 1
                if objective(cfg.data, model, targets) < EPS:
                    found = True
                    break
            if found:
                break
        theirs.append({"found": found, "iterations": its, "ms": (time.perf_counter() - t0) * 1e3})

    # graspik's Python package (python/), when installed: the same grasps in one batch call on
    # one thread (metres, 4×4 matrices); a batch has no per-grasp times, so its mean is given.
    py_row = None
    try:
        import graspik as gp

        pm = gp.Model.from_json(json.dumps(spec))
        tg = np.zeros((len(grasps), len(spec["fingers"]), 4, 4))
        for i, g in enumerate(grasps):
            for k, tip in enumerate(g["fingertips"]):
                tg[i, k, :3, :3] = np.array(tip["rotation"])
                tg[i, k, :3, 3] = np.array(tip["position"]) / 1000.0
                tg[i, k, 3, 3] = 1.0
        t0 = time.perf_counter()
        sol = pm.solve(tg, threads=1)
        mean_ms = (time.perf_counter() - t0) * 1e3 / len(grasps)
        # Each solve of the batch is timed on its thread (Solutions.seconds).
        each = sorted(1e3 * sol.seconds)
        py_row = ("graspik fast (Python batch call)", int(sol.found.sum()), statistics.median(sol.iterations.tolist()), statistics.median(each), each[int(0.95 * (len(each) - 1))], mean_ms)
    except ImportError:
        pass

    med = lambda v: statistics.median(v) if v else float("nan")
    ours_ms = [l["micros"] / 1000.0 for l in ours]
    rows = [
        ("graspik fast (Rust, native)", sum(l["found"] for l in ours), med([l["iterations"] for l in ours]), med(ours_ms), sorted(ours_ms)[int(0.95 * (len(ours_ms) - 1))]),
        (f"mink {version('mink')} (DAQP, restarts)", sum(t["found"] for t in theirs), med([t["iterations"] for t in theirs]), med([t["ms"] for t in theirs]), sorted(t["ms"] for t in theirs)[int(0.95 * (len(theirs) - 1))]),
    ]
    print(f"{spec.get('name') or a.robot}: {a.n} grasps, seed {a.seed}, success F < {EPS} (L = {L_MM} mm), one thread")
    print(f"{'solver':32} {'found':>10} {'its median':>11} {'ms median':>10} {'ms p95':>9}")
    for name, found, its, ms, p95 in rows:
        print(f"{name:32} {found:>5}/{a.n:<4} {its:>11} {ms:>10.3f} {p95:>9.2f}")
    if py_row:
        name, found, its, ms, p95, _ = py_row
        print(f"{name:32} {found:>5}/{a.n:<4} {its:>11} {ms:>10.3f} {p95:>9.2f}")
    print(f"median time ratio mink / graspik: {rows[1][3] / rows[0][3]:.0f}x")
    if py_row:
        mink_mean = statistics.mean(t["ms"] for t in theirs)
        print(f"median time ratio mink / the Python batch: {rows[1][3] / py_row[3]:.0f}x")
        print(f"per grasp, mean (the batch's wall time / N): mink {mink_mean:.3f} ms, graspik native {statistics.mean(ours_ms):.3f} ms, "
              f"the Python batch {py_row[5]:.3f} ms: mink / Python batch {mink_mean / py_row[5]:.0f}x")


if __name__ == "__main__":
    main()
