"""The plant: the differential-drive robot's kinematics, wheel limits and disturbance (stage 2 of the data flow)."""

from .robot import WHEEL_SIGNS, Robot, paper_disturbance

__all__ = ["WHEEL_SIGNS", "Robot", "paper_disturbance"]
