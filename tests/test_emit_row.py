"""emit_row: the measurement scripts' one JSON line per result, printed and appended (never overwritten)."""

import json

from simplan.outputs import emit_row


def test_a_row_is_printed_and_appended_after_what_the_file_held(tmp_path, capsys):
    rows = tmp_path / "rows.jsonl"
    rows.write_text(json.dumps({"kept": 1}) + "\n")
    emit_row({"step": 3, "w1_m": 0.25}, rows)
    emit_row({"step": 4}, None)  # no file: printed only
    assert [json.loads(x) for x in capsys.readouterr().out.splitlines()] == [{"step": 3, "w1_m": 0.25}, {"step": 4}]
    assert [json.loads(x) for x in rows.read_text().splitlines()] == [{"kept": 1}, {"step": 3, "w1_m": 0.25}]
