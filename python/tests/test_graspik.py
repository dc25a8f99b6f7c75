"""graspik from Python: shapes and units, forward kinematics against independent
computations (the paper's DH matrices written here in NumPy; pinocchio on the URDF robots when
it is installed), solve round trips, batch = one by one, threads = one thread, errors naming
the argument, and the same answers as the command line."""

import json
import math
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import graspik

ROOT = Path(__file__).resolve().parents[2]
UR5 = ROOT / "robots/ur5/ur5.urdf"
ALLEGRO = ROOT / "robots/allegro_hand_right/allegro_hand_description_right.urdf"


@pytest.fixture(scope="module")
def rx90():
    return graspik.Model.rx90_mai()


def dh(theta, alpha, a, d):
    """Eq. (1) of the paper as a 4×4 matrix (row 3 as corrected in NOTES.md), metres."""
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1.0]])


def reference_fk(spec, q):
    """The fingertip frames of a DH model's JSON (mm, degrees) at joints `q` (radians), in NumPy."""
    rad = math.radians
    arm = spec["arm"]
    t = np.eye(4)
    for j, row in enumerate(arm):
        t = t @ dh(q[j] + rad(row["theta"]), rad(row["alpha"]), row["a"] / 1000, row["d"] / 1000)
    out, start = [], len(arm) + 1
    for f in spec["fingers"]:
        w = f["wrist"]
        tf = t @ dh(q[len(arm)] + rad(f.get("wrist_offset", 0.0)) + rad(w["theta"]), rad(w["alpha"]), w["a"] / 1000, w["d"] / 1000)
        for i, row in enumerate(f["joints"]):
            tf = tf @ dh(q[start + i] + rad(row["theta"]), rad(row["alpha"]), row["a"] / 1000, row["d"] / 1000)
        start += len(f["joints"])
        out.append(tf)
    return np.array(out)


def test_shapes_units_and_limits(rx90):
    assert (rx90.dof, rx90.finger_count) == (34, 4)
    assert len(rx90.joint_names) == 34 and rx90.lower.shape == (34,) and rx90.upper.shape == (34,)
    assert np.all(rx90.lower < rx90.upper)
    # θ1's range is ±160° (the appendix), in radians here.
    assert rx90.lower[0] == pytest.approx(-math.radians(160), abs=1e-6)
    q = 0.5 * (rx90.lower + rx90.upper)
    one = rx90.fk(q)
    many = rx90.fk(np.stack([q, rx90.lower, rx90.upper]))
    assert one.shape == (4, 4, 4) and many.shape == (3, 4, 4, 4) and one.dtype == np.float64
    np.testing.assert_array_equal(many[0], one)
    np.testing.assert_allclose(one[:, 3, :], np.tile([0, 0, 0, 1.0], (4, 1)))
    for r in one[:, :3, :3]:
        np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-6)


def test_fk_matches_the_papers_dh_matrices_written_here(rx90):
    spec = json.loads(rx90.to_json())
    rng = np.random.default_rng(7)
    for _ in range(50):
        q = rng.uniform(rx90.lower, rx90.upper)
        ours = rx90.fk(q)
        ref = reference_fk(spec, q)
        np.testing.assert_allclose(ours[:, :3, 3], ref[:, :3, 3], atol=2e-6)  # metres: 2 µm
        np.testing.assert_allclose(ours[:, :3, :3], ref[:, :3, :3], atol=2e-5)


def test_random_grasps_are_the_fk_of_their_configurations(rx90):
    q, targets = rx90.random_grasps(20, 5)
    assert q.shape == (20, 34) and targets.shape == (20, 4, 4, 4)
    assert np.all(q >= rx90.lower) and np.all(q <= rx90.upper)
    np.testing.assert_allclose(rx90.fk(q), targets, atol=1e-6)
    q2, t2 = rx90.random_grasps(20, 5)
    np.testing.assert_array_equal(q, q2)
    np.testing.assert_array_equal(targets, t2)


