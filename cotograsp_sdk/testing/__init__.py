"""Reusable test suites. A third-party hand package runs the embodiment contract with:

    # tests/test_contract.py of your plugin package
    import pytest
    from cotograsp_sdk.testing.contract import *  # noqa: F401,F403

    @pytest.fixture(scope="session")
    def embodiment_name():
        return "myhand"
"""
