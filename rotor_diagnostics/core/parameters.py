"""The diagnostics node's parameter table, built from the settings dataclasses, without ROS.

Every live parameter is a `DiagnosticsSettings` field, or `rules.<field>` of
`RuleThresholds`, whose `Setting` (validation.py) gives its range, unit and text: the node
declares its descriptors from `ALL_PARAMETERS`, `replay` reads a parameters file through
`parameters_from_file`, and docs/interfaces.md is generated from the same table.
A setting that is None (unknown) is 0 on ROS, which has no null.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Mapping

import yaml

from rotor_diagnostics.core.classifier import RuleThresholds
from rotor_diagnostics.core.settings import DiagnosticsSettings
from rotor_diagnostics.core.validation import SettingsError, settings_of, static_bound

NODE_NAME = "rotor_diagnostics"
RULE_PREFIX = "rules."


@dataclass(frozen=True)
class ParameterSpec:
    """One node parameter: name, default, unit, text and the range its descriptor shows."""

    name: str
    default: Any
    unit: str
    text: str
    low: float | None = None
    high: float | None = None
    read_only: bool = False
    choices: tuple[str, ...] = ()

    @property
    def description(self) -> str:
        """The descriptor's text: what, unit, and when it may change."""
        when = "start-up only" if self.read_only else "live"
        return f"{self.text} [{self.unit}], {when}"

    @property
    def constraints(self) -> str:
        """The allowed values of a text (or list) parameter, as its descriptor states them."""
        if not self.choices:
            return ""
        which = "each one of " if isinstance(self.default, list) else "one of "
        return which + ", ".join(self.choices)


def _ros_default(value: Any) -> Any:
    if value is None:
        return 0.0
    return list(value) if isinstance(value, tuple) else value


def parameter_table(cls: type, prefix: str = "") -> tuple[ParameterSpec, ...]:
    """The ROS parameters of a settings dataclass: its `Setting` fields with `parameter`."""
    specs = []
    for f, s in settings_of(cls):
        if not s.parameter:
            continue
        text = s.text
        if isinstance(s.low, str):
            text += f" (≥ {prefix}{s.low})"
        if isinstance(s.high, str):
            text += f" (≤ {prefix}{s.high})"
        specs.append(ParameterSpec(prefix + f.name, _ros_default(f.default), s.unit, text,
                                   static_bound(cls, s.low, "low"),
                                   static_bound(cls, s.high, "high"), choices=s.choices))
    return tuple(specs)


SETTINGS_PARAMETERS = parameter_table(DiagnosticsSettings)
RULE_PARAMETERS = parameter_table(RuleThresholds, RULE_PREFIX)
STARTUP_PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec("classifier", "", "-", "replacement classifier as 'module:name' or "
                  "'file.py:name' (a classify(features, context) function or a Classifier "
                  "class); empty = the shipped rules", read_only=True),
    ParameterSpec("hardware_id", "", "-", "hardware_id of the published statuses; empty = the "
                  "node's namespace (rotor at the root namespace)", read_only=True),
)
LIVE_PARAMETERS = SETTINGS_PARAMETERS + RULE_PARAMETERS
ALL_PARAMETERS = LIVE_PARAMETERS + STARTUP_PARAMETERS
DEFAULT_VALUES: dict[str, Any] = {p.name: p.default for p in ALL_PARAMETERS}


def _none_if_zero(value: Any) -> float | None:
    return None if float(value) == 0.0 else float(value)


def _typed(cls: type, values: Mapping[str, Any], prefix: str) -> dict[str, Any]:
    """Field values of `cls` from parameter values: lists → tuples, 0 → None where optional."""
    out = {}
    for f, s in settings_of(cls):
        name = prefix + f.name
        if not s.parameter or name not in values:
            continue
        value = values[name]
        if f.default is None:
            value = _none_if_zero(value)
        elif isinstance(f.default, tuple):
            value = tuple(value)
        out[f.name] = value
    return out


def settings_from_parameters(values: Mapping[str, Any]) -> DiagnosticsSettings:
    """DiagnosticsSettings for parameter values (missing ones keep the defaults).

    Raises:
        SettingsError: a value is out of its range or the settings are inconsistent.
    """
    rules = replace(RuleThresholds(), **_typed(RuleThresholds, values, RULE_PREFIX))
    settings = replace(DiagnosticsSettings(), rules=rules,
                       **_typed(DiagnosticsSettings, values, ""))
    settings.validate()
    return settings


def parameter_text(error: SettingsError) -> str:
    """A settings error in the node's parameter names (`rules.x`; 0 for a setting that is None)."""
    text = str(error).replace("DiagnosticsSettings.", "").replace("RuleThresholds.", RULE_PREFIX)
    return re.sub(r"\b(\w+) = None\b", r"\1 = 0", text)


# --------------------------------------------------------------------------- parameters files
class ParamsFileError(ValueError):
    """A parameters file that cannot be read or holds values the node would refuse."""


def _applies(key: str, node_name: str) -> bool:
    """Whether a parameters-file section reaches a node named `node_name` in the root
    namespace, as rcl matches it: `/**`, `/**/name`, `/*`, `/name` and `name` do; `/*/name`
    (one namespace level) and other nodes' sections do not."""
    parts = [p for p in key.split("/") if p]
    if not parts:
        return False
    *namespace, name = parts
    return name in (node_name, "*", "**") and all(p == "**" for p in namespace)


def _flatten(values: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    flat: dict[str, Any] = {}
    for key, value in values.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            flat.update(_flatten(value, name + "."))
        else:
            flat[name] = value
    return flat


def parameters_from_file(path: Path | str, node_name: str = NODE_NAME) -> dict[str, Any]:
    """The parameters a ROS 2 parameters file gives the node (later sections win).

    Raises:
        ParamsFileError: the file cannot be read or is not a parameters file.
    """
    try:
        data = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as exc:
        raise ParamsFileError(f"--params-file {path}: {exc}") from None
    if not isinstance(data, dict):
        raise ParamsFileError(f"--params-file {path}: not a ROS 2 parameters file")
    values: dict[str, Any] = {}
    for key, section in data.items():
        if _applies(str(key), node_name) and isinstance(section, dict):
            params = section.get("ros__parameters")
            if isinstance(params, dict):
                values.update(_flatten(params))
    return values


def node_values(given: Mapping[str, Any]) -> tuple[dict[str, Any], list[str]]:
    """All parameter values the node would run with (defaults + `given`), and the unknown names."""
    unknown = sorted(set(given) - set(DEFAULT_VALUES))
    return dict(DEFAULT_VALUES, **{k: v for k, v in given.items() if k in DEFAULT_VALUES}), unknown
