"""The canonical contact zones shared by every hand (taxonomy.md; Gonzalez et al.) and the
counts derived from them. A hand declares which of these it has and where they are; the
core never needs more. Every other module reads the counts from here.
"""

from __future__ import annotations

#: id -> (name, part)
ZONES: dict[int, tuple[str, str]] = {
    1: ("palm_proximal_ulnar", "palm"),
    2: ("palm_thenar", "palm"),
    3: ("palm_mid_central", "palm"),
    4: ("palm_mid_radial", "palm"),
    5: ("palm_distal_ulnar", "palm"),
    6: ("palm_distal_middle", "palm"),
    7: ("palm_distal_index", "palm"),
    8: ("index_proxmid_ulnar", "index"),
    9: ("index_proxmid_radial", "index"),
    10: ("index_distal_ulnar", "index"),
    11: ("index_distal_radial", "index"),
    12: ("middle_proxmid_ulnar", "middle"),
    13: ("middle_proxmid_radial", "middle"),
    14: ("middle_distal_ulnar", "middle"),
    15: ("middle_distal_radial", "middle"),
    16: ("ring_proxmid", "ring"),
    17: ("ring_distal", "ring"),
    18: ("little_proxmid", "little"),
    19: ("little_distal", "little"),
    20: ("thumb_proximal", "thumb"),
    21: ("thumb_middle", "thumb"),
    22: ("thumb_distal", "thumb"),
}


def zone_name(zone_id: int) -> str:
    return ZONES[zone_id][0]


#: Zone ids 1..NUM_ZONES; the network's class 0 is "no contact", so it has NUM_ZONES + 1 classes.
NUM_ZONES = len(ZONES)
ZONE_IDS = range(1, NUM_ZONES + 1)
NUM_CLASSES = NUM_ZONES + 1
PALM_ZONE_IDS = frozenset(z for z, (_, part) in ZONES.items() if part == "palm")
#: Hand part ("palm", "thumb", "index", ...) -> its zone ids, parts in name order.
PART_ZONE_IDS: dict[str, frozenset[int]] = {
    part: frozenset(z for z, (_, p) in ZONES.items() if p == part) for part in sorted({p for _, p in ZONES.values()})}
#: Template slots M1..M21 (templates/); the network has one embedding row per slot.
NUM_TEMPLATES = 21
