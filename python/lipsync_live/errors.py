"""The error type of the package: every message starts with ``lipsync-live: ``."""

ERROR_PREFIX = "lipsync-live: "


class LipSyncError(ValueError):
    """Invalid options or input. The message says what was expected and what was received.

    Args:
        message: What went wrong, without the prefix (it is added here).
        code: A stable machine-readable code, e.g. ``invalid-option``.
    """

    def __init__(self, message: str, code: str = "invalid-option") -> None:
        super().__init__(ERROR_PREFIX + message)
        self.code = code
