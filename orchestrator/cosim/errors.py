"""The one exception type for a user's mistakes (an input, a file, an option): a command reports it
in one line and exits with status 2. Anything else that escapes is a fault of the program."""


class UserError(Exception):
    """A mistake in what the user gave: the message names the file, option or variable at fault."""
