name: b-bottleneck-1.8-10
robot_radius: 0.3
robots:
- start:
  - -4.853
  - -2.089
  goal:
  - 3.54
  - 2.532
- start:
  - -3.331
  - 1.502
  goal:
  - 2.593
  - -0.029
- start:
  - -5.318
  - 3.327
  goal:
  - 6.099
  - -2.989
- start:
  - -6.058
  - 1.312
  goal:
  - 5.336
  - 1.706
- start:
  - -4.75
  - 0.425
  goal:
  - 6.087
  - -1.674
- start:
  - -6.256
  - -3.89
  goal:
  - 3.569
  - -3.113
- start:
  - -3.443
  - 3.009
  goal:
  - 5.376
  - 0.427
- start:
  - -5.364
  - -0.888
  goal:
  - 3.74
  - -0.03
- start:
  - -3.014
  - -0.568
  goal:
  - 5.542
  - 3.009
- start:
  - -6.306
  - -1.637
  goal:
  - 2.544
  - -4.361
obstacles:
- type: box
  center:
  - 0.0
  - -5.2
  size:
  - 14.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 5.2
  size:
  - 14.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -7.2
  - 0.0
  size:
  - 0.4
  - 10.4
  yaw: 0.0
- type: box
  center:
  - 7.2
  - 0.0
  size:
  - 0.4
  - 10.4
  yaw: 0.0
- type: box
  center:
  - -0.5
  - 3.05
  size:
  - 5.32
  - 0.4
  yaw: -0.915
- type: box
  center:
  - -0.5
  - -3.05
  size:
  - 5.32
  - 0.4
  yaw: 0.915
