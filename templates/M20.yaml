# Contact topology M20 (taxonomy.md). Zones are canonical zone ids 1..22.
schema_version: 1
id: M20
name: palmar
description: Fingers and palm without the thumb (e.g. a flat object against the palm).
feix: [30]
zones: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19]
group: power
palm: true
