# two_delta_fine: the default cell (configs/two_delta.yaml) at 32 cells per
# axis: (32^3)^2 = 1.07e9 cell pairs, the benchmark cell. Everything except
# `cell` and `grid` is identical to two_delta.yaml; see that file for what
# each key means.

cell: two_delta_fine

robots:
  - name: left
    kind: delta3
    geometry: &delta            # shared by both robots through the alias below
      base_radius: 0.200
      upper_arm: 0.350
      lower_arm: 0.800
      plate_radius: 0.060
      lower_arm_width: 0.100
      rod_radius: 0.012
    mount: {position: [0.0, 0.0, 0.0], yaw_deg: 0}
    workspace: {min: [-0.40, -0.40, -0.80], max: [0.40, 0.40, -0.55]}

  - name: right
    kind: delta3
    geometry: *delta
    mount: {position: [0.70, 0.0, 0.0], yaw_deg: 0}
    workspace: {min: [-0.40, -0.40, -0.80], max: [0.40, 0.40, -0.55]}

grid:
  cells: [32, 32, 32]           # twice two_delta's resolution on every axis

table:
  layout: 4d
  threshold: 0
  symmetry: auto

pairs: auto
