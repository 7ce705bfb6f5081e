name: d-highway-30x3-12
robot_radius: 0.3
robots:
- start:
  - -12.899
  - -2.086
  goal:
  - 11.726
  - 0.079
- start:
  - 13.096
  - -1.939
  goal:
  - -9.479
  - -0.026
- start:
  - -9.46
  - -1.862
  goal:
  - 9.425
  - 2.008
- start:
  - 9.547
  - -1.968
  goal:
  - -14.052
  - 0.066
- start:
  - -10.609
  - 1.957
  goal:
  - 10.676
  - -1.968
- start:
  - 14.292
  - 1.859
  goal:
  - -10.664
  - -1.896
- start:
  - -12.896
  - 2.067
  goal:
  - 12.877
  - 0.06
- start:
  - 10.603
  - 0.049
  goal:
  - -14.1
  - -2.101
- start:
  - -14.329
  - 2.064
  goal:
  - 11.866
  - -1.971
- start:
  - 14.08
  - -0.104
  goal:
  - -10.726
  - 0.093
- start:
  - -11.885
  - 2.138
  goal:
  - 11.737
  - 2.022
- start:
  - 10.621
  - 2.005
  goal:
  - -11.891
  - -1.997
obstacles:
- type: box
  center:
  - 0.0
  - -3.2
  size:
  - 30.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 3.2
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
  - 6.4
  yaw: 0.0
- type: box
  center:
  - 15.2
  - 0.0
  size:
  - 0.4
  - 6.4
  yaw: 0.0
- type: box
  center:
  - -9.135
  - -1.0
  size:
  - 5.73
  - 0.2
  yaw: 0.0
- type: box
  center:
  - 0.134
  - -1.0
  size:
  - 9.608
  - 0.2
  yaw: 0.0
- type: box
  center:
  - 9.269
  - -1.0
  size:
  - 5.462
  - 0.2
  yaw: 0.0
- type: box
  center:
  - -9.158
  - 1.0
  size:
  - 5.683
  - 0.2
  yaw: 0.0
- type: box
  center:
  - -0.443
  - 1.0
  size:
  - 8.546
  - 0.2
  yaw: 0.0
- type: box
  center:
  - 8.715
  - 1.0
  size:
  - 6.57
  - 0.2
  yaw: 0.0
