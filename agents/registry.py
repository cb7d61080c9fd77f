"""Controllers by name: string entry points (nothing heavy imported until a controller is built) and YAML specs.

A *kind* is an implementation (``KINDS``: name -> module:Class, and whether it is learned); a *controller* is
a YAML file ``configs/agents/<name>.yaml`` naming its kind and the kind's ``params``:

    # configs/agents/autopilot_rudder_only.yaml
    controller: autopilot
    description: LOS autopilot, rudder and rpm only
    params: {thruster: {enabled: false}}

A user's controller needs no edit of the project (issue 20): ``controller`` may be an entry point
``package.module:Class`` naming a ``agents.base.Controller`` subclass importable from the working directory
(docs/examples/cross_track_pd.py, run through evaluate.py by tests/test_plugins.py), or a name given to
``register_controller(name, "package.module:Class")`` (or the class itself) in a launcher. A training run's or a
shipped policy's folder (``model.zip`` in it) is a controller too: ``evaluate.py --controllers runs/ppo``.

``import agents`` imports this module, not the kinds' modules: torch (learned policies) and the MPC's solver
load only when such a controller is built (tests/test_agents.py checks it in a fresh interpreter).
"""
from __future__ import annotations

import importlib
import os
import sys
from pathlib import Path
from typing import Any, NamedTuple, Optional, Union

from pydantic import Field

from ship.configbase import ConfigError, Frozen, available, did_you_mean, parse_mapping, read_yaml, resolve_config_path


class Kind(NamedTuple):
    entry_point: str  # "package.module:Class"
    learned: bool = False


KINDS: dict[str, Kind] = {
    "zero": Kind("agents.baselines:ZeroAction"),
    "autopilot": Kind("agents.autopilot:Autopilot"),
    "mpc": Kind("agents.mpc_controller:MPCController"),
    "sb3": Kind("agents.sb3_policy:SB3Policy", learned=True),
}


def register_controller(name: str, entry_point: Union[str, type], learned: Optional[bool] = None) -> None:
    """Make ``name`` a controller kind: ``controller: <name>`` in a YAML then builds ``entry_point``.

    entry_point: ``"package.module:Class"`` or a ``Controller`` subclass; learned: whether it is a learned policy
    (default: the class's ``learned`` attribute, or False for a string). A name already taken by a different
    entry point, or not an identifier, raises ValueError (the shipped kinds cannot be replaced)."""
    if not isinstance(name, str) or not name.isidentifier():
        raise ValueError(f"register_controller: name must be an identifier, got {name!r}")
    if isinstance(entry_point, type):
        _check_controller_class(entry_point, name)
        kind = Kind(f"{entry_point.__module__}:{entry_point.__qualname__}",
                    bool(entry_point.learned) if learned is None else learned)
        _REGISTERED_CLASSES[kind.entry_point] = entry_point
    elif isinstance(entry_point, str) and _is_entry_point(entry_point):
        kind = Kind(entry_point, bool(learned))
    else:
        raise ValueError(f"register_controller: entry_point must be 'package.module:Class' or a Controller subclass, "
                         f"got {entry_point!r}")
    if name in KINDS and KINDS[name].entry_point != kind.entry_point:
        raise ValueError(f"register_controller: kind '{name}' is already {KINDS[name].entry_point}")
    KINDS[name] = kind


_REGISTERED_CLASSES: dict[str, type] = {}  # entry point -> class, for classes registered as objects (e.g. in __main__)


def _is_entry_point(text: str) -> bool:
    """Whether ``text`` has the form ``package.module:Class`` (dotted identifiers on both sides of one colon)."""
    module, sep, attr = text.partition(":")
    return bool(sep) and all(part.isidentifier() for part in module.split(".") + attr.split("."))


def _check_controller_class(cls: Any, label: str) -> None:
    from .base import Controller  # light: numpy and the env's config

    if not (isinstance(cls, type) and issubclass(cls, Controller)):
        raise ConfigError(f"controller '{label}': {cls!r} is not a subclass of agents.base.Controller "
                          "(implement reset(n, seeds) and act(obs, info); see docs/examples/cross_track_pd.py)")


def _kind(controller: str, source: str) -> Kind:
    """The Kind of a spec's ``controller`` value: a registered kind or an entry point; else ConfigError."""
    if controller in KINDS:
        return KINDS[controller]
    if _is_entry_point(controller):
        return Kind(controller)
    raise ConfigError(f"{source}: key 'controller': unknown controller kind '{controller}', {did_you_mean(controller, KINDS)}"
                      f"expected one of {sorted(KINDS)} or an entry point 'package.module:Class'")


class AgentSpec(Frozen):
    """One controller's YAML: its kind (a KINDS key), a description and the kind's params (validated by the kind)."""

    controller: str
    description: str = ""
    params: dict[str, Any] = Field(default_factory=dict)


