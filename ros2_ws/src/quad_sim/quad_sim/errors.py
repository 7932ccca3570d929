"""Exceptions raised by the simulator core.

Every exception subclasses a builtin so callers can catch the generic kind
(``ValueError``, ``ArithmeticError``) without importing this module.
"""


class QuadSimError(Exception):
    """Base class of every quad_sim error."""


class ParameterError(QuadSimError, ValueError):
    """A vehicle, noise or fault parameter is missing, malformed or out of range.

    The message names the source (file or mapping), the key, the offending
    value and what was expected.
    """


class CommandError(QuadSimError, ValueError):
    """A rotor command is malformed.

    Attributes
    ----------
    reason : str
        ``"malformed"`` (wrong length or not numbers), ``"not_finite"`` or ``"negative"``.
    """

    def __init__(self, message: str, reason: str) -> None:
        super().__init__(message)
        self.reason = reason


class SingularAttitudeError(QuadSimError, ArithmeticError):
    """The integrated state left the domain of the ZYX Euler parametrisation.

    Raised when the vehicle turns over (cos(phi) cos(theta) <= 0, the seed's
    "reverse flight"), when |theta| reaches 89 deg (cos(theta) -> 0 makes eqs.
    4.36 and 4.38 singular) or when a state becomes non-finite; the vehicle is lost.
    """
