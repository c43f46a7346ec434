"""The shipped quick policy: loads without pickle and still flies to its goals."""
from importlib.resources import files

import numpy as np

from mjswarm_env.evaluation import evaluate
from mjswarm_train.config import EnvSection
from mjswarm_train.export import PolicyController, load_policy

QUICK = files("mjswarm_train").joinpath("policies", "quick")


def test_shipped_quick_policy_reaches_and_holds_random_goals():
    actor, spec = load_policy(QUICK)          # safetensors + JSON only
    assert spec["policy"]["kind"] == "mlp" and spec["env"]["num_drones"] == 1
    config = EnvSection(**{**spec["env"], "episode_steps": 1500}).swarm_config()
    result = evaluate(PolicyController.load(QUICK), config, episodes=8, seed=123,
                      num_worlds=8, progress=False)
    assert result.aggregate["success_rate"] >= 0.75
    assert result.aggregate["final_distance"] < 0.5
    assert np.isfinite(result.aggregate["flight_distance"])
