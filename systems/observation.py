"""The policy's observation: labeled point cloud + imagined fingers, proprioception,
LTL tokens and the max-affordance point, assembled in one LeafSystem.

Everything is expressed in the robot base frame (``Base``). The proprioception vector
(``PROPRIOCEPTION_SIZE`` = 46) is

=========  =====  ==================================================================
slice      size   content
=========  =====  ==================================================================
0:6        6      UR10e joint positions [rad]
6:30       24     Shadow Hand joint positions, ``HAND_JOINT_NAMES`` order [rad]
30:33      3      palm centre (``PALM_CENTER_P``) position in Base [m]
33:39      6      palm orientation: first two columns of R_BasePalm (continuous 6-D)
39:42      3      palm centre linear velocity in Base [m/s]
42:45      3      palm angular velocity in Base [rad/s]
45         1      t / (period · horizon), the elapsed fraction of the episode
=========  =====  ==================================================================

(DexArt's robot state: joint positions, palm linear/angular velocity, palm position,
t/H, all of its hand's base-link origin in the world frame. We add the palm orientation,
which DexArt's state does not give the policy directly, and use the palm centre in the
base frame, the point the action's twist commands.)
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import BasicVector, Context, LeafSystem, ValueProducer

from dart_drake.models.robot import PALM_CENTER_P, Robot

PROPRIOCEPTION_SIZE = 46


class ObservationSystem(LeafSystem):
    """Assemble the observation dict from the perception, plant and LTL outputs.

    Input ports:
      - ``point_cloud_B`` (abstract float32 (N, 4)): PointCloudSystem's output.
      - ``imagined_points_B`` (abstract float32 (M, 4)): ImaginedFingersSystem's output.
      - ``plant_state`` (vector): the station plant's [q; v].
      - ``ltl_tokens`` (vector, max_len): LtlProgressionSystem's ``tokens``.
      - ``mpo`` (vector, 4): max-affordance point [x, y, z] in Base and a validity flag.
    Output ports:
      - ``observations`` (abstract dict): ``point_cloud`` float32 (N + M, 4) (cloud rows
        first), ``proprioception`` float32 (46,), ``ltl_tokens`` int64 (max_len,), ``mpo``
        float32 (3,) (zeros while the flag is 0).
      - ``proprioception`` (vector, 46): the same vector, float64.
    Stateless; ``t/H`` is read from the context time.
    """

    def __init__(self, robot: Robot, plant, num_points: int, num_imagined: int, max_len: int,
                 horizon: int, period: float, X_WBase: RigidTransform | None = None) -> None:
        super().__init__()
        if not (int(horizon) == horizon and horizon >= 1 and period > 0):
            raise ValueError(f"horizon must be a positive int and period > 0, got "
                             f"{horizon!r}, {period!r}")
        self._robot, self._plant = robot, plant
        self._horizon_time = float(horizon) * float(period)
        self._X_BaseW = (RigidTransform() if X_WBase is None else RigidTransform(X_WBase)).inverse()
        self._hand_joints = list(robot.hand.joints)
        self._shape = (int(num_points) + int(num_imagined), 4)
        self._max_len = int(max_len)
        self._cloud_port = self.DeclareAbstractInputPort(
            "point_cloud_B", AbstractValue.Make(np.zeros((num_points, 4), np.float32)))
        self._fingers_port = self.DeclareAbstractInputPort(
            "imagined_points_B", AbstractValue.Make(np.zeros((num_imagined, 4), np.float32)))
        self._state_port = self.DeclareVectorInputPort("plant_state",
                                                       plant.num_multibody_states())
        self._tokens_port = self.DeclareVectorInputPort("ltl_tokens", self._max_len)
        self._mpo_port = self.DeclareVectorInputPort("mpo", 4)
        self._scratch = self.DeclareCacheEntry(
            "scratch plant context",
            ValueProducer(allocate=lambda: AbstractValue.Make(plant.CreateDefaultContext()),
                          calc=self._calc_scratch),
            prerequisites_of_calc={self.input_port_ticket(self._state_port.get_index())})
        prop_deps = {self._scratch.ticket(), self.time_ticket()}
        self._prop_cache = self.DeclareCacheEntry(
            "proprioception", ValueProducer(
                allocate=lambda: AbstractValue.Make(np.zeros(PROPRIOCEPTION_SIZE)),
                calc=self._calc_prop_cache), prerequisites_of_calc=prop_deps)
        self.DeclareAbstractOutputPort(
            "observations", lambda: AbstractValue.Make(dict()), self._calc_observations,
            prerequisites_of_calc={self.all_input_ports_ticket(), self.time_ticket(),
                                   self._prop_cache.ticket()})
        self.DeclareVectorOutputPort("proprioception", PROPRIOCEPTION_SIZE, self._calc_prop,
                                     prerequisites_of_calc={self._prop_cache.ticket()})

    def _calc_scratch(self, context: Context, value: AbstractValue) -> None:
        self._plant.SetPositionsAndVelocities(value.get_mutable_value(),
                                              self._state_port.Eval(context))

    def proprioception(self, plant_context: Context, time: float) -> np.ndarray:
        """The 46-vector of the module docstring for one plant context."""
        plant, robot = self._plant, self._robot
        out = np.empty(PROPRIOCEPTION_SIZE)
        out[0:6] = plant.GetPositions(plant_context, robot.arm)
        out[6:30] = [j.get_angle(plant_context) for j in self._hand_joints]
        X_WP = robot.palm_body.EvalPoseInWorld(plant_context)
        X_BP = self._X_BaseW.multiply(X_WP)
        out[30:33] = X_BP.multiply(PALM_CENTER_P)
        R = X_BP.rotation().matrix()
        out[33:36], out[36:39] = R[:, 0], R[:, 1]
        V_WP = robot.palm_body.EvalSpatialVelocityInWorld(plant_context)
        V_WC = V_WP.Shift(X_WP.rotation().multiply(PALM_CENTER_P))
        R_BW = self._X_BaseW.rotation()
        out[39:42] = R_BW.multiply(V_WC.translational())
        out[42:45] = R_BW.multiply(V_WC.rotational())
        out[45] = time / self._horizon_time
        return out

    def _calc_prop_cache(self, context: Context, value: AbstractValue) -> None:
        value.set_value(self.proprioception(self._scratch.Eval(context), context.get_time()))

    def _calc_prop(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self._prop_cache.Eval(context))

    def _calc_observations(self, context: Context, output: AbstractValue) -> None:
        cloud = np.empty(self._shape, dtype=np.float32)
        n = self._cloud_port.Eval(context).shape[0]
        cloud[:n] = self._cloud_port.Eval(context)
        cloud[n:] = self._fingers_port.Eval(context)
        mpo = np.asarray(self._mpo_port.Eval(context), float)
        output.set_value({
            "point_cloud": cloud,
            "proprioception": self._prop_cache.Eval(context).astype(np.float32),
            "ltl_tokens": np.asarray(self._tokens_port.Eval(context)).astype(np.int64),
            "mpo": (mpo[:3] if mpo[3] > 0.5 else np.zeros(3)).astype(np.float32),
        })
