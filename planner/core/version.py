"""ftplan's version, looked up in one place (the CLI's ``--version``, ``planner.__version__`` and
plan.json's ``ftplan_version``)."""

from __future__ import annotations

from importlib import metadata


def ftplan_version() -> str:
    """The installed distribution's version (``"unknown"`` when running from an uninstalled tree)."""
    try:
        return metadata.version("ftplan")
    except metadata.PackageNotFoundError:  # pragma: no cover - running from an uninstalled tree
        return "unknown"
