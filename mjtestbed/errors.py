"""Errors that carry a message meant for the user."""


class ConfigError(ValueError):
    """Bad input: names the field, what was given and what is allowed. The CLI exits with code 2."""
