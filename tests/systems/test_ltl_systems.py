"""LabelingSystem, LtlProgressionSystem and TlMdpReward on real Drake diagrams."""

from __future__ import annotations

import random

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.geometry import Box, Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.plant import (
    AddMultibodyPlantSceneGraph,
    ContactModel,
    ContactResults,
    CoulombFriction,
)
from pydrake.multibody.tree import SpatialInertia, UnitInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from dart_drake.ltl import FALSE, TRUE, Vocabulary, instruction_formulas, parse, progress
from dart_drake.systems.ltl_systems import (
    LabelingSystem,
    LtlEvent,
    LtlProgressionSystem,
    TlMdpReward,
    add_ltl_pipeline,
)

PERIOD = 0.05
TOILET = parse("F (toilet_approached & F (lid_grasped & F lid_opened))")


class BallTableTask:
    """Tiny test task: a free ball above a welded table box."""

    def __init__(self, plant, ball, table) -> None:
        self.plant = plant
        self.propositions = frozenset({"ball_high", "ball_left", "ball_touching"})
        self._ball, self._table = ball, table

    def true_propositions(self, plant_context, contact_results) -> frozenset[str]:
        p = self.plant.EvalBodyPoseInWorld(plant_context, self._ball).translation()
        out = set()
        if p[2] > 0.5:
            out.add("ball_high")
        if p[0] < 0.0:
            out.add("ball_left")
        pair = {self._ball.index(), self._table.index()}
        for i in range(contact_results.num_point_pair_contacts()):
            info = contact_results.point_pair_contact_info(i)
            if {info.bodyA_index(), info.bodyB_index()} == pair:
                out.add("ball_touching")
        return frozenset(out)


def build_ball_plant(builder: DiagramBuilder, time_step: float = 0.002):
    plant, _ = AddMultibodyPlantSceneGraph(builder, time_step)
    plant.set_contact_model(ContactModel.kPoint)
    ball = plant.AddRigidBody(
        "ball", SpatialInertia(0.1, np.zeros(3), UnitInertia.SolidSphere(0.05)))
    friction = CoulombFriction(0.5, 0.5)
    plant.RegisterCollisionGeometry(ball, RigidTransform(), Sphere(0.05), "ball", friction)
    table = plant.AddRigidBody(
        "table", SpatialInertia(1.0, np.zeros(3), UnitInertia.SolidBox(1, 1, 0.1)))
    plant.WeldFrames(plant.world_frame(), table.body_frame(), RigidTransform([0, 0, -0.05]))
    plant.RegisterCollisionGeometry(table, RigidTransform(), Box(1, 1, 0.1), "table", friction)
    plant.Finalize()
    return plant, ball, table


def ball_state(plant, xyz) -> np.ndarray:
    x = np.zeros(plant.num_multibody_states())
    x[:4] = [1, 0, 0, 0]   # free-body quaternion
    x[4:7] = xyz
    return x


@pytest.fixture
def labeling():
    builder = DiagramBuilder()
    plant, ball, table = build_ball_plant(builder)
    return plant, LabelingSystem(BallTableTask(plant, ball, table))


def test_labeling_ports_and_fixed_inputs(labeling) -> None:
    plant, system = labeling
    assert system.GetInputPort("plant_state").size() == plant.num_multibody_states() == 13
    ctx = system.CreateDefaultContext()
    system.GetInputPort("contact_results").FixValue(ctx, ContactResults())
    port = system.GetInputPort("plant_state")
    out = system.GetOutputPort("propositions")
    port.FixValue(ctx, ball_state(plant, [-0.3, 0, 1.0]))
    assert out.Eval(ctx) == frozenset({"ball_high", "ball_left"})
    port.FixValue(ctx, ball_state(plant, [0.3, 0, 0.2]))   # the cache must follow the input
    assert out.Eval(ctx) == frozenset()
    port.FixValue(ctx, ball_state(plant, [0.3, 0, 0.7]))
    assert out.Eval(ctx) == frozenset({"ball_high"})


