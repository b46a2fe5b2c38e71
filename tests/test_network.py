"""The contact network: one test per module (shapes, masking, gradient flow), the training
data, checkpoints, and a tiny end-to-end training run whose loss must fall."""

from __future__ import annotations

import pytest
import torch

from cotograsp_sdk.errors import CheckpointMismatchError
from cotograsp_sdk.hand import load_hand
from cotograsp_sdk.handprint.workspace import WorkspaceParams
from cotograsp_sdk.network.attention import PMA, SAB, sinusoidal_positions
from cotograsp_sdk.network.checkpoint import load_model, save_model
from cotograsp_sdk.network.config import PRESETS, preset
from cotograsp_sdk.network.data import HandDataset, labels_for
from cotograsp_sdk.network.model import ContactTopologyNet, elbo_loss
from cotograsp_sdk.network.point_encoder import EdgeConv, PointEncoder, knn_graph
from cotograsp_sdk.network.projection import WorkspaceProjection
from cotograsp_sdk.network.train import train
from cotograsp_sdk.ops.aligned_distance import aligned_distance, aligned_distance_naive

TINY = preset("tiny")


@pytest.fixture(scope="module")
def allegro():
    return load_hand("allegro")


@pytest.fixture(scope="module")
def tiny_data(allegro):
    ws = allegro.workspace(WorkspaceParams(num_points=TINY.num_workspace_points, num_configs=400))
    return HandDataset(allegro, ws.points, TINY, num_train=64, num_val=8, seed=0)


def test_aligned_distance_matches_naive_twin():
    g = torch.Generator().manual_seed(0)
    src, q = torch.randn(2, 50, 3, generator=g), torch.randn(2, 40, 3, generator=g)
    n = torch.nn.functional.normalize(torch.randn(2, 50, 3, generator=g), dim=-1)
    torch.testing.assert_close(aligned_distance(src, n, q), aligned_distance_naive(src, n, q), atol=1e-4, rtol=1e-4)
    # In front of a surface along its normal: the plain distance; behind it: e^(2*2) times larger.
    x, nx = torch.zeros(1, 3), torch.tensor([[0.0, 0, 1]])
    assert aligned_distance(x, nx, torch.tensor([[0.0, 0, 0.01]]))[0, 0] == pytest.approx(0.01, rel=5e-3)  # eps in the cosine
    assert aligned_distance(x, nx, torch.tensor([[0.0, 0, -0.01]]))[0, 0] == pytest.approx(0.01 * torch.e ** 4, rel=5e-3)


def test_aligned_knn_matches_the_exact_search_on_a_handprint(allegro):
    """Searching the aligned k nearest among the Euclidean-nearest candidates equals the
    exact search when the candidates cover everything, and almost always on a real surface."""
    from cotograsp_sdk.ops.aligned_knn import aligned_knn, aligned_knn_naive

    H = allegro.handprint.at(allegro.model, allegro.model.random_q(2, torch.Generator().manual_seed(0)))[:, ::4]
    ws = allegro.workspace(WorkspaceParams(num_points=256, num_configs=400)).points
    exact_d, exact_i = aligned_knn_naive(H[..., :3], H[..., 3:], ws, 5)
    d, i = aligned_knn(H[..., :3], H[..., 3:], ws, 5, candidates=H.shape[1])
    torch.testing.assert_close(d, exact_d)
    d, i = aligned_knn(H[..., :3], H[..., 3:], ws, 5, candidates=32)
    assert (d >= exact_d * 0.99 - 3e-4).all()  # never closer than the true neighbours (the exact
    # matrix uses |y|^2 + |x|^2 - 2 x.y in float32: near zero its square root is off by up to
    # ~2e-4 m; measured 0.2 mm on a point 0 mm from a workspace point)
    near = exact_d[..., 0] < 0.02  # where the projection has weight (exp(-D / 10 mm))
    same = (i[..., 0] == exact_i[..., 0])[near].float().mean()
    assert same > 0.95, same