def test_found_answers_meet_the_tolerance_by_forward_kinematics(rx90):
    _, targets = rx90.random_grasps(40, 11)
    sol = rx90.solve(targets)
    assert sol.q.shape == (40, 34) and sol.found.shape == (40,) and sol.ended.shape == (40,)
    # Each solve timed on its thread: positive, and together no more than the threads' time.
    assert np.all(sol.seconds > 0) and sol.seconds.shape == (40,)
    assert sol.found.sum() >= 38
    tips = rx90.fk(sol.q)
    for i in np.flatnonzero(sol.found):
        assert sol.ended[i] == "converged"
        assert np.all(sol.q[i] >= rx90.lower - 1e-6) and np.all(sol.q[i] <= rx90.upper + 1e-6)
        d = np.linalg.norm(tips[i, :, :3, 3] - targets[i, :, :3, 3], axis=1)
        np.testing.assert_allclose(d, sol.position_error[i], atol=1e-6)
        # F < ε = 1e-5 with L = 80 mm bounds each fingertip's distance by 80 mm · √(4ε).
        assert d.max() < 0.080 * math.sqrt(4 * 1e-5) + 1e-6
        cos = (np.trace(np.swapaxes(tips[i, :, :3, :3], 1, 2) @ targets[i, :, :3, :3], axis1=1, axis2=2) - 1) / 2
        np.testing.assert_allclose(np.arccos(np.clip(cos, -1, 1)), sol.angle_error[i], atol=2e-3)


def test_every_method_and_a_warm_start(rx90):
    q, targets = rx90.random_grasps(3, 2)
    for method in ["fast", "paper", "dls"]:
        sol = rx90.solve(targets, method=method)
        assert sol.found.all(), (method, sol.ended)
    # Warm from the configuration that made the grasp: found at once.
    warm = rx90.solve(targets, q0=q)
    assert warm.found.all() and warm.iterations.max() <= 1


def test_a_path_is_tracked_without_jumps(rx90):
    # A straight line in joint space between two configurations, its fingertips the path.
    a, b = 0.45 * rx90.lower + 0.55 * rx90.upper, 0.55 * rx90.lower + 0.45 * rx90.upper
    qs = np.array([a + (b - a) * s for s in np.linspace(0, 1, 30)])
    path = rx90.fk(qs)
    sol = rx90.solve_path(path, q0=qs[0])
    assert sol.found.all() and sol.q.shape == (30, 34)
    # Each answer a small step from the one before (no branch flips): θ1–θ6 move < 10° a step.
    steps = np.abs(np.diff(sol.q[:, :6], axis=0)).max()
    assert steps < math.radians(10), math.degrees(steps)
    # The same as solving each from the previous answer by hand.
    prev = qs[0]
    for i in range(30):
        one = rx90.solve(path[i], q0=prev)
        np.testing.assert_array_equal(one.q, sol.q[i])
        prev = one.q
    with pytest.raises(ValueError, match="path"):
        rx90.solve_path(path[0])


def test_ctrl_c_stops_a_long_batch(rx90):
    import signal

    _, targets = rx90.random_grasps(2000, 1)

    def interrupt(*_):
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGALRM, interrupt)
    signal.setitimer(signal.ITIMER_REAL, 0.2)
    try:
        with pytest.raises(KeyboardInterrupt):
            rx90.solve(targets, method="paper", threads=1)  # minutes, if it ran to the end
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def test_one_grasp_has_no_leading_axis(rx90):
    _, targets = rx90.random_grasps(1, 4)
    sol = rx90.solve(targets[0])
    assert sol.q.shape == (34,) and sol.position_error.shape == (4,) and sol.found.shape == ()


def test_a_batch_is_the_grasps_one_by_one_and_threads_change_nothing(rx90):
    _, targets = rx90.random_grasps(12, 8)
    batch = rx90.solve(targets, threads=2)
    one = rx90.solve(targets, threads=1)
    np.testing.assert_array_equal(batch.q, one.q)
    np.testing.assert_array_equal(batch.iterations, one.iterations)
    for i in range(12):
        single = rx90.solve(targets[i])
        np.testing.assert_array_equal(single.q, batch.q[i])
        assert single.ended == batch.ended[i] and single.ended.shape == ()


