# three_delta_line: three Delta3 robots in a row along world x, 0.70 m
# apart, each carrying a gripper box under its plate. Neighbours (a-b, b-c)
# can collide; a and c are 1.40 m apart, and whether that pair can meet at
# all is for the builder to prove (`pairs: auto`), not for the config to
# guess. See configs/two_delta.yaml for what each key means.

cell: three_delta_line

robots:
  - name: a
    kind: delta3
    geometry: &delta            # the default cell's arms, shared by all three
      base_radius: 0.200
      upper_arm: 0.350
      lower_arm: 0.800
      plate_radius: 0.060
      lower_arm_width: 0.100
      rod_radius: 0.012
    tools: &gripper             # boxes fixed to the plate, axes of the base frame
      # centre relative to the TCP and half extents: a 0.14 x 0.14 x 0.08 m
      # gripper body hanging just below the plate. At most 8 tools per robot.
      - {center: [0.0, 0.0, -0.04], half_extents: [0.07, 0.07, 0.04]}
    mount: {position: [0.0, 0.0, 0.0], yaw_deg: 0}
    workspace: &ws {min: [-0.40, -0.40, -0.80], max: [0.40, 0.40, -0.55]}

  - name: b
    kind: delta3
    geometry: *delta
    tools: *gripper
    mount: {position: [0.70, 0.0, 0.0], yaw_deg: 0}
    workspace: *ws

  - name: c
    kind: delta3
    geometry: *delta
    tools: *gripper
    mount: {position: [1.40, 0.0, 0.0], yaw_deg: 0}
    workspace: *ws

grid:
  cells: [16, 16, 16]

table:
  layout: 4d
  threshold: 0
  symmetry: auto

pairs: auto