def test_edgeconv_equals_explicit_edge_features():
    """The factorised EdgeConv equals max_j act(W [x_i, x_j - x_i]) computed explicitly."""
    torch.manual_seed(0)
    x = torch.randn(2, 30, 6)
    graph = knn_graph(x[..., :3], 5)
    layer = EdgeConv(6, 8)
    W1 = layer.self_part.weight + layer.neighbour_part.weight  # acts on x_i
    W2 = layer.neighbour_part.weight  # acts on x_j - x_i
    xj = torch.gather(x, 1, graph.reshape(2, -1, 1).expand(-1, -1, 6)).view(2, 30, 5, 6)
    xi = x[:, :, None].expand_as(xj)
    edge = torch.cat([xi, xj - xi], -1) @ torch.cat([W1, W2], 1).T + layer.self_part.bias
    explicit = layer.norm(torch.nn.functional.leaky_relu(edge, 0.2).amax(2))
    torch.testing.assert_close(layer(x, graph), explicit, atol=1e-5, rtol=1e-5)


def test_point_encoder_shapes_and_gradient():
    enc = PointEncoder((16, 16), 24, k=8)
    x = torch.randn(3, 64, 6, requires_grad=True)
    f = enc(x)
    assert f.shape == (3, 64, 24)
    f.sum().backward()
    assert x.grad is not None and all(p.grad is not None for p in enc.parameters())


def test_projection_fades_far_from_input():
    proj = WorkspaceProjection(k=2, gamma=2.0, length_m=0.01)
    pts = torch.tensor([[[0.0, 0, 0, 0, 0, 1], [0.001, 0, 0, 0, 0, 1]]])
    feats = torch.ones(1, 2, 4)
    ws = torch.tensor([[0.0, 0, 0.002], [0.0, 0, 0.3]])
    out = proj(pts, feats, ws)
    assert out.shape == (1, 2, 4)
    assert out[0, 0, 0] > 0.5 and out[0, 1, 0] < 1e-6  # no weight normalisation: empty space is ~0


def test_set_transformer_and_positions():
    x = torch.randn(2, 17, 16)
    assert PMA(16, 4)(x).shape == (2, 1, 16) and SAB(16, 4)(x).shape == (2, 17, 16)
    pe = sinusoidal_positions(10, 16)
    assert pe.shape == (10, 16) and torch.allclose(pe[0, 1::2], torch.ones(8))


def test_full_model_shapes_masking_and_gradients(tiny_data):
    model = ContactTopologyNet(TINY)
    points, slots, labels = tiny_data.train_batch(0)
    logits, mu, logvar = model(points, slots, tiny_data.workspace, labels)
    assert logits.shape == (TINY.batch_size, TINY.num_workspace_points, 23) and mu.shape == (TINY.batch_size, TINY.latent_dim)
    loss, info = elbo_loss(logits, labels, mu, logvar, TINY)
    loss.backward()
    missing = [n for n, p in model.named_parameters() if p.grad is None]
    assert not missing, missing
    # Inference: no labels, z from the prior.
    assert model(points, slots, tiny_data.workspace).shape == logits.shape


def test_training_labels_follow_the_topology(tiny_data, allegro):
    """Labels only use the topology's zones (masking), and every label is a zone the hand has."""
    points, slots, labels = tiny_data.train_batch(3)
    for b in range(len(labels)):
        allowed = set(torch.nonzero(tiny_data.masks[slots[b]]).flatten().tolist()) | {0}
        assert set(labels[b].tolist()) <= allowed
    H = allegro.handprint.at(allegro.model, tiny_data.train_q[:2])
    none = torch.zeros(2, H.shape[1], dtype=torch.bool)
    assert labels_for(H, allegro.handprint.zone, none, tiny_data.workspace, 0.015).sum() == 0
    assert 18 not in tiny_data.masks.nonzero()[:, 1].tolist()  # Allegro has no little finger


