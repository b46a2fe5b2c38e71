# Contact topology M21 (taxonomy.md). Zones are canonical zone ids 1..22.
schema_version: 1
id: M21
name: full power wrap
description: Every zone of the hand wrapped around the object.
feix: [1, 2, 3, 4, 10, 11, 17]
zones: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22]
group: power
palm: true
