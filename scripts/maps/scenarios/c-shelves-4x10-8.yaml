name: c-shelves-4x10-8
robot_radius: 0.3
robots:
- start:
  - -7.244
  - 0.761
  goal:
  - 2.477
  - 0.0
- start:
  - -6.409
  - 2.407
  goal:
  - -1.691
  - 5.6
- start:
  - -7.27
  - 3.541
  goal:
  - -0.549
  - -5.6
- start:
  - -5.818
  - -5.015
  goal:
  - 0.397
  - 2.8
- start:
  - -3.159
  - 2.8
  goal:
  - 6.817
  - -4.246
- start:
  - 3.301
  - 2.8
  goal:
  - 6.024
  - 2.491
- start:
  - 0.422
  - -2.8
  goal:
  - 6.499
  - 4.557
- start:
  - -3.75
  - 5.6
  goal:
  - 7.253
  - -2.787
obstacles:
- type: box
  center:
  - 0.0
  - -6.7
  size:
  - 16.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 6.7
  size:
  - 16.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -8.2
  - 0.0
  size:
  - 0.4
  - 13.4
  yaw: 0.0
- type: box
  center:
  - 8.2
  - 0.0
  size:
  - 0.4
  - 13.4
  yaw: 0.0
- type: box
  center:
  - 0.0
  - -4.2
  size:
  - 10.0
  - 1.0
  yaw: 0.0
- type: box
  center:
  - 0.0
  - -1.4
  size:
  - 10.0
  - 1.0
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 1.4
  size:
  - 10.0
  - 1.0
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 4.2
  size:
  - 10.0
  - 1.0
  yaw: 0.0
