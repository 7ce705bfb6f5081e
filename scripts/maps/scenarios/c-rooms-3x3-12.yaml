name: c-rooms-3x3-12
robot_radius: 0.3
robots:
- start:
  - 4.629
  - 0.628
  goal:
  - -1.079
  - 0.339
- start:
  - 4.912
  - -3.196
  goal:
  - -2.999
  - -1.106
- start:
  - -4.051
  - -0.137
  goal:
  - 0.129
  - 3.491
- start:
  - 0.882
  - 1.007
  goal:
  - -5.379
  - 3.81
- start:
  - 4.928
  - 3.594
  goal:
  - 3.036
  - 0.972
- start:
  - 0.785
  - -5.232
  goal:
  - -3.445
  - 3.334
- start:
  - 2.968
  - -0.329
  goal:
  - -3.654
  - 5.142
- start:
  - -5.212
  - -5.195
  goal:
  - 1.055
  - -0.683
- start:
  - -4.075
  - -4.795
  goal:
  - 0.043
  - -0.203
- start:
  - -5.301
  - -0.665
  goal:
  - 2.797
  - 3.507
- start:
  - -1.146
  - -4.726
  goal:
  - 4.403
  - 4.682
- start:
  - -3.446
  - -2.991
  goal:
  - -0.557
  - -3.433
obstacles:
- type: box
  center:
  - 0.0
  - -6.2
  size:
  - 12.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 6.2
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
  - 12.4
  yaw: 0.0
- type: box
  center:
  - 6.2
  - 0.0
  size:
  - 0.4
  - 12.4
  yaw: 0.0
- type: box
  center:
  - -2.0
  - -5.528
  size:
  - 0.4
  - 0.943
  yaw: 0.0
- type: box
  center:
  - -2.0
  - -2.295
  size:
  - 0.4
  - 3.124
  yaw: 0.0
- type: box
  center:
  - -2.0
  - 2.18
  size:
  - 0.4
  - 3.425
  yaw: 0.0
- type: box
  center:
  - -2.0
  - 5.546
  size:
  - 0.4
  - 0.908
  yaw: 0.0
- type: box
  center:
  - 2.0
  - -5.481
  size:
  - 0.4
  - 1.038
  yaw: 0.0
- type: box
  center:
  - 2.0
  - -1.928
  size:
  - 0.4
  - 3.667
  yaw: 0.0
- type: box
  center:
  - 2.0
  - 1.939
  size:
  - 0.4
  - 1.667
  yaw: 0.0
- type: box
  center:
  - 2.0
  - 4.986
  size:
  - 0.4
  - 2.028
  yaw: 0.0
- type: box
  center:
  - -5.351
  - -2.0
  size:
  - 1.298
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -1.78
  - -2.0
  size:
  - 3.444
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 2.03
  - -2.0
  size:
  - 1.776
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 5.059
  - -2.0
  size:
  - 1.882
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -5.458
  - 2.0
  size:
  - 1.084
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -2.283
  - 2.0
  size:
  - 2.865
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 1.644
  - 2.0
  size:
  - 2.59
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 5.069
  - 2.0
  size:
  - 1.861
  - 0.4
  yaw: 0.0
