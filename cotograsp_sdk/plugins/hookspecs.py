"""The hooks a CoToGrasp plugin may implement. Each is documented with what goes in,
what comes back and when it is called; tests/test_plugins.py checks that every hook
here is documented and exercised.

A third-party hand package needs only this (plus an entry point in its pyproject:
`[project.entry-points.cotograsp] myhand = "myhand_plugin"`):

    from pathlib import Path
    from cotograsp_sdk.plugins import hookimpl

    @hookimpl
    def cotograsp_register_embodiments(registry):
        registry.add_yaml(Path(__file__).parent / "embodiment.yaml")
"""

from cotograsp_sdk.plugins import hookspec


@hookspec
def cotograsp_register_embodiments(registry) -> None:
    """Declare the embodiments (hands) this plugin provides.

    Called once per process, the first time any embodiment is looked up (the
    entry points themselves are imported lazily at that moment too).

    Args:
        registry: an `EmbodimentRegistry`; call `registry.add_yaml(path)` once per
            hand with the path of its embodiment YAML. The YAML is parsed fully
            only when the hand is first used, so registering is cheap.
    Returns:
        Nothing; a name registered by two providers is an error naming both.
    """
