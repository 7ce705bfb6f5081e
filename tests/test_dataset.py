"""The training-set pipeline on tiny worlds: file format, collision-freedom, determinism, resume, bad input."""

import argparse
import hashlib
import json

import numpy as np
import pytest

from planners.data.commands import add_dataset_command
from planners.data.dataset import (
    DatasetConfig,
    _prepare_chunks,
    build_dataset,
    generate_chunk,
    load_dataset,
    write_chunk,
)
from planners.data.trajopt import arc_length, clearance
from planners.data.worlds import WorldConfig, make_world
from simplan.errors import UserError


def tiny(**kw) -> DatasetConfig:
    base = dict(
        n=10,
        seed=3,
        chunk_size=4,
        min_distance=3.0,
        max_distance=6.5,
        starts_per_world=2,
        world=WorldConfig(size=7.0, empty_fraction=0.2, sparse_fraction=0.2),
    )
    base.update(kw)
    return DatasetConfig(**base)


@pytest.fixture(scope="module")
def tiny_file(tmp_path_factory):
    out = tmp_path_factory.mktemp("ds") / "tiny.npz"
    summary = build_dataset(tiny(), out, workers=1, progress=False)
    return out, summary


def test_file_format_and_frame(tiny_file):
    out, summary = tiny_file
    assert summary["trajectories"] == 10
    arrays, cfg = load_dataset(out)
    assert cfg == tiny()
    t = arrays["trajectories"]
    assert t.dtype == np.float32 and t.shape == (10, 60, 2)
    assert arrays["world_seed"].dtype == np.int64
    assert arrays["start"].shape == arrays["goal"].shape == (10, 2)
    assert int(arrays["format_version"]) == 1
    json.loads(str(arrays["config"]))
    assert np.all(t[:, 0] == 0)  # start at the origin
    np.testing.assert_allclose(t[:, -1] * 10.0, arrays["goal"] - arrays["start"], atol=1e-5)
    assert np.all(arrays["astar_waypoints"] >= 60)
    lengths = np.array([arc_length(x * 10.0) for x in t.astype(float)])
    np.testing.assert_allclose(lengths, arrays["length"], rtol=1e-5)
    assert not (out.parent / "tiny.npz.chunks").exists()  # chunk folder removed at the end
    with np.load(out, allow_pickle=False) as f:  # training reads this one array, pickle-free
        assert f["trajectories"].shape == (10, 60, 2)


def test_every_trajectory_collision_free_in_its_rebuilt_world(tiny_file):
    out, _ = tiny_file
    arrays, cfg = load_dataset(out)
    for t, ws, s in zip(arrays["trajectories"], arrays["world_seed"], arrays["start"]):
        world = make_world(cfg.world, int(ws))
        path = t.astype(float) * cfg.scale + s
        assert np.allclose(path[0], s)
        assert clearance(path, world.field, max_step=0.01) >= cfg.robot_radius


def test_byte_identical_whatever_the_worker_count(tiny_file, tmp_path):
    out1, _ = tiny_file
    out2 = tmp_path / "two.npz"
    build_dataset(tiny(), out2, workers=2, progress=False)
    assert hashlib.sha256(out1.read_bytes()).digest() == hashlib.sha256(out2.read_bytes()).digest()


def test_resume_reuses_finished_chunks(tiny_file, tmp_path):
    out1, _ = tiny_file
    out = tmp_path / "resumed.npz"
    folder = _prepare_chunks(tiny(), out)
    write_chunk(folder, 1, generate_chunk(tiny(), 1))  # as if a run stopped after one chunk
    summary = build_dataset(tiny(), out, workers=1, progress=False)
    assert summary["generated_now"] == 10 - 4
    assert out.read_bytes() == out1.read_bytes()


def test_resume_refuses_chunks_of_another_config(tmp_path):
    out = tmp_path / "x.npz"
    write_chunk(_prepare_chunks(tiny(), out), 0, generate_chunk(tiny(), 0))
    with pytest.raises(UserError, match="another configuration"):
        build_dataset(tiny(seed=4), out, workers=1, progress=False)


def test_other_seed_gives_other_data():
    a, b = generate_chunk(tiny(), 0), generate_chunk(tiny(seed=4), 0)
    assert not np.array_equal(a["world_seed"], b["world_seed"])


def test_impossible_density_stops_with_a_message():
    cfg = tiny(
        max_failed_worlds=3,
        sample_tries=10,
        world=WorldConfig(size=7.0, empty_fraction=0, sparse_fraction=0, occupancy=(0.9, 0.9)),
    )
    with pytest.raises(UserError, match="no trajectory could be kept"):
        generate_chunk(cfg, 0)


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--occupancy", "0.5", "0.2"], "occupancy"),
        (["--max-distance", "40"], "does not fit"),
        (["--min-distance", "2", "--max-distance", "2.5"], "never have 60"),
        (["--min-distance", "5", "--max-distance", "4"], "min ≤ max"),
        (["--out", "/etc/passwd/x.npz"], "cannot"),
        (["--out", "data.txt"], ".npz"),
        (["--data", "nope.npz", "--preview", "p.png"], "not found"),
        (["--data", "nope.npz"], "--preview"),
    ],
)
def test_bad_input_raises_user_error(argv, message, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    parser = argparse.ArgumentParser()
    add_dataset_command(parser.add_subparsers())
    args = parser.parse_args(["dataset", "--quiet", *argv])
    with pytest.raises(UserError, match=message):
        args.func(args)


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--n", "0"], "--n: must be in 1..10000000"),
        (["--n", "-5"], "--n: must be in 1..10000000"),
        (["--workers", "0"], "--workers: must be in 1..1024"),
        (["--chunk-size", "0"], "--chunk-size: must be in 1..100000"),
        (["--occupancy", "0.1", "nan"], "--occupancy: must be a number in"),
    ],
)
def test_option_bounds_are_one_line_exit_2(argv, message, tmp_path, monkeypatch, capsys):
    from simplan.cli import main

    monkeypatch.chdir(tmp_path)
    assert main(["dataset", "--quiet", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_existing_output_is_not_overwritten(tiny_file):
    out, _ = tiny_file
    before = out.read_bytes()
    with pytest.raises(UserError, match="exists"):
        build_dataset(tiny(), out, workers=1, progress=False)
    assert out.read_bytes() == before


def test_cli_end_to_end_with_preview(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    parser = argparse.ArgumentParser()
    add_dataset_command(parser.add_subparsers())
    args = parser.parse_args(
        [
            "dataset",
            "--n",
            "6",
            "--out",
            "d/t.npz",
            "--seed",
            "5",
            "--workers",
            "1",
            "--world-size",
            "7",
            "--max-distance",
            "6",
            "--preview",
            "p.png",
            "--quiet",
        ]
    )
    assert args.func(args) == 0
    assert (tmp_path / "d" / "t.npz").is_file() and (tmp_path / "p.png").stat().st_size > 10_000
    assert '"trajectories": 6' in capsys.readouterr().out


def test_truncated_raster_is_exact_below_its_cap():
    from simplan.geometry import rasterize

    world = make_world(WorldConfig(size=6.0, empty_fraction=0, sparse_fraction=0, occupancy=(0.2, 0.2)), 11)
    assert len(world.field) >= 3
    full = rasterize(world.field, (-0.5, -0.5), (6.5, 6.5), 0.05)
    assert full.values.shape == world.grid.values.shape and full.origin == world.grid.origin
    np.testing.assert_allclose(world.grid.values, np.minimum(full.values, 1.0), atol=1e-12)
