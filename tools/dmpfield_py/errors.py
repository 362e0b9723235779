"""The tools' input error."""


class ToolError(Exception):
    """Bad input (a missing or malformed file, no build): the tool prints it on one line and
    exits 2."""
