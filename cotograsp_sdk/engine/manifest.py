"""The run manifest: parameters, versions and every unit's status, rewritten atomically after
each unit. A unit counts as done only when its file exists with the recorded sha256."""

from __future__ import annotations

import json
import platform
from pathlib import Path
from typing import Iterator

from cotograsp_sdk import __version__
from cotograsp_sdk.engine.execute import sha256_of
from cotograsp_sdk.engine.unit import WorkUnit
from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.io import atomic_write_json

MANIFEST = "manifest.json"
FORMAT = "cotograsp-run/1"
#: Unit statuses in the manifest.
STATUSES = ("pending", "running", "retrying", "done", "object_failed", "failed")


class Manifest:
    def __init__(self, out: Path, kind: str, params: dict, units: list[WorkUnit]):
        """kind: "bench" or "dataset"; params: what defines the run (a resume must match them)."""
        self.path = out / MANIFEST
        self.out = out
        if self.path.is_file():
            data = self._read()
            if data.get("kind") != kind or data.get("params") != params:
                raise CotoError(f"{out} holds a {data.get('kind')} run made with other parameters {data.get('params')}; "
                                "use a new --out")
        else:
            data = {"format": FORMAT, "kind": kind, "params": params, "units": {}}
        data["versions"] = {"sdk": __version__, "python": platform.python_version()}
        for u in units:
            data["units"].setdefault(u.key, {"status": "pending", "attempts": 0})
        self.data = data

    def _read(self) -> dict:
        try:
            data = json.loads(self.path.read_text())
        except (json.JSONDecodeError, UnicodeDecodeError) as err:
            raise CotoError(f"{self.path}: not a readable manifest ({err}); move it away and rerun (finished units "
                            "are then run again), or use a new --out") from None
        if not isinstance(data, dict) or data.get("format") != FORMAT or not isinstance(data.get("units"), dict):
            raise CotoError(f"{self.path}: not a {FORMAT} manifest; use a new --out")
        return data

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


def iter_results(out: Path, units: list[WorkUnit] | None = None) -> Iterator[dict]:
    """The result files of the finished units (of `units`, or all in the manifest), checksums
    verified, one at a time (a dataset need not fit in memory)."""
    path = out / MANIFEST
    if not path.is_file():
        raise CotoError(f"{out}: no {MANIFEST}; not a run folder made by `coto bench` or `coto dataset`")
    try:
        entries = json.loads(path.read_text())["units"]
        keys = [u.key for u in units] if units is not None else sorted(entries)
    except (json.JSONDecodeError, UnicodeDecodeError, KeyError, TypeError, AttributeError) as err:
        raise CotoError(f"{path}: not a readable manifest ({err!r})") from None
    for key in keys:
        st = entries.get(key, {})
        f = out / f"units/{key}.json"
        if st.get("status") in ("done", "object_failed") and f.is_file() and sha256_of(f) == st.get("sha256"):
            yield json.loads(f.read_text())


def read_results(out: Path, units: list[WorkUnit] | None = None) -> list[dict]:
    return list(iter_results(out, units))