def test_labeling_scratch_is_per_context(labeling) -> None:
    plant, system = labeling
    c1, c2 = system.CreateDefaultContext(), system.CreateDefaultContext()
    for c in (c1, c2):
        system.GetInputPort("contact_results").FixValue(c, ContactResults())
    system.GetInputPort("plant_state").FixValue(c1, ball_state(plant, [-1, 0, 1]))
    system.GetInputPort("plant_state").FixValue(c2, ball_state(plant, [1, 0, 0]))
    out = system.GetOutputPort("propositions")
    # Interleaved evaluations must not leak state between contexts.
    assert out.Eval(c1) == {"ball_high", "ball_left"}
    assert out.Eval(c2) == frozenset()
    assert out.Eval(c1) == {"ball_high", "ball_left"}
    c3 = c1.Clone()
    system.GetInputPort("plant_state").FixValue(c3, ball_state(plant, [1, 0, 1]))
    assert out.Eval(c3) == {"ball_high"} and out.Eval(c1) == {"ball_high", "ball_left"}
    # Re-fixing contact_results recomputes the output from c1's (still valid)
    # scratch cache entry: it must not have been shared with the clone.
    system.GetInputPort("contact_results").FixValue(c1, ContactResults())
    assert out.Eval(c1) == {"ball_high", "ball_left"}


def test_labeling_rejects_unknown_propositions(labeling) -> None:
    plant, system = labeling

    class BadTask(BallTableTask):
        def true_propositions(self, plant_context, contact_results):
            return frozenset({"not_declared"})

    bad = LabelingSystem(BadTask(plant, plant.GetBodyByName("ball"), plant.GetBodyByName("table")))
    ctx = bad.CreateDefaultContext()
    bad.GetInputPort("contact_results").FixValue(ctx, ContactResults())
    bad.GetInputPort("plant_state").FixValue(ctx, ball_state(plant, [0, 0, 1]))
    with pytest.raises(ValueError, match="not_declared"):
        bad.GetOutputPort("propositions").Eval(ctx)
    with pytest.raises(TypeError, match="plant"):
        LabelingSystem(object())


def _toilet_diagram(formula, r_phi: float = 10.0, r_env: float = 0.25):
    vocab = Vocabulary.from_formulas([formula])
    builder = DiagramBuilder()
    prog = builder.AddNamedSystem("progression", LtlProgressionSystem(formula, PERIOD, vocab, 16))
    reward = builder.AddNamedSystem("reward", TlMdpReward(r_phi))
    env = builder.AddNamedSystem("r_env", ConstantVectorSource([r_env]))
    builder.Connect(prog.GetOutputPort("event"), reward.GetInputPort("event"))
    builder.Connect(env.get_output_port(), reward.GetInputPort("r_env"))
    builder.ExportInput(prog.GetInputPort("propositions"), "propositions")
    builder.ExportOutput(reward.GetOutputPort("reward"), "reward")
    diagram = builder.Build()
    return diagram, prog, vocab


def _run(diagram, prog, labels):
    """Fix σ_k, AdvanceTo(t_{k+1}); record (formula, event, reward, done) after each step."""
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    sim.Initialize()
    rows = []
    for k, sigma in enumerate(labels):
        diagram.GetInputPort("propositions").FixValue(ctx, AbstractValue.Make(frozenset(sigma)))
        sim.AdvanceTo((k + 1) * PERIOD)
        pctx = prog.GetMyContextFromRoot(ctx)
        rows.append((prog.get_formula(ctx), int(prog.GetOutputPort("event").Eval(pctx)[0]),
                     float(diagram.GetOutputPort("reward").Eval(ctx)[0]),
                     float(prog.GetOutputPort("done").Eval(pctx)[0])))
    return sim, rows


def test_toilet_example_formula_and_reward() -> None:
    diagram, prog, vocab = _toilet_diagram(TOILET)
    labels = [set(), {"toilet_approached"}, set(), {"lid_grasped"}, {"lid_opened"}, set(), set()]
    sim, rows = _run(diagram, prog, labels)
    formulas = [r[0] for r in rows]
    assert formulas == [
        TOILET,
        parse("F (lid_grasped & F lid_opened)"),
        parse("F (lid_grasped & F lid_opened)"),
        parse("F lid_opened"),
        TRUE, TRUE, TRUE,
    ]
    assert [r[1] for r in rows] == [0, 0, 0, 0, LtlEvent.SATISFIED, 0, 0]
    assert [r[2] for r in rows] == [0.25, 0.25, 0.25, 0.25, 10.25, 0.25, 0.25]
    assert [r[3] for r in rows] == [0, 0, 0, 0, 1, 1, 1]
    # Tokens follow the remaining formula.
    pctx = prog.GetMyContextFromRoot(sim.get_context())
    ids = prog.GetOutputPort("tokens").Eval(pctx)
    assert ids.shape == (16,) and vocab.decode(ids.astype(int)) == ["true"]


