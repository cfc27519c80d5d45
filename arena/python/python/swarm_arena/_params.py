"""Turning the ``params`` dict of the Python API into the arena's TOML parameters."""

from __future__ import annotations

import json
import math
from typing import Any, Mapping


def params_toml(params: Mapping[str, Any] | None) -> str:
    """TOML text of a flat ``{name: value}`` dict of scenario parameters (``docs/rules.md``).

    Values must be numbers, booleans or strings; the Rust side validates names and ranges and
    raises ``ValueError`` naming the field.
    """
    if not params:
        return ""
    lines = []
    for key, value in params.items():
        if not isinstance(key, str) or not key.replace("_", "").isalnum():
            raise ValueError(f"parameter names are plain identifiers, not {key!r}")
        if isinstance(value, bool):
            text = "true" if value else "false"
        elif isinstance(value, int):
            text = str(value)
        elif isinstance(value, float):
            if not math.isfinite(value):
                raise ValueError(f"parameter {key} must be finite, not {value}")
            text = repr(value)
        elif isinstance(value, str):
            text = json.dumps(value)
        else:
            raise ValueError(
                f"parameter {key} must be a number, a boolean or a string, not {type(value).__name__}"
            )
        lines.append(f"{key} = {text}")
    return "\n".join(lines) + "\n"


WINNERS = {1: "first", -1: "second", 0: "draw"}
REASONS = {0: "elimination", 1: "mutual_elimination", 2: "step_limit", 3: "forfeit"}
