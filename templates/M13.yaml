# Contact topology M13 (taxonomy.md). Zones are canonical zone ids 1..22.
schema_version: 1
id: M13
name: ring
description: Thumb and index finger closing a ring around the object against the web space.
feix: [31]
zones: [4, 7, 8, 9, 10, 11, 20, 21, 22]
group: power
palm: true
