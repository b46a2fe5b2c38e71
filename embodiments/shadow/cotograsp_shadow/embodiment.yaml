# Shadow Dexterous Hand right, as a CoToGrasp embodiment. Frames: palm, palm normal -y,
# fingers +z, +x radial (index/thumb side). The wrist is fixed: the palm is the base.
# See README.md for where each number comes from.
schema_version: 1
name: shadow
version: 0.1.0
description: Shadow Dexterous Hand E-series, right, 22 finger joints (wrist fixed, coupled J1/J2 treated as independent)
urdf: shadow_hand_right.urdf
palm_link: palm
palm_direction: [0, -1, 0]       # -y leaves the palm face (finger flexion curls towards -y)
joints: [FFJ4, FFJ3, FFJ2, FFJ1, MFJ4, MFJ3, MFJ2, MFJ1, RFJ4, RFJ3, RFJ2, RFJ1, LFJ5, LFJ4, LFJ3, LFJ2, LFJ1, THJ5, THJ4, THJ3, THJ2, THJ1]
poses:
  open:              # fingers extended, thumb swung in front of the palm
    FFJ4: 0.0
    FFJ3: 0.0
    FFJ2: 0.0
    FFJ1: 0.0
    MFJ4: 0.0
    MFJ3: 0.0
    MFJ2: 0.0
    MFJ1: 0.0
    RFJ4: 0.0
    RFJ3: 0.0
    RFJ2: 0.0
    RFJ1: 0.0
    LFJ5: 0.0
    LFJ4: 0.0
    LFJ3: 0.0
    LFJ2: 0.0
    LFJ1: 0.0
    THJ5: 0.6
    THJ4: 1.0
    THJ3: 0.0
    THJ2: 0.0
    THJ1: 0.0
  straight:          # handprint reference: every joint at 0
    FFJ4: 0.0
    FFJ3: 0.0
    FFJ2: 0.0
    FFJ1: 0.0
    MFJ4: 0.0
    MFJ3: 0.0
    MFJ2: 0.0
    MFJ1: 0.0
    RFJ4: 0.0
    RFJ3: 0.0
    RFJ2: 0.0
    RFJ1: 0.0
    LFJ5: 0.0
    LFJ4: 0.0
    LFJ3: 0.0
    LFJ2: 0.0
    LFJ1: 0.0
    THJ5: 0.0
    THJ4: 0.0
    THJ3: 0.0
    THJ2: 0.0
    THJ1: 0.0
  canonical:         # relaxed, partly curled
    FFJ4: 0.0
    FFJ3: 0.4
    FFJ2: 0.4
    FFJ1: 0.3
    MFJ4: 0.0
    MFJ3: 0.4
    MFJ2: 0.4
    MFJ1: 0.3
    RFJ4: 0.0
    RFJ3: 0.4
    RFJ2: 0.4
    RFJ1: 0.3
    LFJ5: 0.2
    LFJ4: 0.0
    LFJ3: 0.4
    LFJ2: 0.4
    LFJ1: 0.3
    THJ5: 0.6
    THJ4: 1.0
    THJ3: 0.0
    THJ2: 0.2
    THJ1: 0.3
