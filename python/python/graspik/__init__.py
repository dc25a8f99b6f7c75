"""graspik: grasp inverse kinematics of a hand–arm tree, batched over NumPy arrays.

The Stäubli RX90 with the MA-I hand (Rosell, Sierra, Palomo and Suárez), or any arm with any
hand imported from URDF: forward kinematics and three solvers (the paper's single-joint method,
DLS and a fast Levenberg–Marquardt solver) over batches of grasps.

Units, as the Python robotics ecosystem uses them: metres and radians (a prismatic joint's
value in metres), frames as 4×4 homogeneous matrices in the base frame, ``float64`` arrays in
and out. (graspik's JSON files and command line use millimetres and degrees.)

>>> import graspik
>>> model = graspik.Model.rx90_mai()
>>> q, targets = model.random_grasps(100, seed=1)    # (100, 34), (100, 4, 4, 4)
>>> sol = model.solve(targets)                       # every core, the GIL released
>>> sol.found.mean(), sol.position_error.max()       # metres
"""

from ._graspik import Model, Solutions, reach_map

__all__ = ["Model", "Solutions", "reach_map"]
__version__ = "0.1.0"
