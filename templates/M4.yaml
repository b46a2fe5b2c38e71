# Contact topology M4 (taxonomy.md). Zones are canonical zone ids 1..22.
schema_version: 1
id: M4
name: thumb + 2 fingertips (tripod)
description: Thumb opposing the index and middle fingertips.
feix: [8, 14]
zones: [10, 11, 14, 15, 22]
group: precision
palm: false
