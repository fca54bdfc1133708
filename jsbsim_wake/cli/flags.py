"""Library argument names -> this command line's flags, in error messages.

The library names its own arguments in an :class:`~jsbsim_wake.errors.InputError`
(``duration_s: must be > 0``, ``scheduler 10.0.0.1:8786: connection refused``);
a command that passed them from its options shows the flag instead
(``--duration: ...``, ``--scheduler 10.0.0.1:8786: ...``).  Only a message's
leading name is replaced: the rest is the library's words.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

from jsbsim_wake.errors import InputError

_LEADING_NAME = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)(?=[: ])")


def with_flags(exc: InputError, flags: Mapping[str, str]) -> InputError:
    """``exc`` with its leading library name replaced by its flag in ``flags`` (else ``exc`` itself)."""
    text = str(exc)
    m = _LEADING_NAME.match(text)
    if m is None or m.group(1) not in flags:
        return exc
    return InputError(flags[m.group(1)] + text[m.end():])


__all__ = ["with_flags"]
