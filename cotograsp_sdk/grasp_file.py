"""Reading and writing grasp files (record.py GraspFile; docs/grasp_file.md).

Every problem reaches the user as one message naming the file and the field, e.g.
`grasp file g.json: grasps[3].joints: missing 'joint_4.0'` (exit 1), never a traceback.
"""

from __future__ import annotations

import json
from pathlib import Path

from pydantic import ValidationError

from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.io import atomic_write_json
from cotograsp_sdk.record import FORMAT, FORMAT_VERSION, READABLE_VERSIONS, GraspFile, describe, upgrade_v1

#: Grasp files larger than this are refused before parsing (bytes): 100k grasps are ~500 MB;
#: a bigger file is not one of ours and would only exhaust memory.
MAX_GRASP_FILE_BYTES = 1 << 30


def read_grasp_file(path: str | Path, hand=None) -> GraspFile:
    """The validated file. With `hand` (a Hand), also checks that it was made for that hand and
    that every record's joints are that hand's, complete and within its limits."""
    path = Path(path)
    where = f"grasp file {path}"
    try:
        if path.stat().st_size > MAX_GRASP_FILE_BYTES:
            raise CotoError(f"{where}: larger than {MAX_GRASP_FILE_BYTES >> 20} MiB; not a grasp file")
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise CotoError(f"{where}: not found") from None
    except IsADirectoryError:
        raise CotoError(f"{where}: is a folder; give the .json file") from None
    except UnicodeDecodeError:
        raise CotoError(f"{where}: not text (is it a grasp JSON?)") from None
    except json.JSONDecodeError as err:
        raise CotoError(f"{where}: not valid JSON (line {err.lineno}: {err.msg})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise CotoError(f"{where}: missing \"format\": \"{FORMAT}\" at the top level")
    version = data.get("format_version")
    if version not in READABLE_VERSIONS:
        raise CotoError(f"{where}: format_version {version!r}; this SDK reads {', '.join(map(str, READABLE_VERSIONS))}")
    if version == 1:
        data = upgrade_v1(data)
    try:
        grasp_file = GraspFile.model_validate(data)
    except ValidationError as err:
        raise CotoError(f"{where}: {describe(err)}") from None
    if hand is not None:
        check_for_hand(grasp_file, hand, where)
    return grasp_file


def check_for_hand(grasp_file: GraspFile, hand, where: str) -> None:
    if grasp_file.hand != hand.name:
        raise CotoError(f"{where}: made for hand {grasp_file.hand}, not {hand.name}")
    problems = [p for i, g in enumerate(grasp_file.grasps) for p in g.check_joints(hand, f"grasps[{i}]")]
    if problems:
        raise CotoError(f"{where}: " + "; ".join(problems[:6]) + (f"; ... and {len(problems) - 6} more" if len(problems) > 6 else ""))


def write_grasp_file(path: str | Path, grasp_file: GraspFile) -> Path:
    """Atomically, in the current format version."""
    data = grasp_file.model_dump(mode="json")
    data["format"], data["format_version"] = FORMAT, FORMAT_VERSION
    return atomic_write_json(path, data)
