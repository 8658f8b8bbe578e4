"""acokit's built-in strategy plugins.

This package reaches acokit exactly as a third-party package would: through the ``acokit``
entry-point group (see ``pyproject.toml``), whose hook below registers every plugin class
listed in a module's ``PLUGINS`` and every variant in a module's ``VARIANTS``.
"""

import importlib
import pkgutil

import acokit


@acokit.hookimpl
def acokit_register(registry: "acokit.Registry") -> None:
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        module = importlib.import_module(f"{__name__}.{info.name}")
        for cls in getattr(module, "PLUGINS", ()):
            registry.plugin(cls)
        for spec in getattr(module, "VARIANTS", ()):
            registry.variant(**spec)
