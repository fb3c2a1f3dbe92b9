"""Installed package versions, for the run information that reports and fixtures carry."""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version


def package_version(distribution: str = "litmus") -> str:
    """The installed version of ``distribution``, or "not installed" (a source tree run without installing)."""
    try:
        return version(distribution)
    except PackageNotFoundError:
        return "not installed"
