"""Exceptions shared by every stacktamp layer."""


class StacktampError(Exception):
    """Base class for stacktamp errors."""


class InputError(StacktampError):
    """Bad user input (file, field, value); the CLI reports it and exits with status 2."""
