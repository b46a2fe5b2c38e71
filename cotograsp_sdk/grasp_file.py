"""The grasp file (JSON) shared by `coto grasp`, `coto classify` and `coto simulate`.

    {
      "format": "cotograsp-grasps", "format_version": 1,
      "hand": "allegro",
      "object": {"path": "mug.obj", "scale": 1.0},
      "grasps": [
        {"requested_topology": "M3",
         "T_palm_object": [[...], [...], [...], [0, 0, 0, 1]],   # object frame -> palm frame
         "joints": {"joint_0.0": 0.1, ...},                       # radians, by joint name
         ...}                                                     # later stages add keys
      ]
    }

The object frame is the file's own frame after `scale` (metres).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.io import atomic_write_json

FORMAT = "cotograsp-grasps"
FORMAT_VERSION = 1


def read_grasp_file(path: str | Path) -> dict:
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise CotoError(f"grasp file {path}: not found") from None
    except json.JSONDecodeError as err:
        raise CotoError(f"grasp file {path}: not valid JSON (line {err.lineno}: {err.msg})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise CotoError(f"grasp file {path}: missing \"format\": \"{FORMAT}\" at the top level")
    if data.get("format_version") != FORMAT_VERSION:
        raise CotoError(f"grasp file {path}: format_version {data.get('format_version')!r}; this SDK reads {FORMAT_VERSION}")
    for key in ("hand", "object", "grasps"):
        if key not in data:
            raise CotoError(f"grasp file {path}: missing key {key!r}")
    for i, g in enumerate(data["grasps"]):
        for key in ("T_palm_object", "joints"):
            if key not in g:
                raise CotoError(f"grasp file {path}: grasps[{i}] has no {key!r}")
        T = np.asarray(g["T_palm_object"], dtype=float)
        if T.shape != (4, 4) or not np.allclose(T[3], [0, 0, 0, 1]):
            raise CotoError(f"grasp file {path}: grasps[{i}].T_palm_object must be a 4x4 homogeneous matrix")
    return data


def write_grasp_file(path: str | Path, data: dict) -> Path:
    return atomic_write_json(path, {"format": FORMAT, "format_version": FORMAT_VERSION, **data})