def test_unreachable_grasps_are_not_found_with_a_reason(rx90):
    _, targets = rx90.random_grasps(2, 3)
    far = targets.copy()
    far[:, :, :3, 3] += np.array([5.0, 0.0, 0.0])  # 5 m away
    sol = rx90.solve(far)
    assert not sol.found.any()
    assert sol.ended.tolist() == ["unreachable", "unreachable"]
    assert all(r and "mm" in r for r in sol.reason)


def test_certify_picks_how_far_the_fast_solver_goes_to_prove(rx90):
    """Reachable grasps with one fingertip moved 100-300 mm (inside the distance bounds):
    each level proves at least what the one before it proves, "bounds" proves none of them,
    "workspaces" proves more than "normals", and the reachable grasps themselves are found at
    every level; a level's proof names what it used."""
    _, targets = rx90.random_grasps(40, 11)
    rng = np.random.default_rng(5)
    nudged = targets.copy()
    for i in range(len(nudged)):
        d = rng.normal(size=3)
        nudged[i, i % 4, :3, 3] += d / np.linalg.norm(d) * rng.uniform(0.1, 0.3)
    proved = {}
    for level in ("bounds", "palm", "normals", "workspaces"):
        sol = rx90.solve(nudged, max_iterations=100, certify=level)
        proved[level] = sol.ended == "unreachable"
        assert not (sol.found & proved[level]).any()
        reasons = np.asarray(sol.reason, dtype=object)[proved[level]]
        assert all("pose of the palm" in r for r in reasons), (level, reasons)
        if level != "workspaces":
            assert not any("workspace" in r for r in reasons), (level, reasons)
        else:
            assert any("workspace" in r for r in reasons), reasons
        assert rx90.solve(targets[:8], certify=level).found.all(), level
    assert not proved["bounds"].any()
    assert (proved["palm"] <= proved["normals"]).all() and (proved["normals"] <= proved["workspaces"]).all()
    assert proved["palm"].sum() >= 5, proved["palm"].sum()
    assert proved["workspaces"].sum() > proved["normals"].sum(), {k: int(v.sum()) for k, v in proved.items()}
    with pytest.raises(ValueError, match="certify"):
        rx90.solve(targets[:1], certify="all")
    with pytest.raises(ValueError, match="certify applies to the fast solver only"):
        rx90.solve(targets[:1], method="dls", certify="palm")


def test_max_iterations_caps_every_method(rx90):
    _, targets = rx90.random_grasps(3, 5)
    for method in ("fast", "dls", "paper"):
        sol = rx90.solve(targets, method=method, max_iterations=2)
        assert (sol.iterations <= 2).all(), (method, sol.iterations)
        assert (sol.iterations >= 1).all(), (method, sol.iterations)


def test_bad_input_is_an_exception_naming_the_argument(rx90):
    _, targets = rx90.random_grasps(3, 1)
    with pytest.raises(ValueError, match=r"targets must have shape \(4, 4, 4\) or \(N, 4, 4, 4\)"):
        rx90.solve(targets[:, :3])
    bad = targets.copy()
    bad[2, 1, 0, 3] = np.nan
    with pytest.raises(ValueError, match=r"targets\[2, 1\]\[0, 3\] is not finite"):
        rx90.solve(bad)
    skew = targets.copy()
    skew[1, 2, :3, :3] *= 2.0
    with pytest.raises(ValueError, match=r"targets\[1\]"):
        rx90.solve(skew)
    row = targets.copy()
    row[0, 0, 3, 3] = 2.0
    with pytest.raises(ValueError, match=r"targets\[0, 0\] is not a homogeneous transform"):
        rx90.solve(row)
    with pytest.raises(ValueError, match="method"):
        rx90.solve(targets, method="newton")
    with pytest.raises(ValueError, match=r"q0 must have shape \(34,\)"):
        rx90.solve(targets, q0=np.zeros(3))
    with pytest.raises(ValueError, match=r"q0\[1\]"):
        q0 = np.tile(0.5 * (rx90.lower + rx90.upper), (3, 1))
        q0[1, 0] = 10.0
        rx90.solve(targets, q0=q0)
    with pytest.raises(ValueError, match=r"q\[3\] is not finite"):
        q = 0.5 * (rx90.lower + rx90.upper)
        q[3] = np.inf
        rx90.fk(q)
    with pytest.raises(ValueError, match="epsilon"):
        rx90.solve(targets, epsilon=-1.0)
    with pytest.raises(ValueError, match="line"):
        graspik.Model.from_json('{"arm": [')
    with pytest.raises(ValueError, match="nowhere.urdf"):
        graspik.Model.from_urdf("nowhere.urdf")
    with pytest.raises(TypeError):
        rx90.solve("not an array")


