"""The trainer's typed configuration tree (one YAML preset = one ``TrainConfig``).

Every node is a frozen, keyword-only dataclass validated on construction: a bad value raises
``ValueError`` naming the field, the value and what is allowed. ``TrainConfig.from_dict``
rejects unknown keys (with the list of known ones), so a typo in a preset or a ``key=value``
override never passes silently. ``to_dict`` gives plain YAML/JSON data back.

Units: every "steps" count below is in *drone-steps* (SB3 timesteps: one slot of the VecEnv
is one drone of one world, so one control step of B worlds x N drones is B*N timesteps),
except ``PPOConfig.n_steps`` (control steps per slot per rollout, SB3's meaning) and the
replay parameters, which are in seconds of simulated time.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

from mjswarm_env import SwarmConfig
from mjswarm_env.config import DEFAULT_REWARD_WEIGHTS, ObservationConfig, RewardConfig
from mjswarm_env.validation import choice as _choice
from mjswarm_env.validation import fail as _fail
from mjswarm_env.validation import number as _number

ACTIVATIONS = ("tanh", "relu", "elu", "gelu", "silu")
POLICY_KINDS = ("attention", "mlp")
BACKENDS = ("direct", "supersuit")
REPLAY_MODES = ("auto", "always", "off")


def _as_int(value: Any) -> Any:
    """YAML reads ``3e8`` as a float; accept integral floats for step counts."""
    if isinstance(value, float) and value.is_integer():
        return int(value)
    return value


@dataclass(frozen=True, kw_only=True)
class EnvSection:
    """The environment to train in; mapped onto ``mjswarm_env.SwarmConfig``.

    ``reward_weights`` overrides the paper's weights by term name (the rest keep their
    default); ``shaping_scale`` multiplies the shaped terms (the paper: 0.005).
    ``observation``: further ``mjswarm_env.config.ObservationConfig`` fields (e.g. the
    ablations ``neighbor_obs``, ``neighbor_range``, ``obstacle_obs``, ``num_obstacles``),
    validated by the env. ``obstacle_density_range`` / ``obstacle_size_range``: draw each
    training episode's density / diameter uniformly from ``[low, high]`` (the curriculum's
    optional randomisation); evaluation uses the fixed ``obstacle_density`` / ``_size``.
    """
    num_drones: int = 8
    num_neighbors: int = 2
    obstacle_density: float = 0.2
    obstacle_size: float = 0.6
    scenario: str = "mix"
    thrust_noise: float = 1.0
    sensor_noise: float = 1.0
    episode_steps: int = 1500
    reward_weights: Mapping[str, float] = field(default_factory=dict)
    shaping_scale: float = 0.005
    observation: Mapping[str, Any] = field(default_factory=dict)
    obstacle_density_range: Sequence[float] | None = None
    obstacle_size_range: Sequence[float] | None = None

    def __post_init__(self) -> None:
        for name in ("obstacle_density_range", "obstacle_size_range"):
            value = getattr(self, name)
            if isinstance(value, (list, tuple)):
                object.__setattr__(self, name, tuple(value))
        if not isinstance(self.observation, Mapping):
            _fail("env", "observation", self.observation,
                  "a mapping of mjswarm_env ObservationConfig fields")
        object.__setattr__(self, "observation", dict(self.observation))
        if not isinstance(self.reward_weights, Mapping):
            _fail("env", "reward_weights", self.reward_weights,
                  f"a mapping from term name ({list(DEFAULT_REWARD_WEIGHTS)}) to weight")
        object.__setattr__(self, "reward_weights", dict(self.reward_weights))
        object.__setattr__(self, "episode_steps", _as_int(self.episode_steps))
        try:
            self.swarm_config()
        except ValueError as err:   # re-raise naming the trainer's key
            raise ValueError(f"env: {err}") from None

    def swarm_config(self) -> SwarmConfig:
        """The env's own config tree (validated by the env)."""
        base = SwarmConfig.from_kwargs(
            num_drones=self.num_drones, num_neighbors=self.num_neighbors,
            obstacle_density=self.obstacle_density, obstacle_size=self.obstacle_size,
            scenario=self.scenario, thrust_noise=self.thrust_noise,
            sensor_noise=self.sensor_noise, episode_steps=self.episode_steps,
            collision_scale=1.0)
        changes: dict[str, Any] = {"reward": RewardConfig(
            weights=dict(self.reward_weights), shaping_scale=self.shaping_scale)}
        if self.obstacle_density_range is not None or self.obstacle_size_range is not None:
            changes["obstacles"] = dataclasses.replace(
                base.obstacles, density_range=self.obstacle_density_range,
                size_range=self.obstacle_size_range)
        if self.observation:
            known = {f.name for f in dataclasses.fields(ObservationConfig)}
            bad = sorted(set(self.observation) - known)
            if bad:
                raise ValueError(f"observation keys {bad} are unknown; allowed: {sorted(known)}")
            changes["observation"] = dataclasses.replace(base.observation, **self.observation)
        return base.replace(**changes)


