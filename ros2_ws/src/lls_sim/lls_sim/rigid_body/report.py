"""What an analysis command returns: its data (for ``--json``) and the text it prints."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Report:
    """The result of one ``lls_analysis`` subcommand: ``data`` as JSON-ready values, ``text`` for people."""

    data: dict
    text: str
