"""A dynamic differential-drive robot: a MuJoCo model written from physical parameters (the ``[physics]`` extra).

The kinematic :class:`~fpid_core.plant.robot.Robot` moves exactly as its wheels are told (Eq. 19-21). This one
has mass and inertia, motors that follow a speed set point with a finite gain and a torque limit, wheels that
roll on the ground by friction and may slip, and a passive caster: what a controller tuned on kinematics meets on
a real platform. It is driven by the same wheel-speed commands at the control period ``dt`` (the physics steps
``timestep`` inside it) and observed as the same planar pose ``(x, y, theta)``.

MuJoCo itself is imported when a model is first built, so this module (and ``fpid_core``) imports without it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import _checks
from .robot import WHEEL_SIGNS, Robot

#: Wheel width [m] (the wheel's inertia and drawing; the contact is a point on its rim).
WHEEL_WIDTH = 0.02
#: Tilt of the body's vertical axis beyond which the robot counts as flipped: cos 60 deg.
FLIPPED_COS = 0.5
#: What a dynamic robot takes from the kinematic robot it stands for (:meth:`MujocoRobot.matching`).
SHARED = ("dt", "half_track", "wheel_radius", "wheel_sign", "wheel_speed_limit")
#: The kinematic robot's actuation and sensing faults that the dynamic plant does not model.
UNMODELLED = ("delay_steps", "slip", "radius_scale", "half_track_scale", "pose_noise_std")


def _mujoco() -> Any:
    try:
        import mujoco
    except ImportError as exc:  # pragma: no cover - the message is what matters
        raise ImportError("MujocoRobot needs MuJoCo: pip install 'fpid[physics]' (the mujoco package, 3.x)") from exc
    return mujoco


def _num(v: float) -> str:
    return repr(float(v))


@dataclass(frozen=True)
class MujocoRobot:
    """A differential-drive robot simulated by MuJoCo: chassis, two driven wheels, a ball caster, flat ground.

    The chassis frame sits at the middle of the wheel axle, ``x`` forward, ``z`` up; its origin's ground
    position and its yaw are the observed pose. Each wheel is a hinge driven by a velocity servo: torque
    ``tau = motor_gain (omega_set - omega)`` clipped to ``+-motor_torque``, with ``omega_set`` the commanded
    wheel speed (plus the disturbance) over ``wheel_radius``, clipped to ``wheel_speed_limit``. The wheels touch
    the ground with sliding friction ``friction``; the caster, a sphere fixed under the chassis behind the axle,
    with ``caster_friction`` (0: frictionless). Gravity 9.81 m/s^2.

    Parameters
    ----------
    dt : float, optional
        Control period [s]: one :meth:`step` holds the set point this long. Default 0.1.
    timestep : float, optional
        Physics step [s]; must divide ``dt``. Default 0.002.
    half_track : float, optional
        Half the distance between the wheel contact points, L [m]. Default 0.1.
    wheel_radius : float, optional
        R [m]. Default 0.1.
    wheel_sign : {"left_minus_right", "standard"}, optional
        Which wheel the first command drives, as for :class:`~fpid_core.Robot`: with ``"left_minus_right"``
        (default) the robot turns with ``vL - vR``, so the "left" command drives the wheel on the chassis' -y
        side. Default "left_minus_right".
    body_mass : float, optional
        Chassis mass [kg], wheels not included. Default 4.
    body_inertia : (float, float, float), optional
        Chassis principal moments about its centre of mass (roll, pitch, yaw) [kg m^2]. Default (0.0167, 0.0333,
        0.0433): a 0.3 x 0.2 x 0.1 m box of 4 kg.
    com_offset : float, optional
        Centre of mass of the chassis ahead of the axle [m] (negative: towards the caster). Between
        ``-caster_offset`` and 0 it rests on all three contacts. Default -0.05.
    wheel_mass : float, optional
        Each wheel's mass [kg] (a disc: spin inertia ``m R^2 / 2``). Default 0.3.
    motor_torque : float, optional
        Each motor's torque limit [N m]. Default 2.
    motor_gain : float, optional
        Velocity-servo gain [N m s/rad]: torque per rad/s of speed error. Default 5.
    wheel_speed_limit : float or None, optional
        Limit of the wheel set point [m/s]; None (default) = none. Controllers see it as the kinematic robot's.
    friction : float, optional
        Wheel-ground sliding friction coefficient (> 0). Default 1.
    caster_friction : float, optional
        Caster-ground sliding friction coefficient (>= 0). Default 0.
    caster_offset : float, optional
        Distance of the caster behind the axle [m] (> 0). Default 0.15.
    caster_radius : float, optional
        Radius of the caster sphere [m], at most ``wheel_radius``. Default 0.025.

    Raises
    ------
    ValueError
        A parameter that is not physical (naming it and the value), or a ``timestep`` that does not divide ``dt``.
    """

    dt: float = 0.1
    timestep: float = 0.002
    half_track: float = 0.1
    wheel_radius: float = 0.1
    wheel_sign: str = "left_minus_right"
    body_mass: float = 4.0
    body_inertia: Any = (0.0167, 0.0333, 0.0433)
    com_offset: float = -0.05
    wheel_mass: float = 0.3
    motor_torque: float = 2.0
    motor_gain: float = 5.0
    wheel_speed_limit: float | None = None
    friction: float = 1.0
    caster_friction: float = 0.0
    caster_offset: float = 0.15
    caster_radius: float = 0.025
    _compiled: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in ("dt", "timestep", "half_track", "wheel_radius", "body_mass", "wheel_mass", "motor_torque",
                     "motor_gain", "friction", "caster_offset", "caster_radius"):
            object.__setattr__(self, name, _checks.real(name, getattr(self, name), positive=True))
        object.__setattr__(self, "caster_friction", _checks.real("caster_friction", self.caster_friction, minimum=0.0))
        object.__setattr__(self, "com_offset", _checks.real("com_offset", self.com_offset))
        if self.wheel_speed_limit is not None:
            object.__setattr__(self, "wheel_speed_limit",
                               _checks.real("wheel_speed_limit", self.wheel_speed_limit, positive=True))
        object.__setattr__(self, "wheel_sign", _checks.choice("wheel_sign", self.wheel_sign, WHEEL_SIGNS))
        inertia = _checks.float_array("body_inertia", self.body_inertia)
        if inertia.shape != (3,):
            raise ValueError(f"body_inertia must be 3 principal moments [kg m^2], got {_checks.shown(self.body_inertia)}")
        for k, v in enumerate(inertia):
            _checks.real(f"body_inertia[{k}]", v, positive=True)
        a, b, c = (float(v) for v in inertia)
        if a + b < c or b + c < a or a + c < b:
            raise ValueError(f"body_inertia must satisfy the triangle inequality of a rigid body, got {[a, b, c]}")
        object.__setattr__(self, "body_inertia", (a, b, c))
        if self.caster_radius > self.wheel_radius:
            raise ValueError(f"caster_radius must be at most wheel_radius = {self.wheel_radius}, got "
                             f"{self.caster_radius}")
        if not -self.caster_offset < self.com_offset < 0.0:
            raise ValueError(f"com_offset must lie between -caster_offset = {-self.caster_offset} and 0 (the chassis "
                             f"rests on the wheels and the caster), got {self.com_offset}")
        ratio = self.dt / self.timestep
        if abs(ratio - round(ratio)) > 1e-9 * ratio:
            raise ValueError(f"timestep must divide dt = {self.dt}: got timestep = {self.timestep} ({ratio:g} steps)")

    @classmethod
    def matching(cls, robot: Robot, **keywords: Any) -> MujocoRobot:
        """The dynamic robot that stands for a kinematic ``robot``: its geometry and limits, the other parameters
        from ``keywords`` (MujocoRobot's own defaults otherwise).

        Copied: ``dt``, ``half_track``, ``wheel_radius``, ``wheel_sign``, ``wheel_speed_limit`` (the limit of the
        wheel set point). ``wheel_accel_limit`` ``a`` becomes the torque limit that accelerates the whole robot in
        a straight line at ``a`` on flat ground, ``motor_torque = a (M R / 2 + I_w / R)`` with ``M`` the chassis
        and both wheels' mass, ``R`` the wheel radius and ``I_w = m_w R^2 / 2`` a wheel's spin inertia (unless
        ``keywords`` set ``motor_torque``): where the kinematic motor moves its speed by at most ``a dt`` per step,
        the dynamic one pushes with at most that torque, so a turn, a heavier load or a slipping wheel changes
        what it reaches. ``integration`` has no counterpart (the physics integrates itself) and is not read.

        Parameters
        ----------
        robot : Robot
            The kinematic robot.
        **keywords
            Any parameter of MujocoRobot but the five copied from ``robot``.

        Returns
        -------
        MujocoRobot

        Raises
        ------
        TypeError
            ``robot`` not a Robot, or a keyword that the robot sets or MujocoRobot does not have.
        ValueError
            A robot with an actuation delay, slip, radius or track mismatch or pose noise, none of which the
            dynamic plant models (naming the parameter and the value), or a parameter MujocoRobot refuses.
        """
        if not isinstance(robot, Robot):
            raise TypeError(f"robot must be a fpid_core.Robot, got {type(robot).__name__}")
        nominal = Robot()
        for name in UNMODELLED:
            if getattr(robot, name) != getattr(nominal, name):
                raise ValueError(f"MujocoRobot does not model the kinematic robot's {name} "
                                 f"(robot.{name} = {_checks.shown(getattr(robot, name))}): use {name} = "
                                 f"{_checks.shown(getattr(nominal, name))}, or perturb the dynamic plant's own "
                                 "parameters")
        fields = [f for f in cls.__dataclass_fields__ if not f.startswith("_")]
        for key in keywords:
            if key in SHARED:
                raise TypeError(f"{key} is the kinematic robot's (robot.{key} = {getattr(robot, key)!r}): set it there")
            if key not in fields:
                raise TypeError(f"MujocoRobot has no parameter {key!r}; {_checks.closest(key, fields)}")
        shared = {k: getattr(robot, k) for k in SHARED}
        if robot.wheel_accel_limit is not None and "motor_torque" not in keywords:
            sized = cls(**shared, **keywords)  # the masses and radius the torque is sized for, checked
            mass = sized.body_mass + 2.0 * sized.wheel_mass
            spin = sized.wheel_mass * sized.wheel_radius ** 2 / 2.0
            keywords["motor_torque"] = robot.wheel_accel_limit * (mass * sized.wheel_radius / 2.0
                                                                  + spin / sized.wheel_radius)
        return cls(**shared, **keywords)

    @property
    def substeps(self) -> int:
        """Physics steps per control period."""
        return int(round(self.dt / self.timestep))

    @property
    def kinematic(self) -> Robot:
        """The kinematic robot with this one's geometry, sign and speed limit: what a controller is set up for."""
        return Robot(dt=self.dt, half_track=self.half_track, wheel_radius=self.wheel_radius,
                     wheel_sign=self.wheel_sign, wheel_speed_limit=self.wheel_speed_limit)

    def body_to_wheels(self, v: Any, omega: Any) -> tuple[np.ndarray, np.ndarray]:
        """As :meth:`fpid_core.Robot.body_to_wheels`."""
        return self.kinematic.body_to_wheels(v, omega)

    def wheel_angular_speed(self, v: Any) -> np.ndarray:
        """Wheel angular speed [rad/s] for wheel rim speed(s) ``v`` [m/s]."""
        return np.asarray(v, dtype=float) / self.wheel_radius

    def mjcf(self) -> str:
        """The MJCF model (XML) of this robot, at the origin heading +x."""
        R, L, w = self.wheel_radius, self.half_track, WHEEL_WIDTH
        s = 1.0 if self.wheel_sign == "left_minus_right" else -1.0
        ia, ir = self.wheel_mass * R * R / 2.0, self.wheel_mass * (3.0 * R * R + w * w) / 12.0
        limit = "" if self.wheel_speed_limit is None else (
            f' ctrllimited="true" ctrlrange="{_num(-self.wheel_speed_limit / R)} {_num(self.wheel_speed_limit / R)}"')
        caster_condim = 1 if self.caster_friction == 0.0 else 3

        def wheel(name: str, side: float) -> str:
            return (f'<body name="{name}" pos="0 {_num(side * L)} 0">'
                    f'<joint name="{name}" type="hinge" axis="0 1 0"/>'
                    f'<inertial pos="0 0 0" mass="{_num(self.wheel_mass)}" diaginertia="{_num(ir)} {_num(ia)} {_num(ir)}"/>'
                    f'<geom type="sphere" size="{_num(R)}" contype="0" conaffinity="1" '
                    f'condim="3" friction="{_num(self.friction)} 0 0"/></body>')

        def motor(name: str) -> str:
            return (f'<velocity joint="{name}" kv="{_num(self.motor_gain)}" forcelimited="true" '
                    f'forcerange="{_num(-self.motor_torque)} {_num(self.motor_torque)}"{limit}/>')

        ix, iy, iz = self.body_inertia
        return f"""<mujoco model="fpid differential drive">
  <option timestep="{_num(self.timestep)}" integrator="implicitfast" cone="elliptic" impratio="10" gravity="0 0 -9.81"/>
  <worldbody>
    <geom name="ground" type="plane" size="0 0 1" contype="1" conaffinity="0" condim="1" friction="0 0 0"/>
    <body name="chassis" pos="0 0 {_num(R)}">
      <freejoint name="chassis"/>
      <inertial pos="{_num(self.com_offset)} 0 0" mass="{_num(self.body_mass)}" diaginertia="{_num(ix)} {_num(iy)} {_num(iz)}"/>
      <geom type="box" size="{_num(self.caster_offset / 2)} {_num(0.8 * L)} 0.01" pos="{_num(-self.caster_offset / 2)} 0 0" contype="0" conaffinity="0" mass="0"/>
      <geom name="caster" type="sphere" size="{_num(self.caster_radius)}" pos="{_num(-self.caster_offset)} 0 {_num(self.caster_radius - R)}" contype="0" conaffinity="1" condim="{caster_condim}" friction="{_num(self.caster_friction)} 0 0"/>
      {wheel("left", -s)}
      {wheel("right", s)}
    </body>
  </worldbody>
  <actuator>
    {motor("left")}
    {motor("right")}
  </actuator>
</mujoco>
"""

    def model(self) -> Any:
        """The compiled ``mujoco.MjModel`` and the state the robot settles to at rest (built once per object)."""
        if "model" not in self._compiled:
            mujoco = _mujoco()
            m = mujoco.MjModel.from_xml_string(self.mjcf())
            d = mujoco.MjData(m)
            mujoco.mj_step(m, d, nstep=int(round(0.5 / self.timestep)))  # let the contacts take the weight
            self._compiled.update(model=m, rest=(d.qpos.copy(), d.act.copy()))
        return self._compiled["model"]

    def start(self, pose: Any) -> MujocoRun:
        """A fresh simulation with the robot at rest at ``pose`` = ``(x [m], y [m], theta [rad])``."""
        return MujocoRun(self, _checks.pose("pose", pose))

    def __getstate__(self) -> dict:
        # The compiled model stays behind (a worker builds its own): only the parameters travel.
        state = {k: getattr(self, k) for k in self.__dataclass_fields__ if k != "_compiled"}
        return state

    def __setstate__(self, state: dict) -> None:
        for k, v in state.items():
            object.__setattr__(self, k, v)
        object.__setattr__(self, "_compiled", {})


class MujocoRun:
    """One simulation of a :class:`MujocoRobot`: a private ``mujoco.MjData`` stepped one control period at a time."""

    def __init__(self, robot: MujocoRobot, pose: np.ndarray) -> None:
        mujoco = _mujoco()
        self.robot = robot
        self._mj = mujoco
        self._m = robot.model()
        self._d = mujoco.MjData(self._m)
        qpos, act = robot._compiled["rest"]
        d = self._d
        d.qpos[:] = qpos
        d.act[:] = act
        x, y, theta = (float(v) for v in pose)
        d.qpos[0], d.qpos[1] = x, y
        # The settled attitude (a small pitch onto the caster), turned to the heading.
        yaw = np.array([math.cos(theta / 2), 0.0, 0.0, math.sin(theta / 2)])
        q = np.empty(4)
        mujoco.mju_mulQuat(q, yaw, qpos[3:7])
        d.qpos[3:7] = q
        mujoco.mj_forward(self._m, d)
        self._qadr = [int(self._m.jnt_qposadr[self._m.joint(n).id]) for n in ("left", "right")]
        self._theta = theta
        self._heading0 = self._yaw() - theta  # the settled attitude's own yaw (0 up to rounding)

    def _yaw(self) -> float:
        r = self._d.xmat[1]
        return math.atan2(r[3], r[0])

    def pose(self) -> np.ndarray:
        """``(x, y, theta)`` of the axle's middle; ``theta`` continuous (unwrapped) across steps."""
        d = self._d
        raw = self._yaw() - self._heading0
        self._theta += math.remainder(raw - self._theta, 2.0 * math.pi)
        return np.array([d.xpos[1][0], d.xpos[1][1], self._theta])

    def wheel_angles(self) -> tuple[float, float]:
        return self._d.qpos[self._qadr[0]], self._d.qpos[self._qadr[1]]

    def step(self, v_left: float, v_right: float) -> tuple[np.ndarray, tuple[float, float], bool, str | None]:
        """Hold the wheel set points ``v_left``, ``v_right`` [m/s] for one control period.

        Returns
        -------
        (pose, wheel speeds, saturated, failure)
            The pose at the end; the wheels' mean rim speeds over the period [m/s]; whether a motor reached its
            torque limit or the set point its speed limit; None, or why the simulation cannot go on
            (``"unstable"``: MuJoCo's accelerations blew up; ``"flipped"``: the chassis tilted past 60 deg).
        """
        mj, m, d, rob = self._mj, self._m, self._d, self.robot
        R = rob.wheel_radius
        d.ctrl[0], d.ctrl[1] = v_left / R, v_right / R
        a0 = self.wheel_angles()
        saturated = rob.wheel_speed_limit is not None and max(abs(v_left), abs(v_right)) > rob.wheel_speed_limit
        limit = rob.motor_torque * (1.0 - 1e-9)
        for _ in range(rob.substeps):
            mj.mj_step(m, d)
            if not saturated and (abs(d.actuator_force[0]) >= limit or abs(d.actuator_force[1]) >= limit):
                saturated = True
        a1 = self.wheel_angles()
        speeds = (R * (a1[0] - a0[0]) / rob.dt, R * (a1[1] - a0[1]) / rob.dt)
        failure = None
        if d.warning[mj.mjtWarning.mjWARN_BADQACC].number > 0 or not np.all(np.isfinite(d.qpos)):
            failure = "unstable"
        elif d.xmat[1][8] < FLIPPED_COS:
            failure = "flipped"
        return self.pose(), speeds, saturated, failure

    def wheel_speeds(self) -> tuple[float, float]:
        """The wheels' rim speeds now [m/s]."""
        R, v = self.robot.wheel_radius, self._d.qvel
        return R * v[self._m.jnt_dofadr[self._m.joint("left").id]], R * v[self._m.jnt_dofadr[self._m.joint("right").id]]


__all__ = ["SHARED", "UNMODELLED", "MujocoRobot", "MujocoRun"]
