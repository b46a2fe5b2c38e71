"""CoToGrasp SDK: contact-topology-conditioned grasp synthesis for robot hands.

Architecture (imports point downwards only):
    plugins/     where embodiments come from (entry points, local YAML store)
    embodiment/  the pydantic schema of a hand and its validation
    kinematics/  URDF -> batched FK, collision geometry, self-collision
    handprint/   handprint discretisation and the canonical workspace
    ops/         pure geometric helpers (FPS, Hilbert order, aligned distance)
None of these modules names a specific hand.
"""

__version__ = "0.1.0"

from cotograsp_sdk.errors import CotoError  # noqa: E402,F401