@dataclass(frozen=True, kw_only=True)
class VecEnvSection:
    """How drones become SB3 VecEnv slots: ``num_worlds`` x ``num_drones`` slots.

    ``direct``: ``SwarmVecEnv`` over one batched ``SwarmCore`` (default: measured faster,
    see the README section). ``supersuit``: PettingZoo env -> SuperSuit
    ``pettingzoo_env_to_vec_env_v1`` + ``concat_vec_envs_v1`` (no collision replay).

    ``normalize_obs``: SB3 ``VecNormalize`` running mean/variance of the observation,
    clipped to +-``clip_obs`` standard deviations; the final statistics are baked into the
    export. ``normalize_reward``: VecNormalize's discounted-return scaling of the reward.
    """
    backend: str = "direct"
    num_worlds: int = 16
    normalize_obs: bool = True
    normalize_reward: bool = False
    clip_obs: float = 10.0

    def __post_init__(self) -> None:
        _choice("vec_env", "backend", self.backend, BACKENDS)
        _number("vec_env", "num_worlds", self.num_worlds, 1, 4096, integer=True)
        for name in ("normalize_obs", "normalize_reward"):
            if not isinstance(getattr(self, name), bool):
                _fail("vec_env", name, getattr(self, name), "true or false")
        _number("vec_env", "clip_obs", self.clip_obs, 0.0, 1e6, lo_open=True)


@dataclass(frozen=True, kw_only=True)
class PolicySection:
    """The actor-critic network (paper section III-C).

    ``kind="attention"``: own / neighbour / obstacle 2-layer MLP encoders of width
    ``hidden``, ``heads``-head self-attention over the neighbour and obstacle tokens
    (residual + LayerNorm), concatenation, then ``head_layers`` MLP to the 4 Gaussian means.
    ``kind="mlp"``: the "no attention" ablation, a plain MLP of ``hidden`` over the whole
    observation (2 layers). ``separate_critic``: the critic has its own encoder of the same
    shape (the paper). ``log_std_init``: the state-independent log standard deviation at the
    start (actions in [-1, 1], see the action mapping).
    """
    kind: str = "attention"
    hidden: int = 64
    heads: int = 4
    activation: str = "tanh"
    head_layers: tuple[int, ...] = (64,)
    separate_critic: bool = True
    log_std_init: float = -0.5
    ortho_init: bool = True

    def __post_init__(self) -> None:
        _choice("policy", "kind", self.kind, POLICY_KINDS)
        _number("policy", "hidden", self.hidden, 1, 4096, integer=True)
        _number("policy", "heads", self.heads, 1, 64, integer=True)
        if self.kind == "attention" and self.hidden % self.heads:
            _fail("policy", "heads", self.heads, f"a divisor of policy.hidden = {self.hidden}")
        _choice("policy", "activation", self.activation, ACTIVATIONS)
        layers = self.head_layers
        if isinstance(layers, list):
            layers = tuple(layers)
            object.__setattr__(self, "head_layers", layers)
        if not isinstance(layers, tuple) or not all(
                isinstance(n, int) and not isinstance(n, bool) and 1 <= n <= 4096
                for n in layers):
            _fail("policy", "head_layers", self.head_layers,
                  "a list of layer widths, each an integer in [1, 4096] (may be empty)")
        if not isinstance(self.separate_critic, bool):
            _fail("policy", "separate_critic", self.separate_critic, "true or false")
        if not isinstance(self.ortho_init, bool):
            _fail("policy", "ortho_init", self.ortho_init, "true or false")
        _number("policy", "log_std_init", self.log_std_init, -10.0, 2.0)


