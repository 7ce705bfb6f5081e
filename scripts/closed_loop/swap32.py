"""32 robots swapping on a circle (radius 6.4 m, 12.7 m to go: more than one 60-waypoint horizon at
1 m/s covers), open loop vs closed loop. Writes runs/closed_loop_swap32/{open,closed}/.

    python scripts/closed_loop/swap32.py [--weights PATH] [--no-video] [--time-limit 120]
"""

from push import compare, parse_args  # this folder's script


def main():
    args = parse_args("runs/closed_loop_swap32")
    from simplan.scenario import builtin

    compare(builtin("swap-32"), args)


if __name__ == "__main__":
    main()
