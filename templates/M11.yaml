# Contact topology M11 (taxonomy.md). Zones are canonical zone ids 1..22.
schema_version: 1
id: M11
name: stick / ventral
description: A stick lying along the fingers and palm, thumb tip closing it.
feix: [29, 32]
zones: [1, 6, 8, 9, 12, 13, 14, 15, 17, 19, 22]
group: object-specific
palm: true
