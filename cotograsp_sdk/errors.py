"""One exception family, so the CLI can turn any of them into a clear message and exit code.

Exit codes of `coto` (docs/cli.md; tested in tests/test_cli_docs.py):
"""

#: Success.
EXIT_OK = 0
#: Bad input: a file, field, flag value or name that is wrong; the message says what is valid.
EXIT_BAD_INPUT = 1
#: Usage error: an unknown flag or a missing required argument (argparse).
EXIT_USAGE = 2
#: The command ran, but no grasp was found within the budget.
EXIT_NOTHING_FOUND = 3
#: `coto bench` / `coto dataset` finished, but some units failed after their retries.
EXIT_UNITS_FAILED = 4
#: Interrupted by Ctrl-C (SIGINT) or SIGTERM; what finished is kept and a rerun resumes.
EXIT_INTERRUPTED = 130


class CotoError(Exception):
    """A user-facing error. `str(err)` is the whole message, remedy included."""

    exit_code = EXIT_BAD_INPUT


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
