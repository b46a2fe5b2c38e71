# Allegro Hand right, as a CoToGrasp embodiment. Frames: palm_link, palm normal +x,
# fingers +z, index finger at +y, ring at -y (see README.md for where each number comes from).
schema_version: 1
name: allegro
version: 0.1.0
description: Wonik Allegro Hand v4, right, 16 DoF, 4 fingers (no little finger)
urdf: allegro_hand_right.urdf
palm_link: palm_link
palm_direction: [1, 0, 0]        # +x leaves the palm face (flexing fingers curl towards +x)
joints: [joint_0.0, joint_1.0, joint_2.0, joint_3.0, joint_4.0, joint_5.0, joint_6.0, joint_7.0, joint_8.0, joint_9.0, joint_10.0, joint_11.0, joint_12.0, joint_13.0, joint_14.0, joint_15.0]
poses:
  open:              # fingers extended, thumb rotated into opposition
    joint_0.0: 0
    joint_1.0: 0
    joint_2.0: 0
    joint_3.0: 0
    joint_4.0: 0
    joint_5.0: 0
    joint_6.0: 0
    joint_7.0: 0
    joint_8.0: 0
    joint_9.0: 0
    joint_10.0: 0
    joint_11.0: 0
    joint_12.0: 1.0
    joint_13.0: 0.2
    joint_14.0: 0.1
    joint_15.0: 0.1
  straight:          # handprint reference; joint_12.0 clamped to its lower limit 0.263
    joint_0.0: 0
    joint_1.0: 0
    joint_2.0: 0
    joint_3.0: 0
    joint_4.0: 0
    joint_5.0: 0
    joint_6.0: 0
    joint_7.0: 0
    joint_8.0: 0
    joint_9.0: 0
    joint_10.0: 0
    joint_11.0: 0
    joint_12.0: 0.263
    joint_13.0: 0
    joint_14.0: 0
    joint_15.0: 0
  canonical:         # relaxed, partly curled
    joint_0.0: 0
    joint_1.0: 0.4
    joint_2.0: 0.4
    joint_3.0: 0.3
    joint_4.0: 0
    joint_5.0: 0.4
    joint_6.0: 0.4
    joint_7.0: 0.3
    joint_8.0: 0
    joint_9.0: 0.4
    joint_10.0: 0.4
    joint_11.0: 0.3
    joint_12.0: 1.1
    joint_13.0: 0.4
    joint_14.0: 0.3
    joint_15.0: 0.3
