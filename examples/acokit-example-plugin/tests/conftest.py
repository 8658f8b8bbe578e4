"""acokit's pytest plugin is opt-in: this line makes pytest rewrite the asserts of
`acokit.testing.PluginConformance`, so that a failing conformance check shows its values."""

pytest_plugins = ["acokit.testing"]
