"""The simulator facade: one pybullet client in DIRECT mode that owns the table, the Panda and the objects.

Bodies, joints and links are looked up by name, never by index.  Close it (or use it as a context
manager) to free the client.  Only this package touches the pybullet client.
"""

from nlrp_repl.robot.sim.articulation import JOINT_FRICTION_N
from nlrp_repl.robot.sim.contacts import LANDING_STEP_M
from nlrp_repl.robot.sim.core import FINGER_MAX_M, GRIPPER_FORCE_N, HZ, Sim, data_path
from nlrp_repl.robot.sim.objects import FILL_RAYS
from nlrp_repl.robot.sim.state import ObjectState

__all__ = [
    "FILL_RAYS",
    "FINGER_MAX_M",
    "GRIPPER_FORCE_N",
    "HZ",
    "JOINT_FRICTION_N",
    "LANDING_STEP_M",
    "ObjectState",
    "Sim",
    "data_path",
]
