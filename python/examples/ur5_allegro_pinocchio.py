"""The UR5 carrying the Allegro hand, imported from their URDF files, against pinocchio's
forward kinematics of the same files (an independent implementation): `pip install pin`.

    python python/examples/ur5_allegro_pinocchio.py
"""

import math
from pathlib import Path

import numpy as np

import graspik

ROOT = Path(__file__).resolve().parents[2]
UR5 = ROOT / "robots/ur5/ur5.urdf"
ALLEGRO = ROOT / "robots/allegro_hand_right/allegro_hand_description_right.urdf"


def main() -> None:
    model = graspik.Model.from_urdf(
        UR5, attach=ALLEGRO, at="ee_link", mount=(0, 0, 0.095, 0, 0, 0),
        continuous_range_deg=360, contact_spheres=False,
    )
    print(model, model.tips)
    import pinocchio as pin

    arm = pin.buildModelFromUrdf(str(UR5))
    hand = pin.buildModelFromUrdf(str(ALLEGRO))
    taken = {f.name for f in arm.frames}
    for i, f in enumerate(hand.frames):
        if f.name in taken and f.name != "universe":
            f.name = f"{hand.name}/{f.name}"
            hand.frames[i] = f
    robot = pin.appendModel(arm, hand, arm.getFrameId("ee_link"), pin.SE3(np.eye(3), np.array([0, 0, 0.095])))
    data = robot.createData()
    worst = 0.0
    rng = np.random.default_rng(1)
    for _ in range(1000):
        q = rng.uniform(model.lower, model.upper)
        qp = pin.neutral(robot)
        for name, v in zip(model.joint_names, q):
            j = robot.joints[robot.getJointId(name)]
            qp[j.idx_q : j.idx_q + j.nq] = [math.cos(v), math.sin(v)] if j.nq == 2 else [v]
        pin.forwardKinematics(robot, data, qp)
        pin.updateFramePlacements(robot, data)
        ref = np.array([data.oMf[robot.getFrameId(t)].homogeneous for t in model.tips])
        worst = max(worst, float(np.abs(model.fk(q)[:, :3, 3] - ref[:, :3, 3]).max()))
    print(f"1000 configurations: fingertips within {worst * 1e6:.2f} µm of pinocchio's")


if __name__ == "__main__":
    main()
