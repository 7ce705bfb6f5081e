name: b-door-1.2-4
robot_radius: 0.3
robots:
- start:
  - -2.877
  - 1.442
  goal:
  - 3.554
  - -3.4
- start:
  - -5.283
  - -2.835
  goal:
  - 2.051
  - -0.468
- start:
  - 2.894
  - -2.274
  goal:
  - -3.345
  - -1.107
- start:
  - 1.672
  - 3.597
  goal:
  - -5.163
  - -1.144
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
  - -2.8
  size:
  - 0.4
  - 4.4
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 2.8
  size:
  - 0.4
  - 4.4
  yaw: 0.0
