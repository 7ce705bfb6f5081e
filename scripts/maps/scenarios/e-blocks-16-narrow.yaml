name: e-blocks-16-narrow
robot_radius: 0.3
robots:
- start:
  - -7.149
  - -7.148
  goal:
  - 7.149
  - 7.148
- start:
  - -7.091
  - -5.978
  goal:
  - 7.091
  - 5.978
- start:
  - -5.96
  - -7.054
  goal:
  - 5.96
  - 7.054
- start:
  - -5.963
  - -5.956
  goal:
  - 5.963
  - 5.956
- start:
  - 6.025
  - -7.061
  goal:
  - -6.025
  - 7.061
- start:
  - 6.027
  - -5.984
  goal:
  - -6.027
  - 5.984
- start:
  - 7.106
  - -7.087
  goal:
  - -7.106
  - 7.087
- start:
  - 7.068
  - -5.969
  goal:
  - -7.068
  - 5.969
- start:
  - 6.002
  - 6.008
  goal:
  - -6.002
  - -6.008
- start:
  - 6.046
  - 7.098
  goal:
  - -6.046
  - -7.098
- start:
  - 7.081
  - 5.995
  goal:
  - -7.081
  - -5.995
- start:
  - 7.114
  - 7.13
  goal:
  - -7.114
  - -7.13
- start:
  - -7.088
  - 5.967
  goal:
  - 7.088
  - -5.967
- start:
  - -7.077
  - 7.114
  goal:
  - 7.077
  - -7.114
- start:
  - -6.021
  - 6.012
  goal:
  - 6.021
  - -6.012
- start:
  - -5.983
  - 7.068
  goal:
  - 5.983
  - -7.068
obstacles:
- type: box
  center:
  - -3.0
  - -3.0
  size:
  - 4.0
  - 4.0
  yaw: 0.0
- type: box
  center:
  - -3.0
  - 3.0
  size:
  - 4.0
  - 4.0
  yaw: 0.0
- type: box
  center:
  - 3.0
  - -3.0
  size:
  - 4.0
  - 4.0
  yaw: 0.0
- type: box
  center:
  - 3.0
  - 3.0
  size:
  - 4.0
  - 4.0
  yaw: 0.0
