name: d-highway-15x2-6
robot_radius: 0.3
robots:
- start:
  - -5.528
  - -0.89
  goal:
  - 6.573
  - -0.907
- start:
  - 5.361
  - 1.13
  goal:
  - -3.241
  - 1.028
- start:
  - -4.22
  - 1.125
  goal:
  - 6.745
  - 0.854
- start:
  - 2.968
  - 0.965
  goal:
  - -6.714
  - 0.894
- start:
  - -3.034
  - -1.094
  goal:
  - 5.366
  - -1.025
- start:
  - 4.329
  - 0.911
  goal:
  - -5.619
  - 0.924
obstacles:
- type: box
  center:
  - 0.0
  - -2.2
  size:
  - 15.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 2.2
  size:
  - 15.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -7.7
  - 0.0
  size:
  - 0.4
  - 4.4
  yaw: 0.0
- type: box
  center:
  - 7.7
  - 0.0
  size:
  - 0.4
  - 4.4
  yaw: 0.0
- type: box
  center:
  - -3.668
  - 0.0
  size:
  - 1.665
  - 0.2
  yaw: 0.0
- type: box
  center:
  - 0.278
  - 0.0
  size:
  - 3.026
  - 0.2
  yaw: 0.0
- type: box
  center:
  - 3.945
  - 0.0
  size:
  - 1.109
  - 0.2
  yaw: 0.0
