"""Controllers by name, for the command line and sweeps.

A factory is ``factory(config: SwarmConfig, layout: ObservationLayout) -> Controller``.
Built-in entries are ``"module:attribute"`` strings imported on first use, so this module
imports nothing heavy. To add a controller either put one line in ``_BUILTIN`` (baselines
shipped with ``mjswarm_env``) or call ``register_controller(name, factory)`` before
``make_controller`` runs (anything else). ``make_controller`` also accepts
``"package.module:factory"`` for a factory that was never registered.

Trained policies come from the trainer: ``load_policy(path, config)`` imports
``POLICY_LOADER`` (``mjswarm_train``, which needs torch) only when called. Its contract:
``loader(path) -> Controller``; a controller with a ``layout`` attribute is checked against
the configuration's observation layout.
"""
from __future__ import annotations

import importlib
from typing import Callable

from .config import SwarmConfig
from .controller import Controller
from .layout import ObservationLayout

ControllerFactory = Callable[[SwarmConfig, ObservationLayout], Controller]

#: name -> "module:attribute" of a factory (imported lazily).
_BUILTIN: dict[str, str] = {
    "hover": "mjswarm_env.registry:hover_factory",
    "straight_to_goal": "mjswarm_env.baselines.factories:straight_to_goal_factory",
    "sbc": "mjswarm_env.baselines.factories:sbc_factory",
}
_REGISTERED: dict[str, ControllerFactory] = {}
POLICY_LOADER = "mjswarm_train.export:PolicyController.load"


def hover_factory(config: SwarmConfig, layout: ObservationLayout) -> Controller:
    """Hold the spawn altitude and damp velocity (``baselines.HoverController``)."""
    from .baselines import HoverController
    return HoverController(layout)


def layout_for(config: SwarmConfig) -> ObservationLayout:
    """The observation layout the core builds for ``config`` (without compiling a model)."""
    return config.observation.layout


def register_controller(name: str, factory: ControllerFactory, *,
                        replace: bool = False) -> None:
    """Make ``factory`` available as ``name``; an existing name needs ``replace=True``."""
    if not isinstance(name, str) or not name or ":" in name:
        raise ValueError(f"controller name {name!r} is invalid; allowed: a non-empty string "
                         f"without ':'")
    if not callable(factory):
        raise ValueError(f"factory for {name!r} is not callable")
    if not replace and name in controller_names():
        raise ValueError(f"controller {name!r} is already registered; pass replace=True")
    _REGISTERED[name] = factory


def controller_names() -> list[str]:
    return sorted({*_BUILTIN, *_REGISTERED})


def _resolve(target: str) -> object:
    """``"package.module:attr.sub"`` -> the object (ImportError / AttributeError if not)."""
    module, _, attr = target.partition(":")
    obj = importlib.import_module(module)
    for part in attr.split("."):
        obj = getattr(obj, part)
    return obj


def _import(target: str, what: str) -> object:
    try:
        return _resolve(target)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"{what} {target!r} could not be imported ({exc})") from exc


def make_controller(name: str, config: SwarmConfig,
                    layout: ObservationLayout | None = None) -> Controller:
    """A fresh controller ``name`` (registered, built-in, or ``"module:factory"``)."""
    layout = layout or layout_for(config)
    if name in _REGISTERED:
        factory = _REGISTERED[name]
    elif name in _BUILTIN:
        factory = _import(_BUILTIN[name], "controller")
    elif ":" in name:
        factory = _import(name, "controller factory")
    else:
        raise ValueError(f"controller {name!r} is unknown; allowed: "
                         f"{', '.join(controller_names())} or 'package.module:factory'")
    return factory(config, layout)


def load_policy(path: str, config: SwarmConfig,
                layout: ObservationLayout | None = None) -> Controller:
    """A trained policy at ``path`` as a Controller, through the trainer's loader."""
    try:
        loader = _resolve(POLICY_LOADER)
    except (ImportError, AttributeError) as exc:
        raise RuntimeError(
            f"--policy needs the trainer ({POLICY_LOADER}): install it with "
            f"pip install '.[train]' (mjswarm_train, torch, stable-baselines3); "
            f"the import failed: {exc}") from exc
    controller = loader(path)
    layout = layout or layout_for(config)
    own = getattr(controller, "layout", None)
    if own is not None and own.size != layout.size:
        raise ValueError(f"policy {str(path)!r} reads {own.size} observation values per "
                         f"drone (K = {own.num_neighbors}); the configuration gives "
                         f"{layout.size} (K = {layout.num_neighbors}): pass the policy's "
                         f"--num-neighbors")
    return controller
