"""The benchmark's metrics (method.md section 7), one module per definition, all computed
from `Cell`s (cells.py). Every report, benchmark script and ablation table calls these.

Tie policy (credit.py): a grasp whose recognition ties between k topologies counts 1/k
towards each of them, so a tie between the requested topology and another one is half
right. The final check still accepts a grasp whose tie includes the requested topology.
"""
