"""Physics-check presets (evaluation.md): `cotograsp` (parity with the authors' validator)
and `strict` (as common peer benchmarks)."""

from __future__ import annotations

from dataclasses import dataclass, replace

from cotograsp_sdk.errors import UnknownNameError

#: Six test directions, one after the other (object frame = world frame = palm frame).
DIRECTIONS = ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1))


@dataclass(frozen=True)
class Protocol:
    name: str
    force_n: float  # constant external force on the object
    friction: float  # Coulomb friction of every hand-object contact (simulate.py: HAND_FRICTION)
    hold_s: float  # per direction
    max_displacement_m: float = 0.02  # success: the object stays within this of its settled position
    max_rotation_deg: float | None = None  # strict: also report/require < 15 deg
    max_contact_force_n: float = 500.0  # above: severe interpenetration, failure
    max_initial_penetration_m: float = 0.01  # grasps penetrating deeper are rejected before simulating
    object_mass_kg: float = 0.1
    spinning_friction: float = 0.02  # torsional friction of a contact (Bullet's coefficient)
    time_step_s: float = 1 / 500  # fixed step, 100 solver iterations: stable for light objects and fingertips
    solver_iterations: int = 100
    close_s: float = 0.25  # pre-grasp -> grasp, and grasp -> squeeze, each
    settle_s: float = 0.2
    wall_limit_s: float = 60.0  # bounded time per grasp
    # A push's hold ends early once the object has come to rest under it: moved less than
    # rest_speed_m_s and turned less than rest_turn_deg_s over rest_window_s (checked every
    # 0.1 s). None (both presets): every hold runs its full hold_s, as evaluation.md asks; with
    # 0.2 s, 3 of 150 strict outcomes differ (docs/results.md). 1 mm/s creeps 2 mm over a strict
    # hold, a tenth of the 2 cm limit; 0.5 deg/s turns 1 deg, a fifteenth of strict's 15 deg.
    rest_window_s: float | None = None
    rest_speed_m_s: float = 0.001
    rest_turn_deg_s: float = 0.5
    # How the hand closes after reaching the grasp (physics/simulate.py): "balanced" closes each
    # finger near the object until it presses with forces about squeeze.contact_force_n that
    # balance on the object (closing_forces.py; on 328 dev cells strict held 118 -> 122 of 160
    # Allegro and 57 -> 63 of 168 Shadow grasps, docs/results.md); "force" with that force on
    # every finger (until 2026-12-21); "least-push" as "balanced", but where no balance exists
    # the forces that push the object least (closing_forces.py) instead of F on every finger
    # (measured neutral, 46 vs 46 of 86 grasps, docs/physics.md); "squeeze" drives to the
    # record's squeezed joints at full URDF effort (the seed's execution aid, for ablation).
    closing: str = "balanced"


PROTOCOLS = {
    "cotograsp": Protocol("cotograsp", force_n=0.05, friction=3.0, hold_s=1.0),
    "strict": Protocol("strict", force_n=0.98, friction=0.6, hold_s=2.0, max_rotation_deg=15.0),
}


#: Closings a protocol name may ask for after a colon: `strict:squeeze`.
CLOSINGS = ("balanced", "least-push", "force", "squeeze")
#: A protocol name ending in this holds each push only until the object is at rest: `strict+rest`.
REST_SUFFIX = "+rest"
#: Its Protocol.rest_window_s (seconds): two reads of the pose 0.1 s apart, both still. With it,
#: 147 of 150 strict and 150 of 150 cotograsp outcomes matched the full holds (docs/results.md).
REST_WINDOW_S = 0.2


def protocol(name: str) -> Protocol:
    """A preset by name; `PRESET:CLOSING` is that preset with another closing (an ablation), and
    a trailing `+rest` ends each push's hold once the object is at rest (faster; not the spec's)."""
    rest = name.endswith(REST_SUFFIX)
    preset, _, closing = (name[:-len(REST_SUFFIX)] if rest else name).partition(":")
    if preset not in PROTOCOLS:
        raise UnknownNameError(f"unknown protocol {name!r}; valid: {', '.join(PROTOCOLS)}, optionally followed by "
                               f":{'|'.join(CLOSINGS)} (the closing) and {REST_SUFFIX} (holds end at rest)")
    if closing and closing not in CLOSINGS:
        raise UnknownNameError(f"unknown closing {closing!r} in protocol {name!r}; valid: {', '.join(CLOSINGS)}")
    if not (rest or closing):
        return PROTOCOLS[preset]
    return replace(PROTOCOLS[preset], name=name, closing=closing or PROTOCOLS[preset].closing,
                   rest_window_s=REST_WINDOW_S if rest else None)
