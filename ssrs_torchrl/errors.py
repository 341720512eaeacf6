"""The one exception users see for bad input."""


class ConfigError(ValueError):
    """A config value that cannot work; the message names the key and the fix."""
