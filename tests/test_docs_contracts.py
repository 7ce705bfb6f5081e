"""The docs say where everything is: every docs/ entry is indexed in docs/README.md, local links resolve,
and every report.json key a run writes is named in docs/ARCHITECTURE.md."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

from controllers.safety import SafetyFilter
from planners.straight import StraightPlanner
from simplan.events import Event
from simplan.loop import LoopConfig, run_closed_loop
from simplan.outcome import build_report
from simplan.pipeline import execute_plan
from simplan.scenario import builtin

DOCS = Path(__file__).resolve().parents[1] / "docs"
ARCH = (DOCS / "ARCHITECTURE.md").read_text()


def test_every_docs_entry_is_indexed_as_hand_written_or_generated():
    index = (DOCS / "README.md").read_text()
    missing = [p.name for p in DOCS.iterdir() if p.name not in index]
    assert not missing, f"add to docs/README.md (hand-written or generated, and by what): {missing}"


def test_local_links_in_the_docs_index_and_architecture_resolve():
    for name in ("README.md", "ARCHITECTURE.md"):
        text = (DOCS / name).read_text()
        for target in re.findall(r"\]\(([^)#:]+)\)", text):
            assert (DOCS / target).exists(), f"docs/{name} links to missing {target}"


def _keys(d: dict, prefix: str = "") -> set[str]:
    return {prefix + k for k in d}


def test_every_report_key_is_documented():
    s = dataclasses.replace(builtin("swap-2"), events=(Event("stop", 0.5, robot=1),))
    plan = StraightPlanner().plan(s)
    opened = build_report(s, "straight", 0, plan=plan, **execute_plan(s, plan, safety_filter=True))
    # straight swap-2 plans cross, and the loop never follows a plan that fails the exact check: offset lanes
    lanes = dataclasses.replace(s, starts=s.starts + [[0, 1.0], [0, -1.0]])
    closed = run_closed_loop(lanes, StraightPlanner(), LoopConfig(time_limit=1.0, safety_filter=True)).report
    keys = _keys(opened) | _keys(closed)
    for section in ("plan", "timing", "execution", "closed_loop"):
        for rep in (opened, closed):
            keys |= _keys(rep.get(section, {}))
    keys |= _keys(closed["replans"][0]) | _keys(opened["execution"]["physics"])
    config = set(SafetyFilter().to_dict()) | {"enabled"}  # the filter's own config, documented with it
    keys |= _keys(opened["execution"]["safety_filter"]) - config
    missing = sorted(k for k in keys if f"`{k}`" not in ARCH)
    assert not missing, f"report.json keys not in docs/ARCHITECTURE.md's report table: {missing}"