def test_tiny_training_run_loss_falls_and_resumes(allegro, tmp_path):
    cfg = preset("tiny", learning_rate=3e-3)
    store = {"store_samples": 512, "store_root": tmp_path / "store"}
    first = train(allegro, cfg, tmp_path, steps=40, eval_every=20, num_train_configs=64, num_val_configs=8, progress=False, **store)
    log = (tmp_path / "train_log.jsonl").read_text().splitlines()
    assert len(log) == 2 and (tmp_path / "loss_curve.png").is_file() and (tmp_path / "model.safetensors").is_file()
    import json

    rows = [json.loads(line) for line in log]
    assert rows[1]["ce"] < rows[0]["ce"]  # the loss falls
    resumed = train(allegro, cfg, tmp_path, steps=60, eval_every=20, num_train_configs=64, num_val_configs=8, resume=True,
                    progress=False, **store)
    assert resumed["step"] == 60 and len((tmp_path / "train_log.jsonl").read_text().splitlines()) == 3
    assert first["step"] == 40


def test_checkpoint_round_trip_and_mismatch(allegro, tmp_path):
    model = ContactTopologyNet(TINY)
    save_model(tmp_path, model, {"hand": "allegro", "spec_hash": allegro.embodiment.spec_hash, "num_classes": 23})
    loaded, meta = load_model(tmp_path / "model.safetensors", "allegro", allegro.embodiment.spec_hash, 23)
    for (k, a), (_, b) in zip(model.state_dict().items(), loaded.state_dict().items()):
        torch.testing.assert_close(a, b, msg=k)
    with pytest.raises(CheckpointMismatchError, match="trained for hand 'allegro'"):
        load_model(tmp_path / "model.safetensors", "shadow", "0123", 23)
    with pytest.raises(CheckpointMismatchError, match="spec"):
        load_model(tmp_path / "model.safetensors", "allegro", "changed-spec", 23)


def test_paper_preset_is_table_4():
    p = PRESETS["paper"]
    assert (p.num_workspace_points, p.graph_k, p.projection_k, p.point_features, p.topology_embedding) == (8192, 16, 5, 1024, 64)
    assert p.token_dim == 1088 and (p.encoder_blocks, p.encoder_heads) == (4, 8)
    assert (p.patch_size, p.projection_candidates) == (1, 0)  # every point a token, exact aligned kNN
    assert (p.label_embedding, p.global_latent, p.latent_hidden, p.latent_dim, p.num_classes) == ((128, 64), 1024, 512, 64, 23)
    assert (p.batch_size, p.learning_rate, p.beta_kl) == (32, 1e-5, 0.1)


def test_training_store_is_balanced_deterministic_and_rebuilds_a_missing_shard(allegro, tmp_path):
    from cotograsp_sdk.network.store import SHARD_SAMPLES, TrainingStore

    ws = allegro.workspace(WorkspaceParams(num_points=TINY.num_workspace_points, num_configs=400))
    data = HandDataset(allegro, ws.points, TINY, num_train=64, num_val=8, seed=0)
    store = TrainingStore(data, 2 * SHARD_SAMPLES, root=tmp_path)
    assert store.missing() == [0, 1]
    store.build()
    first = store.shard_path(1).read_bytes()
    store.shard_path(1).unlink()
    assert store.missing() == [1]
    store.build()
    assert store.shard_path(1).read_bytes() == first  # resumable: the same shard again
    samples = store.load()
    assert len(samples) == 2 * SHARD_SAMPLES
    counts = torch.bincount(samples.arrays["slots"].long(), minlength=21)[data.valid_slots]
    assert counts.max() - counts.min() <= 2  # every topology valid on the hand, equally often
    b = samples.batch(torch.arange(4))
    assert b.points.dtype == torch.float32 and b.geometry.graph.shape == (4, TINY.num_input_points, TINY.graph_k)
    # The stored geometry is what the model would compute itself.
    geo = ContactTopologyNet(TINY).input_geometry(b.points, ws.points)
    assert (geo.graph[..., 0] == b.geometry.graph[..., 0]).float().mean() > 0.99
    # Without stored geometry (GPU training) the model computes it; a store of its own.
    bare = TrainingStore(data, SHARD_SAMPLES, root=tmp_path, geometry=False)
    assert bare.folder != store.folder
    bare.build()
    nb = bare.load().batch(torch.arange(2))
    assert nb.geometry is None
    assert ContactTopologyNet(TINY)(nb.points, nb.slots, ws.points, nb.labels, nb.geometry)[0].shape[:2] == (2, TINY.num_workspace_points)
    # Another data config is another store, not a misread one.
    other = TrainingStore(HandDataset(allegro, ws.points, preset("tiny", graph_k=4), 64, 8, 0), SHARD_SAMPLES, root=tmp_path)
    assert other.folder != store.folder


