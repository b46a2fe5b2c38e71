"""Contact-topology templates (templates/M*.yaml) and their resolution on a given hand.

On a hand without some zones a topology keeps the zones the hand has; a topology
that then equals a lower-numbered one is dropped and asking for it names the one
that replaces it (Allegro: M6 becomes M5, so Allegro has 20 topologies).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Annotated, Literal

from annotated_types import Len
from pydantic import Field, model_validator

from cotograsp_sdk.embodiment.loading import parse_model
from cotograsp_sdk.embodiment.schema import StrictModel
from cotograsp_sdk.errors import SpecError, UnknownNameError
from cotograsp_sdk.zones import NUM_ZONES, PALM_ZONE_IDS

TEMPLATE_SCHEMA_VERSION = 1
GROUPS = ("power", "precision", "object-specific")


class TopologyTemplate(StrictModel):
    schema_version: Literal[1]
    id: str = Field(pattern=r"^M[1-9][0-9]*$")
    name: str
    description: str
    feix: Annotated[list[int], Len(1)] = Field(description="Feix et al. grasp types this topology covers")
    zones: Annotated[list[Annotated[int, Field(ge=1, le=NUM_ZONES)]], Len(1)]
    group: Literal["power", "precision", "object-specific"]
    palm: bool

    @model_validator(mode="after")
    def _palm_flag_matches_zones(self) -> "TopologyTemplate":
        has_palm = any(z in PALM_ZONE_IDS for z in self.zones)
        if self.palm != has_palm:
            raise ValueError(f"palm: {self.palm} contradicts the zones (palm zones 1..7 present: {has_palm})")
        return self

    @property
    def number(self) -> int:
        return int(self.id[1:])


def templates_dir() -> Path:
    return Path(str(resources.files("cotograsp_templates")))


def load_templates(folder: Path | None = None) -> list[TopologyTemplate]:
    """All templates of `folder` (default: the shipped templates/), sorted M1, M2, ..."""
    folder = folder or templates_dir()
    paths = sorted(folder.glob("M*.yaml"))
    out = [parse_model(p, TopologyTemplate, TEMPLATE_SCHEMA_VERSION)[0] for p in paths]
    ids = [t.id for t in out]
    for p, t in zip(paths, out):
        if p.stem != t.id:
            raise SpecError(str(p), [(None, "id", f"id {t.id!r} does not match the file name {p.name}")])
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise SpecError(str(folder), [(None, "id", f"topology ids defined twice: {dup}")])
    return sorted(out, key=lambda t: t.number)


@lru_cache(maxsize=1)
def default_templates() -> tuple[TopologyTemplate, ...]:
    return tuple(load_templates())


@dataclass(frozen=True)
class HandTopology:
    """A template as it applies to one hand."""

    template: TopologyTemplate
    zones: frozenset[int]  # the template's zones that this hand has

    @property
    def id(self) -> str:
        return self.template.id


class HandTopologies:
    """The topologies valid on a hand (zones restricted to the hand's, duplicates dropped)."""

    def __init__(self, hand_zone_ids: list[int], hand_name: str = "this hand", templates=None):
        self.hand_name = hand_name
        self.valid: list[HandTopology] = []
        self.replaced: dict[str, str] = {}  # dropped id -> the id that replaces it
        self.unsupported: dict[str, str] = {}  # id -> why
        hand_zones = set(hand_zone_ids)
        for t in templates or default_templates():
            zones = frozenset(t.zones) & hand_zones
            twin = next((v for v in self.valid if v.zones == zones), None)
            if not zones:
                self.unsupported[t.id] = f"{hand_name} has none of its zones"
            elif twin is not None:
                self.replaced[t.id] = twin.id
            else:
                self.valid.append(HandTopology(t, zones))
        self._by_id = {v.id: v for v in self.valid}
        self._by_feix = {f: v for v in self.valid for f in v.template.feix}
        for t in templates or default_templates():
            if t.id in self.replaced:
                for f in t.feix:
                    self._by_feix.setdefault(f, self._by_id[self.replaced[t.id]])

    def ids(self) -> list[str]:
        return [v.id for v in self.valid]

    def __len__(self) -> int:
        return len(self.valid)

    def get(self, name: str) -> HandTopology:
        """By `M3`, `m3` or Feix number `F24`; errors list the valid names."""
        key = name.strip().upper()
        valid = ", ".join(self.ids())
        m = re.fullmatch(r"F(\d+)", key)
        if m:
            found = self._by_feix.get(int(m.group(1)))
            if found is None:
                raise UnknownNameError(f"no topology of {self.hand_name} covers Feix type {m.group(1)}; valid: {valid} or F1..F33")
            return found
        if key in self._by_id:
            return self._by_id[key]
        if key in self.replaced:
            raise UnknownNameError(f"{key} equals {self.replaced[key]} on {self.hand_name} (it lacks the other zones); "
                                   f"use {self.replaced[key]}. Valid topologies: {valid}")
        if key in self.unsupported:
            raise UnknownNameError(f"{key} is not supported on {self.hand_name}: {self.unsupported[key]}. Valid: {valid}")
        raise UnknownNameError(f"unknown topology {name!r}; valid topologies for {self.hand_name}: {valid} (or a Feix number like F24)")


@lru_cache(maxsize=64)
def _topologies(zone_ids: tuple[int, ...], hand_name: str) -> HandTopologies:
    return HandTopologies(list(zone_ids), hand_name)


def topologies_of(embodiment) -> HandTopologies:
    """The topology table of an embodiment, built once per process (Hand.topologies reads it)."""
    return _topologies(tuple(embodiment.spec.zone_ids()), embodiment.name)
