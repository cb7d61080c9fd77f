"""Ship a policy: copy a run folder's best (or final) model into a policy folder the sb3 controller loads.

    python -m agents.training.export runs/ppo policies/ppo [--final]

The policy folder gets model.zip and vecnormalize.pkl (from ``best/`` unless --final; a PPO-Lagrangian's
model.cost_critic.pt beside them too), and the run's
config.yaml, spaces.json, command.txt, git.txt, summary.json, curves.csv and eval.csv (so the exact command
and seed that reproduce it travel with it); TensorBoard logs stay behind (size).
"""
from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path
from typing import Sequence

from ship.cli import fail
from ship.configbase import ConfigError

RECORDS = ("config.yaml", "spaces.json", "command.txt", "git.txt", "summary.json", "curves.csv", "eval.csv")
MODEL = ("model.zip", "vecnormalize.pkl")
OPTIONAL = ("model.cost_critic.pt",)  # PPO-Lagrangian's cost critic (agents.training.lagrangian.cost_critic_path)


def export(run: Path, dest: Path, final: bool = False) -> Path:
    """Copy the policy of run folder ``run`` into ``dest`` (created); ConfigError if a file is missing."""
    source = run if final else run / "best"
    missing = [str(source / f) for f in MODEL if not (source / f).is_file()]
    missing += [str(run / f) for f in RECORDS if not (run / f).is_file()]
    if missing:
        raise ConfigError(f"run folder {run}: missing {missing} (a finished train.py run is expected)")
    dest.mkdir(parents=True, exist_ok=True)
    for f in MODEL + tuple(f for f in OPTIONAL if (source / f).is_file()):
        shutil.copy2(source / f, dest / f)
    for f in RECORDS:
        shutil.copy2(run / f, dest / f)
    (dest / "selected.txt").write_text(("final model" if final else "best validation model (best/)") + f" of {run}\n")
    return dest


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m agents.training.export", description=__doc__.split("\n\n")[0])
    p.add_argument("run", type=Path, help="train.py run folder")
    p.add_argument("dest", type=Path, help="policy folder to write (e.g. policies/ppo)")
    p.add_argument("--final", action="store_true", help="ship the final model instead of the best validation one")
    args = p.parse_args(argv)
    try:
        print(export(args.run, args.dest, args.final))
    except ConfigError as exc:
        return fail(exc)
    return 0


if __name__ == "__main__":
    sys.exit(main())
