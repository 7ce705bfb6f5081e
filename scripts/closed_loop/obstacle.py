"""Open loop vs closed loop when an obstacle appears: swap-4, a 0.6 m disc drops into the centre
at t = 3 s (the robots are on their way in). Writes runs/closed_loop_obstacle/{open,closed}/.

    python scripts/closed_loop/obstacle.py [--weights PATH] [--no-video]
"""

from push import compare, parse_args  # this folder's script


def main():
    args = parse_args("runs/closed_loop_obstacle")
    from simplan.scenario import builtin, scenario_from_dict

    spec = builtin("swap-4").to_dict()
    spec.update(
        name="swap-4-obstacle",
        events=[
            {
                "type": "obstacle",
                "time": 3.0,
                "obstacle": {"type": "circle", "center": [0.0, 0.0], "radius": 0.6},
            },
        ],
    )
    compare(scenario_from_dict(spec), args, replan_on_events=True)


if __name__ == "__main__":
    main()
