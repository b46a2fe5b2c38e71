"""Why a simulated grasp failed, as one class of the failure funnel (metrics/funnel.py).

The classes follow the physics check's order (physics/simulate.py): a grasp too deep in the
object is not simulated; then the hand closes, the object settles, and is pushed along each
direction in turn."""

from __future__ import annotations

from cotograsp_sdk.physics.protocol import Protocol
from cotograsp_sdk.record import SimulationRecord

HELD = "held"
INITIAL_PENETRATION = "initial penetration"
LOST_CONTACT = "lost contact while closing"
TURNED = "turned"
CONTACT_FORCE = "contact force"
TIME_LIMIT = "time limit"
MOVED_PREFIX = "moved under "  # + the direction, e.g. "moved under +x"


def untouched_after_closing(sim: SimulationRecord) -> bool:
    """No hand-object contact left after closing and settling: nothing holds the object. None of
    the 839 such strict simulations of the dev runs at 4 grasps per cell (both hands) held. `sim`
    a SimulationRecord or the simulator's SimResult (the same fields)."""
    return sim.contacts == 0


def lost_contact(sim: SimulationRecord, proto: Protocol) -> bool:
    """The funnel's "lost contact while closing": untouched after the closing, or the object
    already left the grasp (moved proto.max_displacement_m, the push test's own limit) before any
    push, whatever the first push then did. The synthesis closing check
    (SynthesisOptions.closing_check) refuses on this test: of the grasps that passed a check on
    contact alone in the first 10 dev objects' runs, those moved 2 cm or more while closing held
    under strict 39 % (Shadow, 22 of 57) and 69 % (Allegro, 25 of 36) of the time, the others
    82 % and 89 %."""
    return untouched_after_closing(sim) or sim.closing_displacement_m >= proto.max_displacement_m


def physics_outcome(sim: SimulationRecord, proto: Protocol) -> str:
    """HELD or the failure class of one simulation under `proto`."""
    if sim.success:
        return HELD
    reason = sim.reason
    if reason.startswith("initial penetration"):
        return INITIAL_PENETRATION
    if reason.startswith("contact force"):
        return CONTACT_FORCE
    if reason.startswith("over the"):
        return TIME_LIMIT
    if lost_contact(sim, proto):
        return LOST_CONTACT
    if reason.startswith("turned"):
        return TURNED
    if reason.startswith("moved"):
        return MOVED_PREFIX + reason.rsplit(" ", 1)[-1]
    return reason