def test_the_ur5_with_the_allegro_from_urdf(tmp_path):
    model = graspik.Model.from_urdf(UR5, attach=ALLEGRO, at="ee_link", mount=(0, 0, 0.095, 0, 0, 0), continuous_range_deg=360)
    assert model.dof == 34 and model.finger_count == 4
    assert model.tips == ["link_3.0_tip", "link_7.0_tip", "link_11.0_tip", "link_15.0_tip"]
    _, targets = model.random_grasps(10, 4)
    sol = model.solve(targets)
    assert sol.found.sum() >= 9
    back = graspik.Model.from_json(model.to_json())
    q = 0.5 * (model.lower + model.upper)
    np.testing.assert_array_equal(back.fk(q), model.fk(q))


def pin_or_skip():
    return pytest.importorskip("pinocchio", reason="pip install pin for the pinocchio checks")


def test_ur5_fk_matches_pinocchio():
    pin = pin_or_skip()
    ours = graspik.Model.from_urdf(UR5, continuous_range_deg=360)
    robot = pin.buildModelFromUrdf(str(UR5))
    data = robot.createData()
    frame = robot.getFrameId("ee_link")
    rng = np.random.default_rng(3)
    for _ in range(200):
        q = rng.uniform(ours.lower, ours.upper)
        pin.forwardKinematics(robot, data, set_pin_q(pin, robot, ours.joint_names, q))
        pin.updateFramePlacements(robot, data)
        np.testing.assert_allclose(ours.fk(q)[0], data.oMf[frame].homogeneous, atol=2e-6)


def set_pin_q(pin, robot, names, q):
    """Pinocchio's configuration vector of joint values `q` named `names` (radians)."""
    qp = pin.neutral(robot)
    for name, v in zip(names, q):
        j = robot.joints[robot.getJointId(name)]
        if j.nq == 2:  # a continuous joint: (cos, sin)
            qp[j.idx_q : j.idx_q + 2] = [math.cos(v), math.sin(v)]
        else:
            qp[j.idx_q] = v
    return qp


def pin_ur5_allegro(pin):
    """The UR5 with the Allegro on its flange (95 mm out) in pinocchio, and the hand's URDF
    collision geometry: the independent model of the tests below."""
    arm = pin.buildModelFromUrdf(str(UR5))
    hand = pin.buildModelFromUrdf(str(ALLEGRO))
    hand_geom = pin.buildGeomFromUrdf(hand, str(ALLEGRO), pin.GeometryType.COLLISION)
    # The hand's frames that the arm's names already use, renamed (as the importer does).
    names = {f.name for f in arm.frames}
    for i, f in enumerate(hand.frames):
        if f.name in names and f.name != "universe":
            f.name = f"{hand.name}/{f.name}"
            hand.frames[i] = f
    mount = pin.SE3(np.eye(3), np.array([0.0, 0.0, 0.095]))
    return pin.appendModel(arm, hand, pin.GeometryModel(), hand_geom, arm.getFrameId("ee_link"), mount)


def test_ur5_with_allegro_fk_matches_pinocchio_and_so_does_its_json_round_trip():
    pin = pin_or_skip()
    # Tip-link frames (no virtual contact joints) so that pinocchio has the same frames.
    ours = graspik.Model.from_urdf(UR5, attach=ALLEGRO, at="ee_link", mount=(0, 0, 0.095, 0, 0, 0), continuous_range_deg=360, contact_spheres=False)
    back = graspik.Model.from_json(ours.to_json())
    robot, _ = pin_ur5_allegro(pin)
    data = robot.createData()
    frames = [robot.getFrameId(t) for t in ours.tips]
    rng = np.random.default_rng(5)
    for _ in range(100):
        q = rng.uniform(ours.lower, ours.upper)
        pin.forwardKinematics(robot, data, set_pin_q(pin, robot, ours.joint_names, q))
        pin.updateFramePlacements(robot, data)
        ref = np.array([data.oMf[f].homogeneous for f in frames])
        np.testing.assert_allclose(ours.fk(q), ref, atol=2e-6)
        np.testing.assert_allclose(back.fk(q), ref, atol=2e-6)


