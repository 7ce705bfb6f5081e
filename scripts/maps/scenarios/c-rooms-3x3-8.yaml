name: c-rooms-3x3-8
robot_radius: 0.3
robots:
- start:
  - -1.128
  - 4.837
  goal:
  - 4.073
  - 2.847
- start:
  - 2.892
  - -4.465
  goal:
  - -4.651
  - 3.658
- start:
  - 4.116
  - 4.177
  goal:
  - 3.567
  - -0.29
- start:
  - 4.285
  - -3.305
  goal:
  - -0.922
  - 0.858
- start:
  - -4.512
  - 0.344
  goal:
  - -0.691
  - 3.114
- start:
  - 3.417
  - 5.078
  goal:
  - -2.952
  - -2.896
- start:
  - 3.492
  - 0.863
  goal:
  - 0.488
  - 0.015
- start:
  - -4.027
  - -3.313
  goal:
  - -2.907
  - -0.7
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
  - -5.092
  size:
  - 0.4
  - 1.816
  yaw: 0.0
- type: box
  center:
  - -2.0
  - -1.627
  size:
  - 0.4
  - 2.714
  yaw: 0.0
- type: box
  center:
  - -2.0
  - 2.563
  size:
  - 0.4
  - 3.268
  yaw: 0.0
- type: box
  center:
  - -2.0
  - 5.699
  size:
  - 0.4
  - 0.603
  yaw: 0.0
- type: box
  center:
  - 2.0
  - -5.255
  size:
  - 0.4
  - 1.49
  yaw: 0.0
- type: box
  center:
  - 2.0
  - -2.202
  size:
  - 0.4
  - 2.216
  yaw: 0.0
- type: box
  center:
  - 2.0
  - 1.55
  size:
  - 0.4
  - 2.887
  yaw: 0.0
- type: box
  center:
  - 2.0
  - 5.097
  size:
  - 0.4
  - 1.806
  yaw: 0.0
- type: box
  center:
  - -5.136
  - -2.0
  size:
  - 1.729
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -1.669
  - -2.0
  size:
  - 2.804
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 2.451
  - -2.0
  size:
  - 3.036
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 5.584
  - -2.0
  size:
  - 0.832
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -4.908
  - 2.0
  size:
  - 2.183
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -1.919
  - 2.0
  size:
  - 1.395
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 2.059
  - 2.0
  size:
  - 4.162
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 5.67
  - 2.0
  size:
  - 0.66
  - 0.4
  yaw: 0.0
