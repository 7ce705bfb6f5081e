import math

import numpy as np
import pytest
import yaml

from simplan.errors import UserError
from simplan.loaders import load_scenario
from simplan.scenario import builtin, builtin_names, scenario_from_dict


def _base(**over):
    d = {
        "name": "t",
        "robots": [{"start": [3.0, 0.0], "goal": [-3.0, 0.0]}, {"start": [0.0, 3.0], "goal": [0.0, -3.0]}],
        "obstacles": [{"type": "circle", "center": [5.0, 5.0], "radius": 0.5}],
    }
    d.update(over)
    return d


def test_yaml_round_trip(tmp_path):
    s = scenario_from_dict(
        _base(
            obstacles=[{"type": "box", "center": [2, 2], "size": [1, 0.5], "yaw": 0.3}], limits={"v_max": 1.5}
        )
    )
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(s.to_dict(), sort_keys=False))
    t = load_scenario(path)
    assert np.array_equal(t.starts, s.starts) and np.array_equal(t.goals, s.goals)
    assert t.obstacles == s.obstacles and t.limits == s.limits and t.robot_radius == 0.3


@pytest.mark.parametrize(
    "over, match",
    [
        ({"colour": 1}, "unknown key 'colour'"),
        ({"robots": []}, "1..256 robots"),
        ({"robot_radius": -1}, r"robot_radius: must be in \[0.01, 10\]"),
        ({"robot_radius": "big"}, "robot_radius: expected a number"),
        (
            {"robots": [{"start": [0, float("nan")], "goal": [1, 1]}]},
            r"robots\[0\].start\[1\]: must be finite",
        ),
        ({"robots": [{"start": [0, 0]}]}, "missing 'goal'"),
        ({"robots": [{"start": [0, 0], "goal": [1, 1], "speed": 2}]}, "unknown key 'speed'"),
        (
            {"robots": [{"start": [0, 0], "goal": [3, 0]}, {"start": [0.5, 0], "goal": [-3, 0]}]},
            "closer than",
        ),
        (
            {"robots": [{"start": [0, 0], "goal": [3, 0]}, {"start": [2, 2], "goal": [3, 0.2]}]},
            "goal.*closer",
        ),
        ({"obstacles": [{"type": "circle", "center": [3.0, 0.2], "radius": 0.1}]}, "inside or touching"),
        (
            {"obstacles": [{"type": "box", "center": [0, 0], "size": [0, 1]}]},
            "size: side lengths must be ≥ 0.01 m",
        ),
        ({"obstacles": [{"type": "triangle", "center": [0, 0]}]}, "expected 'circle' or 'box'"),
        ({"limits": {"v_max": 0}}, r"limits.v_max: must be in \[0.05, 50\]"),
        ({"limits": {"warp": 9}}, "unknown key 'warp'"),
    ],
)
def test_validation_errors_name_the_field(over, match):
    with pytest.raises(UserError, match=match) as e:
        scenario_from_dict(_base(**over))
    assert "\n" not in str(e.value)


def test_touching_obstacle_is_rejected_at_exactly_the_radius():
    ok = _base(obstacles=[{"type": "circle", "center": [3.0, 0.5], "radius": 0.19}])
    scenario_from_dict(ok)
    bad = _base(obstacles=[{"type": "circle", "center": [3.0, 0.5], "radius": 0.2}])
    with pytest.raises(UserError, match="touching"):
        scenario_from_dict(bad)


@pytest.mark.parametrize(
    "n, radius", [(2, 3.0), (8, 3.0), (9, 4.0), (16, 4.0), (32, 32 * 1.25 / (2 * math.pi))]
)
def test_swap_builtins(n, radius):
    s = builtin(f"swap-{n}")
    assert s.n_robots == n
    np.testing.assert_allclose(np.linalg.norm(s.starts, axis=1), radius)
    np.testing.assert_allclose(s.goals, -s.starts)


def test_every_listed_builtin_is_valid_and_obstacle_swaps_block_the_straight_lines():
    for name in builtin_names():
        s = builtin(name)
        scenario_from_dict(s.to_dict(), source=name)  # passes its own validation
    s = builtin("obstacle-swap-6")
    mid = 0.5 * (s.starts + s.goals)
    assert (s.obstacle_field.sdf(mid) < s.robot_radius).all()
    assert builtin("multimodal-1").n_robots == 1


def test_bad_names_and_files(tmp_path):
    with pytest.raises(UserError, match="unknown scenario 'swop-4'.*obstacle-swap-4"):
        load_scenario("swop-4")
    with pytest.raises(UserError, match="N ≥ 2"):
        load_scenario("swap-1")
    with pytest.raises(UserError, match="not found"):
        load_scenario(tmp_path / "missing.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("robots: [unclosed")
    with pytest.raises(UserError, match="not valid YAML"):
        load_scenario(bad)
    evil = tmp_path / "evil.yaml"
    evil.write_text("!!python/object/apply:os.system ['echo pwned']")
    with pytest.raises(UserError):
        load_scenario(evil)
    lst = tmp_path / "list.yaml"
    lst.write_text(yaml.safe_dump([1, 2]))
    with pytest.raises(UserError, match="expected a mapping"):
        load_scenario(lst)


def test_random_fields_are_seeded_valid_and_distinct():
    a, b, c = builtin("field-6-s3"), builtin("field-6-s3"), builtin("field-6-s4")
    assert np.array_equal(a.starts, b.starts) and a.obstacles == b.obstacles
    assert not np.array_equal(a.starts, c.starts)
    assert 3 <= len(a.obstacles) <= 6 and a.n_robots == 6
    scenario_from_dict(a.to_dict())
    with pytest.raises(UserError, match="1 ≤ N ≤ 12"):
        builtin("field-40-s0")
