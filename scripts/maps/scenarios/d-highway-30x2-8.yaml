name: d-highway-30x2-8
robot_radius: 0.3
robots:
- start:
  - -11.885
  - 1.021
  goal:
  - 9.485
  - 1.128
- start:
  - 11.907
  - -1.089
  goal:
  - -9.335
  - -1.065
- start:
  - -12.933
  - 0.957
  goal:
  - 14.219
  - 1.016
- start:
  - 10.671
  - 1.05
  goal:
  - -10.497
  - -1.0
- start:
  - -10.633
  - 1.083
  goal:
  - 10.621
  - -1.059
- start:
  - 9.471
  - -1.017
  goal:
  - -12.927
  - -0.858
- start:
  - -11.76
  - -0.944
  goal:
  - 12.925
  - 1.019
- start:
  - 13.048
  - -0.913
  goal:
  - -14.133
  - 1.036
obstacles:
- type: box
  center:
  - 0.0
  - -2.2
  size:
  - 30.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 2.2
  size:
  - 30.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -15.2
  - 0.0
  size:
  - 0.4
  - 4.4
  yaw: 0.0
- type: box
  center:
  - 15.2
  - 0.0
  size:
  - 0.4
  - 4.4
  yaw: 0.0
- type: box
  center:
  - -10.472
  - 0.0
  size:
  - 3.055
  - 0.2
  yaw: 0.0
- type: box
  center:
  - -3.635
  - 0.0
  size:
  - 7.42
  - 0.2
  yaw: 0.0
- type: box
  center:
  - 3.965
  - 0.0
  size:
  - 4.579
  - 0.2
  yaw: 0.0
- type: box
  center:
  - 9.927
  - 0.0
  size:
  - 4.146
  - 0.2
  yaw: 0.0
