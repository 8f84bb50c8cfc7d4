"""The one exception type for bad input.

:class:`UserError` is what a caller got wrong (an argument, an option, a config value, a
file): its message names the field and says what was expected. The CLI turns it into one
line and exit code 2; anything else is a bug and keeps its traceback. It subclasses
``ValueError``, so code that catches ``ValueError`` keeps working.
"""

from __future__ import annotations


class UserError(ValueError):
    """Bad input: the message names the field (``"--episodes: expected at least 1, got 0"``)."""
