"""The committed study tables (docs/studies/) regenerate identically
(examples/studies/check_regenerated.py): the fast study here (slow marker: ~25 s on 2 idle
workers), every study by ``python examples/studies/check_regenerated.py``."""

from __future__ import annotations

import pytest

from conftest import ROOT, study_module


@pytest.fixture(scope="module")
def check():
    yield from study_module("check_regenerated")


def test_only_the_wall_times_are_masked(check):
    text = "\n".join(["| mu | ours (%) | time (s) |", "|---|---|---|",
                      "| 0.15 | 13.7 | 41.2 |", "",
                      "| run | iterations, trims, done after |", "|---|---|",
                      "| a | 2, 5, 3.1 s |", "SLSQP (3 iterations, 120 s). 0.5 deg"])
    assert check.masked(text) == ["| mu | ours (%) | time (s) |", "|---|---|---|",
                                  "| 0.15 | 13.7 |<t>|", "",
                                  "| run | iterations, trims, done after |", "|---|---|",
                                  "| a | 2, 5, <t> s |", "SLSQP (3 iterations, <t> s). 0.5 deg"]
    # a changed result is not masked
    assert check.masked("| 0.15 | 13.8 | 41.2 |") != check.masked("| 0.15 | 13.7 | 41.2 |")


def test_every_committed_table_has_its_study(check):
    written = {f for _, files in check.STUDIES.values() for f in files}
    committed = {p.name for p in (ROOT / "docs" / "studies").iterdir() if p.suffix in (".md", ".json")}
    assert committed == written


@pytest.mark.slow
def test_ch4_articulated_table_regenerates_identically(check):
    assert check.main(["ch4_articulated", "--workers", "1"]) == 0
