# Contact topology M18 (taxonomy.md). Zones are canonical zone ids 1..22.
schema_version: 1
id: M18
name: 3-finger sphere
description: Sphere held by index, middle, the thumb and the central palm.
feix: [28]
zones: [3, 4, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 20, 21, 22]
group: power
palm: true