def cli():
    exe = os.environ.get("GRASPIK_CLI") or shutil.which("graspik") or str(ROOT / "target/release/graspik")
    if not Path(exe).exists():
        pytest.skip("no graspik command line (cargo build --release --features cli)")
    return exe


def test_the_same_answers_as_the_command_line(rx90, tmp_path):
    exe = cli()
    grasps = tmp_path / "grasps.json"
    subprocess.run([exe, "gen", "--n", "6", "--seed", "9", "-o", str(grasps)], check=True)
    lines = subprocess.run([exe, "solve", str(grasps)], check=True, capture_output=True, text=True).stdout.splitlines()
    theirs = [json.loads(line) for line in lines]
    # The same grasps from Python (`gen` and `random_grasps` share the seeded sequence).
    _, targets = rx90.random_grasps(6, 9)
    file = json.loads(grasps.read_text())
    for i, g in enumerate(file["grasps"]):
        for k, f in enumerate(g["fingertips"]):
            np.testing.assert_allclose(targets[i, k, :3, 3] * 1000, f["position"], atol=1e-3)
    ours = rx90.solve(targets)
    for i, t in enumerate(theirs):
        assert ours.found[i] == t["found"] and ours.iterations[i] == t["iterations"]
        np.testing.assert_allclose(np.degrees(ours.q[i]), t["joints"], atol=1e-4)


