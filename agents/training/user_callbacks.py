"""A training config's own callbacks (key ``callbacks``): stable-baselines3 BaseCallbacks named by entry point.

    callbacks:
      - entry_point: mypackage.callbacks:StopOnPlateau     # 'package.module:Class' (Class may be dotted)
        kwargs: {patience: 5}                              # Class(**kwargs)

Each is imported and built when the config is checked (train.py does so before it creates the run folder), so
a module that does not import, a name that is not there, a class that is not a BaseCallback or kwargs the class
refuses are a ConfigError naming the file, the key (``callbacks.<i>.entry_point`` or ``.kwargs``) and the entry
point. The module is found on the Python path or in the working directory (``python train.py`` puts the
script's folder first, not the working directory). The callbacks run after the run's own (curves, validation,
checkpoints, wall limit) and see the same ``self.model``, ``self.num_timesteps`` and ``self.logger``; one whose
``_on_step`` returns False stops training, which is then saved as at the end (summary.json ``stopped_by``).
"""
from __future__ import annotations

import importlib
import os
import sys
from typing import Any, Sequence

from ship.configbase import ConfigError

from .config import CallbackSpec


def import_entry_point(entry_point: str) -> Any:
    """The object named by 'package.module:Attr.Sub' (its module imported; the working directory searched too)."""
    module_name, _, attr = entry_point.partition(":")
    if os.getcwd() not in sys.path and "" not in sys.path:
        sys.path.append(os.getcwd())
    obj: Any = importlib.import_module(module_name)
    for part in attr.split("."):
        obj = getattr(obj, part)
    return obj


def callback_class(spec: CallbackSpec, key: str, source: str) -> type:
    """The BaseCallback subclass of a spec; ConfigError naming ``source``, ``key`` and the entry point otherwise."""
    from stable_baselines3.common.callbacks import BaseCallback

    where = f"{source}: key '{key}.entry_point': callback {spec.entry_point!r}"
    try:
        cls = import_entry_point(spec.entry_point)
    except ImportError as exc:
        raise ConfigError(f"{where} cannot be imported: {exc}") from None
    except AttributeError as exc:
        raise ConfigError(f"{where}: its module has no such name ({exc})") from None
    if not (isinstance(cls, type) and issubclass(cls, BaseCallback)):
        raise ConfigError(f"{where} is {cls!r}, not a subclass of stable_baselines3.common.callbacks.BaseCallback")
    return cls


def build_user_callbacks(specs: Sequence[CallbackSpec], source: str) -> list[Any]:
    """The callbacks of a config's ``callbacks`` list, built in order (module docstring for the errors)."""
    built = []
    for i, spec in enumerate(specs):
        key = f"callbacks.{i}"
        cls = callback_class(spec, key, source)
        try:
            built.append(cls(**spec.kwargs))
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"{source}: key '{key}.kwargs': callback {spec.entry_point!r} refused "
                              f"{spec.kwargs}: {exc}") from None
    return built