class LoadedSpec(NamedTuple):
    name: str  # the file stem (or the name given)
    spec: AgentSpec
    source: str  # the file it came from, for error messages


def available_controllers() -> list[str]:
    """Names of the shipped controllers (configs/agents/*.yaml)."""
    return available("agents")


def is_policy_folder(name_or_path: Union[str, Path]) -> bool:
    """Whether ``name_or_path`` is a folder holding a trained SB3 model (a train.py run or a policies/ folder)."""
    path = Path(name_or_path)
    return path.is_dir() and (path / "model.zip").is_file()


def policy_folder_spec(folder: Union[str, Path]) -> LoadedSpec:
    """The spec of a run or policy folder: kind sb3 on that folder, named after it (``runs/ppo`` -> ``ppo``)."""
    path = Path(folder).resolve()
    spec = AgentSpec(controller="sb3", description=f"SB3 policy from {folder}", params={"policy": str(path)})
    return LoadedSpec(path.name, spec, str(path))


def load_spec(name_or_path: Union[str, Path]) -> LoadedSpec:
    """The validated spec of a shipped controller name, a YAML path or a policy folder; unknown names, keys or
    kinds: ConfigError (an entry point's module is imported only when the controller is built)."""
    if is_policy_folder(name_or_path):
        return policy_folder_spec(name_or_path)
    path = resolve_config_path("agents", name_or_path)
    spec = parse_mapping(AgentSpec, read_yaml(path), str(path), "controller")
    _kind(spec.controller, str(path))
    return LoadedSpec(Path(path).stem, spec, str(path))


def controller_class(kind: str) -> type:
    """The class behind a kind or an entry point (imports its module, from the working directory too);
    ImportError names the kind and the entry point, ConfigError a class that is no Controller."""
    entry_point = _kind(kind, "controller").entry_point
    if entry_point in _REGISTERED_CLASSES:
        return _REGISTERED_CLASSES[entry_point]
    module, _, attr = entry_point.partition(":")
    if os.getcwd() not in sys.path and "" not in sys.path:  # a user's module beside them (python evaluate.py puts
        sys.path.append(os.getcwd())  # the script's folder first, not the working directory)
    try:
        cls = importlib.import_module(module)
        for part in attr.split("."):
            cls = getattr(cls, part)
    except (ImportError, AttributeError) as exc:
        raise ImportError(f"controller kind '{kind}' ({entry_point}) cannot be imported: {exc}") from exc
    _check_controller_class(cls, kind)
    return cls


def make(name_or_spec: Union[str, Path, LoadedSpec], context) -> Any:
    """Build the controller ``name_or_spec`` (a name in configs/agents, a YAML path or a LoadedSpec) for ``context``."""
    loaded = name_or_spec if isinstance(name_or_spec, LoadedSpec) else load_spec(name_or_spec)
    cls = controller_class(loaded.spec.controller)
    controller = cls(context, loaded.spec.params, loaded.source)
    controller.name = loaded.name
    return controller


def is_learned(name: str) -> bool:
    """Whether the controller ``name`` is a learned policy (a shipped kind: without importing it)."""
    controller = load_spec(name).spec.controller
    if controller in KINDS:
        return KINDS[controller].learned
    return bool(getattr(controller_class(controller), "learned", False))


# The main job's comparison (issue 10 and 11): the autopilot a trawler has today, the MPC with and without the
# shaft constraint, and the shipped learned policies with and without it. The scripted variants (zero,
# autopilot_rudder_only, autopilot_sloppy) serve the reward-ordering check and are named explicitly. SAC left the
# comparison (issue 19 item 3; policies/README.md): at 400-930 env-steps/s here it needs hours of a core a seed
# to converge (1.5 M steps in 75 min: 49 m on the hauls, 589 s over rated), and as an unconstrained policy it
# adds nothing to ppo's row; `--controllers sac` still runs it.
MAIN_COMPARISON = ("autopilot", "mpc", "mpc_unconstrained", "ppo", "ppo_lagrangian", "ppo_shield", "ppo_lagrangian_residual")


def default_controllers() -> tuple[list[str], dict[str, str]]:
    """The main comparison's controllers whose kind imports here, and {name: reason} for those left out."""
    chosen, skipped = [], {}
    shipped = set(available_controllers())
    for name in MAIN_COMPARISON:
        if name not in shipped:
            skipped[name] = f"no configs/agents/{name}.yaml"
            continue
        loaded = load_spec(name)
        try:
            controller_class(loaded.spec.controller)
        except ImportError as exc:
            skipped[name] = str(exc)
            continue
        chosen.append(name)
    return chosen, skipped
