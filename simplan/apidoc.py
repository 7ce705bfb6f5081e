"""docs/api.md from the real signatures and docstrings of the public API (`simplan.__all__`).

    python -m simplan.apidoc > docs/api.md     # regenerate; tests/test_apidoc.py fails when it is stale
"""

from __future__ import annotations

import dataclasses
import inspect

import simplan

HEADER = """# Python API

Everything below is importable from the package top (`import simplan`). Generated from the code by
`python -m simplan.apidoc > docs/api.md`; a test fails when this page and the signatures disagree.
Bad input raises `simplan.UserError` with the same one-line message as the CLI's exit status 2.

```python
import simplan

run = simplan.run("swap-8", planner="diffusion", preset="fast", seed=0)   # plan → time → MuJoCo → report
print(run.success, run.report["execution"]["min_robot_distance_m"])
run.save("runs/swap-8")            # report.json, plan.npz, run.png, report.html — what `simplan run` writes
run.plot("swap-8.png")             # map, paths, closest approach, contacts, distance/tracking timelines
run.animate("swap-8.gif")          # drawn with matplotlib: no GL needed
```

A notebook shows a `Run` as a summary table with its picture, and an `Animation` as an inline video.
A walk-through that CI executes top to bottom: [quickstart.ipynb](quickstart.ipynb).
"""

FUNCTIONS = ("load_scenario", "make_scenario", "scenario_names", "planner_names", "make_plan", "time_plan",
             "run", "execute")  # fmt: skip
CLASSES = ("Run", "Animation", "Scenario", "Limits", "Plan", "Reference", "Execution", "Circle", "Box",
           "UserError")  # fmt: skip


def _signature(name: str, obj) -> str:
    sig = str(inspect.signature(obj)).replace("'", "")
    return f"{name}{sig}"


def _doc(obj) -> str:
    return inspect.cleandoc(obj.__doc__ or "")


def public_methods(cls) -> list[tuple[str, object]]:
    """Methods and properties defined by the class itself (not dunder, not private)."""
    out = []
    for name, member in vars(cls).items():
        if name.startswith("_") and name != "_repr_html_":
            continue
        if isinstance(member, property) or inspect.isfunction(member):
            out.append((name, member))
    return out


def render() -> str:
    parts = [HEADER, "## Functions\n"]
    for name in FUNCTIONS:
        fn = getattr(simplan, name)
        parts.append(f"### `simplan.{name}`\n\n```python\n{_signature(name, fn)}\n```\n\n{_doc(fn)}\n")
    parts.append("## Types\n")
    for name in CLASSES:
        cls = getattr(simplan, name)
        parts.append(f"### `simplan.{name}`\n")
        if dataclasses.is_dataclass(cls):
            fields = ", ".join(f"{f.name}: {_type(f.type)}" for f in dataclasses.fields(cls) if f.init)
            parts.append(f"dataclass fields: `{fields}`\n")
        doc = _doc(cls)
        if doc and not doc.startswith(f"{name}("):  # dataclass auto-docs repeat the fields
            parts.append(doc + "\n")
        for mname, member in public_methods(cls):
            if isinstance(member, property):
                parts.append(f"- `.{mname}` (property): {_first(member.fget)}")
            else:
                parts.append(f"- `.{_signature(mname, member).replace('(self, ', '(').replace('(self)', '()')}`: "
                             f"{_first(member)}")  # fmt: skip
        parts.append("")
    return "\n".join(parts).rstrip() + "\n"


def _type(t) -> str:
    return t if isinstance(t, str) else getattr(t, "__name__", str(t))


def _first(obj) -> str:
    doc = _doc(obj)
    return " ".join(doc.split("\n\n")[0].split()) if doc else ""


if __name__ == "__main__":
    print(render(), end="")
