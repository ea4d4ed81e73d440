"""The CLI's human tables print cells, headers and titles as written (rich markup escaped, not interpreted)."""

import io
import sys

from mobilecosim.cli._common import print_table


def _printed(monkeypatch, rows, title=None):
    buf = io.StringIO()
    monkeypatch.setattr(sys, "stdout", buf)
    print_table(rows, title=title)
    return buf.getvalue()


def test_brackets_in_cells_headers_and_title_survive(monkeypatch):
    # "[r/min]" and "[bold]" are rich markup tags: unescaped, rich swallows the first and styles the second away
    out = _printed(
        monkeypatch,
        [{"speed [r/min]": "1500 [r/min]", "note": "[bold]x"}],
        title="steady [kW]",
    )
    assert "speed [r/min]" in out
    assert "1500 [r/min]" in out
    assert "[bold]x" in out
    assert "steady [kW]" in out


def test_floats_keep_their_format(monkeypatch):
    out = _printed(monkeypatch, [{"p_bar": 123.456789}])
    assert "123.5" in out
