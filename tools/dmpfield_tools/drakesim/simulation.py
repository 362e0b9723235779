# SPDX-License-Identifier: BSD-3-Clause
"""The Drake diagram of tools/drake-sim and its two ways of running (real time or lockstep)."""

import dataclasses
import math
import sys
import time
import xml.etree.ElementTree as ElementTree
from collections.abc import Callable

import numpy as np
import yaml
from drake import lcmt_iiwa_command, lcmt_iiwa_status
from pydrake.lcm import DrakeLcm
from pydrake.manipulation import (
    IiwaCommandReceiver,
    IiwaControlMode,
    IiwaDriver,
    IiwaStatusSender,
    SimIiwaDriver,
)
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex, RevoluteJoint
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.lcm import LcmInterfaceSystem, LcmPublisherSystem, LcmSubscriberSystem
from pydrake.systems.primitives import Demultiplexer, Gain

NUM_JOINTS = 7  # Drake's driver and its messages are for the 7-joint iiwa only


class SetupError(Exception):
    """A model or configuration the simulation cannot use (exit code 2)."""


@dataclasses.dataclass
class SimSettings:
    urdf: str
    sim_config: str
    lcm_url: str
    status_channel: str
    command_channel: str
    time_step: float  # s, MultibodyPlant's discrete step
    status_period: float  # s, between status messages


def _initial_q(path: str) -> np.ndarray:
    """iiwa-sim's initial_q (rad) from its configuration file, so both simulators start alike."""
    try:
        with open(path, encoding="utf-8") as f:
            values = (yaml.safe_load(f) or {}).get("initial_q")
    except (OSError, yaml.YAMLError) as e:
        raise SetupError(f"{path}: cannot read it ({e})") from e
    if (
        not isinstance(values, list)
        or len(values) != NUM_JOINTS
        or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in values)
    ):
        raise SetupError(
            f"{path}: initial_q = {values}: expected {NUM_JOINTS} finite numbers (rad)"
        )
    return np.array(values, dtype=float)


def _urdf_efforts(urdf: str) -> dict[str, float]:
    """{revolute joint name: effort limit (N m)} from the URDF's <limit effort=...>."""
    try:
        robot = ElementTree.parse(urdf).getroot()
    except (OSError, ElementTree.ParseError) as e:
        raise SetupError(f"{urdf}: cannot read it ({e})") from e
    efforts = {}
    for joint in robot.iter("joint"):
        if joint.get("type") != "revolute":
            continue
        limit = joint.find("limit")
        effort = float(limit.get("effort", "nan")) if limit is not None else math.nan
        if not (effort > 0 and math.isfinite(effort)):
            raise SetupError(
                f"{urdf}: joint {joint.get('name')}: effort = {effort}: expected "
                "a finite number > 0 (N m)"
            )
        efforts[joint.get("name")] = effort
    return efforts


def _add_arm(plant: MultibodyPlant, urdf: str) -> ModelInstanceIndex:
    """The arm into plant (welded to the world by the URDF's joint to its `world` link), one
    actuator per revolute joint with the URDF's effort limit, finalized. Returns the instance."""
    efforts = _urdf_efforts(urdf)
    try:
        instance = Parser(plant).AddModels(urdf)[0]
    except RuntimeError as e:
        raise SetupError(f"{urdf}: Drake cannot load it ({e})") from e
    joints = [plant.get_joint(index) for index in plant.GetJointIndices(instance)]
    revolute = [joint for joint in joints if isinstance(joint, RevoluteJoint)]
    if len(revolute) != NUM_JOINTS:
        raise SetupError(f"{urdf}: {len(revolute)} revolute joints, expected {NUM_JOINTS}")
    for joint in revolute:
        plant.AddJointActuator(joint.name(), joint, efforts[joint.name()])
    plant.Finalize()
    if plant.num_positions() != NUM_JOINTS:
        raise SetupError(
            f"{urdf}: {plant.num_positions()} positions, expected {NUM_JOINTS} (an "
            "arm welded to the world by a joint to a link named world)"
        )
    return instance