def test_violation_penalised_once_and_absorbing() -> None:
    diagram, prog, _ = _toilet_diagram(parse("!arm_contact U lid_opened"), r_phi=3.0, r_env=1.0)
    _, rows = _run(diagram, prog, [set(), {"arm_contact"}, {"lid_opened"}, set()])
    assert [r[0] for r in rows] == [parse("!arm_contact U lid_opened"), FALSE, FALSE, FALSE]
    assert [r[2] for r in rows] == [1.0, -2.0, 1.0, 1.0]


def test_rewards_match_tl_mdp_definition_on_random_words() -> None:
    # The reference is Eq. 4 written out with `progress`: this checks the systems'
    # event/reward wiring and timing, both signs included, not progression itself.
    rng = random.Random(3)
    props = ["toilet_approached", "lid_grasped", "lid_opened", "arm_contact", "hand_released"]
    formulas = (instruction_formulas("toilet", "complex")[:3]
                + instruction_formulas("toilet", "heterogeneous")[:3])
    outcomes = set()
    for formula in formulas:
        diagram, prog, _ = _toilet_diagram(formula, r_phi=2.0, r_env=0.0)
        labels = [{p for p in props if rng.random() < 0.35} for _ in range(12)]
        _, rows = _run(diagram, prog, labels)
        # Eq. 4 step by step: R(s_k, φ_k) uses prog(L(s_k), φ_k); terminal φ ends the bonus.
        phi, expected = formula, []
        for sigma in labels:
            nxt = progress(phi, frozenset(sigma))
            terminal_before = phi in (TRUE, FALSE)
            expected.append(0.0 if terminal_before else 2.0 * (nxt == TRUE) - 2.0 * (nxt == FALSE))
            phi = nxt
        got = [r[2] for r in rows]
        assert got == expected
        assert sum(1 for x in got if x != 0.0) <= 1  # the system pays at most once
        outcomes |= {x for x in got if x != 0.0}
    assert outcomes == {2.0, -2.0}  # both the satisfaction and the violation path ran


def test_set_instruction_resets_context() -> None:
    diagram, prog, _ = _toilet_diagram(TOILET)
    sim, rows = _run(diagram, prog, [{"toilet_approached", "lid_grasped", "lid_opened"}])
    assert rows[-1][0] == TRUE and rows[-1][1] == LtlEvent.SATISFIED
    ctx = sim.get_mutable_context()
    prog.set_instruction(ctx, "F lid_opened")                        # root context
    pctx = prog.GetMyContextFromRoot(ctx)
    assert prog.get_formula(ctx) == parse("F lid_opened")
    assert prog.GetOutputPort("event").Eval(pctx)[0] == 0
    assert prog.GetOutputPort("done").Eval(pctx)[0] == 0
    prog.set_instruction(prog.GetMyMutableContextFromRoot(ctx), TOILET)  # own context
    assert prog.get_formula(ctx) == TOILET
    with pytest.raises(ValueError, match="max_len"):
        prog.set_instruction(ctx, " & ".join(f"F lid_opened{i}" for i in range(6)))
    # A fresh default context starts from the constructor's instruction.
    assert prog.get_formula(prog.CreateDefaultContext()) == TOILET


def test_constructor_and_reward_validation() -> None:
    vocab = Vocabulary.from_formulas([TOILET])
    with pytest.raises(ValueError, match="period"):
        LtlProgressionSystem(TOILET, 0.0, vocab, 16)
    with pytest.raises(ValueError, match="max_len"):
        LtlProgressionSystem(TOILET, PERIOD, vocab, 4)
    # The check covers the closure, not only the instruction (11 vs 19 tokens).
    retry = parse("F (a & X (!c U (g & F s)))")
    with pytest.raises(ValueError, match="max_len=12"):
        LtlProgressionSystem(retry, PERIOD, vocab, 12)
    LtlProgressionSystem(retry, PERIOD, vocab, 19)
    with pytest.raises(ValueError, match="r_phi"):
        TlMdpReward(-1.0)
    reward = TlMdpReward(1.0)
    ctx = reward.CreateDefaultContext()
    reward.GetInputPort("r_env").FixValue(ctx, [0.5])
    for code, expected in ((0, 0.5), (1, 1.5), (2, -0.5)):
        reward.GetInputPort("event").FixValue(ctx, [code])
        assert reward.GetOutputPort("reward").Eval(ctx)[0] == expected
    reward.GetInputPort("event").FixValue(ctx, [3])
    with pytest.raises(ValueError, match="event"):
        reward.GetOutputPort("reward").Eval(ctx)


