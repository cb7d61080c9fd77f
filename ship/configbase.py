"""What every config of the project shares: the frozen validated base class, the error, YAML reading.

Vessel (ship.config), scenario (ship.scenario), environment (envs.config) and controller configs all
derive from ``Frozen`` (unknown keys forbidden, immutable), load through ``read_yaml`` and
``parse_mapping``, and report problems as ``ConfigError`` naming the file, the dotted key and the reason
(DESIGN principle 3). An unknown key or name is reported with the valid ones and the closest of them
(``did_you_mean``: "did you mean 'corridor_half_width_lpp'?").
"""
from __future__ import annotations

import copy
import difflib
import types
from pathlib import Path
from typing import Annotated, Any, Callable, Iterable, Literal, Mapping, Optional, Union, get_args, get_origin

import yaml
from pydantic import BaseModel, ConfigDict, ValidationError

CONFIG_ROOT = Path(__file__).resolve().parent.parent / "configs"


class ConfigError(ValueError):
    """A configuration file or value is invalid; the message names file, key and reason."""


class Frozen(BaseModel):
    """Base of every config class: unknown keys are errors, instances are immutable."""

    model_config = ConfigDict(extra="forbid", frozen=True)


def did_you_mean(name: str, choices: Iterable[str]) -> str:
    """"did you mean '<closest>'? " for the one of ``choices`` closest to ``name`` (difflib, ratio >= 0.6), else ""."""
    close = difflib.get_close_matches(str(name), [str(c) for c in choices], n=1)
    return f"did you mean '{close[0]}'? " if close else ""


def unknown_key_reason(name: str, valid: Optional[list[str]]) -> str:
    """The reason of an unknown key ``name`` among the ``valid`` keys (None: not known here)."""
    if not valid:
        return "unknown key"
    return f"unknown key; {did_you_mean(name, valid)}valid keys: {valid}"


def _members(annotation: Any) -> list[Any]:
    """The alternatives of a type annotation: Annotated, Optional and Union unwrapped."""
    origin = get_origin(annotation)
    if origin is Annotated:
        return _members(get_args(annotation)[0])
    if origin is Union or origin is types.UnionType:
        return [m for arg in get_args(annotation) for m in _members(arg)]
    return [annotation]


def _is_model(annotation: Any) -> bool:
    return isinstance(annotation, type) and issubclass(annotation, BaseModel)


def _carries_tag(model: type[BaseModel], tag: str) -> bool:
    """Whether a field of ``model`` is a Literal holding ``tag`` (the member a discriminated union's tag selects)."""
    return any(get_origin(f.annotation) is Literal and tag in get_args(f.annotation) for f in model.model_fields.values())


def _child(annotation: Any, part: Any) -> Any:
    """The annotation one step down a pydantic error location: a field of a model, the member a union's tag selects,
    an item of a list or tuple, a value of a mapping; None where the location leaves what is known."""
    members = _members(annotation)
    models = [m for m in members if _is_model(m)]
    if isinstance(part, str):
        tagged = [m for m in models if _carries_tag(m, part)] if len(models) > 1 else []
        if len(tagged) == 1:
            return tagged[0]
        for m in models:
            if part in m.model_fields:
                return m.model_fields[part].annotation
    for m in members:
        origin, args = get_origin(m), get_args(m)
        if origin in (list, tuple, set, frozenset) and isinstance(part, int) and args:
            return args[0]
        if origin in (dict, Mapping) and len(args) == 2:
            return args[1]
    return None


def valid_keys(model: type[BaseModel], loc: tuple) -> Optional[list[str]]:
    """The keys the mapping at pydantic location ``loc`` (the unknown key's parent) accepts, sorted; None if unknown."""
    node: Any = model
    for part in loc:
        node = _child(node, part)
        if node is None:
            return None
    models = [m for m in _members(node) if _is_model(m)]
    if len(models) != 1:
        return None
    return sorted(f.alias or name for name, f in models[0].model_fields.items())


