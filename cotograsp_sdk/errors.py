"""One exception family, so the CLI can turn any of them into a clear message and exit code."""


class CotoError(Exception):
    """A user-facing error. `str(err)` is the whole message, remedy included."""

    exit_code = 1


class SpecError(CotoError):
    """An embodiment YAML (or a template file) is invalid.

    `problems` is a list of (line, key_path, message); line is 1-based or None.
    """

    def __init__(self, file: str, problems: list[tuple[int | None, str, str]]):
        self.file = file
        self.problems = problems
        lines = [f"invalid file {file}:"]
        for line, key, msg in problems:
            where = f"{file}:{line}" if line else file
            lines.append(f"  {where}  {key or '<root>'}  {msg}")
        super().__init__("\n".join(lines))


class UnknownNameError(CotoError):
    """A name (hand, topology, object set) that does not exist; the message lists valid ones."""


class PluginConflictError(CotoError):
    """Two providers registered the same embodiment name."""


class CheckpointMismatchError(CotoError):
    """A network checkpoint does not belong to the embodiment it is loaded for."""
