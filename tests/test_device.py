"""The device option: names checked once, the optimiser's inputs copied to a device, the CPU
path unchanged; on a machine with a CUDA GPU, grasps synthesised there."""

from __future__ import annotations

import subprocess
import sys
from collections import namedtuple

import pytest
import torch

from cotograsp_sdk.device import on_device, torch_device
from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.hand import load_hand
from cotograsp_sdk.options import validated
from cotograsp_sdk.synthesis.energy import ContactTargets, GraspEnergy
from cotograsp_sdk.synthesis.options import SynthesisOptions

CUDA = torch.cuda.is_available()


@pytest.mark.parametrize("name", ["gpu", "cuda0", "CUDA", "cuda:", "", "cpu:0"])
def test_a_device_that_is_not_cpu_or_cuda_names_the_flag_and_the_valid_values(name):
    with pytest.raises(CotoError, match=r"--device must be cpu, cuda or cuda:N"):
        torch_device(name)
    with pytest.raises(CotoError, match=r"--device: .* is not valid"):
        validated(SynthesisOptions, {"device": name}, flag=lambda f: "--" + f)


@pytest.mark.skipif(CUDA, reason="this machine has a CUDA GPU")
def test_cuda_without_a_gpu_says_so_and_what_to_use():
    with pytest.raises(CotoError, match=r"--device cuda: this torch build sees no CUDA GPU .* use --device cpu"):
        torch_device("cuda")


def test_coto_grasp_refuses_a_missing_gpu_before_loading_anything(tmp_path):
    out = tmp_path / "g.json"
    run = subprocess.run([sys.executable, "-m", "cotograsp_cli.main", "grasp", "--hand", "allegro", "--topology", "M3",
                          "--device", "tpu", "--out", str(out)], capture_output=True, text=True)
    assert run.returncode != 0 and "--device: 'tpu' is not valid" in run.stderr and not out.exists()
    if not CUDA:
        run = subprocess.run([sys.executable, "-m", "cotograsp_cli.main", "grasp", "--hand", "allegro", "--topology",
                              "M3", "--device", "cuda", "--out", str(out)], capture_output=True, text=True)
        assert run.returncode != 0 and "sees no CUDA GPU" in run.stderr and not out.exists()


@pytest.mark.parametrize("command", [["bench", "--hand", "allegro", "--objects", "dev", "--limit", "1"],
                                     ["dataset", "--hand", "allegro", "--objects", "dev", "--limit", "1"]])
def test_bench_and_dataset_refuse_a_bad_or_missing_device_before_any_cell_runs(command, tmp_path):
    out = tmp_path / "run"
    base = [sys.executable, "-m", "cotograsp_cli.main", *command, "--topologies", "M3", "--per", "1", "--out", str(out)]
    run = subprocess.run([*base, "--device", "tpu"], capture_output=True, text=True)
    assert run.returncode == 1 and "--device: 'tpu' is not valid" in run.stderr and not out.exists()
    if not CUDA:
        run = subprocess.run([*base, "--device", "cuda"], capture_output=True, text=True)
        assert run.returncode == 1 and "--device cuda: this torch build sees no CUDA GPU" in run.stderr
        assert not out.exists()


def test_run_units_refuses_a_bad_device_and_gives_ray_workers_a_share_of_the_gpus(tmp_path):
    """An actor that asks Ray for no GPU sees none (Ray empties its CUDA_VISIBLE_DEVICES), so
    --device cuda asks each for an even share; a cuda:N index would not name its GPU there."""
    from cotograsp_sdk.engine.runner import _ray_gpu_share, run_units

    class Cluster:
        def __init__(self, gpus):
            self.gpus = gpus

        def cluster_resources(self):
            return {"CPU": 16.0, **({"GPU": float(self.gpus)} if self.gpus else {})}

    assert _ray_gpu_share(Cluster(1), 4, "cpu") == 0.0
    assert _ray_gpu_share(Cluster(1), 4, "cuda") == 0.25
    assert _ray_gpu_share(Cluster(8), 4, "cuda") == 1.0
    with pytest.raises(CotoError, match=r"--device cuda: the Ray cluster has no GPU; use --device cpu"):
        _ray_gpu_share(Cluster(0), 2, "cuda")
    with pytest.raises(CotoError, match=r"--device must be cpu, cuda or cuda:N, got 'tpu'"):
        run_units([], tmp_path / "r", "dataset", {}, device="tpu")  # the Python API: refused before any unit
    with pytest.raises(CotoError, match=r"--device cuda:1: with --backend ray name --device cuda"):
        run_units([], tmp_path / "r", "dataset", {}, backend="ray", device="cuda:1")
    assert not (tmp_path / "r").exists()


