# Contact topology M3 (taxonomy.md). Zones are canonical zone ids 1..22.
schema_version: 1
id: M3
name: thumb-index pad pinch
description: Thumb pad against the index fingertip pad.
feix: [9, 24]
zones: [10, 11, 22]
group: precision
palm: false
