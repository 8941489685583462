"""agents/ has no import cycles (static analysis, function-level and relative imports included)."""

from __future__ import annotations

from pathlib import Path

import agents.cli


def test_agents_has_no_import_cycles(import_graph):
    assert import_graph.find_cycle(import_graph.graph(Path(agents.cli.__file__).parent)) is None
