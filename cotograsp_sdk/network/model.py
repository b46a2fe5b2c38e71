"""The contact-topology CVAE (method.md section 5).

    points (B, N, 6) --PointEncoder--> (B, N, F_P) --WorkspaceProjection--> (B, W, F_P)
    ++ topology embedding F_T on every token, + sinusoidal positions --Transformer--> tokens
    posterior (training): tokens ++ MLP(one-hot labels) --PMA--SAB--> Z --> mu, logvar
    decoder: AdaLN(tokens; z) --MLP--> (B, W, classes) logits; class = canonical zone id, 0 = none.
"""

from __future__ import annotations

import torch
from torch import Tensor, nn

from cotograsp_sdk.network.attention import PMA, SAB, sinusoidal_positions
from cotograsp_sdk.network.config import NetworkConfig
from cotograsp_sdk.network.point_encoder import PointEncoder
from cotograsp_sdk.network.projection import WorkspaceProjection


def mlp(widths: list[int]) -> nn.Sequential:
    layers: list[nn.Module] = []
    for a, b in zip(widths[:-1], widths[1:]):
        layers += [nn.Linear(a, b), nn.GELU()]
    return nn.Sequential(*layers[:-1])


class ContactTopologyNet(nn.Module):
    def __init__(self, cfg: NetworkConfig):
        super().__init__()
        self.cfg = cfg
        D = cfg.token_dim
        self.point_encoder = PointEncoder(cfg.edge_layers, cfg.point_features, cfg.graph_k)
        self.projection = WorkspaceProjection(cfg.projection_k, cfg.aligned_gamma, cfg.projection_length_m)
        self.topology_embedding = nn.Embedding(cfg.num_topologies, cfg.topology_embedding)
        self.register_buffer("positions", sinusoidal_positions(cfg.num_workspace_points, D), persistent=False)
        block = nn.TransformerEncoderLayer(D, cfg.encoder_heads, D * cfg.encoder_ffn_mult, cfg.dropout,
                                           activation="gelu", batch_first=True, norm_first=True)
        self.transformer = nn.TransformerEncoder(block, cfg.encoder_blocks, enable_nested_tensor=False)
        # Posterior q(z | tokens, labels), training only.
        self.label_embedding = mlp([cfg.num_classes, *cfg.label_embedding])
        P = D + cfg.label_embedding[-1]
        self.pool = PMA(P, cfg.pooling_heads)
        self.pool_sab = SAB(P, cfg.pooling_heads)
        self.to_global = nn.Linear(P, cfg.global_latent)
        self.to_latent = mlp([cfg.global_latent, cfg.latent_hidden, 2 * cfg.latent_dim])
        # Decoder p(labels | tokens, z) with adaptive LayerNorm.
        self.adaln = nn.Linear(cfg.latent_dim, 2 * D)
        nn.init.zeros_(self.adaln.weight)
        nn.init.zeros_(self.adaln.bias)
        self.decoder_norm = nn.LayerNorm(D, elementwise_affine=False)
        self.head = mlp([D, D, cfg.num_classes])

    def tokens(self, points: Tensor, topology: Tensor, workspace: Tensor) -> Tensor:
        """points: (B, N, 6) palm frame (metres, unit normals); topology: (B,) template index
        (M1 -> 0); workspace: (W, 3) palm frame. Returns (B, W, D)."""
        f = self.point_encoder(points)
        fw = self.projection(points, f, workspace)
        ft = self.topology_embedding(topology)[:, None].expand(-1, fw.shape[1], -1)
        return self.transformer(torch.cat([fw, ft], dim=-1) + self.positions[: fw.shape[1]])

    def posterior(self, tokens: Tensor, labels: Tensor) -> tuple[Tensor, Tensor]:
        """labels: (B, W) class ids -> mu, logvar (B, psi)."""
        onehot = nn.functional.one_hot(labels, self.cfg.num_classes).to(tokens.dtype)
        x = torch.cat([tokens, self.label_embedding(onehot)], dim=-1)
        g = self.to_global(self.pool_sab(self.pool(x))[:, 0])
        mu, logvar = self.to_latent(g).chunk(2, dim=-1)
        return mu, logvar.clamp(-10, 10)

    def decode(self, tokens: Tensor, z: Tensor) -> Tensor:
        """tokens (B, W, D), z (B, psi) -> logits (B, W, classes)."""
        scale, shift = self.adaln(z)[:, None].chunk(2, dim=-1)
        return self.head(self.decoder_norm(tokens) * (1 + scale) + shift)

    def forward(self, points, topology, workspace, labels=None):
        """Training (labels given): logits, mu, logvar. Inference: logits with z ~ N(0, I)."""
        t = self.tokens(points, topology, workspace)
        if labels is None:
            z = torch.randn(points.shape[0], self.cfg.latent_dim, device=points.device)
            return self.decode(t, z)
        mu, logvar = self.posterior(t, labels)
        z = mu + torch.randn_like(mu) * torch.exp(0.5 * logvar)
        return self.decode(t, z), mu, logvar


def elbo_loss(logits: Tensor, labels: Tensor, mu: Tensor, logvar: Tensor, cfg: NetworkConfig) -> tuple[Tensor, dict]:
    """Eq. 13: cross-entropy over workspace points + beta KL(q || N(0, I))."""
    weight = torch.ones(cfg.num_classes, device=logits.device)
    weight[0] = cfg.background_weight
    ce = nn.functional.cross_entropy(logits.flatten(0, 1), labels.flatten(), weight=weight)
    kl = (-0.5 * (1 + logvar - mu.pow(2) - logvar.exp()).sum(-1)).mean()
    loss = ce + cfg.beta_kl * kl
    return loss, {"loss": loss.item(), "ce": ce.item(), "kl": kl.item()}
