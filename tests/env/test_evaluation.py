"""The evaluation harness, sweeps, the controller registry and the mjswarm-eval CLI."""
import json

import mujoco
import numpy as np
import pytest

from mjswarm_env import (ObservationLayout, SwarmConfig, SwarmCore, evaluate_cli, evaluation,
                         registry)
from mjswarm_env import crazyflie as cf
from mjswarm_env.config import MetricConfig, NoiseConfig, ObstacleConfig, TimingConfig
from mjswarm_env.evaluation import episode_seed, evaluate
from mjswarm_env.sweeps import sweep, with_parameter


class ConstantHover:
    """Every rotor at the hover command: with noise off a drone stays where it is."""

    def __init__(self):
        self.resets = []

    def reset(self, num_worlds, num_drones):
        self.resets.append((num_worlds, num_drones))

    def __call__(self, obs, state):
        assert obs.shape[:2] == state.position.shape[:2]
        return np.full(obs.shape[:2] + (4,), cf.HOVER_COMMAND)


def quiet_config(n, steps, density=0.0, grace=0.0):
    """No noise, so ConstantHover holds every drone still."""
    return SwarmConfig(num_drones=n, obstacles=ObstacleConfig(density=density),
                       noise=NoiseConfig(thrust=0.0, sensor=0.0),
                       timing=TimingConfig(episode_steps=steps),
                       metrics=MetricConfig(collision_grace=grace))


class GoalAtSpawn(SwarmCore):
    """A scripted start: goals on the spawns; with ``stack``, drone 1 placed 9 cm above
    drone 0 (centres within the 0.1 m collision range, discs not touching)."""
    stack = False

    def reset(self, seed=None, worlds=None):
        obs = super().reset(seed, worlds)
        for b in range(self.num_worlds):
            qpos = self.datas[b].qpos[self.index.drone_qpos].reshape(-1, 7)
            if self.stack:
                qpos[1, :3] = qpos[0, :3] + [0.0, 0.0, 0.09]
            mujoco.mj_forward(self.models[b], self.datas[b])
            self.arrays["goal"][b] = qpos[:, :3]
            self.arrays["last_pos"][b] = qpos[:, :3]
        return obs


@pytest.fixture
def scripted(monkeypatch):
    def use(stack):
        cls = type("Scripted", (GoalAtSpawn,), {"stack": stack})
        monkeypatch.setattr(evaluation, "SwarmCore", cls)
    return use


def test_hovering_drones_match_hand_computed_metrics():
    """Drones that stay put: final distance = |spawn - goal| of the episode's own reset."""
    config = quiet_config(3, 60)
    result = evaluate(ConstantHover(), config, 3, seed=7, num_worlds=2, progress=False)
    for ep in result.episodes:
        core = SwarmCore(config)
        core.reset(seed=ep.seed)
        spawn = core.world_state().position[0]
        dist = np.linalg.norm(spawn - core.arrays["goal"][0], axis=-1)
        np.testing.assert_allclose(ep.metrics["final_distance"], dist, atol=1e-3)
        np.testing.assert_allclose(ep.metrics["flight_distance"], 0.0, atol=1e-3)
        np.testing.assert_array_equal(ep.metrics["reached"], dist < core.arrays["goal_radius"][0])
        assert not ep.metrics["collided"].any()
        np.testing.assert_array_equal(ep.metrics["success"], ep.metrics["reached"])
        assert (ep.steps, ep.unstable, ep.scenario) == (60, False, core.scenario(0))
    agg = result.aggregate
    assert agg["success_rate"] == pytest.approx(result.per_drone("success").mean())
    assert agg["final_distance"] == pytest.approx(result.per_drone("final_distance").mean())
    assert agg["collision_rate"] == 0.0 and agg["episodes"] == 3


def test_a_drone_at_its_goal_succeeds(scripted):
    scripted(stack=False)
    result = evaluate(ConstantHover(), quiet_config(1, 40), 2, seed=0, progress=False)
    for ep in result.episodes:
        assert ep.metrics["reached"].all() and ep.metrics["success"].all()
        assert not ep.metrics["collided"].any()
        assert ep.metrics["final_distance"][0] < 1e-3
        assert ep.metrics["flight_distance"][0] < 1e-3
    assert result.aggregate["success_rate"] == 1.0


