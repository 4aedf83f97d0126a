"""The exceptions the engine raises, with the messages the command line prints."""


class StratotetherError(Exception):
    """Base of every error stratotether raises."""


class ScenarioError(StratotetherError, ValueError):
    """A scenario that cannot be used: a syntax error, a key out of range, a missing section."""


class WindFileError(StratotetherError, ValueError):
    """A wind series that cannot be read or flown: a bad file, a profile that ends below the
    target altitude, a time range that selects nothing."""


class OptionError(StratotetherError, ValueError):
    """A keyword argument out of its range (named as the command line spells the option)."""


class OutputError(StratotetherError, OSError):
    """An output file that cannot be written (or would overwrite an input)."""


class RunError(StratotetherError, RuntimeError):
    """A run that stopped with an error after it started."""
