"""Solve a batch of seeded reachable grasps of the RX90 + MA-I and summarise it; with
matplotlib installed, plot the histograms of iterations and of the fingertip errors.

    python python/examples/solve_batch.py [N] [--plot out.png]
"""

import sys
import time

import numpy as np

import graspik


def main(argv: list[str]) -> None:
    n = int(argv[1]) if len(argv) > 1 and not argv[1].startswith("--") else 1000
    model = graspik.Model.rx90_mai()
    q_true, targets = model.random_grasps(n, seed=1)  # (n, 34), (n, 4, 4, 4): metres
    t0 = time.perf_counter()
    sol = model.solve(targets)  # every core, the GIL released
    seconds = time.perf_counter() - t0
    found = sol.found
    print(f"{model.name}: {found.sum()} of {n} found in {seconds:.3f} s ({n / seconds:.0f} grasps/s)")
    print(f"  iterations: median {np.median(sol.iterations):.0f}, max {sol.iterations.max()}")
    print(f"  worst fingertip error of the found: {sol.position_error[found].max() * 1e3:.3f} mm, "
          f"{np.degrees(sol.angle_error[found].max()):.3f}°")
    # Never trust, verify: forward kinematics of the answers against the targets.
    tips = model.fk(sol.q[found])
    gap = np.linalg.norm(tips[:, :, :3, 3] - targets[found][:, :, :3, 3], axis=-1)
    print(f"  re-checked by forward kinematics: {gap.max() * 1e3:.3f} mm at worst")
    if "--plot" in argv:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.5))
        a.hist(sol.iterations, bins=40)
        a.set_xlabel("iterations")
        b.hist(sol.position_error[found].ravel() * 1e3, bins=40)
        b.set_xlabel("fingertip error (mm)")
        fig.tight_layout()
        fig.savefig(argv[argv.index("--plot") + 1])


if __name__ == "__main__":
    main(sys.argv)
