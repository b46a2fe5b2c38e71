# Contact topology M12 (taxonomy.md). Zones are canonical zone ids 1..22.
schema_version: 1
id: M12
name: inferior pincer
description: Object pinched between the whole index finger and the whole thumb.
feix: [33]
zones: [8, 9, 10, 11, 20, 21, 22]
group: precision
palm: false
