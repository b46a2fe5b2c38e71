# Contact topology M17 (taxonomy.md). Zones are canonical zone ids 1..22.
schema_version: 1
id: M17
name: extension type
description: Fingertips and the whole thumb with the thenar eminence.
feix: [18]
zones: [2, 10, 11, 14, 15, 17, 19, 20, 21, 22]
group: power
palm: true
