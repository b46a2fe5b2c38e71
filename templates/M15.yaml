# Contact topology M15 (taxonomy.md). Zones are canonical zone ids 1..22.
schema_version: 1
id: M15
name: parallel extension
description: Flat fingers against the thumb tip, no palm (e.g. a plate).
feix: [22]
zones: [8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 22]
group: power
palm: false