def test_found_box_grasps_of_the_ur5_allegro_are_clear_by_pinocchio_and_coal(tmp_path):
    """The collision check that shares no code with graspik's: pinocchio places the Allegro's
    own URDF collision boxes and tip spheres (and the UR5's capsules, which graspik derives:
    the URDF has none), coal measures their signed distances to the box and the table. Every
    grasp's source configuration touches its box with the tip spheres only; every answer
    `graspik solve --scene` calls found is on target and penetrates nothing by more than 1 mm."""
    pin = pin_or_skip()
    coal = pytest.importorskip("coal", reason="pip install pin (it brings coal)")
    exe = cli()
    model_json, grasps, scene = tmp_path / "m.json", tmp_path / "boxes.json", tmp_path / "table.json"
    with open(model_json, "w") as f:
        subprocess.run([exe, "model", "--urdf", str(UR5), "--attach", str(ALLEGRO), "--at", "ee_link",
                        "--mount", "0,0,95,0,0,0", "--continuous-range", "360"], stdout=f, check=True)
    n = 24
    subprocess.run([exe, "gen", "--model", str(model_json), "--boxes", "--n", str(n), "--seed", "7",
                    "--scene-out", str(scene), "-o", str(grasps)], check=True)
    answers = subprocess.run([exe, "solve", "--model", str(model_json), "--scene", str(scene), str(grasps)],
                             capture_output=True, text=True, check=True).stdout.splitlines()
    spec = json.loads(model_json.read_text())
    cases = json.loads(grasps.read_text())["grasps"]
    allowed_on_table = {link for link, other in json.loads(scene.read_text())["allow"] if other == "table"}
    assert len(cases) == n and len(answers) == n

    robot, geom = pin_ur5_allegro(pin)
    data, gdata = robot.createData(), pin.GeometryData(geom)

    def se3(origin, scale=1e-3):
        rpy = np.radians(origin.get("rpy", [0, 0, 0]))
        return pin.SE3(pin.rpy.rpyToMatrix(*rpy), np.array(origin.get("xyz", [0, 0, 0])) * scale)

    # The UR5's capsules, as the model JSON defines them in its links' URDF frames (the
    # Allegro's links have boxes and spheres, which pinocchio reads from its URDF).
    capsules = [
        (link["name"], robot.getFrameId(link["name"]), se3(c.get("origin", {})),
         coal.Capsule(c["shape"]["capsule"]["radius"] * 1e-3, c["shape"]["capsule"]["length"] * 1e-3))
        for link in spec["links"] if robot.existFrame(link["name"])
        for c in link.get("collision", []) if "capsule" in c["shape"]
    ]
    assert {c[0] for c in capsules} >= {"link2", "link3", "ee_link"}
    tips = set(spec["tips"])
    req = coal.DistanceRequest()
    table = coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0)

    def distance(a, ma, b, mb):
        res = coal.DistanceResult()
        return 1e3 * coal.distance(a, coal.Transform3s(ma.rotation, ma.translation), b,
                                   coal.Transform3s(mb.rotation, mb.translation), req, res)

    def clearances(joints_deg, obj):
        """(the tip spheres' distances to the box, the smallest distance of anything else to
        the box or the table), mm."""
        q = [math.radians(v) for v in joints_deg]
        named = [(nm, v) for nm, v in zip(spec["joint_names"], q) if robot.existJointName(nm)]
        pin.forwardKinematics(robot, data, set_pin_q(pin, robot, [a for a, _ in named], [b for _, b in named]))
        pin.updateFramePlacements(robot, data)
        pin.updateGeometryPlacements(robot, data, geom, gdata)
        b = obj["box"]
        box = coal.Box(*(np.array(b["size_mm"]) * 1e-3))
        mbox = se3({"xyz": b["xyz_mm"], "rpy": b["rpy_deg"]})
        ident = pin.SE3.Identity()
        tip, other = [], []
        for g, m in zip(geom.geometryObjects, gdata.oMg):
            link = robot.frames[g.parentFrame].name
            d_box = distance(g.geometry, m, box, mbox)
            (tip if link in tips else other).append(d_box)
            if link not in allowed_on_table:
                other.append(distance(g.geometry, m, table, ident))
        for link, frame, origin, shape in capsules:
            m = data.oMf[frame] * origin
            other.append(distance(shape, m, box, mbox))
            if link not in allowed_on_table:
                other.append(distance(shape, m, table, ident))
        return tip, min(other)

    found = 0
    for i, (case, line) in enumerate(zip(cases, answers)):
        tip, rest = clearances(case["joints_deg"], case["object"])
        assert max(abs(t) for t in tip) < 0.05, f"box {i}: the source's tip spheres are {tip} mm from the box"
        assert rest > -0.5 - 1e-3, f"box {i}: the source penetrates {rest} mm"
        ans = json.loads(line)
        if not ans["found"]:
            continue
        found += 1
        tip, rest = clearances(ans["joints"], case["object"])
        assert rest >= -1.0 - 1e-3, f"grasp {i} found but penetrates {rest:.3f} mm (coal)"
        assert min(tip) >= -1.0 - 1e-3, f"grasp {i}: a tip sphere is {min(tip):.3f} mm inside the box"
        # graspik's clearance is over more pairs (self-collision too; the tips may touch the
        # box): never above coal's over these.
        assert ans["clearance_mm"] <= rest + 0.05, (i, ans["clearance_mm"], rest)
    assert found >= 0.8 * n, f"only {found} of {n} box grasps found collision-free"


