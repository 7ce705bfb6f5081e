"""The one exception type for bad input: the CLI turns it into a one-line message and exit status 2."""


class UserError(Exception):
    """Input the user can fix (bad file, bad value, existing output). Message is one line, names the field."""