def test_corrupted_inputs_stay_on_the_surface_side_they_show(allegro):
    from cotograsp_sdk.network.data import NOISE_MAX_M, corrupt

    h = allegro.handprint.at(allegro.model, allegro.model.pose("straight")[None])[0]
    g = torch.Generator().manual_seed(3)
    for _ in range(5):
        p = corrupt(h, 300, g)
        assert p.shape == (300, 6)
        torch.testing.assert_close(p[:, 3:].norm(dim=-1), torch.ones(300))
        # every corrupted point lies within a few noise sigmas of a handprint point
        assert torch.cdist(p[:, :3], h[:, :3]).min(1).values.max() < 5 * NOISE_MAX_M


def test_an_older_architecture_is_refused_with_a_retrain_hint(allegro, tmp_path):
    import json

    save_model(tmp_path, ContactTopologyNet(TINY), {"hand": "allegro", "spec_hash": allegro.embodiment.spec_hash, "num_classes": 23})
    meta = json.loads((tmp_path / "model.json").read_text())
    del meta["config"]["architecture"]  # what a checkpoint of architecture 1 looks like
    (tmp_path / "model.json").write_text(json.dumps(meta))
    with pytest.raises(CheckpointMismatchError, match="architecture 1.*retrain"):
        load_model(tmp_path / "model.safetensors", "allegro", allegro.embodiment.spec_hash, 23)