def test_two_drones_forced_together_collide_once_and_fail(scripted):
    scripted(stack=True)
    result = evaluate(ConstantHover(), quiet_config(2, 40), 1, seed=3, progress=False,
                      record=1)
    m = result.episodes[0].metrics
    np.testing.assert_array_equal(m["collided_drone"], [True, True])
    np.testing.assert_array_equal(m["collided_obstacle"], [False, False])
    np.testing.assert_array_equal(m["reached"], [True, True])
    np.testing.assert_array_equal(m["success"], [False, False])
    onsets = result.trajectories[0].collision_onsets("drone")
    np.testing.assert_array_equal(onsets.sum(axis=0), [1, 1])   # one collision, held
    assert onsets[1].all()                                     # from the first step
    agg = result.aggregate
    assert (agg["collision_rate"], agg["drone_collision_rate"],
            agg["obstacle_collision_rate"], agg["success_rate"]) == (1.0, 1.0, 0.0, 0.0)


def test_collisions_in_the_grace_period_do_not_count(scripted):
    scripted(stack=True)
    result = evaluate(ConstantHover(), quiet_config(2, 40, grace=1.5), 1, seed=3,
                      progress=False)
    assert result.episodes[0].metrics["success"].all()


def test_deterministic_and_independent_of_num_worlds():
    config = SwarmConfig.from_kwargs(num_drones=3, episode_steps=25, obstacle_density=0.3)

    def run(b, seed=5):
        c = registry.make_controller("hover", config)
        return evaluate(c, config, 5, seed, num_worlds=b, progress=False)

    ref = run(1)
    for other in (run(1), run(2), run(5), run(8)):
        assert [e.seed for e in other.episodes] == [e.seed for e in ref.episodes]
        assert [e.scenario for e in other.episodes] == [e.scenario for e in ref.episodes]
        for a, b in zip(ref.episodes, other.episodes):
            for k in a.metrics:
                np.testing.assert_array_equal(a.metrics[k], b.metrics[k])
    assert run(5).num_worlds == 5 and run(8).num_worlds == 5
    diff = run(2, seed=6)
    assert not np.array_equal(diff.per_drone("final_distance"), ref.per_drone("final_distance"))
    assert ref.episodes[0].seed == episode_seed(5, 0) != episode_seed(5, 1)


def test_controller_reset_per_batch_and_timings():
    config = quiet_config(2, 10)
    ctrl = ConstantHover()
    result = evaluate(ctrl, config, 5, seed=0, num_worlds=2, progress=False)
    assert ctrl.resets == [(2, 2)] * 3
    assert result.inference_ms.shape == (30,) and (result.inference_ms > 0).all()
    agg = result.aggregate
    assert 0 < agg["inference_ms_median"] <= agg["inference_ms_p95"]


def test_result_json_and_validation(tmp_path):
    config = quiet_config(2, 10)
    result = evaluate(ConstantHover(), config, 2, seed=1, progress=False, name="const")
    data = json.loads(result.save_json(tmp_path / "r.json").read_text())
    assert data["controller"] == "const" and len(data["episodes"]) == 2
    assert data["config"]["num_drones"] == 2
    assert data["aggregate"]["success_rate"] == result.aggregate["success_rate"]
    assert "| const |" in result.table()
    for kwargs, match in ((dict(episodes=0), "episodes"), (dict(num_worlds=0), "num_worlds"),
                          (dict(seed=-1), "seed"), (dict(record=[5]), "record")):
        args = dict(episodes=2, seed=0) | kwargs
        with pytest.raises(ValueError, match=match):
            evaluate(ConstantHover(), config, args.pop("episodes"), args.pop("seed"),
                     progress=False, **args)


def test_progress_fallback_without_tqdm(monkeypatch, capsys):
    import builtins
    real_import = builtins.__import__

    def no_tqdm(name, *args, **kwargs):
        if name.startswith("tqdm"):
            raise ImportError("no tqdm")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_tqdm)
    evaluate(ConstantHover(), quiet_config(1, 5), 2, seed=0, progress=True, name="c")
    assert "c: 2/2 episodes" in capsys.readouterr().err


