"""Network sizes as a config with named presets (method.md section 5, seed Table 4).

`paper` equals Table 4 (for large GPUs). `cpu` is the shipped default, sized by
measurement on a 2-core laptop-class CPU (benchmarks/results/network.json).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

from cotograsp_sdk.errors import CheckpointMismatchError, CotoError, UnknownNameError
from cotograsp_sdk.zones import NUM_CLASSES, NUM_TEMPLATES


#: The layout of ContactTopologyNet's weights. 2: workspace tokens grouped into patches of
#: consecutive (Hilbert-ordered) points, per-point decoder. Checkpoints of another
#: architecture are refused with a retrain hint.
ARCHITECTURE = 2


@dataclass(frozen=True)
class NetworkConfig:
    architecture: int = ARCHITECTURE
    # Inputs and workspace
    num_input_points: int = 512  # points of the input cloud (handprint or object surface)
    num_workspace_points: int = 1024  # N_W basis points (tokens)
    graph_k: int = 8  # K of the static kNN graph (Table 4: 16; 8 measured 1.4x faster per step)
    projection_k: int = 5  # k nearest input points per workspace point
    # The k are searched among this many Euclidean-nearest input points (ops/aligned_knn.py);
    # 0 = among all. Measured agreement with the exact search: benchmarks/results/train_speed.json.
    projection_candidates: int = 32
    # Workspace points per transformer token: consecutive along the Hilbert order, so a patch
    # is a small blob of space. Attention then runs over N_W / patch_size tokens; the decoder
    # still labels every workspace point (its own feature ++ its patch's token).
    patch_size: int = 8
    # False: each patch token also gets a sinusoidal code of its index along the Hilbert order,
    # which means a place only in the workspace the network was trained on. True (the universal
    # network, network/universal.py): no index codes, tokens know where they are from their
    # points' coordinates alone, read in the canonical hand frame, so any hand's workspace can
    # be plugged in.
    canonical_frame: bool = False
    aligned_gamma: float = 2.0
    # exp(-D_raw / projection_length_m): D_raw is in metres, so without a length scale
    # exp(-D) would be ~1 everywhere in reach and empty space would not fade.
    projection_length_m: float = 0.01
    # Training label gate: a workspace point is labelled with the zone of the nearest active
    # handprint point within this aligned distance. Must exceed the workspace spacing, or
    # zones fall between basis points: measured on 64 samples, the ground-truth labels hold
    # every template zone (label-consistency 1.0 on both hands) at N_W 1024 with 15 mm, but
    # only 0.72 (Allegro) / 0.92 (Shadow) with the code's 9 mm (right for N_W 8192).
    label_distance_m: float = 0.015
    # Point encoder: EdgeConv widths after the 12-d edge feature; concat -> F_P
    edge_layers: tuple[int, ...] = (32, 64, 64)
    point_features: int = 96  # F_P = F_W
    # Conditioning and encoder
    topology_embedding: int = 32  # F_T
    encoder_blocks: int = 2
    encoder_heads: int = 4
    encoder_ffn_mult: int = 2
    dropout: float = 0.0
    # Posterior / CVAE
    label_embedding: tuple[int, ...] = (64, 32)  # F_A MLP
    pooling_heads: int = 4
    global_latent: int = 128  # Z
    latent_hidden: int = 128
    latent_dim: int = 32  # psi
    num_classes: int = NUM_CLASSES  # canonical zones + background (class = zone id)
    num_topologies: int = NUM_TEMPLATES  # template slots M1..M21 (embedding rows)
    # Training
    batch_size: int = 16
    learning_rate: float = 3e-4
    beta_kl: float = 0.01  # code value; the paper's is 0.1
    background_weight: float = 0.2  # CE weight of class 0: most workspace points are background

    @property
    def token_dim(self) -> int:
        return self.point_features + self.topology_embedding

    def to_dict(self) -> dict:
        d = asdict(self)
        return {k: list(v) if isinstance(v, tuple) else v for k, v in d.items()}

    @classmethod
    def from_dict(cls, d: dict) -> "NetworkConfig":
        from dataclasses import fields

        known = {f.name for f in fields(cls)}
        if d.get("architecture") != ARCHITECTURE:
            raise CheckpointMismatchError(
                f"network architecture {d.get('architecture', 1)}, this SDK builds architecture {ARCHITECTURE}")
        unknown = sorted(set(d) - known)
        if unknown:
            raise CotoError(f"network config: unknown keys {unknown}; valid: {', '.join(sorted(known))}")
        kw = {k: tuple(v) if isinstance(v, list) else v for k, v in d.items()}
        return cls(**kw)


PRESETS: dict[str, NetworkConfig] = {
    # Seed Table 4 (4 x A100, ~35 h): N_W 8192, DGCNN [12, 64, 64, 128, 256, 512] -> 1024,
    # F_T 64, encoder 1088 x 4 blocks x 8 heads, F_A [128, 64], Z 1024, hidden 512, psi 64.
    "paper": NetworkConfig(
        num_input_points=2048, num_workspace_points=8192, graph_k=16, edge_layers=(64, 64, 128, 256, 512),
        point_features=1024, topology_embedding=64, encoder_blocks=4, encoder_heads=8, encoder_ffn_mult=4,
        label_embedding=(128, 64), pooling_heads=8, global_latent=1024, latent_hidden=512, latent_dim=64,
        batch_size=32, learning_rate=1e-5, beta_kl=0.1, background_weight=1.0, label_distance_m=0.009,
        patch_size=1, projection_candidates=0,  # attention over every workspace point, exact projection
    ),
    # Sized on this 2-core CPU (batch 16, benchmarks/results/train_speed.json): N_W 1024 (N_W 512
    # needs a 20 mm label gate and still loses zones on Shadow), 512 input points, patches of 8,
    # graph K 8, 2 blocks: ~0.17 s per step from the training store (architecture 1 with
    # every point a token: 1.7 s).
    "cpu": NetworkConfig(),
    # For tests: trains a few steps in seconds.
    "tiny": NetworkConfig(num_input_points=256, num_workspace_points=256, patch_size=4, edge_layers=(16, 16), point_features=32,
                          topology_embedding=8, encoder_blocks=1, encoder_heads=2, label_embedding=(16, 8),
                          pooling_heads=2, global_latent=32, latent_hidden=32, latent_dim=8, batch_size=4,
                          learning_rate=1e-3),
}


def preset(name: str, **overrides) -> NetworkConfig:
    if name not in PRESETS:
        raise UnknownNameError(f"unknown network preset {name!r}; valid: {', '.join(PRESETS)}")
    return replace(PRESETS[name], **overrides)
