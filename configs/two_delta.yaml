# two_delta: the default ctab cell (docs/cell-model.md Section 1 describes every key;
# schemas/cell.schema.json is the machine-readable form).
#
# Two identical Delta3 robots hang side by side over a conveyor, 0.70 m apart
# along world x. Their workspaces (0.80 m wide each) overlap by 0.10 m in x,
# and their arms reach further than their TCPs, so the pair can collide:
# that is what the collision table of this cell answers.
#
# Units: metres; angles in degrees for yaw_deg (or radians for yaw).
# Unknown keys are errors, so a typo never goes unnoticed.

cell: two_delta                 # name of the cell: [A-Za-z0-9_.-]+

robots:                         # two or more; this order is the query order
  - name: left                  # unique in the cell: [A-Za-z0-9_.-]+
    kind: delta3                # the only robot kind for now
    # The geometry is written once, anchored as &delta, and reused by alias.
    geometry: &delta
      base_radius: 0.200        # base centre to each actuator axis
      upper_arm: 0.350          # actuator axis to elbow ball joint
      lower_arm: 0.800          # elbow to plate ball joint; must exceed upper_arm
      plate_radius: 0.060       # plate centre (the TCP) to each plate ball joint
      lower_arm_width: 0.100    # distance between the two parallel rods
      rod_radius: 0.012         # radius of each rod; must be < lower_arm_width / 2
    # No tools: the plate and gripper are left out of this cell.
    mount:                      # base frame B in the world frame W
      position: [0.0, 0.0, 0.0] # origin of B in W
      yaw_deg: 0                # rotation of B about W's z axis, degrees
    workspace:                  # the TCP box, in B (z is negative: below the base)
      min: [-0.40, -0.40, -0.80]
      max: [0.40, 0.40, -0.55]

  - name: right
    kind: delta3
    geometry: *delta            # the same arms as `left`
    mount:
      position: [0.70, 0.0, 0.0]
      yaw_deg: 0
    workspace:
      min: [-0.40, -0.40, -0.80]
      max: [0.40, 0.40, -0.55]

grid:
  # Cells per robot axis x, y, z; each a power of two in 2..1024. A pair
  # table has (16^3)^2 = 1.7e7 cells; the loader checks that every grid
  # corner of every workspace is reachable.
  cells: [16, 16, 16]

table:                          # optional; ctab-build flags override these
  layout: 4d                    # 6d | 5d | 4d (4d: 2D slices over split axes z, z')
  threshold: 0                  # 4d slice clustering threshold (cells); 0 = exact slices
  symmetry: auto                # auto: fold the y mirror symmetry when it is sound | off

pairs: auto                     # every pair that can meet; or a list like [[left, right]]
