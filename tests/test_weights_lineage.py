"""Every shipped fine-tune names its init, and that init is the shipped file it was trained from (sha256),
or a committed record of an unshipped intermediate stage (`init_record`) that itself starts from one."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from planners.diffusion.weights import DEFAULT_DIR

ROOT = Path(__file__).resolve().parents[1]


def _shipped_init(meta: dict, name: str, depth: int = 0) -> str:
    """The shipped model a record's chain of inits starts from (checking every link's sha256 and data)."""
    assert depth < 5, f"{name}: init chain too long"
    init = meta["train_config"]["init_from"]
    if meta.get("init_record"):  # an intermediate stage, kept as its record only
        stage = json.loads((ROOT / meta["init_record"]).read_text())
        assert stage["weights_sha256"] == meta["init_sha256"], f"{name}: init_record is not its init"
        assert stage["dataset_sha256"] == meta["dataset_sha256"], f"{name}: stage trained on other data"
        return _shipped_init(stage, meta["init_record"], depth + 1)
    init_file = DEFAULT_DIR / f"{Path(init).name}.safetensors"
    assert init_file.is_file(), f"{name}: init {init} is not a shipped model"
    assert hashlib.sha256(init_file.read_bytes()).hexdigest() == meta["init_sha256"], name
    parent = json.loads((DEFAULT_DIR / f"{Path(init).name}.json").read_text())
    assert meta["dataset_sha256"] == parent["dataset_sha256"], f"{name}: trained on other data than its init"
    return Path(init).name


def test_each_shipped_fine_tune_records_the_shipped_init_it_started_from():
    fine_tunes = {}
    for record in sorted(DEFAULT_DIR.glob("*.json")):
        meta = json.loads(record.read_text())
        if not meta.get("train_config", {}).get("init_from"):
            continue
        assert meta["complete"], record.name
        fine_tunes[record.stem] = _shipped_init(meta, record.name)
    assert fine_tunes.get("v2") == "default" and fine_tunes.get("v3") == "v2"
