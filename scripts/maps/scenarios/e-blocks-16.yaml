name: e-blocks-16
robot_radius: 0.3
robots:
- start:
  - -9.593
  - -9.565
  goal:
  - 9.593
  - 9.565
- start:
  - -9.585
  - -8.509
  goal:
  - 9.585
  - 8.509
- start:
  - -8.503
  - -9.568
  goal:
  - 8.503
  - 9.568
- start:
  - -8.519
  - -8.471
  goal:
  - 8.519
  - 8.471
- start:
  - 8.494
  - -9.625
  goal:
  - -8.494
  - 9.625
- start:
  - 8.494
  - -8.46
  goal:
  - -8.494
  - 8.46
- start:
  - 9.606
  - -9.597
  goal:
  - -9.606
  - 9.597
- start:
  - 9.578
  - -8.463
  goal:
  - -9.578
  - 8.463
- start:
  - 8.476
  - 8.531
  goal:
  - -8.476
  - -8.531
- start:
  - 8.462
  - 9.593
  goal:
  - -8.462
  - -9.593
- start:
  - 9.585
  - 8.502
  goal:
  - -9.585
  - -8.502
- start:
  - 9.587
  - 9.597
  goal:
  - -9.587
  - -9.597
- start:
  - -9.631
  - 8.475
  goal:
  - 9.631
  - -8.475
- start:
  - -9.601
  - 9.577
  goal:
  - 9.601
  - -9.577
- start:
  - -8.501
  - 8.514
  goal:
  - 8.501
  - -8.514
- start:
  - -8.456
  - 9.633
  goal:
  - 8.456
  - -9.633
obstacles:
- type: box
  center:
  - -4.5
  - -4.5
  size:
  - 6.0
  - 6.0
  yaw: 0.0
- type: box
  center:
  - -4.5
  - 4.5
  size:
  - 6.0
  - 6.0
  yaw: 0.0
- type: box
  center:
  - 4.5
  - -4.5
  size:
  - 6.0
  - 6.0
  yaw: 0.0
- type: box
  center:
  - 4.5
  - 4.5
  size:
  - 6.0
  - 6.0
  yaw: 0.0