@dataclass(frozen=True, kw_only=True)
class PPOSection:
    """Stable-Baselines3 PPO settings (SB3's names and meanings); ``lr_schedule="linear"``
    decays the learning rate linearly to 0 at ``run.total_timesteps``."""
    learning_rate: float = 3e-4
    lr_schedule: str = "constant"
    n_steps: int = 128            # control steps per slot per rollout
    batch_size: int = 1024        # minibatch size (samples)
    n_epochs: int = 4
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    ent_coef: float = 0.0
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    target_kl: float | None = None

    def __post_init__(self) -> None:
        _number("ppo", "learning_rate", self.learning_rate, 0.0, 1.0, lo_open=True)
        _choice("ppo", "lr_schedule", self.lr_schedule, ("constant", "linear"))
        _number("ppo", "n_steps", self.n_steps, 1, 10**6, integer=True)
        _number("ppo", "batch_size", self.batch_size, 2, 10**8, integer=True)
        _number("ppo", "n_epochs", self.n_epochs, 1, 1000, integer=True)
        _number("ppo", "gamma", self.gamma, 0.0, 1.0)
        _number("ppo", "gae_lambda", self.gae_lambda, 0.0, 1.0)
        _number("ppo", "clip_range", self.clip_range, 0.0, 10.0, lo_open=True)
        _number("ppo", "ent_coef", self.ent_coef, 0.0, 10.0)
        _number("ppo", "vf_coef", self.vf_coef, 0.0, 100.0)
        _number("ppo", "max_grad_norm", self.max_grad_norm, 0.0, 1e6, lo_open=True)
        if self.target_kl is not None:
            _number("ppo", "target_kl", self.target_kl, 0.0, 100.0, lo_open=True)


@dataclass(frozen=True, kw_only=True)
class ReplaySection:
    """Collision replay (paper section III-D; defaults are FACTS.md's values).

    A checkpoint of each world every ``checkpoint_interval`` s, the last ``history`` s kept;
    on a collision after ``min_time`` s the checkpoint ``rewind`` s before it is stored (at
    most one event per ``event_spacing`` s of an episode; replayed episodes are not stored
    again). A new episode is a replay with probability ``replay_prob``; an event is dropped
    after ``max_replays``. ``mode="auto"`` turns the buffer on once the fraction of
    drone-steps on the floor over the last rollout is below ``enable_floor_fraction``.
    """
    mode: str = "auto"
    checkpoint_interval: float = 0.5
    history: float = 3.0
    rewind: float = 1.5
    min_time: float = 1.5
    event_spacing: float = 5.0
    capacity: int = 20
    replay_prob: float = 0.75
    max_replays: int = 10
    enable_floor_fraction: float = 0.05

    def __post_init__(self) -> None:
        _choice("replay", "mode", self.mode, REPLAY_MODES)
        _number("replay", "checkpoint_interval", self.checkpoint_interval, 0.0, 100.0,
                lo_open=True)
        _number("replay", "history", self.history, self.checkpoint_interval, 1000.0)
        _number("replay", "rewind", self.rewind, 0.0, self.history)
        _number("replay", "min_time", self.min_time, 0.0, 1e4)
        _number("replay", "event_spacing", self.event_spacing, 0.0, 1e4)
        _number("replay", "capacity", self.capacity, 1, 10**5, integer=True)
        _number("replay", "replay_prob", self.replay_prob, 0.0, 1.0)
        _number("replay", "max_replays", self.max_replays, 1, 10**6, integer=True)
        _number("replay", "enable_floor_fraction", self.enable_floor_fraction, 0.0, 1.0)


@dataclass(frozen=True, kw_only=True)
class CurriculumSection:
    """Collision-penalty scale: ``start_scale`` at step 0, linear to 1 at ``ramp_steps``
    drone-steps (the paper: 3e8 of 1e9), then 1. ``ramp_steps = 0`` means 1 from the start."""
    start_scale: float = 0.0
    ramp_steps: int = 300_000_000

    def __post_init__(self) -> None:
        object.__setattr__(self, "ramp_steps", _as_int(self.ramp_steps))
        _number("curriculum", "start_scale", self.start_scale, 0.0, 1.0)
        _number("curriculum", "ramp_steps", self.ramp_steps, 0, 10**13, integer=True)


