"""CoToGrasp embodiment plugin: the allegro hand (see README.md next to this package)."""

from pathlib import Path

from cotograsp_sdk.plugins import hookimpl

SPEC_PATH = Path(__file__).with_name("embodiment.yaml")


@hookimpl
def cotograsp_register_embodiments(registry):
    registry.add_yaml(SPEC_PATH)