zones:
  # Palm (palm_link box: y in +-0.0565, z in [-0.095, 0]); authors' cuts from taxonomy.md.
  - id: 3            # -0.013 <= y < 0.027, -0.048 <= z < -0.024
    links: [palm_link]
    where:
      - {frame: palm_link, normal: [0, 1, 0], offset_m: -0.013}
      - {frame: palm_link, normal: [0, -1, 0], offset_m: -0.027}
      - {frame: palm_link, normal: [0, 0, 1], offset_m: -0.048}
      - {frame: palm_link, normal: [0, 0, -1], offset_m: 0.024}
  - id: 4            # y >= 0.027, -0.048 <= z < -0.024
    links: [palm_link]
    where:
      - {frame: palm_link, normal: [0, 1, 0], offset_m: 0.027}
      - {frame: palm_link, normal: [0, 0, 1], offset_m: -0.048}
      - {frame: palm_link, normal: [0, 0, -1], offset_m: 0.024}
  - id: 5            # y < -0.013, z >= -0.024 (under the ring finger)
    links: [palm_link]
    where:
      - {frame: palm_link, normal: [0, -1, 0], offset_m: 0.013}
      - {frame: palm_link, normal: [0, 0, 1], offset_m: -0.024}
  - id: 6            # -0.013 <= y < 0.027, z >= -0.024 (under the middle finger)
    links: [palm_link]
    where:
      - {frame: palm_link, normal: [0, 1, 0], offset_m: -0.013}
      - {frame: palm_link, normal: [0, -1, 0], offset_m: -0.027}
      - {frame: palm_link, normal: [0, 0, 1], offset_m: -0.024}
  - id: 7            # y >= 0.027, z >= -0.024 (under the index finger)
    links: [palm_link]
    where:
      - {frame: palm_link, normal: [0, 1, 0], offset_m: 0.027}
      - {frame: palm_link, normal: [0, 0, 1], offset_m: -0.024}
  - id: 1            # the rest of the palm face
    links: [palm_link]
  # Thumb. Its pad faces +x of link_14.0 (flexion axes +y); zone 2 is the thumb base's lower part.
  - id: 2
    links: [link_12.0]
    where: [{frame: link_12.0, normal: [0, 0, -1], offset_m: -0.02}]   # z <= 0.02
  - id: 20
    links: [link_12.0, link_13.0]
    facing: {frame: link_14.0, direction: [1, 0, 0]}
  - id: 21           # upper part of link_14.0
    links: [link_14.0]
    where: [{frame: link_14.0, normal: [0, 0, 1], offset_m: 0.035}]
    facing: {frame: link_14.0, direction: [1, 0, 0]}
  - id: 20           # lower part of link_14.0
    links: [link_14.0]
    facing: {frame: link_14.0, direction: [1, 0, 0]}
  - id: 22           # upper link_15.0 and the thumb tip
    links: [link_15.0]
    where: [{frame: link_15.0, normal: [0, 0, 1], offset_m: 0.02}]
    facing: {frame: link_14.0, direction: [1, 0, 0]}
  - id: 22
    links: [link_15.0_tip]
    facing: {frame: link_14.0, direction: [1, 0, 0]}
  - id: 21           # lower link_15.0
    links: [link_15.0]
    facing: {frame: link_14.0, direction: [1, 0, 0]}
  # Index (finger 0), split radial (+y, thumb side) / ulnar by the sign of local y.
  - id: 8
    links: [link_0.0, link_1.0, link_2.0]
    where: [{frame: link_1.0, normal: [0, -1, 0], offset_m: 0.0}]   # ulnar half: local y <= 0
  - id: 9
    links: [link_0.0, link_1.0, link_2.0]
  - id: 10
    links: [link_3.0, link_3.0_tip]
    where: [{frame: link_3.0, normal: [0, -1, 0], offset_m: 0.0}]
  - id: 11
    links: [link_3.0, link_3.0_tip]
  # Middle (finger 1)
  - id: 12
    links: [link_4.0, link_5.0, link_6.0]
    where: [{frame: link_5.0, normal: [0, -1, 0], offset_m: 0.0}]   # ulnar half: local y <= 0
  - id: 13
    links: [link_4.0, link_5.0, link_6.0]
  - id: 14
    links: [link_7.0, link_7.0_tip]
    where: [{frame: link_7.0, normal: [0, -1, 0], offset_m: 0.0}]
  - id: 15
    links: [link_7.0, link_7.0_tip]
  # Ring (finger 2): not split
  - id: 16
    links: [link_8.0, link_9.0, link_10.0]
  - id: 17
    links: [link_11.0, link_11.0_tip]
  # No little finger: zones 18 and 19 are absent.
energy_weights: {dist: 1.0, pen: 0.5, spen: 1.0, joint: 1.0, rep: 1.0, touch: 30.0}
self_collision:
  ignore_pairs:
    - [palm_link, link_13.0]     # the single palm box overlaps the thumb's second link
  min_distance_m: 0.002
  spen_margin_m: 0.03           # authors' code value for Allegro (paper: 0.025)
pose_sampling:                  # authors' official values for Allegro
  workspace_centre_m: [0.0, 0.025, 0.0]
  radius_m: 0.11
  finger_direction: [0, 0, 1]   # palm -> fingertips, palm frame (checked against the geometry)
  min_height_m: -0.01
  palm_clearance_m: 0.01
squeeze: {distance_m: 0.01, approach_distance_m: 0.10}
checkpoint: checkpoint/model.safetensors   # CPU preset, trained with `coto train` (checkpoint/README.md)
