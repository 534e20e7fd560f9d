"""The package version, one place for pyproject.toml, reports and ``--version``."""

__version__ = "0.1.0"
