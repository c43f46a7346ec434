"""YAML presets shipped as package data, ``--config FILE`` and ``key=value`` overrides.

Resolution order: a preset (``quick``, ``cpu``, ``paper``, ``deploy``) or a YAML file, then
each ``section.key=value`` override in order (values parsed as YAML: ``1e6``, ``[64, 64]``,
``true``, ``{distance: 2.0}``). The merged mapping is validated by ``TrainConfig.from_dict``.
"""
from __future__ import annotations

import copy
import re
from importlib import resources
from pathlib import Path
from typing import Any, Iterable, Mapping

import yaml

from .config import SECTIONS, TrainConfig

PRESETS = ("quick", "cpu", "paper", "deploy")


class _Loader(yaml.SafeLoader):
    """SafeLoader that also reads ``1e6`` / ``3e8`` as numbers (YAML 1.1 needs ``1.0e+6``)."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                 |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                 |\.[0-9_]+(?:[eE][-+][0-9]+)?
                 |[-+]?\.(?:inf|Inf|INF)
                 |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


def _yaml(text: str):
    return yaml.load(text, Loader=_Loader)  # noqa: S506 - a SafeLoader subclass


def preset_text(name: str) -> str:
    """The YAML text of a shipped preset."""
    if name not in PRESETS:
        raise ValueError(f"preset = {name!r} is invalid; allowed: one of {list(PRESETS)}")
    return resources.files(__package__).joinpath("presets", f"{name}.yaml").read_text()


def _load_yaml(text: str, source: str) -> dict[str, Any]:
    try:
        data = _yaml(text)
    except yaml.YAMLError as err:
        raise ValueError(f"{source}: not valid YAML: {err}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ValueError(f"{source}: a config must be a mapping of sections, got "
                         f"{type(data).__name__}")
    return data


def load_mapping(preset: str | None = None, path: str | Path | None = None) -> dict[str, Any]:
    """The raw mapping of a preset or of a YAML file (exactly one of them)."""
    if (preset is None) == (path is None):
        raise ValueError("give exactly one of a preset name or a config file")
    if preset is not None:
        return _load_yaml(preset_text(preset), f"preset {preset!r}")
    file = Path(path)  # type: ignore[arg-type]
    if not file.is_file():
        raise ValueError(f"config file {str(file)!r} does not exist")
    return _load_yaml(file.read_text(), str(file))


def apply_overrides(data: Mapping[str, Any], overrides: Iterable[str]) -> dict[str, Any]:
    """A copy of ``data`` with each ``section.key=value`` (or ``name=value``) applied."""
    out = copy.deepcopy(dict(data))
    for item in overrides:
        if "=" not in item:
            raise ValueError(f"override {item!r} is not of the form section.key=value")
        key, raw = item.split("=", 1)
        try:
            value = _yaml(raw) if raw.strip() else None
        except yaml.YAMLError as err:
            raise ValueError(f"override {item!r}: value is not valid YAML: {err}") from None
        parts = key.strip().split(".")
        if parts == ["name"]:
            out["name"] = str(value)
            continue
        if len(parts) < 2 or parts[0] not in SECTIONS:
            raise ValueError(f"override key {key!r} must be section.key with section among "
                             f"{list(SECTIONS)} (or 'name')")
        node = out.setdefault(parts[0], {})
        for part in parts[1:-1]:       # e.g. env.reward_weights.distance=2
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise ValueError(f"override key {key!r}: {part!r} is not a mapping")
        node[parts[-1]] = value
    return out


def resolve(preset: str | None = None, path: str | Path | None = None,
            overrides: Iterable[str] = ()) -> TrainConfig:
    """Preset or file, then overrides, validated."""
    return TrainConfig.from_dict(apply_overrides(load_mapping(preset, path), overrides))


def dump(config: TrainConfig) -> str:
    """YAML text of a resolved config (loads back with ``--config``)."""
    return yaml.safe_dump(config.to_dict(), sort_keys=False)
