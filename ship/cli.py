"""What every command line of the project shares: how a result is printed and how an error is reported."""
from __future__ import annotations

import json
import sys

EXIT_BAD_INPUT = 2


def emit(result: dict, as_json: bool) -> int:
    """Print a result as JSON or as an aligned key/value list; returns the success exit code."""
    if as_json:
        print(json.dumps(result, indent=2, default=float))
    else:
        for key, value in result.items():
            print(f"{key:28s} {value:.4g}" if isinstance(value, float) else f"{key:28s} {value}")
    return 0


def fail(exc: Exception) -> int:
    """Report a bad-input error on stderr, one line, and return the bad-input exit code."""
    print(f"error: {exc}", file=sys.stderr)
    return EXIT_BAD_INPUT


def report(compute, markdown, as_markdown: bool, as_json: bool) -> int:
    """A study's command-line ending: ``compute()`` the result (a ConfigError or ValueError is reported as bad input),
    then print it as ``markdown(result)`` or through ``emit``; returns the exit code."""
    from .configbase import ConfigError

    try:
        result = compute()
    except (ConfigError, ValueError) as exc:
        return fail(exc)
    if as_markdown:
        print(markdown(result))
        return 0
    return emit(result, as_json)
