"""The embodiment contract run against every selected hand (see cotograsp_sdk/testing/contract.py)."""

from cotograsp_sdk.testing.contract import *  # noqa: F401,F403
