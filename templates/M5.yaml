# Contact topology M5 (taxonomy.md). Zones are canonical zone ids 1..22.
schema_version: 1
id: M5
name: thumb + 3 fingertips (quadpod)
description: Thumb opposing the index, middle and ring fingertips.
feix: [7, 27]
zones: [10, 11, 14, 15, 17, 22]
group: precision
palm: false
