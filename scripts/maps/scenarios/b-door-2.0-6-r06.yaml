name: b-door-2.0-6-r06
robot_radius: 0.6
robots:
- start:
  - -3.308
  - 2.745
  goal:
  - 2.403
  - 3.46
- start:
  - -2.987
  - -2.423
  goal:
  - 1.662
  - 0.44
- start:
  - -1.613
  - 2.319
  goal:
  - 2.097
  - -3.479
- start:
  - 2.797
  - -0.966
  goal:
  - -4.975
  - -2.592
- start:
  - 4.765
  - -3.755
  goal:
  - -3.498
  - 0.704
- start:
  - 3.592
  - 0.72
  goal:
  - -4.909
  - -0.712
obstacles:
- type: box
  center:
  - 0.0
  - -5.2
  size:
  - 12.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 5.2
  size:
  - 12.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -6.2
  - 0.0
  size:
  - 0.4
  - 10.4
  yaw: 0.0
- type: box
  center:
  - 6.2
  - 0.0
  size:
  - 0.4
  - 10.4
  yaw: 0.0
- type: box
  center:
  - 0.0
  - -3.0
  size:
  - 0.4
  - 4.0
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 3.0
  size:
  - 0.4
  - 4.0
  yaw: 0.0
