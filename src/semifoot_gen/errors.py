"""Exceptions raised by the runtime."""


class ParameterError(ValueError):
    """Unphysical or malformed parameters; the message lists every problem, ``.problems`` holds them one by one."""

    def __init__(self, message, problems=None):
        super().__init__(message)
        self.problems = list(problems) if problems is not None else [str(message)]


class InputError(ValueError):
    """A state, angle or grid argument of the wrong shape, or not finite."""


class InputTypeError(InputError, TypeError):
    """An argument of the wrong type (a non-controller as controller, parameters of another model); both a
    ValueError (like every bad input) and a TypeError."""


class KernelManifestError(RuntimeError):
    """The generated kernels do not match their manifest or the derive sources."""


class WalkingError(RuntimeError):
    """A single run did not walk the requested steps; ``.result`` holds what it did."""

    def __init__(self, message, result=None):
        super().__init__(message)
        self.result = result


class CapabilityError(TypeError):
    """The model has no such capability (e.g. no knee-strike); the message names both."""


class OutputError(OSError):
    """An output file or folder could not be written (``filename`` names it); the old file, if any, is intact."""


class WorkerError(RuntimeError):
    """Worker processes died (killed, out of memory) more often than the retries allow; finished work is kept."""
