"""Strict JSON encoding shared by model files, results and the CLI's ``--json`` output.

JSON has no ``inf``/``nan``; they are written as the strings ``"inf"``, ``"-inf"`` and ``"nan"``,
which ``float()`` reads back.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np


def jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        # JSON has no inf/nan: encode as strings a reader can parse with float().
        return "inf" if obj > 0 else ("-inf" if obj < 0 else "nan")
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, Path):
        return str(obj)
    return obj


def to_json(obj: Any) -> str:
    """Serialise results to strict JSON (``inf``/``nan`` become the strings ``"inf"``/``"nan"``)."""
    return json.dumps(jsonable(obj), indent=2, allow_nan=False)
