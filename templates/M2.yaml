# Contact topology M2 (taxonomy.md). Zones are canonical zone ids 1..22.
schema_version: 1
id: M2
name: lateral (key) pinch
description: Thumb pad pressing on the radial side of the index finger (e.g. turning a key).
feix: [16]
zones: [9, 11, 22]
group: precision
palm: false
