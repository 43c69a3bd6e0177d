"""Exceptions every capability raises; each carries the SPEC §2 exit status the CLI reports."""


class DualcarryError(Exception):
    """Base of dualcarry's own errors. ``exit_code`` is the status the CLI exits with."""

    exit_code = 1


class InputError(DualcarryError, ValueError):
    """Bad input or usage: a broken file, an invalid parameter (exit status 2)."""

    exit_code = 2


class JobFailed(DualcarryError):
    """The job ran and failed: no path within the limits, a device that answers wrongly (exit status 1)."""

    exit_code = 1
