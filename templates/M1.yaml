# Contact topology M1 (taxonomy.md). Zones are canonical zone ids 1..22.
schema_version: 1
id: M1
name: index-middle adduction grip
description: An object held between the sides of the index and middle fingers (e.g. a cigarette).
feix: [23]
zones: [8, 10, 13, 15]
group: object-specific
palm: false
