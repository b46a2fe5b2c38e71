"""Stream a grasp dataset back (see docs/dataset.md).

    ds = GraspDataset("out/allegro-dev")
    for g in ds: ...                       # one dict per grasp (the grasp record + task fields)
    arrays = ds.arrays()                   # numpy: joints (G, D), T_palm_object (G, 4, 4), success (G,), ...
    torch_ds = ds.torch()                  # a torch.utils.data.Dataset of (joints, pose, success) tensors
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Iterator

import numpy as np

from cotograsp_sdk.dataset.run import MANIFEST
from cotograsp_sdk.errors import CotoError


class GraspDataset:
    def __init__(self, folder: str | Path):
        self.folder = Path(folder)
        path = self.folder / MANIFEST
        if not path.is_file():
            raise CotoError(f"{self.folder}: no {MANIFEST}; not a dataset folder made by `coto dataset`")
        self.manifest = json.loads(path.read_text())
        self.sim = self.manifest["params"]["sim"]

    def task_files(self) -> list[Path]:
        return [self.folder / "tasks" / f"{k}.json" for k, st in sorted(self.manifest["tasks"].items()) if st["status"] == "done"]

    def __iter__(self) -> Iterator[dict]:
        for f in self.task_files():
            data = json.loads(f.read_text())
            for g in data["grasps"]:
                yield {**g, "object": data["task"]["object_name"], "hand": data["task"]["hand"]}

    def arrays(self) -> dict[str, np.ndarray]:
        rows = list(self)
        if not rows:
            return {"joints": np.zeros((0, 0)), "T_palm_object": np.zeros((0, 4, 4)), "success": np.zeros(0, bool),
                    "requested": np.array([]), "recognised": np.array([]), "object": np.array([])}
        names = list(rows[0]["joints"])
        return {
            "joint_names": np.array(names),
            "joints": np.array([[g["joints"][n] for n in names] for g in rows]),
            "T_palm_object": np.array([g["T_palm_object"] for g in rows]),
            "success": np.array([bool(g.get("simulation", {}).get(self.sim or "", {}).get("success")) for g in rows]),
            "requested": np.array([g["requested_topology"] for g in rows]),
            "recognised": np.array([g["recognition"]["label"] for g in rows]),
            "object": np.array([g["object"] for g in rows]),
        }

    def torch(self):
        import torch
        from torch.utils.data import TensorDataset

        a = self.arrays()
        return TensorDataset(torch.tensor(a["joints"], dtype=torch.float32),
                             torch.tensor(a["T_palm_object"], dtype=torch.float32),
                             torch.tensor(a["success"]))