def test_on_device_copies_tensors_in_attributes_and_containers_and_leaves_the_original():
    Pair = namedtuple("Pair", "a b")

    class Holder:
        def __init__(self):
            self.t = torch.ones(2)
            self.pair = Pair(torch.zeros(1), 3)
            self.cache = {(1, "x"): torch.ones(3)}
            self.items = [torch.ones(1), "name"]

    h = Holder()
    c = on_device(h, torch.device("cpu"))
    assert c is not h and isinstance(c.pair, Pair) and c.pair.b == 3 and c.items[1] == "name"
    assert c.cache is not h.cache and torch.equal(c.cache[(1, "x")], h.cache[(1, "x")])
    c.cache[(2, "y")] = torch.zeros(1)
    assert (2, "y") not in h.cache  # the original's caches are its own


def test_on_its_own_device_the_hand_and_the_geometry_are_themselves(ball):
    hand = load_hand("allegro")
    _, geo = ball
    assert hand.on("cpu") is hand and geo.on(torch.device("cpu")) is geo


def test_the_optimiser_on_copies_of_the_hand_and_geometry_gives_the_same_grasp(ball):
    """What `--device cuda` runs, on CPU copies: a rebuilt HandModel, the handprint, surface and
    self-collision tensors copied, the grids copied; the same iterates to the bit."""
    hand = load_hand("allegro")
    obj, geo = ball
    copied_hand, copied_geo = hand.copy_on(torch.device("cpu")), geo.copy_on(torch.device("cpu"))
    assert copied_hand.model is not hand.model and copied_hand.collision.hand is copied_hand.model
    assert copied_geo.sdf is not geo.sdf
    T_po = torch.eye(4)[None]
    T_po[0, :3, 3] = torch.tensor([0.0, 0.0, 0.07])  # the ball in front of the palm
    targets = ContactTargets.from_lists([{10: torch.tensor([0.0, 0.03, 0.0]), 22: torch.tensor([0.0, -0.03, 0.0])}])
    active = torch.zeros(1, 23, dtype=torch.bool)
    active[0, [10, 22]] = True
    q0 = hand.model.pose("canonical")[None]
    results = [GraspEnergy(h, g, whole_surface=True, touch=True, sliced_spen=True).optimise(q0, T_po, targets, active,
                                                                                        iterations=20)
               for h, g in ((hand, geo), (copied_hand, copied_geo))]
    (q_a, T_a, terms_a, it_a), (q_b, T_b, terms_b, it_b) = results
    assert it_a == it_b and torch.equal(q_a, q_b) and torch.equal(T_a, T_b)
    assert all(torch.equal(terms_a[k], terms_b[k]) for k in terms_a)
    assert terms_a["pen"].item() >= 0 and terms_a["spen"].item() >= 0


@pytest.mark.skipif(not CUDA, reason="needs a CUDA GPU")
def test_grasps_synthesised_on_a_gpu_are_found_and_pass_the_final_check():
    """On a GPU machine: the request the CPU answers with 2 grasps finds 2 on cuda too, each
    through the final check (float rounding differs between devices, so the grasps may)."""
    from cotograsp_sdk.objects.sets import object_set
    from cotograsp_sdk.synthesis.pipeline import GraspSynthesizer

    hand = load_hand("allegro")
    obj = next(e for e in object_set("dev") if e.name == "toy_cylinder").load()
    cpu = GraspSynthesizer(hand).run(obj, "M12", num=2, seed=3)
    gpu = GraspSynthesizer(hand, options=SynthesisOptions(device="cuda")).run(obj, "M12", num=2, seed=3)
    assert len(gpu.grasps) == len(cpu.grasps) == 2
    assert all(g.checks.final_check and "M12" in g.recognition.tied for g in gpu.grasps)
