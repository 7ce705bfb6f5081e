"""YAML for input files: yaml.SafeLoader minus what hides mistakes or multiplies memory.

- Aliases are refused: nested anchors (`a: &a [*b, *b, ...]`) expand exponentially into the values
  and into any message that quotes them (the "billion laughs"); a scenario never needs them.
- Duplicate keys are refused instead of keeping the last one silently.
- Floats follow YAML 1.2 as well (`2e0`, `1e-3`, `.5`): YAML 1.1 reads an exponent without a dot as a
  string, which only ever surprised people.
- The file is read only up to limits.FILE_MAX_BYTES.
"""

from __future__ import annotations

import re
from pathlib import Path

import yaml

from simplan import limits
from simplan.errors import UserError
from simplan.limits import short


class StrictSafeLoader(yaml.SafeLoader):
    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise UserError(f"line {event.start_mark.line + 1}: YAML aliases (*name) are not accepted; write the value out")
        return super().compose_node(parent, index)

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                duplicate = key in seen
            except TypeError:  # an unhashable key (a list): SafeLoader refuses it below
                continue
            if duplicate:
                raise UserError(f"line {key_node.start_mark.line + 1}: duplicate key {short(key)}")
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


StrictSafeLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)


def load_yaml_text(text: str, source: str):
    try:
        return yaml.load(text, Loader=StrictSafeLoader)  # noqa: S506 (a SafeLoader subclass)
    except UserError as e:
        raise UserError(f"{short(source)}: {e}") from None
    except yaml.YAMLError as e:
        raise UserError(f"{short(source)}: {_yaml_problem(e)}") from None
    except RecursionError:
        raise UserError(f"{short(source)}: YAML nested too deeply") from None


def _yaml_problem(e: yaml.YAMLError) -> str:
    """Where and what: the first line of PyYAML's message was its context ('while scanning for the next
    token'), without the line, the column or the problem (a tab: 'found character '\\t' that cannot start
    any token')."""
    mark = getattr(e, "problem_mark", None)
    problem = getattr(e, "problem", None) or (str(e).strip().splitlines() or [type(e).__name__])[0]
    context = getattr(e, "context", None)
    if context and problem.startswith("but "):  # 'expected a single document in the stream, but found …'
        problem = f"{context}, {problem}"
    where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
    hint = "; YAML indents with spaces, not tabs" if "'\\t'" in problem else ""
    return f"{where}not valid YAML ({problem[:120]}{hint})"


def load_yaml_file(path: Path):
    """Parse a YAML file (bounded size) with StrictSafeLoader; one-line UserErrors."""
    try:
        with open(path, "rb") as f:
            raw = f.read(limits.FILE_MAX_BYTES + 1)
    except OSError as e:
        raise UserError(f"cannot read {short(path)}: {e.strerror}") from None
    if len(raw) > limits.FILE_MAX_BYTES:
        raise UserError(f"{short(path)}: larger than {limits.FILE_MAX_BYTES // 2**20} MiB; not a scenario file")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise UserError(f"{short(path)}: not UTF-8 text") from None
    return load_yaml_text(text, str(path))
