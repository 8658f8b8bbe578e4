"""One exception family: every user mistake is an ``AcokitError`` with a one-line message
that names the thing, the rule and the value."""


class AcokitError(Exception):
    """Base of every error acokit raises on purpose."""


class ConfigError(AcokitError, ValueError):
    """A variant, plugin parameter or experiment spec breaks a rule."""


class MapError(AcokitError, ValueError):
    """A map or scenario file is missing or malformed, or a point is unusable."""


class PluginError(AcokitError):
    """A plugin is unknown, conflicts with another, or raised while running."""