def test_falling_ball_pipeline_with_real_contacts() -> None:
    builder = DiagramBuilder()
    plant, ball, table = build_ball_plant(builder)
    task = BallTableTask(plant, ball, table)
    formula = parse("F (ball_high & F ball_touching)")
    labeling, prog, reward = add_ltl_pipeline(
        builder, task, formula, period=PERIOD, vocabulary=Vocabulary.from_formulas([formula]),
        max_len=8, r_phi=1.0)
    builder.Connect(plant.get_state_output_port(), labeling.GetInputPort("plant_state"))
    builder.Connect(plant.get_contact_results_output_port(),
                    labeling.GetInputPort("contact_results"))
    env = builder.AddSystem(ConstantVectorSource([0.0]))
    builder.Connect(env.get_output_port(), reward.GetInputPort("r_env"))
    diagram = builder.Build()
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    plant.SetFreeBodyPose(plant.GetMyMutableContextFromRoot(ctx), ball,
                          RigidTransform([0.1, 0, 0.7]))
    sim.Initialize()
    rewards, labels = [], []
    for k in range(30):
        sim.AdvanceTo((k + 1) * PERIOD)
        rewards.append(reward.get_output_port().Eval(reward.GetMyContextFromRoot(ctx))[0])
        labels.append(labeling.get_output_port().Eval(labeling.GetMyContextFromRoot(ctx)))
    assert labels[0] == {"ball_high"}
    assert "ball_touching" in labels[-1] and "ball_high" not in labels[-1]
    assert prog.get_formula(ctx) == TRUE
    assert rewards.count(1.0) == 1 and rewards.count(0.0) == 29
    # The ball has indeed come down in the plant (the last label says it touches).
    z = plant.EvalBodyPoseInWorld(plant.GetMyContextFromRoot(ctx), ball).translation()[2]
    assert z < 0.06


def test_labeling_on_the_toilet_station_matches_the_task() -> None:
    from dart_drake.models.objects.registry import list_instances
    from dart_drake.systems.scenario import Scenario
    from dart_drake.systems.station import build_station
    from dart_drake.tasks.toilet import ToiletTask

    station = build_station(Scenario(object_instance=list_instances("toilet", "seen")[0]))
    plant, robot = station.plant, station.robot
    task = ToiletTask(plant, station.obj, robot.palm_body, robot.hand.finger_bodies,
                      robot.arm_bodies)
    builder = DiagramBuilder()
    st = builder.AddNamedSystem("station", station.diagram)
    labeling = builder.AddNamedSystem("labeling", LabelingSystem(task))
    builder.Connect(st.GetOutputPort("plant_state"), labeling.GetInputPort("plant_state"))
    builder.Connect(st.GetOutputPort("contact_results"),
                    labeling.GetInputPort("contact_results"))
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    plant_ctx = plant.GetMyMutableContextFromRoot(ctx)
    out = labeling.GetOutputPort("propositions")
    lab_ctx = labeling.GetMyContextFromRoot(ctx)

    def direct() -> frozenset[str]:
        contacts = plant.get_contact_results_output_port().Eval(plant_ctx)
        return task.true_propositions(plant_ctx, contacts)

    assert "lid_opened" not in out.Eval(lab_ctx)
    assert out.Eval(lab_ctx) == direct()
    station.obj.joint.set_angle(plant_ctx, station.obj.q_goal)   # lid fully open
    assert "lid_opened" in out.Eval(lab_ctx) and out.Eval(lab_ctx) == direct()
    rng = np.random.default_rng(0)
    q0 = plant.GetPositions(plant_ctx)
    for _ in range(3):
        plant.SetPositions(plant_ctx, q0 + rng.normal(0.0, 0.05, q0.size))
        assert out.Eval(lab_ctx) == direct()
