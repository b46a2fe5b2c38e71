"""The 21 contact-topology templates M1..M21 as data files (one YAML each).

Read them with `cotograsp_sdk.topology.templates.load_templates()`; the schema is
`cotograsp_sdk.topology.templates.TopologyTemplate`.
"""