def test_sweep_over_a_parameter(tmp_path):
    base = quiet_config(1, 10)
    res = sweep(lambda c: registry.make_controller("hover", c), base, "num_drones", [1, 2],
                episodes=1, seed=0, progress=False, name="hover")
    assert [r.config.num_drones for r in res.results] == [1, 2]
    assert res.table().count("\n") == 3 and "| num_drones |" in res.table()
    data = json.loads(res.save_json(tmp_path / "s.json").read_text())
    assert [row["value"] for row in data["rows"]] == [1, 2]
    assert with_parameter(base, "num_neighbors", 4).observation.num_neighbors == 4
    assert with_parameter(base, "obstacle_size", 0.85).obstacles.radius == 0.425
    assert with_parameter(base, "obstacle_density", 0.8).obstacles.count == 51
    with pytest.raises(ValueError, match="sweep parameter 'speed'"):
        with_parameter(base, "speed", 1)
    with pytest.raises(ValueError, match="an integer"):
        with_parameter(base, "num_neighbors", 2.5)
    with pytest.raises(ValueError, match="values is empty"):
        sweep(ConstantHover, base, "num_drones", [], episodes=1, seed=0)


def test_registry_hooks():
    config = quiet_config(2, 5)
    assert "hover" in registry.controller_names()
    registry.register_controller("test_const", lambda c, layout: ConstantHover(), replace=True)
    assert isinstance(registry.make_controller("test_const", config), ConstantHover)
    with pytest.raises(ValueError, match="already registered"):
        registry.register_controller("hover", lambda c, layout: ConstantHover())
    with pytest.raises(ValueError, match="unknown; allowed: .*hover"):
        registry.make_controller("nope", config)
    via_path = registry.make_controller("mjswarm_env.registry:hover_factory", config)
    assert type(via_path).__name__ == "HoverController"


class FakePolicy(ConstantHover):
    """Stands in for the trainer's PolicyController: ``load(path)`` with a layout."""

    def __init__(self, layout):
        super().__init__()
        self.layout = layout

    @classmethod
    def load(cls, path):
        return cls(ObservationLayout(3 if "k3" in str(path) else 2))


def test_policy_loader_hook(monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(registry, "POLICY_LOADER", f"{__name__}:FakePolicy.load")
    config = quiet_config(2, 5)
    assert isinstance(registry.load_policy("p", config), FakePolicy)
    with pytest.raises(ValueError, match="reads 46 observation values"):
        registry.load_policy("p_k3", config)
    evaluate_cli.main(["--policy", "p", "--num-drones", "2", "--episode-steps", "5",
                       "--episodes", "1", "--out", str(tmp_path), "--no-progress"])
    assert "| policy p |" in capsys.readouterr().out


def test_cli_end_to_end(tmp_path, capsys):
    out = tmp_path / "eval"
    assert evaluate_cli.main(["--num-drones", "2", "--episode-steps", "30", "--episodes", "2",
                              "--num-worlds", "2", "--out", str(out), "--no-progress",
                              "--video", "--plot", "--camera", "top"]) == 0
    printed = capsys.readouterr().out
    assert "| controller | success | collision |" in printed and "| hover |" in printed
    data = json.loads((out / "results.json").read_text())
    assert data["controller"] == "hover" and len(data["episodes"]) == 2
    assert (out / "trajectory.png").stat().st_size > 1000
    assert (out / "episode0.gif").stat().st_size > 1000


def test_cli_sweep_and_errors(tmp_path, capsys, monkeypatch):
    out = tmp_path / "sw"
    evaluate_cli.main(["--sweep", "obstacle_density", "--values", "0,0.5", "--num-drones", "1",
                       "--episode-steps", "10", "--episodes", "1", "--out", str(out),
                       "--no-progress"])
    assert "| obstacle_density |" in capsys.readouterr().out
    assert (out / "sweep_obstacle_density.png").stat().st_size > 1000
    assert len(json.loads((out / "sweep_obstacle_density.json").read_text())["rows"]) == 2
    monkeypatch.setattr(registry, "POLICY_LOADER", "mjswarm_train_absent:load_controller")
    for argv, message in ((["--controller", "nope"], "controller 'nope' is unknown"),
                          (["--policy", "p.zip"], "needs the trainer"),
                          (["--obstacle-density", "2"], "obstacles.density = 2.0"),
                          (["--values", "1,2"], "--values needs --sweep")):
        with pytest.raises(SystemExit) as exit_info:
            evaluate_cli.main(argv + ["--out", str(out), "--no-progress"])
        assert exit_info.value.code == 2
        assert message in capsys.readouterr().err
