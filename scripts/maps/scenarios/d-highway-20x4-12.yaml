name: d-highway-20x4-12
robot_radius: 0.3
robots:
- start:
  - -6.859
  - -2.749
  goal:
  - 7.888
  - -0.818
- start:
  - 9.057
  - -2.785
  goal:
  - -5.455
  - -2.622
- start:
  - -9.338
  - 0.842
  goal:
  - 5.528
  - -2.652
- start:
  - 6.86
  - -1.003
  goal:
  - -5.456
  - 2.79
- start:
  - -6.887
  - 1.022
  goal:
  - 6.67
  - 2.598
- start:
  - 7.876
  - -2.691
  goal:
  - -9.158
  - -1.044
- start:
  - -8.147
  - 2.664
  goal:
  - 8.052
  - 1.03
- start:
  - 5.722
  - 0.892
  goal:
  - -6.725
  - 2.683
- start:
  - -9.165
  - 2.608
  goal:
  - 8.073
  - 2.826
- start:
  - 5.54
  - 2.698
  goal:
  - -5.557
  - 0.788
- start:
  - -6.844
  - -0.84
  goal:
  - 6.92
  - 0.761
- start:
  - 9.26
  - -0.807
  goal:
  - -8.023
  - -2.66
obstacles:
- type: box
  center:
  - 0.0
  - -3.8
  size:
  - 20.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 3.8
  size:
  - 20.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -10.2
  - 0.0
  size:
  - 0.4
  - 7.6
  yaw: 0.0
- type: box
  center:
  - 10.2
  - 0.0
  size:
  - 0.4
  - 7.6
  yaw: 0.0
- type: box
  center:
  - -5.764
  - -1.8
  size:
  - 2.472
  - 0.2
  yaw: 0.0
- type: box
  center:
  - -0.245
  - -1.8
  size:
  - 5.366
  - 0.2
  yaw: 0.0
- type: box
  center:
  - 5.519
  - -1.8
  size:
  - 2.962
  - 0.2
  yaw: 0.0
- type: box
  center:
  - -5.762
  - 0.0
  size:
  - 2.475
  - 0.2
  yaw: 0.0
- type: box
  center:
  - -0.139
  - 0.0
  size:
  - 5.571
  - 0.2
  yaw: 0.0
- type: box
  center:
  - 5.623
  - 0.0
  size:
  - 2.753
  - 0.2
  yaw: 0.0
- type: box
  center:
  - -5.659
  - 1.8
  size:
  - 2.682
  - 0.2
  yaw: 0.0
- type: box
  center:
  - -0.213
  - 1.8
  size:
  - 5.009
  - 0.2
  yaw: 0.0
- type: box
  center:
  - 5.446
  - 1.8
  size:
  - 3.108
  - 0.2
  yaw: 0.0
