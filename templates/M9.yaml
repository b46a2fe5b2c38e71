# Contact topology M9 (taxonomy.md). Zones are canonical zone ids 1..22.
schema_version: 1
id: M9
name: writing tripod
description: Pen-holding tripod resting in the first web space.
feix: [20]
zones: [4, 7, 10, 11, 13, 15, 22]
group: object-specific
palm: true