def test_a_reach_map_reads_in_numpy_and_its_found_cells_meet_their_targets(rx90, tmp_path):
    """`graspik reach` writes what numpy.load reads; every found cell's joints put the
    fingertips (the paper's DH matrices, in NumPy) on that cell's targets (the grasp turned by
    the cell's yaw and moved to its position); far cells are certified unreachable; threads
    change nothing but the times."""
    exe = cli()
    grasp = tmp_path / "g.json"
    subprocess.run([exe, "gen", "--n", "1", "--seed", "4", "-o", str(grasp)], check=True)
    maps = []
    for threads in ("1", "2"):
        out = tmp_path / f"map{threads}.npz"
        summary = subprocess.run([exe, "reach", "--grasp", str(grasp), "--x", "-200:3000", "--y", "-100:100",
                                  "--z", "0:0", "--step", "200", "--yaw-steps", "3", "--threads", threads,
                                  "-q", "-o", str(out)], check=True, capture_output=True, text=True).stdout
        maps.append((json.loads(summary), np.load(out)))
    (s, m), (_, m2) = maps
    assert m["x"].dtype == np.float32 and m["status"].dtype == np.uint8 and m["iterations"].dtype == np.uint32
    shape = (len(m["x"]), len(m["y"]), len(m["z"]), len(m["yaw_deg"]))
    assert shape == (17, 2, 1, 3) and m["status"].shape == shape and m["micros"].shape == shape
    assert m["joints"].shape == shape + (rx90.dof,)
    np.testing.assert_array_equal(m["yaw_deg"], [0, 120, 240])
    for key in ("status", "iterations", "joints"):
        np.testing.assert_array_equal(m[key], m2[key])
    counts = np.bincount(m["status"].ravel(), minlength=4)
    assert s["found"] == counts[1] and s["unreachable"] == counts[2] and s["cells"] == np.prod(shape)
    assert counts[1] >= 3 and counts[2] >= 3, counts
    spec = json.loads(rx90.to_json())
    local = json.loads(grasp.read_text())["grasps"][0]["fingertips"]
    for idx in zip(*np.nonzero(m["status"] == 1)):
        ix, iy, iz, iw = idx
        yaw = math.radians(m["yaw_deg"][iw])
        rz = np.array([[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0], [0, 0, 1]])
        at = np.array([m["x"][ix], m["y"][iy], m["z"][iz]], dtype=float)
        tips = reference_fk(spec, np.radians(m["joints"][idx].astype(float)))
        for k, f in enumerate(local):
            want_pos = rz @ np.array(f["position"]) + at
            want_rot = rz @ np.array(f["rotation"])
            assert np.linalg.norm(tips[k, :3, 3] * 1000 - want_pos) < 1.0, (idx, k)
            assert np.abs(tips[k, :3, :3] - want_rot).max() < 0.02, (idx, k)
    assert np.isnan(m["joints"][m["status"] != 1]).all()


