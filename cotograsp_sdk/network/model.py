"""The contact-topology CVAE (method.md section 5), architecture 2 (patch tokens).

    points (B, N, 6) --PointEncoder--> (B, N, F_P) --WorkspaceProjection--> (B, W, F_P)
    + Linear(workspace xyz): the per-point workspace features u
    patches of P consecutive (Hilbert-ordered) points --Linear--> (B, W/P, F_P)
    ++ topology embedding F_T, + sinusoidal patch positions (unless cfg.canonical_frame) --Transformer--> tokens (B, W/P, D)
    posterior (training): tokens ++ patch mean of MLP(one-hot labels) --PMA--SAB--> Z --> mu, logvar
    decoder, per workspace point: AdaLN(Linear(patch token) + u; z) --MLP--> (B, W, classes) logits;
    class = canonical zone id, 0 = none.

Departure from the paper (docs/method-departures in method.md terms): the paper attends over
all N_W points; attention over N_W / P patches is what makes training on a 2-core CPU
reach about 90 samples/s (benchmarks/results/train_speed.json; architecture 1: 12), and the
per-point decoder keeps the per-point resolution of the output.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import Tensor, nn

from cotograsp_sdk.network.attention import PMA, SAB, sinusoidal_positions
from cotograsp_sdk.network.config import NetworkConfig
from cotograsp_sdk.network.point_encoder import PointEncoder, knn_graph
from cotograsp_sdk.network.projection import WorkspaceProjection
from cotograsp_sdk.ops.aligned_knn import aligned_knn

#: Workspace coordinates are divided by this before their linear embedding: about a hand's
#: reach, so the inputs are O(1).
POSITION_SCALE_M = 0.1


def mlp(widths: list[int]) -> nn.Sequential:
    layers: list[nn.Module] = []
    for a, b in zip(widths[:-1], widths[1:]):
        layers += [nn.Linear(a, b), nn.GELU()]
    return nn.Sequential(*layers[:-1])


@dataclass
class Encoding:
    """What the decoder needs from one (cloud, topology): both depend on them only, so a
    batch of z draws reuses them."""

    tokens: Tensor  # (B, W/P, D) transformer output, one per patch
    points: Tensor  # (B, W, F_P) per-workspace-point features u

    def repeat(self, s: int) -> "Encoding":
        """Each row s times (row-major: b0 b0 ... b1 b1 ...), for s draws of z."""
        return Encoding(self.tokens.repeat_interleave(s, dim=0), self.points.repeat_interleave(s, dim=0))


@dataclass
class InputGeometry:
    """The weight-free geometry of one batch of input clouds: computed once per sample when
    the training store is built, instead of at every step (two top-k searches, ~40 % of a
    CPU training step). Integer tensors are long; distances float32."""

    graph: Tensor  # (B, N, graph_k) kNN graph of the input points (PointEncoder)
    distances: Tensor  # (B, W, projection_k) aligned distances, metres (WorkspaceProjection)
    neighbours: Tensor  # (B, W, projection_k) indices into the N input points


@torch.no_grad()
def input_geometry(points: Tensor, workspace: Tensor, cfg: NetworkConfig) -> InputGeometry:
    """points (B, N, 6) palm frame; workspace (W, 3) palm frame."""
    D, idx = aligned_knn(points[..., :3], points[..., 3:], workspace, cfg.projection_k, cfg.aligned_gamma,
                         cfg.projection_candidates or None)
    return InputGeometry(knn_graph(points[..., :3], cfg.graph_k), D, idx)


class ContactTopologyNet(nn.Module):
    def __init__(self, cfg: NetworkConfig):
        super().__init__()
        if cfg.num_workspace_points % cfg.patch_size:
            raise ValueError(f"num_workspace_points {cfg.num_workspace_points} is not a multiple of patch_size {cfg.patch_size}")
        self.cfg = cfg
        D, F, P = cfg.token_dim, cfg.point_features, cfg.patch_size
        self.point_encoder = PointEncoder(cfg.edge_layers, F, cfg.graph_k)
        self.projection = WorkspaceProjection(cfg.projection_k, cfg.aligned_gamma, cfg.projection_length_m,
                                              cfg.projection_candidates or None)
        self.position = nn.Linear(3, F)
        self.patch_embedding = nn.Linear(P * F, F)
        self.topology_embedding = nn.Embedding(cfg.num_topologies, cfg.topology_embedding)
        self.register_buffer("positions", sinusoidal_positions(cfg.num_workspace_points // P, D), persistent=False)
        block = nn.TransformerEncoderLayer(D, cfg.encoder_heads, D * cfg.encoder_ffn_mult, cfg.dropout,
                                           activation="gelu", batch_first=True, norm_first=True)
        self.transformer = nn.TransformerEncoder(block, cfg.encoder_blocks, enable_nested_tensor=False)
        # Posterior q(z | tokens, labels), training only.
        self.label_embedding = mlp([cfg.num_classes, *cfg.label_embedding])
        A = D + cfg.label_embedding[-1]
        self.pool = PMA(A, cfg.pooling_heads)
        self.pool_sab = SAB(A, cfg.pooling_heads)
        self.to_global = nn.Linear(A, cfg.global_latent)
        self.to_latent = mlp([cfg.global_latent, cfg.latent_hidden, 2 * cfg.latent_dim])
        # Decoder p(labels | tokens, z) with adaptive LayerNorm, per workspace point: its
        # patch's token (brought to F) plus its own feature u.
        self.token_to_points = nn.Linear(D, F)
        self.adaln = nn.Linear(cfg.latent_dim, 2 * F)
        nn.init.zeros_(self.adaln.weight)
        nn.init.zeros_(self.adaln.bias)
        self.decoder_norm = nn.LayerNorm(F, elementwise_affine=False)
        self.head = mlp([F, F, cfg.num_classes])

    def input_geometry(self, points: Tensor, workspace: Tensor) -> InputGeometry:
        return input_geometry(points, workspace, self.cfg)

    def encode(self, points: Tensor, topology: Tensor, workspace: Tensor, geometry: InputGeometry | None = None) -> Encoding:
        """points: (B, N, 6) palm frame (metres, unit normals); topology: (B,) template index
        (M1 -> 0); workspace: (W, 3) palm frame, Hilbert-ordered; geometry: precomputed
        `input_geometry(points, workspace)`, or None to compute it here."""
        B, W, P = points.shape[0], workspace.shape[0], self.cfg.patch_size
        g = geometry if geometry is not None else self.input_geometry(points, workspace)
        f = self.point_encoder(points, g.graph)
        u = self.projection(points, f, workspace, (g.distances, g.neighbours)) + self.position(workspace / POSITION_SCALE_M)
        patches = self.patch_embedding(u.reshape(B, W // P, P * u.shape[-1]))
        ft = self.topology_embedding(topology)[:, None].expand(-1, patches.shape[1], -1)
        x = torch.cat([patches, ft], dim=-1)
        tokens = self.transformer(x if self.cfg.canonical_frame else x + self.positions[: patches.shape[1]])
        return Encoding(tokens, u)

    def posterior(self, enc: Encoding, labels: Tensor) -> tuple[Tensor, Tensor]:
        """labels: (B, W) class ids -> mu, logvar (B, psi)."""
        B, W = labels.shape
        onehot = nn.functional.one_hot(labels, self.cfg.num_classes).to(enc.tokens.dtype)
        per_patch = self.label_embedding(onehot).view(B, W // self.cfg.patch_size, self.cfg.patch_size, -1).mean(2)
        x = torch.cat([enc.tokens, per_patch], dim=-1)
        g = self.to_global(self.pool_sab(self.pool(x))[:, 0])
        mu, logvar = self.to_latent(g).chunk(2, dim=-1)
        return mu, logvar.clamp(-10, 10)

    def decode(self, enc: Encoding, z: Tensor) -> Tensor:
        """z (B, psi) -> logits (B, W, classes)."""
        x = self.token_to_points(enc.tokens).repeat_interleave(self.cfg.patch_size, dim=1) + enc.points
        scale, shift = self.adaln(z)[:, None].chunk(2, dim=-1)
        return self.head(self.decoder_norm(x) * (1 + scale) + shift)

    def forward(self, points, topology, workspace, labels=None, geometry: InputGeometry | None = None):
        """Training (labels given): logits, mu, logvar. Inference: logits with z ~ N(0, I)."""
        enc = self.encode(points, topology, workspace, geometry)
        if labels is None:
            z = torch.randn(points.shape[0], self.cfg.latent_dim, device=points.device)
            return self.decode(enc, z)
        mu, logvar = self.posterior(enc, labels)
        z = mu + torch.randn_like(mu) * torch.exp(0.5 * logvar)
        return self.decode(enc, z), mu, logvar


def elbo_loss(logits: Tensor, labels: Tensor, mu: Tensor, logvar: Tensor, cfg: NetworkConfig) -> tuple[Tensor, dict]:
    """Eq. 13: cross-entropy over workspace points + beta KL(q || N(0, I))."""
    weight = torch.ones(cfg.num_classes, device=logits.device)
    weight[0] = cfg.background_weight
    ce = nn.functional.cross_entropy(logits.flatten(0, 1), labels.flatten(), weight=weight)
    kl = (-0.5 * (1 + logvar - mu.pow(2) - logvar.exp()).sum(-1)).mean()
    loss = ce + cfg.beta_kl * kl
    return loss, {"loss": loss.item(), "ce": ce.item(), "kl": kl.item()}