def test_train_on_two_processes_with_ddp(tmp_path):
    """`coto train --nproc 2`: two gloo ranks on CPU, one global batch split between them."""
    import json
    import os
    import subprocess
    import sys

    env = {**os.environ, "COTO_HOME": str(tmp_path / "home")}
    out = tmp_path / "run"
    res = subprocess.run([sys.executable, "-m", "cotograsp_cli.main", "train", "--hand", "allegro", "--preset", "tiny",
                          "--steps", "6", "--eval-every", "3", "--store-samples", "512", "--nproc", "2", "--out", str(out),
                          "--json"], capture_output=True, text=True, env=env, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    rows = [json.loads(line) for line in (out / "train_log.jsonl").read_text().splitlines()]
    assert [r["step"] for r in rows] == [3, 6] and rows[-1]["samples_seen"] == 6 * TINY.batch_size
    meta = json.loads((out / "model.json").read_text())
    assert meta["processes"] == 2 and meta["steps"] == 6
    load_model(out / "model.safetensors", "allegro", meta["spec_hash"], 23)
    assert json.loads(res.stdout)["checkpoint"].endswith("model.safetensors")


def test_opposition_scores_zones_that_face_each_other():
    from cotograsp_sdk.network.data import opposition

    zone = torch.tensor([1, 1, 2, 2])
    facing = torch.tensor([[[0, 0, 0, 0, 0, 1], [0.01, 0, 0, 0, 0, 1], [0, 0, 0.05, 0, 0, -1], [0.01, 0, 0.05, 0, 0, -1]]])
    away = facing.clone()
    away[..., 3:] *= -1
    scores = opposition(torch.cat([facing, away]).float(), zone, [frozenset({1, 2}), frozenset({1})], 23)
    torch.testing.assert_close(scores, torch.tensor([[1.0, 0.0], [-1.0, 0.0]]))


def test_realising_configurations_are_drawn_for_their_topology(tiny_data):
    from cotograsp_sdk.network.data import REALISING_TOP_FRACTION, opposition, topology_index

    best = tiny_data.realising()
    k = int(len(tiny_data.train_q) * REALISING_TOP_FRACTION)
    assert best.shape[1] == k
    slot = topology_index(21)
    g = torch.Generator().manual_seed(0)
    always = tiny_data.pick_configs(torch.full((20,), slot), g, 1.0)
    assert set(always.tolist()) <= set(best[slot].tolist())
    never = tiny_data.pick_configs(torch.full((200,), slot), g, 0.0)
    assert not set(never.tolist()) <= set(best[slot].tolist())
    # The kept ones score higher than the pool on average.
    zones = [frozenset(tiny_data.masks[slot].nonzero().flatten().tolist())]
    H = tiny_data.hand.handprint.at(tiny_data.hand.model, tiny_data.train_q)
    s = opposition(H, tiny_data.hand.handprint.zone, zones, 23)[:, 0]
    assert s[best[slot]].mean() > s.mean()


@pytest.mark.skipif(not __import__("sys").platform.startswith("linux"), reason="reads /proc")
def test_ddp_ranks_die_with_a_killed_coto_train(tmp_path):
    """SIGKILL of `coto train --nproc 2` alone: its two ranks must not train on."""
    import os
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path

    from helpers import children as _children, survivors

    env = {**os.environ, "COTO_HOME": str(tmp_path / "home")}
    proc = subprocess.Popen([sys.executable, "-m", "cotograsp_cli.main", "train", "--hand", "allegro", "--preset", "tiny",
                             "--steps", "100000", "--store-samples", "512", "--nproc", "2", "--out", str(tmp_path / "run")],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    try:
        deadline, ranks = time.time() + 300, []
        while time.time() < deadline and len(ranks) < 2:
            time.sleep(0.5)
            ranks = [c for c in _children(proc.pid) if "spawn_main" in Path(f"/proc/{c}/cmdline").read_bytes().decode(errors="replace")]
        assert len(ranks) == 2, "coto train --nproc 2 started no ranks"
        time.sleep(2)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
        assert not survivors(ranks), "a rank outlived coto train"
    finally:
        if proc.poll() is None:
            proc.kill()


def test_draws_decoded_as_they_are_read_are_predicts_draws(allegro):
    """ContactPredictor.draws decodes DECODE_CHUNK draws at a time, when first read; its naive
    twin, predict, decodes all at once. Same labels for every draw, read in any order, and the
    generator left where predict leaves it (the next pose's draws are the same too)."""
    from cotograsp_sdk.network.inference import DECODE_CHUNK, ContactPredictor

    predictor = ContactPredictor(allegro)
    pts = torch.rand(800, 3, generator=torch.Generator().manual_seed(1)) * 0.06 + torch.tensor([0.04, 0.0, 0.06])
    normals = torch.nn.functional.normalize(torch.randn(800, 3, generator=torch.Generator().manual_seed(2)), dim=-1)
    S = 3 * DECODE_CHUNK + 1
    g_all, g_lazy = torch.Generator().manual_seed(5), torch.Generator().manual_seed(5)
    full = predictor.predict(pts, normals, ["M21"], S, g_all)
    lazy = predictor.draws(pts, normals, "M21", S, g_lazy)
    for s in [DECODE_CHUNK + 1, 0, S - 1, *range(S)]:
        assert torch.equal(lazy.labels(s), full.labels[0, s]), s
    assert len(lazy) == S and torch.equal(torch.randn(4, generator=g_all), torch.randn(4, generator=g_lazy))
    assert (full.labels[0] > 0).any()  # the draws predict some contact, so equal labels are not all background
