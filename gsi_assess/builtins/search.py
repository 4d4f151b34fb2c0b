"""Built-in search strategies (none yet: see issue 4)."""

from __future__ import annotations

from gsi_assess import hookimpl


@hookimpl
def gsi_assess_search_strategies():
    return []
