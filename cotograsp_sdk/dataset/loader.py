"""Stream a grasp dataset back (see docs/dataset.md).

    ds = GraspDataset("out/allegro-dev")
    for g, where in ds.records(): ...      # GraspRecord (record.py) and (hand, object) it belongs to
    arrays = ds.arrays()                   # numpy: joints (G, D), T_palm_objectfile (G, 4, 4), success (G,), ...
    torch_ds = ds.torch()                  # a torch.utils.data.Dataset of (joints, pose, success) tensors
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Iterator

import numpy as np

from cotograsp_sdk.engine.manifest import MANIFEST, iter_results
from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.record import GraspRecord, parse_records


class GraspDataset:
    def __init__(self, folder: str | Path):
        self.folder = Path(folder)
        path = self.folder / MANIFEST
        if not path.is_file():
            raise CotoError(f"{self.folder}: no {MANIFEST}; not a dataset folder made by `coto dataset`")
        try:
            manifest = json.loads(path.read_text())
        except (json.JSONDecodeError, UnicodeDecodeError) as err:
            raise CotoError(f"{path}: not a readable manifest ({err})") from None
        if not isinstance(manifest, dict) or manifest.get("kind") != "dataset":
            raise CotoError(f"{self.folder}: not a dataset made by `coto dataset` (manifest kind "
                            f"{manifest.get('kind') if isinstance(manifest, dict) else None!r})")
        self.protocol = (manifest.get("params") or {}).get("protocol")

    def records(self) -> Iterator[tuple[GraspRecord, dict]]:
        for r in iter_results(self.folder):  # checksum-verified unit files, one at a time
            u = r["unit"]
            for g in parse_records(r.get("grasps", []), f"{self.folder}/units/{u['hand']}/{u['object_name']}/{u['topology']}.json"):
                yield g, {"hand": u["hand"], "object": u["object_name"]}

    def __iter__(self) -> Iterator[GraspRecord]:
        return (g for g, _ in self.records())

    def arrays(self) -> dict[str, np.ndarray]:
        rows = list(self.records())
        if not rows:
            return {"joint_names": np.array([]), "joints": np.zeros((0, 0)), "T_palm_objectfile": np.zeros((0, 4, 4)),
                    "success": np.zeros(0, bool), "requested": np.array([]), "recognised": np.array([]),
                    "object": np.array([])}
        names = list(rows[0][0].joints)
        return {
            "joint_names": np.array(names),
            "joints": np.array([[g.joints[n] for n in names] for g, _ in rows]),
            "T_palm_objectfile": np.array([g.T_palm_objectfile for g, _ in rows]),
            "success": np.array([g.held(self.protocol) if self.protocol else False for g, _ in rows]),
            "requested": np.array([g.requested_topology for g, _ in rows]),
            "recognised": np.array([g.recognition.label if g.recognition else "none" for g, _ in rows]),
            "object": np.array([w["object"] for _, w in rows]),
        }

    def torch(self):
        import torch
        from torch.utils.data import TensorDataset

        a = self.arrays()
        return TensorDataset(torch.tensor(a["joints"], dtype=torch.float32),
                             torch.tensor(a["T_palm_objectfile"], dtype=torch.float32),
                             torch.tensor(a["success"]))
