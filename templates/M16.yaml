# Contact topology M16 (taxonomy.md). Zones are canonical zone ids 1..22.
schema_version: 1
id: M16
name: light tool
description: Fingers wrapped with the upper palm and the thumb tip.
feix: [5]
zones: [5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 22]
group: power
palm: true
