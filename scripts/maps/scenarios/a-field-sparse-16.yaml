name: a-field-sparse-16
robot_radius: 0.3
robots:
- start:
  - 4.162
  - -1.547
  goal:
  - -4.166
  - 0.179
- start:
  - -3.488
  - -1.121
  goal:
  - 5.891
  - -4.253
- start:
  - -4.045
  - -5.142
  goal:
  - 2.706
  - 3.082
- start:
  - -5.738
  - -5.897
  goal:
  - -2.94
  - 2.448
- start:
  - 1.418
  - -2.041
  goal:
  - 0.779
  - -4.819
- start:
  - -4.459
  - 2.047
  goal:
  - -0.845
  - -5.652
- start:
  - -2.639
  - 4.159
  goal:
  - -1.035
  - -0.991
- start:
  - 0.134
  - 5.792
  goal:
  - 1.4
  - 5.728
- start:
  - -4.098
  - 5.72
  goal:
  - 4.985
  - 3.577
- start:
  - 2.183
  - 1.173
  goal:
  - -1.472
  - 0.99
- start:
  - -5.766
  - 3.62
  goal:
  - 3.581
  - 1.001
- start:
  - -4.185
  - -3.282
  goal:
  - 0.185
  - -3.731
- start:
  - -0.425
  - 0.235
  goal:
  - -2.997
  - 0.554
- start:
  - 4.888
  - -5.056
  goal:
  - -5.439
  - -0.734
- start:
  - -3.925
  - 3.208
  goal:
  - -5.649
  - -3.648
- start:
  - 2.87
  - 4.767
  goal:
  - -0.082
  - -2.359
obstacles:
- type: circle
  center:
  - -1.686
  - -2.481
  radius: 0.816
- type: circle
  center:
  - 3.218
  - -3.568
  radius: 0.697
- type: circle
  center:
  - 1.812
  - -0.552
  radius: 0.744
- type: circle
  center:
  - -0.549
  - 4.139
  radius: 0.367
- type: box
  center:
  - -2.221
  - -3.997
  size:
  - 1.179
  - 0.636
  yaw: -2.911
