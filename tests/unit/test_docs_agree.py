"""The docs say what the code does (issue 19): every study-config key is documented with its default and range,
the scenario profile ranges in docs/scenarios.md are the code's, and every summary figure of a run is explained."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from mobilecosim.cosim.scenario import PROFILE_RANGES
from mobilecosim.studies.config import SteadyCriterion, StudyConfig

DOCS = Path(__file__).resolve().parents[2] / "docs"


def _table_rows(text: str, heading: str) -> dict[str, list[str]]:
    """key -> cells of the markdown table under ``heading`` (a row may document several keys)."""
    sec = text.split(heading, 1)[1].split("\n## ", 1)[0]
    rows = {}
    for line in sec.splitlines():
        if line.startswith("| `"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            for k in re.findall(r"`([^`]+)`", cells[0]):
                rows[k] = cells
    return rows


def test_every_study_config_key_is_documented():
    rows = _table_rows((DOCS / "theory" / "steady_study.md").read_text(), "## Study config")
    keys = [k for k in StudyConfig.model_fields if k != "steady"] + [
        f"steady.{k}" for k in SteadyCriterion.model_fields
    ]
    assert sorted(rows) == sorted(keys)
    for k, f in [
        *StudyConfig.model_fields.items(),
        *((f"steady.{k}", v) for k, v in SteadyCriterion.model_fields.items()),
    ]:
        if k == "steady" or f.default is None:
            continue
        default = list(f.default) if isinstance(f.default, tuple) else [f.default]
        shown = [float(x) for x in re.findall(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?", rows[k][-1])]
        assert all(any(v == pytest.approx(d, rel=1e-12) for v in shown) for d in default), (k, default, rows[k][-1])


def test_the_load_pressure_range_in_the_docs_is_the_codes():
    """docs/scenarios.md said load_pressure_bar 0-400 while the code allowed 0-350."""
    key = "load_pressure_bar"
    rows = _table_rows((DOCS / "scenarios.md").read_text(), "# Scenario files")
    lo, hi = PROFILE_RANGES[key]
    assert f"{lo:g}–{hi:g}" in rows[key][2], rows[key]


def test_every_run_summary_figure_is_explained():
    import inspect

    from mobilecosim.studies import summary

    text = (DOCS / "scenarios.md").read_text()
    keys = re.findall(r'"(\w+)":', inspect.getsource(summary.run_summary))
    assert "shaft_momentum_residual_N_m_s" in keys
    missing = [
        k
        for k in keys
        if f"`{k}`" not in text
        and k
        not in (
            "machine",
            "machine_hash",
            "completed",
            "duration_s",
            "wall_s",
            "kind",
            "time_s",
            "speed_rpm",
            "limit_rpm",
            "message",
            "event",
        )
    ]
    assert not missing, missing
