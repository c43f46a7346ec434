"""Config tree, presets, overrides and the CLI's argument handling."""
from __future__ import annotations

import pytest
import yaml

from mjswarm_train import cli
from mjswarm_train.config import TrainConfig
from mjswarm_train.presets import PRESETS, apply_overrides, dump, load_mapping, resolve

from .conftest import tiny_dict


@pytest.mark.parametrize("name", PRESETS)
def test_presets_resolve_and_round_trip(name):
    config = resolve(preset=name)
    assert config.name == name
    again = TrainConfig.from_dict(yaml.safe_load(dump(config)))
    assert again == config


def test_paper_preset_has_the_papers_ppo_settings():
    p = resolve(preset="paper")
    assert (p.ppo.learning_rate, p.ppo.gamma, p.ppo.gae_lambda, p.ppo.clip_range) == \
        (1e-4, 0.99, 1.0, 0.1)
    assert (p.policy.hidden, p.policy.heads, p.ppo.n_steps, p.ppo.batch_size) == \
        (256, 4, 128, 1024)
    assert p.curriculum.ramp_steps == 300_000_000


def test_deploy_preset_is_the_onboard_size():
    d = resolve(preset="deploy")
    assert 10 <= d.policy.hidden <= 16 and d.policy.heads == 1


def test_overrides_apply_in_order_and_parse_yaml():
    config = resolve(preset="quick", overrides=[
        "policy.hidden=32", "policy.head_layers=[16, 16]", "run.total_timesteps=2e5",
        "env.reward_weights.distance=2.0", "policy.hidden=48", "name=mine"])
    assert config.policy.hidden == 48
    assert config.policy.head_layers == (16, 16)
    assert config.run.total_timesteps == 200_000
    assert config.env.reward_weights == {"distance": 2.0}
    assert config.env.swarm_config().reward.weights["distance"] == 2.0
    assert config.name == "mine"


@pytest.mark.parametrize("override, words", [
    ("policy.hiden=3", ["policy.hiden", "allowed", "hidden"]),
    ("polcy.hidden=3", ["polcy", "section"]),
    ("policy.activation=sigmoid", ["policy.activation", "sigmoid", "tanh"]),
    ("ppo.gamma=1.5", ["ppo.gamma", "1.5", "[0.0, 1.0]"]),
    ("policy.heads=5", ["policy.heads", "divisor"]),
    ("env.num_drones=0", ["num_drones", "0"]),
    ("env.reward_weights.speed=1", ["speed", "term names"]),
    ("vec_env.backend=gym", ["vec_env.backend", "direct"]),
    ("ppo.batch_size=100000000", ["ppo.batch_size", "rollout"]),
    ("noequals", ["section.key=value"]),
])
def test_bad_overrides_name_field_and_allowed(override, words):
    with pytest.raises(ValueError) as err:     # paper: the attention model (heads checked)
        resolve(preset="paper", overrides=[override])
    for w in words:
        assert w in str(err.value)


def test_supersuit_backend_refuses_replay():
    with pytest.raises(ValueError, match="replay.mode"):
        TrainConfig.from_dict(tiny_dict(vec_env={"backend": "supersuit"},
                                        replay={"mode": "auto"}))


def test_config_file_and_unknown_section(tmp_path):
    f = tmp_path / "c.yaml"
    f.write_text(yaml.safe_dump(tiny_dict()))
    assert resolve(path=f).name == "tiny"
    f.write_text("nonsense: {a: 1}\n")
    with pytest.raises(ValueError, match="unknown config section"):
        resolve(path=f)
    with pytest.raises(ValueError, match="does not exist"):
        load_mapping(path=tmp_path / "missing.yaml")


def test_apply_overrides_does_not_mutate_input():
    data = tiny_dict()
    apply_overrides(data, ["policy.hidden=4"])
    assert data["policy"]["hidden"] == 8


def test_cli_help_lists_presets_and_sections(capsys):
    with pytest.raises(SystemExit) as exit_:
        cli.main(["--help"])
    assert exit_.value.code == 0
    out = capsys.readouterr().out
    for word in ("quick", "cpu", "paper", "deploy", "--resume", "replay", "curriculum",
                 "tensorboard"):
        assert word in out


def test_cli_print_config_and_errors(capsys):
    assert cli.main(["--preset", "cpu", "--print-config", "policy.hidden=24"]) == 0
    printed = yaml.safe_load(capsys.readouterr().out)
    assert printed["policy"]["hidden"] == 24 and printed["name"] == "cpu"
    assert cli.main(["--preset", "cpu", "--print-config", "policy.hidden=-1"]) == 2
    assert "policy.hidden" in capsys.readouterr().err
    assert cli.main(["--show-preset", "quick"]) == 0
    assert "num_drones: 1" in capsys.readouterr().out


def test_cli_resume_needs_a_run_dir(tmp_path, capsys):
    assert cli.main(["--resume", str(tmp_path)]) == 2
    assert "not a run directory" in capsys.readouterr().err


def test_obstacle_randomisation_reaches_the_env_for_training_only():
    from mjswarm_train.presets import resolve
    cfg = resolve(preset="cpu", overrides=["env.obstacle_density_range=[0.1, 0.4]",
                                           "env.obstacle_size_range=[0.4, 0.8]"])
    obstacles = cfg.env.swarm_config().obstacles
    assert obstacles.density_range == (0.1, 0.4) and obstacles.size_range == (0.4, 0.8)
    assert cfg.eval_swarm_config().obstacles.density_range is None
    with pytest.raises(ValueError, match="density_range"):
        resolve(preset="cpu", overrides=["env.obstacle_density_range=[0.5, 0.1]"])