class DrakeSim:
    """The diagram: plant + SimIiwaDriver + command receiver + status sender on LCM."""

    def __init__(self, settings: SimSettings) -> None:
        self.settings = settings
        q0 = _initial_q(settings.sim_config)
        self.lcm = DrakeLcm(settings.lcm_url) if settings.lcm_url else DrakeLcm()
        builder = DiagramBuilder()
        plant, _ = AddMultibodyPlantSceneGraph(builder, settings.time_step)
        instance = _add_arm(plant, settings.urdf)
        # The driver's own model of the arm for inverse dynamics (as on the real controller).
        self.controller_plant = MultibodyPlant(0.0)
        _add_arm(self.controller_plant, settings.urdf)
        lower = plant.GetPositionLowerLimits()
        upper = plant.GetPositionUpperLimits()
        if np.any(q0 < lower) or np.any(q0 > upper):
            raise SetupError(
                f"{settings.sim_config}: initial_q = {q0.tolist()}: expected "
                "positions within the URDF's joint limits"
            )
        builder.AddSystem(LcmInterfaceSystem(self.lcm))

        driver_config = IiwaDriver(
            control_mode="position_only", lcm_status_period=settings.status_period
        )
        driver = SimIiwaDriver.AddToBuilder(
            builder, plant, instance, driver_config, self.controller_plant
        )
        command_sub = builder.AddSystem(
            LcmSubscriberSystem.Make(
                channel=settings.command_channel,
                lcm_type=lcmt_iiwa_command,
                lcm=self.lcm,
                use_cpp_serializer=True,
            )
        )
        receiver = builder.AddSystem(IiwaCommandReceiver(NUM_JOINTS, IiwaControlMode.kPositionOnly))
        builder.Connect(command_sub.get_output_port(), receiver.GetInputPort("lcmt_iiwa_command"))
        # Before the first command the receiver holds the pose it measured at the start.
        state_demux = builder.AddSystem(Demultiplexer(2 * NUM_JOINTS, NUM_JOINTS))
        builder.Connect(plant.get_state_output_port(instance), state_demux.get_input_port())
        builder.Connect(state_demux.get_output_port(0), receiver.GetInputPort("position_measured"))
        builder.Connect(receiver.GetOutputPort("position"), driver.GetInputPort("position"))

        sender = builder.AddSystem(IiwaStatusSender(NUM_JOINTS))
        status_pub = builder.AddSystem(
            LcmPublisherSystem.Make(
                channel=settings.status_channel,
                lcm_type=lcmt_iiwa_status,
                lcm=self.lcm,
                publish_period=settings.status_period,
                use_cpp_serializer=True,
            )
        )
        builder.Connect(sender.get_output_port(), status_pub.get_input_port())
        for source, sink in (
            ("position_commanded", "position_commanded"),
            ("position_measured", "position_measured"),
            ("velocity_estimated", "velocity_estimated"),
            ("torque_external", "torque_external"),
        ):
            builder.Connect(driver.GetOutputPort(source), sender.GetInputPort(sink))
        # The driver's torques are negative in the status messages (Drake's convention there).
        for source, sink in (
            ("torque_commanded", "torque_commanded"),
            ("torque_measured", "torque_measured"),
        ):
            negate = builder.AddSystem(Gain(-1.0, NUM_JOINTS))
            builder.Connect(driver.GetOutputPort(source), negate.get_input_port())
            builder.Connect(negate.get_output_port(), sender.GetInputPort(sink))

        self.diagram = builder.Build()
        self.simulator = Simulator(self.diagram)
        self.plant = plant
        context = self.simulator.get_mutable_context()
        plant.SetPositions(plant.GetMyMutableContextFromRoot(context), instance, q0)

        # The process's own view of the traffic, for lockstep and the progress lines.
        self.last_status_utime = None
        self.last_q = q0.copy()
        self.answered_utime = None
        self.commands = 0
        self.lcm.Subscribe(settings.status_channel, self._on_status)
        self.lcm.Subscribe(settings.command_channel, self._on_command)

    def _on_status(self, data: bytes) -> None:
        status = lcmt_iiwa_status.decode(data)
        self.last_status_utime = status.utime
        self.last_q = np.array(status.joint_position_measured)

    def _on_command(self, data: bytes) -> None:
        self.commands += 1
        try:
            self.answered_utime = lcmt_iiwa_command.decode(data).utime
        except ValueError:
            self.answered_utime = None

    def _announce(self, mode: str) -> None:
        s = self.settings
        print(
            f"drake-sim: {s.urdf}, {NUM_JOINTS} joints, MultibodyPlant step {s.time_step:g} s, "
            f"status every {s.status_period:g} s on {s.status_channel}, commands on "
            f"{s.command_channel}, {mode}",
            flush=True,
        )

    def _progress(self, t: float) -> None:
        print(
            f"drake-sim: t = {t:.3f} s, {self.commands} commands, q = "
            f"[{', '.join(f'{v:.4f}' for v in self.last_q)}]",
            flush=True,
        )

    def _advance(self, t: float, next_report: float) -> float:
        self.simulator.AdvanceTo(t)
        if t + 1e-9 >= next_report:
            self._progress(t)
            return next_report + 1.0
        return next_report

    def run_realtime(
        self, duration: float, rate: float, stop_requested: Callable[[], bool]
    ) -> None:
        self._announce(f"real-time rate {rate:g}" if rate > 0 else "as fast as possible")
        self.simulator.set_target_realtime_rate(rate)
        self.simulator.Initialize()
        chunk = 0.1  # s of simulated time between checks for a stop request
        t, next_report = 0.0, 1.0
        while not stop_requested() and t < duration:
            t = min(t + chunk, duration)
            next_report = self._advance(t, next_report)
        self._stopped(t)

    def run_lockstep(
        self, duration: float, timeout: float, stop_requested: Callable[[], bool]
    ) -> None:
        self._announce("lockstep")
        self.simulator.set_target_realtime_rate(0.0)
        self.simulator.Initialize()  # publishes the status of t = 0
        period = self.settings.status_period
        k, next_report, timeouts = 0, 1.0, 0
        while not stop_requested() and k * period < duration:
            awaited = self._wait_for_status(k * period, timeout, stop_requested)
            if awaited is not None and not self._wait_for_answer(awaited, timeout, stop_requested):
                timeouts += 1
                if timeouts <= 5 or timeouts % 1000 == 0:
                    print(
                        f"drake-sim: lockstep: no command for status utime {awaited} within "
                        f"{timeout:g} s, stepping without one ({timeouts} times)",
                        file=sys.stderr,
                        flush=True,
                    )
            k += 1
            next_report = self._advance(k * period, next_report)
        self._stopped(k * period)

    def _wait_for_status(
        self, t: float, timeout: float, stop_requested: Callable[[], bool]
    ) -> int | None:
        """The utime of the status published for time t once it came back on the bus."""
        expected = int(t * 1e6)
        deadline = time.monotonic() + timeout
        while not stop_requested() and time.monotonic() < deadline:
            if self.last_status_utime is not None and abs(self.last_status_utime - expected) <= 1:
                return self.last_status_utime
            self.lcm.HandleSubscriptions(10)
        return None

    def _wait_for_answer(
        self, utime: int, timeout: float, stop_requested: Callable[[], bool]
    ) -> bool:
        deadline = time.monotonic() + timeout
        while not stop_requested() and time.monotonic() < deadline:
            if self.answered_utime == utime:
                return True
            self.lcm.HandleSubscriptions(10)
        return self.answered_utime == utime

    def _stopped(self, t: float) -> None:
        print(f"drake-sim: stopped at t = {t:.3f} s after {self.commands} commands", flush=True)
