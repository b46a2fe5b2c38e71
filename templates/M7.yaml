# Contact topology M7 (taxonomy.md). Zones are canonical zone ids 1..22.
schema_version: 1
id: M7
name: distal type
description: Proximal and middle phalanges of the fingers with the thumb's middle segment (e.g. scissors).
feix: [19]
zones: [8, 9, 12, 13, 16, 18, 21]
group: power
palm: false
