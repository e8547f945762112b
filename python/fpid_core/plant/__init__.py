"""The plant: the differential-drive robot's kinematics, wheel limits and disturbance (stage 2 of the data flow), and
a dynamic robot simulated by MuJoCo (:mod:`.mujoco`, the ``[physics]`` extra)."""

from .. import _names
from .mujoco import MujocoRobot
from .robot import WHEEL_SIGNS, Robot, wheel_sine_disturbance

#: The plant models a robot is simulated with: the kinematic robot of Eq. 13-21 and MuJoCo's dynamic one.
PLANT_MODELS = ("kinematic", "mujoco")

__all__ = ["PLANT_MODELS", "WHEEL_SIGNS", "MujocoRobot", "Robot", "wheel_sine_disturbance"]
__getattr__ = _names.renamed_attributes(__name__, {"paper_disturbance": "wheel_sine_disturbance"})


def __dir__() -> list[str]:
    """The public names, those of ``__all__`` (what tab completion offers)."""
    return list(__all__)
