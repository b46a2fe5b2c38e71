# Contact topology M8 (taxonomy.md). Zones are canonical zone ids 1..22.
schema_version: 1
id: M8
name: lateral tripod
description: Index and thumb tips with the side of the middle finger.
feix: [25]
zones: [10, 11, 13, 15, 22]
group: object-specific
palm: false
