# Contact topology M10 (taxonomy.md). Zones are canonical zone ids 1..22.
schema_version: 1
id: M10
name: tripod variation
description: Tripod with the whole thumb and a ring-finger support.
feix: [21]
zones: [4, 7, 10, 11, 12, 13, 14, 15, 17, 20, 21, 22]
group: object-specific
palm: true
