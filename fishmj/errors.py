"""Error type for bad user input: the CLI turns it into exit status 2 and one stderr line."""


class InputError(ValueError):
    """A user-supplied value, file or name is bad; the message names it and what is expected."""


class PlantUnstable(InputError):
    """A plant's simulation went unphysical (MuJoCo's instability warnings) under the user's
    arguments or start; commands that know which argument set the start rephrase it."""
