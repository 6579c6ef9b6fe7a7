# four_delta_conveyor: four Delta3 robots, two on each side of a conveyor
# that runs along world x at y = 0 (seen from above, +y up):
#
#        far_left (0.00, +0.35)  yaw 180     far_right (0.70, +0.35)  yaw 180
#   ==================== conveyor along +x, y = 0 ====================
#        near_left (0.00, -0.35) yaw 0       near_right (0.70, -0.35) yaw 0
#
# Every workspace reaches 0.40 m along its base +y and 0.15 m back, and
# base +y faces the conveyor: the near side (yaw 0) covers world y
# -0.50..+0.05, the far side, turned by yaw 180, -0.05..+0.50. Across the
# conveyor the TCP boxes overlap 0.10 m in y; along it neighbours 0.70 m
# apart overlap 0.10 m in x (as in two_delta). So the robots facing each
# other (near_left-far_left, near_right-far_right), the neighbours
# (near_left-near_right, far_left-far_right) and the diagonals
# (near_left-far_right, near_right-far_left, in the 0.10 x 0.10 m square
# over the belt where all four boxes meet) can all meet: `pairs: auto`
# keeps all six. Same arms as two_delta, no tools; 16 cells per axis (tests
# build every shipped cell). See configs/two_delta.yaml for what each key
# means.

cell: four_delta_conveyor

robots:
  - name: near_left
    kind: delta3
    geometry: &delta
      base_radius: 0.200
      upper_arm: 0.350
      lower_arm: 0.800
      plate_radius: 0.060
      lower_arm_width: 0.100
      rod_radius: 0.012
    mount: {position: [0.0, -0.35, 0.0], yaw_deg: 0}
    workspace: &ws {min: [-0.40, -0.15, -0.80], max: [0.40, 0.40, -0.55]}

  - name: near_right
    kind: delta3
    geometry: *delta
    mount: {position: [0.70, -0.35, 0.0], yaw_deg: 0}
    workspace: *ws

  - name: far_left
    kind: delta3
    geometry: *delta
    mount: {position: [0.0, 0.35, 0.0], yaw_deg: 180}
    workspace: *ws

  - name: far_right
    kind: delta3
    geometry: *delta
    mount: {position: [0.70, 0.35, 0.0], yaw_deg: 180}
    workspace: *ws

grid:
  cells: [16, 16, 16]

table:
  layout: 4d
  threshold: 0
  symmetry: auto

pairs: auto
