# packing_line: a batch manifest (`ctab-build batch`) for a line of three
# cells, each with two tool variants: six tables, built into one directory
# and listed in its catalogue.json.
#
# Each cell names a base config (relative to this file) and renames it with
# `cell:` (the name servers and publishers use). A variant either keeps the
# base as it is or overrides `tools` (per robot, by name), `grid` or
# `table`; a variant may instead give a `config:` file of its own.
# Everything is validated like a cell config, errors with file and line.

line: packing_line

cells:
  - cell: infeed                # two robots feed the line from the conveyor
    config: ../two_delta.yaml
    variants:
      - name: suction           # a suction cup under each plate
        tools:
          left: &cup [{center: [0.0, 0.0, -0.025], half_extents: [0.03, 0.03, 0.025]}]
          right: *cup
      - name: gripper           # the 0.14 x 0.14 x 0.08 m gripper of three_delta_line
        tools:
          left: &gripper [{center: [0.0, 0.0, -0.04], half_extents: [0.07, 0.07, 0.04]}]
          right: *gripper

  - cell: pick                  # three robots pick into boxes
    config: ../three_delta_line.yaml
    variants:
      - name: gripper           # the base config's own gripper
      - name: wide_gripper      # a gripper 0.20 m wide along x
        tools:
          a: &wide [{center: [0.0, 0.0, -0.04], half_extents: [0.10, 0.07, 0.04]}]
          b: *wide
          c: *wide

  - cell: outfeed               # two robots close the boxes
    config: ../two_delta.yaml
    variants:
      - name: suction
        tools: {left: *cup, right: *cup}
      - name: gripper
        tools: {left: *gripper, right: *gripper}