@dataclass(frozen=True, kw_only=True)
class RunSection:
    """Length, seeding, logging, evaluation and checkpoint cadence (drone-steps)."""
    total_timesteps: int = 1_000_000
    seed: int = 0
    threads: int = 2              # torch threads for the PPO update
    rollout_threads: int = 1      # torch threads while collecting (small batches: 1 is best)
    eval_every: int = 500_000     # 0 = only at the end
    eval_episodes: int = 20       # episodes per evaluation (each of num_drones drones)
    eval_episode_steps: int = 0   # control steps of an evaluation episode; 0 = env's
    checkpoint_every: int = 500_000
    keep_checkpoints: int = 3
    progress_bar: bool = True

    def __post_init__(self) -> None:
        for name in ("total_timesteps", "eval_every", "checkpoint_every"):
            object.__setattr__(self, name, _as_int(getattr(self, name)))
        _number("run", "total_timesteps", self.total_timesteps, 1, 10**13, integer=True)
        _number("run", "seed", self.seed, 0, 2**32 - 1, integer=True)
        _number("run", "threads", self.threads, 1, 256, integer=True)
        _number("run", "rollout_threads", self.rollout_threads, 1, 256, integer=True)
        _number("run", "eval_every", self.eval_every, 0, 10**13, integer=True)
        _number("run", "eval_episodes", self.eval_episodes, 1, 10**6, integer=True)
        _number("run", "eval_episode_steps", self.eval_episode_steps, 0, 10**7, integer=True)
        _number("run", "checkpoint_every", self.checkpoint_every, 0, 10**13, integer=True)
        _number("run", "keep_checkpoints", self.keep_checkpoints, 1, 10**4, integer=True)
        if not isinstance(self.progress_bar, bool):
            _fail("run", "progress_bar", self.progress_bar, "true or false")


SECTIONS: dict[str, type] = {
    "env": EnvSection, "vec_env": VecEnvSection, "policy": PolicySection,
    "ppo": PPOSection, "replay": ReplaySection, "curriculum": CurriculumSection,
    "run": RunSection,
}


@dataclass(frozen=True, kw_only=True)
class TrainConfig:
    """Root of the trainer's tree; ``name`` labels the preset or experiment."""
    name: str = "custom"
    env: EnvSection = field(default_factory=EnvSection)
    vec_env: VecEnvSection = field(default_factory=VecEnvSection)
    policy: PolicySection = field(default_factory=PolicySection)
    ppo: PPOSection = field(default_factory=PPOSection)
    replay: ReplaySection = field(default_factory=ReplaySection)
    curriculum: CurriculumSection = field(default_factory=CurriculumSection)
    run: RunSection = field(default_factory=RunSection)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            _fail("config", "name", self.name, "a non-empty string")
        for key, kind in SECTIONS.items():
            if not isinstance(getattr(self, key), kind):
                _fail("config", key, getattr(self, key), f"a {kind.__name__}")
        n_slots = self.vec_env.num_worlds * self.env.num_drones
        rollout = self.ppo.n_steps * n_slots
        if self.ppo.batch_size > rollout:
            _fail("ppo", "batch_size", self.ppo.batch_size,
                  f"at most the rollout size n_steps * num_worlds * num_drones = {rollout}")
        if self.vec_env.backend == "supersuit" and self.replay.mode != "off":
            _fail("replay", "mode", self.replay.mode,
                  "'off' with vec_env.backend = 'supersuit' (replay needs the direct "
                  "VecEnv's snapshot access)")

    def eval_swarm_config(self) -> SwarmConfig:
        """The env of evaluations: the training env with ``run.eval_episode_steps`` and
        the fixed obstacle density and size (no per-episode randomisation)."""
        env = dataclasses.replace(self.env, obstacle_density_range=None,
                                  obstacle_size_range=None)
        if self.run.eval_episode_steps:
            env = dataclasses.replace(env, episode_steps=self.run.eval_episode_steps)
        return env.swarm_config()

    @property
    def rollout_size(self) -> int:
        """Samples per PPO rollout: n_steps x worlds x drones."""
        return self.ppo.n_steps * self.vec_env.num_worlds * self.env.num_drones

    # ------------------------------------------------------------------ plain data
    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"name": self.name}
        for key in SECTIONS:
            section = dataclasses.asdict(getattr(self, key))
            out[key] = {k: (list(v) if isinstance(v, tuple) else v) for k, v in section.items()}
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "TrainConfig":
        if not isinstance(data, Mapping):
            raise ValueError(f"a config must be a mapping of sections; got {type(data).__name__}")
        unknown = set(data) - {"name", *SECTIONS}
        if unknown:
            raise ValueError(f"unknown config section(s) {sorted(unknown)}; allowed: "
                             f"{['name', *SECTIONS]}")
        kwargs: dict[str, Any] = {}
        if "name" in data:
            kwargs["name"] = data["name"]
        for key, kind in SECTIONS.items():
            section = data.get(key) or {}
            if not isinstance(section, Mapping):
                raise ValueError(f"config section {key!r} must be a mapping; got {section!r}")
            names = {f.name for f in dataclasses.fields(kind)}
            bad = set(section) - names
            if bad:
                raise ValueError(f"unknown key(s) {sorted(f'{key}.{b}' for b in bad)}; "
                                 f"allowed in {key!r}: {sorted(names)}")
            kwargs[key] = kind(**section)
        return cls(**kwargs)
