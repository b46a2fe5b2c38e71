# Contact topology M6 (taxonomy.md). Zones are canonical zone ids 1..22.
schema_version: 1
id: M6
name: thumb + 4 fingertips
description: Thumb opposing all four fingertips.
feix: [6, 12, 13]
zones: [10, 11, 14, 15, 17, 19, 22]
group: precision
palm: false
