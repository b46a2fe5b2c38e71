# Contact topology M19 (taxonomy.md). Zones are canonical zone ids 1..22.
schema_version: 1
id: M19
name: 4-finger sphere
description: Sphere held by index, middle, ring, the thumb and the palm.
feix: [26]
zones: [2, 3, 4, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 20, 21, 22]
group: power
palm: true
