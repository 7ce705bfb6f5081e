"""Every shipped fine-tune names its init, and that init is the shipped file it was trained from (sha256)."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from planners.diffusion.weights import DEFAULT_DIR


def test_each_shipped_fine_tune_records_the_shipped_init_it_started_from():
    fine_tunes = 0
    for record in sorted(DEFAULT_DIR.glob("*.json")):
        meta = json.loads(record.read_text())
        init = meta.get("train_config", {}).get("init_from")
        if not init:
            continue
        fine_tunes += 1
        init_file = DEFAULT_DIR / f"{Path(init).name}.safetensors"
        assert init_file.is_file(), f"{record.name}: init {init} is not a shipped model"
        assert hashlib.sha256(init_file.read_bytes()).hexdigest() == meta["init_sha256"], record.name
        assert (
            meta["complete"]
            and meta["dataset_sha256"]
            == json.loads((DEFAULT_DIR / f"{Path(init).name}.json").read_text())["dataset_sha256"]
        ), f"{record.name}: trained on other data than its init"
    assert fine_tunes >= 2  # v2 (from default) and v3 (from v2)