zones:
  # Palm, cuts of taxonomy.md in the palm frame (knuckle row z ~ 0.095).
  - id: 2            # thenar: x >= 0.002, -3x + 0.046 <= z < 0.5x + 0.039
    links: [palm]
    where:
      - {frame: palm, normal: [1, 0, 0], offset_m: 0.002}
      - {frame: palm, normal: [3, 0, 1], offset_m: 0.046}
      - {frame: palm, normal: [0.5, 0, -1], offset_m: -0.039}
  - id: 3            # 0.002 <= x < 0.022, 0.5x + 0.039 <= z < 0.074
    links: [palm]
    where:
      - {frame: palm, normal: [1, 0, 0], offset_m: 0.002}
      - {frame: palm, normal: [-1, 0, 0], offset_m: -0.022}
      - {frame: palm, normal: [-0.5, 0, 1], offset_m: 0.039}
      - {frame: palm, normal: [0, 0, -1], offset_m: -0.074}
  - id: 4            # first web space: x >= 0.022, 0.05 <= z < 0.074
    links: [palm]
    where:
      - {frame: palm, normal: [1, 0, 0], offset_m: 0.022}
      - {frame: palm, normal: [0, 0, 1], offset_m: 0.05}
      - {frame: palm, normal: [0, 0, -1], offset_m: -0.074}
  - id: 6            # 0.002 <= x < 0.022, z >= 0.074
    links: [palm]
    where:
      - {frame: palm, normal: [1, 0, 0], offset_m: 0.002}
      - {frame: palm, normal: [-1, 0, 0], offset_m: -0.022}
      - {frame: palm, normal: [0, 0, 1], offset_m: 0.074}
  - id: 7            # x >= 0.022, z >= 0.074
    links: [palm]
    where:
      - {frame: palm, normal: [1, 0, 0], offset_m: 0.022}
      - {frame: palm, normal: [0, 0, 1], offset_m: 0.074}
  - id: 5            # ring/little MCP pads: x < 0.002, z >= 0.074, and the distal lfmetacarpal
    links: [palm, lfmetacarpal]
    where:
      - {frame: palm, normal: [-1, 0, 0], offset_m: -0.002}
      - {frame: palm, normal: [0, 0, 1], offset_m: 0.074}
  - id: 1            # the rest of the palm and the lower lfmetacarpal
    links: [palm, lfmetacarpal]
  # Fingers, split radial (+x) / ulnar by the sign of local x.
  - id: 8
    links: [ffproximal, ffmiddle]
    where: [{frame: ffproximal, normal: [-1, 0, 0], offset_m: 0.0}]   # ulnar half: local x <= 0
  - id: 9
    links: [ffproximal, ffmiddle]
  - id: 10
    links: [ffdistal]
    where: [{frame: ffdistal, normal: [-1, 0, 0], offset_m: 0.0}]
  - id: 11
    links: [ffdistal]
  - id: 12
    links: [mfproximal, mfmiddle]
    where: [{frame: mfproximal, normal: [-1, 0, 0], offset_m: 0.0}]   # ulnar half: local x <= 0
  - id: 13
    links: [mfproximal, mfmiddle]
  - id: 14
    links: [mfdistal]
    where: [{frame: mfdistal, normal: [-1, 0, 0], offset_m: 0.0}]
  - id: 15
    links: [mfdistal]
  - id: 16
    links: [rfproximal, rfmiddle]
  - id: 17
    links: [rfdistal]
  - id: 18
    links: [lfproximal, lfmiddle]
  - id: 19
    links: [lfdistal]
  # Thumb: its pad faces -x of thproximal (THJ2/THJ1 curl the thumb that way).
  - id: 20
    links: [thproximal]
    facing: {frame: thproximal, direction: [-1, 0, 0]}
  - id: 21
    links: [thmiddle]
    facing: {frame: thproximal, direction: [-1, 0, 0]}
  - id: 22
    links: [thdistal]
    facing: {frame: thproximal, direction: [-1, 0, 0]}
energy_weights: {dist: 1.0, pen: 0.5, spen: 1.0, joint: 1.0, rep: 1.0, touch: 30.0}
self_collision:
  ignore_pairs:                 # capsule end-spheres reach into the palm at the knuckles
    - [palm, ffproximal]
    - [palm, mfproximal]
    - [palm, rfproximal]
    - [palm, lfproximal]
    - [palm, thproximal]
    - [lfmetacarpal, rfproximal]
  min_distance_m: 0.002
  spen_margin_m: 0.019          # authors' code value for Shadow (paper: 0.025)
pose_sampling:                  # authors' official values for Shadow
  workspace_centre_m: [0.01, 0.0, 0.1]
  radius_m: 0.08
  finger_direction: [0, 0, 1]   # palm -> fingertips, palm frame (checked against the geometry)
  min_height_m: 0.07
  palm_clearance_m: 0.01
squeeze: {distance_m: 0.01, approach_distance_m: 0.10}
checkpoint: checkpoint/model.safetensors   # CPU preset, trained with `coto train` (checkpoint/README.md)
