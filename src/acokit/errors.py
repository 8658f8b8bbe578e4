"""One exception family: every user mistake is an ``AcokitError`` with a one-line message
that names the thing, the rule and the value."""


class AcokitError(Exception):
    """Base of every error acokit raises on purpose. Its message is one line whatever the
    values quoted in it (a name read from a file may hold a line break): breaks print as
    ``\\n``."""

    def __str__(self) -> str:
        return super().__str__().replace("\r", "\\r").replace("\n", "\\n")


class ConfigError(AcokitError, ValueError):
    """A variant, plugin parameter or experiment spec breaks a rule."""


class MapError(AcokitError, ValueError):
    """A map or scenario file is missing or malformed, or a point is unusable."""


class PluginError(AcokitError):
    """A plugin is unknown, conflicts with another, or raised while running."""