def format_validation_error(path: Path | str, err: ValidationError, tags: tuple[str, ...] = (),
                            model: Optional[type[BaseModel]] = None) -> str:
    """One line per problem: '<file>: key '<dotted.key>': <reason>'; the discriminated-union ``tags`` left out of keys.

    An unknown key's reason lists the valid keys at its place and the closest of them, when ``model`` (the config
    class validated) is given."""
    lines = []
    hidden = set(tags)
    for e in err.errors():
        key = ".".join(str(p) for p in e["loc"] if not (isinstance(p, str) and p in hidden))
        reason = e["msg"]
        if e["type"] == "extra_forbidden":
            valid = valid_keys(model, tuple(e["loc"][:-1])) if model is not None else None
            reason = unknown_key_reason(str(e["loc"][-1]), valid)
        lines.append(f"{path}: key '{key}': {reason}")
    return "\n".join(lines)


def available(kind: str) -> list[str]:
    """Names of the configs shipped in configs/<kind> (e.g. 'vessels', 'scenarios')."""
    return sorted(p.stem for p in (CONFIG_ROOT / kind).glob("*.yaml"))


def resolve_config_path(kind: str, name_or_path: str | Path) -> Path:
    """A shipped config name (``trawler``) or a path to a YAML file; unknown names raise ConfigError."""
    label = kind.rstrip("s")
    candidate = Path(name_or_path)
    if candidate.suffix in (".yaml", ".yml"):
        if not candidate.is_file():
            raise ConfigError(f"{label} file not found: {candidate}")
        return candidate
    path = CONFIG_ROOT / kind / f"{name_or_path}.yaml"
    if not path.is_file():
        names = available(kind)
        raise ConfigError(f"unknown {label} '{name_or_path}': {did_you_mean(str(name_or_path), names)}expected one of "
                          f"{names} or a path to a .yaml file")
    return path


def read_yaml(path: Path) -> Any:
    """Parse a YAML file; a syntax error raises ConfigError naming the file."""
    try:
        with open(path, encoding="utf-8") as fh:
            return yaml.safe_load(fh)
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML: {exc}") from exc


def parse_mapping(model: type[BaseModel], data: Any, source: str, what: str, tags: tuple[str, ...] = ()):
    """Validate a mapping as config class ``model``; any problem raises ConfigError naming source, key and reason."""
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: expected a mapping of {what} keys at the top level, got {type(data).__name__}")
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(format_validation_error(source, exc, tags, model)) from None


def merge_over(base: dict, overrides: dict, whole: Callable[[str, Any], bool] | None = None) -> dict:
    """A copy of ``base`` with ``overrides`` merged in: nested mappings key by key, everything else replaced.

    ``whole(key, value)`` (top level only) marks an override taken whole rather than merged, e.g. a section whose
    keys depend on its ``kind`` or ``model``, so that no mix of two variants' keys results.
    """
    out = copy.deepcopy(base)
    for key, value in overrides.items():
        merge = isinstance(value, dict) and isinstance(out.get(key), dict) and not (whole and whole(key, value))
        out[key] = merge_over(out[key], value) if merge else copy.deepcopy(value)
    return out


def raw_config(kind: str, source: Any, config_class: type[BaseModel], what: str) -> tuple[dict, str]:
    """The mapping of a config given as a shipped name (configs/<kind>/), a YAML path, a mapping or a validated
    ``config_class`` instance, with a label naming where it came from (for error messages)."""
    if isinstance(source, config_class):
        return source.model_dump(mode="python"), f"<{config_class.__name__} {getattr(source, 'name', '')}>".replace(" >", ">")
    if isinstance(source, dict):
        return copy.deepcopy(source), "<dict>"
    if isinstance(source, (str, Path)):
        path = resolve_config_path(kind, source)
        data = read_yaml(path)
        if not isinstance(data, dict):
            raise ConfigError(f"{path}: expected a mapping of {what} keys at the top level, got {type(data).__name__}")
        return data, str(path)
    raise ConfigError(f"{what} config: expected a name, a .yaml path, a mapping or a {config_class.__name__}, "
                      f"got {type(source).__name__}")
