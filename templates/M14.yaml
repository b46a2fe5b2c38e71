# Contact topology M14 (taxonomy.md). Zones are canonical zone ids 1..22.
schema_version: 1
id: M14
name: fixed hook
description: Fingers hooked around a handle, no thumb (e.g. a bag handle).
feix: [15]
zones: [5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19]
group: power
palm: true
