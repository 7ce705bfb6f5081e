name: b-door-1.6-6
robot_radius: 0.3
robots:
- start:
  - -1.536
  - 0.322
  goal:
  - 2.759
  - 0.634
- start:
  - -3.495
  - 0.809
  goal:
  - 5.102
  - 2.423
- start:
  - -4.81
  - 0.377
  goal:
  - 3.556
  - -4.368
- start:
  - 1.852
  - -2.533
  goal:
  - -1.933
  - 4.027
- start:
  - 2.408
  - -0.631
  goal:
  - -4.796
  - -4.377
- start:
  - 4.638
  - -3.913
  goal:
  - -2.345
  - -2.163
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
  - -2.9
  size:
  - 0.4
  - 4.2
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 2.9
  size:
  - 0.4
  - 4.2
  yaw: 0.0