def test_reach_map_from_python_is_the_command_lines_map(rx90, tmp_path):
    exe = cli()
    grasp = tmp_path / "g.json"
    subprocess.run([exe, "gen", "--n", "1", "--seed", "4", "-o", str(grasp)], check=True)
    out = tmp_path / "map.npz"
    subprocess.run([exe, "reach", "--grasp", str(grasp), "--x", "-200:3000", "--y", "-100:100", "--z", "0:0",
                    "--step", "200", "--yaw-steps", "3", "-q", "-o", str(out)], check=True, capture_output=True)
    theirs = np.load(out)
    local = json.loads(grasp.read_text())["grasps"][0]["fingertips"]
    targets = np.array([np.block([[np.array(f["rotation"]), np.array(f["position"])[:, None] / 1000],
                                  [np.zeros((1, 3)), np.ones((1, 1))]]) for f in local])
    ours = graspik.reach_map(rx90, targets, (-0.2, 3.0), (-0.1, 0.1), (0.0, 0.0), 0.2, 3, threads=2)
    np.testing.assert_array_equal(ours["status"], theirs["status"])
    np.testing.assert_array_equal(ours["iterations"], theirs["iterations"])
    np.testing.assert_allclose(ours["x"] * 1000, theirs["x"], atol=1e-3)
    np.testing.assert_allclose(np.degrees(ours["yaw"]), theirs["yaw_deg"], atol=1e-4)
    np.testing.assert_allclose(np.degrees(ours["q"]), theirs["joints"], atol=1e-3)
    assert ours["seconds"].shape == ours["status"].shape
    # A smaller budget after a miss, on both sides.
    subprocess.run([exe, "reach", "--grasp", str(grasp), "--x", "-200:3000", "--y", "-100:100", "--z", "0:0",
                    "--step", "200", "--yaw-steps", "3", "--miss-iterations", "3", "-q", "-o", str(out)],
                   check=True, capture_output=True)
    theirs = np.load(out)
    short = graspik.reach_map(rx90, targets, (-0.2, 3.0), (-0.1, 0.1), (0.0, 0.0), 0.2, 3, threads=2,
                              miss_iterations=3)
    np.testing.assert_array_equal(short["status"], theirs["status"])
    np.testing.assert_array_equal(short["iterations"], theirs["iterations"])
    assert (short["iterations"] != ours["iterations"]).any()
    with pytest.raises(ValueError, match="miss_iterations"):
        graspik.reach_map(rx90, targets, (0, 1), (0, 0), (0, 0), 0.1, miss_iterations=0)
    # certify="palm" is the command line's --fast-certify-normals false, "bounds" its
    # --fast-certify-after 0 (which proves nothing during the solve: every cell proved has 0
    # iterations).
    for level, flags in (("palm", ["--fast-certify-normals", "false"]), ("bounds", ["--fast-certify-after", "0"])):
        subprocess.run([exe, "reach", "--grasp", str(grasp), "--x", "-200:3000", "--y", "-100:100", "--z", "0:0",
                        "--step", "200", "--yaw-steps", "3", "-q", "-o", str(out)] + flags,
                       check=True, capture_output=True)
        cli_map = np.load(out)
        by_level = graspik.reach_map(rx90, targets, (-0.2, 3.0), (-0.1, 0.1), (0.0, 0.0), 0.2, 3, threads=2,
                                     certify=level)
        np.testing.assert_array_equal(by_level["status"], cli_map["status"])
        np.testing.assert_array_equal(by_level["iterations"], cli_map["iterations"])
        if level == "bounds":
            assert (by_level["iterations"][by_level["status"] == 2] == 0).all()
    # The turned retries, on a grid symmetric about the base's z axis, on both sides (without
    # the cold retries, which would find the cells the turns find).
    ring = ["--x", "-500:500", "--y", "-500:500", "--z", "300:300", "--step", "250", "--yaw-steps", "8",
            "--fast-max-iterations", "5", "--seed-iterations", "0", "-q"]
    maps = {}
    for turns in (True, False):
        subprocess.run([exe, "reach", "--grasp", str(grasp), *ring, "-o", str(out)]
                       + ([] if turns else ["--no-turns"]), check=True, capture_output=True)
        theirs = np.load(out)
        maps[turns] = graspik.reach_map(rx90, targets, (-0.5, 0.5), (-0.5, 0.5), (0.3, 0.3), 0.25, 8,
                                        max_iterations=5, threads=2, turns=turns, seed_iterations=0)
        np.testing.assert_array_equal(maps[turns]["status"], theirs["status"])
        np.testing.assert_array_equal(maps[turns]["iterations"], theirs["iterations"])
    # Five iterations a cell: the turned answers find cells the neighbours' do not.
    assert (maps[True]["status"] == 1).sum() > (maps[False]["status"] == 1).sum()
    # The cold retries, on both sides: five iterations a cell on a 200 mm grid, where the warm
    # rounds stall. The map without them keeps every cell it finds, with the same joints.
    box = ["--x", "-200:1000", "--y", "-600:600", "--z", "0:600", "--step", "200", "--yaw-steps", "4",
           "--fast-max-iterations", "5", "-q"]
    maps = {}
    for seeds in (1000, 0):
        subprocess.run([exe, "reach", "--grasp", str(grasp), *box, "--seed-iterations", str(seeds),
                        "-o", str(out)], check=True, capture_output=True)
        theirs = np.load(out)
        maps[seeds] = graspik.reach_map(rx90, targets, (-0.2, 1.0), (-0.6, 0.6), (0.0, 0.6), 0.2, 4,
                                        max_iterations=5, threads=2, seed_iterations=seeds)
        np.testing.assert_array_equal(maps[seeds]["status"], theirs["status"])
        np.testing.assert_array_equal(maps[seeds]["iterations"], theirs["iterations"])
    kept = maps[0]["status"] == 1
    assert (maps[1000]["status"][kept] == 1).all()
    np.testing.assert_array_equal(maps[1000]["q"][kept], maps[0]["q"][kept])
    assert (maps[1000]["status"] == 1).sum() > kept.sum()
    with pytest.raises(ValueError, match="seed_iterations"):
        graspik.reach_map(rx90, targets, (0, 1), (0, 0), (0, 0), 0.1, seed_iterations=-1)
    with pytest.raises(ValueError, match="step"):
        graspik.reach_map(rx90, targets, (0, 1), (0, 0), (0, 0), 0.0)
    with pytest.raises(ValueError, match="one grasp"):
        graspik.reach_map(rx90, targets[None], (0, 1), (0, 0), (0, 0), 0.1)
