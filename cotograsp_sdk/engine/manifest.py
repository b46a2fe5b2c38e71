"""The run manifest: parameters, versions and every unit's status, rewritten atomically after
each unit. A unit counts as done only when its file exists with the recorded sha256."""

from __future__ import annotations

import json
import os
import platform
import sys
from pathlib import Path
from typing import Iterator

from cotograsp_sdk import __version__
from cotograsp_sdk.engine.execute import DONE, OBJECT_FAILED, RESULT_FORMAT, manifest_fields, sha256_of
from cotograsp_sdk.engine.unit import WorkUnit
from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.io import atomic_write_json

MANIFEST = "manifest.json"
FORMAT = "cotograsp-run/1"
#: Unit statuses in the manifest.
STATUSES = ("pending", "running", "retrying", "done", "object_failed", "failed")


class Manifest:
    def __init__(self, out: Path, kind: str, params: dict, units: list[WorkUnit]):
        """kind: "bench" or "dataset"; params: what defines the run (a resume must match them).

        A manifest that cannot be read (truncated, mistyped) is kept as manifest.json.damaged
        and rebuilt from the unit files on disk: a file whose unit matches a planned unit
        counts as finished, so nothing finished is run again."""
        self.path = out / MANIFEST
        self.out = out
        self.recovered: int | None = None  # units recovered from their files, when the manifest was rebuilt
        data = self._read() if self.path.is_file() else None
        if data is not None:
            if data.get("kind") != kind or data.get("params") != params:
                raise CotoError(f"{out} holds a {data.get('kind')} run made with other parameters {data.get('params')}; "
                                "use a new --out")
        else:
            data = {"format": FORMAT, "kind": kind, "params": params, "units": {}}
            if self.path.is_file():
                data["units"] = self._recover(units)
        data["versions"] = {"sdk": __version__, "python": platform.python_version()}
        for u in units:
            data["units"].setdefault(u.key, {"status": "pending", "attempts": 0})
        self.data = data

    def _read(self) -> dict | None:
        """The manifest, or None when it is not a readable cotograsp-run/1 manifest."""
        try:
            data = json.loads(self.path.read_text())
        except (json.JSONDecodeError, UnicodeDecodeError, ValueError):
            return None
        return data if _is_manifest(data) else None

    def _recover(self, units: list[WorkUnit]) -> dict:
        damaged = self.path.with_name(MANIFEST + ".damaged")
        os.replace(self.path, damaged)
        entries = {}
        for u in units:
            f = self.out / u.relpath
            try:
                result = json.loads(f.read_text())
                ok = (result.get("format") == RESULT_FORMAT and result.get("unit") == u.to_dict()
                      and result.get("status") in (DONE, OBJECT_FAILED) and isinstance(result.get("grasps"), list))
            except (OSError, ValueError, AttributeError):
                ok = False
            if ok:
                entries[u.key] = {**manifest_fields(u, result, f), "attempts": 1, "recovered": True}
        self.recovered = len(entries)
        print(f"note: {self.path} could not be read; rebuilt it from the {len(entries)} finished unit files in "
              f"{self.out / 'units'} (the damaged file is kept as {damaged.name})", file=sys.stderr)
        return entries

    def entry(self, unit: WorkUnit) -> dict:
        return self.data["units"][unit.key]

    def is_finished(self, unit: WorkUnit) -> bool:
        st = self.entry(unit)
        f = self.out / unit.relpath
        return st["status"] in ("done", "object_failed") and f.is_file() and sha256_of(f) == st.get("sha256")

    def update(self, unit: WorkUnit, **fields) -> None:
        self.entry(unit).update(fields)

    def counts(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for st in self.data["units"].values():
            out[st["status"]] = out.get(st["status"], 0) + 1
        return out

    def save(self) -> None:
        self.data["summary"] = self.counts()
        atomic_write_json(self.path, self.data)


def _is_manifest(data) -> bool:
    return (isinstance(data, dict) and data.get("format") == FORMAT and isinstance(data.get("units"), dict)
            and all(isinstance(e, dict) and e.get("status") in STATUSES for e in data["units"].values()))


def iter_results(out: Path, units: list[WorkUnit] | None = None) -> Iterator[dict]:
    """The result files of the finished units (of `units`, or all in the manifest), checksums
    verified, one at a time (a dataset need not fit in memory)."""
    path = out / MANIFEST
    if not path.is_file():
        raise CotoError(f"{out}: no {MANIFEST}; not a run folder made by `coto bench` or `coto dataset`")
    try:
        data = json.loads(path.read_text())
    except (UnicodeDecodeError, ValueError) as err:
        data, why = None, f" ({err})"
    else:
        why = ""
    if not _is_manifest(data):
        raise CotoError(f"{path}: not a readable {FORMAT} manifest{why}; rerun the command that made it (same flags) "
                        "to rebuild it from its unit files")
    entries = data["units"]
    keys = [u.key for u in units] if units is not None else sorted(entries)
    for key in keys:
        st = entries.get(key, {})
        f = out / f"units/{key}.json"
        if st.get("status") in ("done", "object_failed") and f.is_file() and sha256_of(f) == st.get("sha256"):
            yield json.loads(f.read_text())


def read_results(out: Path, units: list[WorkUnit] | None = None) -> list[dict]:
    return list(iter_results(out, units))
