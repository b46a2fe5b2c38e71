"""Grasp synthesis end to end (method.md section 6): pose -> network -> label check ->
force closure -> energy optimisation -> execution aids -> recognised topology.

    synth = GraspSynthesizer(load_hand("allegro"))
    result = synth.run(load_object("mug.obj"), "M3", num=4, seed=0)
    result.grasps   # list[GraspRecord] (record.py)

Frames: inside this module poses are T_palm_objectcentred (the object's centred frame, which
ObjectGeometry works in); records store T_palm_objectfile.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import torch

from cotograsp_sdk import __version__
from cotograsp_sdk.device import torch_device
from cotograsp_sdk.errors import EXIT_NOTHING_FOUND, CotoError
from cotograsp_sdk.hand import Hand
from cotograsp_sdk.network.evaluate import label_consistent, zone_set
from cotograsp_sdk.network.inference import ContactPredictor
from cotograsp_sdk.network.universal import UNIVERSAL
from cotograsp_sdk.objects.geometry import ObjectGeometry
from cotograsp_sdk.objects.loading import GraspObject
from cotograsp_sdk.physics.protocol import PROTOCOLS
from cotograsp_sdk.physics.outcome import untouched_after_closing
from cotograsp_sdk.record import Checks, GraspFile, GraspRecord, GraspedObject, RecognitionRecord
from cotograsp_sdk.synthesis.adam import Adam
from cotograsp_sdk.synthesis.energy import HANDPRINT_STRIDE, ContactTargets, GraspEnergy
from cotograsp_sdk.synthesis.force_closure import (contacts_in_force_closure, distinct_contacts,
                                                   project_zone_barycentres)
from cotograsp_sdk.synthesis.options import SynthesisOptions
from cotograsp_sdk.synthesis.pose_sampling import PoseSampler
from cotograsp_sdk.synthesis.stability import STABILITY_FRICTION_MU, PartContacts, fingers_in_reach
from cotograsp_sdk.synthesis.stable_targets import stable_targets
from cotograsp_sdk.topology.recognition import Recognition, observed_zones, recognise
from cotograsp_sdk.synthesis.stats import Stats
from cotograsp_sdk.tolerances import (FINAL_MAX_PENETRATION_M, FINAL_MAX_SELF_OVERLAP_M, SQUEEZE_CONTACT_M,
                                      SQUEEZE_LEARNING_RATE_RAD, SQUEEZE_STEPS)
from cotograsp_sdk.zones import NUM_CLASSES

Options = SynthesisOptions  # the short name the Python API has always used
#: Object surface points given to the network and to the pose sampler.
OBJECT_CLOUD_POINTS = 4000
#: Hull samples for palm-topology approach poses.
HULL_SAMPLES = 2000
#: Largest object extent (metres) relative to the hand's workspace diameter before refusing.
MAX_SIZE_FRACTION_OF_WORKSPACE = 1.5
#: Smallest object extent a hand can grasp (metres).
MIN_OBJECT_EXTENT_M = 0.01
#: Candidates that passed the label and force-closure checks, optimised per grasp still
#: wanted: the final check rejects some, and one batched optimisation is cheaper than rounds.
CANDIDATES_PER_GRASP = 6


class NoGraspFound(CotoError):
    exit_code = EXIT_NOTHING_FOUND

    def __init__(self, message: str, stats: "Stats | None" = None):
        super().__init__(message)
        self.stats = stats  # what was tried: pass counts and per-stage seconds


@dataclass
class SynthesisResult:
    grasps: list[GraspRecord]
    stats: Stats
    preprocess_s: float  # object geometry and samples, before the first pose
    topology: str  # the resolved id ("F24" -> "M…")

    @property
    def seconds_per_grasp(self) -> float:
        """Synthesis seconds (preprocessing excluded) per grasp found."""
        return sum(self.stats.timings_s.values()) / max(1, len(self.grasps))


@dataclass
class OptimisedCandidate:
    """One optimised candidate before its final check: what ranking reads and its record needs."""

    candidate: dict  # _checked_candidate's
    q: torch.Tensor  # (D,) joints, radians
    T: torch.Tensor  # (4, 4) T_palm_objectcentred after the pose refinement
    terms: dict[str, torch.Tensor]  # its energy terms, (1,) each
    energy_total: float
    start: str  # the start it was optimised from
    iterations: int
    recognition: Recognition
    penetration_m: float  # the deepest handprint point inside the mesh (SDF), metres
    handprint: torch.Tensor  # (N, 3) the handprint, object centred frame, metres
    parts: PartContacts
    contact_imbalance: float  # parts.imbalance(), as the record stores it (4 decimals): ranking reads this
    fingers_in_reach: int
    contact_closure: float | None = None  # with rank_by_closure / rank_by_closing_balance (stability.py)
    closing_balanced: bool | None = None


class GraspSynthesizer:
    def __init__(self, hand: Hand, weights=None, options: SynthesisOptions | None = None):
        self.hand = hand
        self.options = options or SynthesisOptions()
        # The no-network baseline needs no checkpoint.
        if weights is None and self.options.network == "universal":
            weights = UNIVERSAL
        self.device = torch_device(self.options.device, "device")
        self._hand_on_device = hand.on(self.device)  # what the optimiser and the squeeze read
        self.predictor = ContactPredictor(hand, weights, self.device) if self.options.use_network else None
        self._sampler: PoseSampler | None = None
        self._probe = None  # PyBullet scene for the final check's penetration test
        with torch.no_grad():
            self._canonical_handprint = hand.handprint.at(hand.model, hand.model.pose("canonical")[None])[0, :, :3]

    def _template_contacts(self, zones: set[int], T_po: np.ndarray, geo: ObjectGeometry) -> dict[int, torch.Tensor]:
        """Ablation without the network: each template zone's handprint points (canonical pose)
        moved to the nearest object surface point; palm frame."""
        T_op = torch.tensor(np.linalg.inv(T_po), dtype=torch.float32)
        T = torch.tensor(T_po, dtype=torch.float32)
        out = {}
        for z in sorted(zones):
            h = self._canonical_handprint[self.hand.handprint.zone == z]
            p, _, _ = geo.nearest_surface(h @ T_op[:3, :3].T + T_op[:3, 3])
            out[z] = p @ T[:3, :3].T + T[:3, 3]
        return out

    def _check_size(self, obj: GraspObject) -> None:
        ps = self.hand.spec.pose_sampling
        size = float(obj.extents.max())
        limit = MAX_SIZE_FRACTION_OF_WORKSPACE * 2 * ps.radius_m
        if size > limit:
            raise CotoError(f"object {obj.path} is {size:.3f} m across, too large for hand {self.hand.name!r} "
                            f"(at most {limit:.3f} m); rescale it with --scale or --size")
        if size < MIN_OBJECT_EXTENT_M:
            raise CotoError(f"object {obj.path} is {size * 1000:.1f} mm across, too small for hand {self.hand.name!r} "
                            f"(at least {MIN_OBJECT_EXTENT_M * 1000:.0f} mm); rescale it with --scale or --size")

    def run(self, obj: GraspObject, topology: str, num: int = 1, seed: int = 0, progress=None,
            geometry: ObjectGeometry | None = None) -> SynthesisResult:
        """`num` grasps of `obj` with `topology` (or fewer when the pose budget runs out; none
        raises NoGraspFound). progress: optional callable(found, num) after each batch.
        geometry: the object's ObjectGeometry when the caller has built it already."""
        hand, opt = self.hand, self.options
        topo = hand.topology(topology)
        if num < 1:
            raise CotoError(f"num must be at least 1, got {num}")
        if seed < 0:
            raise CotoError(f"seed must be >= 0, got {seed}")
        self._check_size(obj)
        torch.manual_seed(seed)
        gen = torch.Generator().manual_seed(seed)
        rng = np.random.default_rng(seed)  # stable-target choices
        stats = Stats()
        t = time.perf_counter()
        geo = geometry if geometry is not None else ObjectGeometry(obj)
        cloud_p, cloud_n = geo.surface_samples(OBJECT_CLOUD_POINTS, seed=seed)
        hull = geo.hull
        hp, hf = hull.sample(HULL_SAMPLES, return_index=True, seed=seed)  # seeded: same seed, same grasps
        hull_n = hull.face_normals[hf]
        if self._sampler is None:  # its per-topology sub-workspaces are reused across runs
            self._sampler = PoseSampler(hand, seed, opposition=opt.opposition_poses)
        sampler = self._sampler
        sampler.reseed(seed)
        prep_s = time.perf_counter() - t
        found: list[GraspRecord] = []
        lost_in_closing: list[tuple[GraspRecord, OptimisedCandidate]] = []  # refused by the closing check only
        few_contacts: list[tuple[GraspRecord, OptimisedCandidate]] = []  # kept by it, too few contact points
        attempts_left = num * opt.pose_budget
        while len(found) < num and attempts_left > 0:
            want = (num - len(found)) * (CANDIDATES_PER_GRASP if opt.final_check else 1)
            accepted, attempts_left = self._candidates(want, attempts_left, topo, sampler, geo, obj, cloud_p, cloud_n,
                                                       hp, hull_n, gen, rng, stats)
            if not accepted:
                break
            optimised = self._optimise(accepted, topo, geo, obj, stats)
            order = list(range(len(optimised)))
            if opt.rank_by_closure or opt.rank_by_reach or opt.rank_by_balance or opt.rank_by_closing_balance:
                # the most stable first (stability.py)
                order.sort(key=lambda i: (not optimised[i].closing_balanced if opt.rank_by_closing_balance else False,
                                          (optimised[i].contact_closure <= 0) if opt.rank_by_closure else False,
                                          -optimised[i].fingers_in_reach if opt.rank_by_reach else 0,
                                          optimised[i].contact_imbalance if opt.rank_by_balance else 0.0))
            # The final check in ranking order, until enough pass: the grasps kept are the
            # first that pass, as when every candidate was checked (2-3 of the 6 per grasp
            # are, where all six were).
            t, closing_s = time.perf_counter(), stats.timings_s["closing_check"]
            chosen = []
            for i in order:
                if len(found) + len(chosen) >= num:
                    break
                record = self._final_record(optimised[i], topo, geo, obj, stats)
                stats.final_checks += 1
                stats.final_passed += record.checks.final_check
                if opt.final_check and not record.checks.final_check:
                    continue
                if opt.closing_check:
                    record, touched = self._closing_checked(record, obj, geo, stats)
                    if not record.checks.closing_check:
                        if touched:  # never returned: none of 38 untouched on the dev runs held under strict
                            lost_in_closing.append((record, optimised[i]))
                        else:
                            stats.closing_untouched += 1
                        continue
                    if record.closing_contacts < opt.closing_min_contacts:
                        few_contacts.append((record, optimised[i]))
                        stats.closing_few_contacts += 1
                        continue
                chosen.append((record, optimised[i]))
            # the closing check's own seconds are its stage's, not recognition's
            stats.timings_s["recognition"] += time.perf_counter() - t - (stats.timings_s["closing_check"] - closing_s)
            found += self._kept(chosen, geo, obj, stats)
            if progress is not None:
                progress(len(found), num)
        # The search is over with too few grasps that the closing kept with enough contacts: then
        # those it kept with fewer (closing_contacts says so), then those it lost but the hand still
        # touched rather than none (checks.closing_check False; they held under strict 39-69 % of
        # the time), each best ranked first.
        for spare in (few_contacts, lost_in_closing):
            if len(found) < num and spare:
                found += self._kept(spare[:num - len(found)], geo, obj, stats)
        if not found:
            draws = opt.resample_budget if opt.use_network else 1
            raise NoGraspFound(
                f"no {topo.id} grasp of {obj.path.name} found on {hand.name}: {stats.poses} poses x {draws} "
                f"network samples; label check passed {stats.label_passed}/{stats.label_checks}, force closure "
                f"{stats.fc_passed}/{stats.fc_checks}, final contact check {stats.final_passed}/{stats.final_checks} "
                f"(refused: {stats.final_wrong_topology} wrong topology, {stats.final_penetration} penetrating, "
                f"{stats.final_self_overlap} self-overlapping)"
                + (f", closing check {stats.closing_passed}/{stats.closing_checks} ({stats.closing_untouched} left the "
                   f"object untouched)" if opt.closing_check else "") + ". "
                "Try another topology, more --num, or --no-label-check/--no-force-closure/--no-final-check", stats)
        return SynthesisResult(found, stats, prep_s, topo.id)

    def _candidates(self, want, attempts_left, topo, sampler, geo, obj, cloud_p, cloud_n, hp, hull_n, gen, rng, stats):
        """Sample poses and network contacts until `want` pass the label and force-closure checks
        (or the pose budget runs out). Returns the candidates and the poses left."""
        opt = self.options
        template = set(topo.zones)
        accepted = []
        draws = opt.resample_budget if opt.use_network else 1  # contact hypotheses per pose
        while len(accepted) < want and attempts_left > 0:
            attempts_left -= 1
            t = time.perf_counter()
            T_po, q_drawn = sampler.sample_with_configuration(frozenset(topo.zones), hp, hull_n, cloud_p.numpy())
            stats.poses += 1
            R, tr = torch.tensor(T_po[:3, :3], dtype=torch.float32), torch.tensor(T_po[:3, 3], dtype=torch.float32)
            pts, nrm = cloud_p @ R.T + tr, cloud_n @ R.T
            stats.timings_s["pose_sampling"] += time.perf_counter() - t
            t = time.perf_counter()
            if opt.use_network:  # encoded now, its draws decoded as the loop below reads them
                pred = self.predictor.draws(pts, nrm, topo.id, opt.resample_budget, gen)
            stats.timings_s["network"] += time.perf_counter() - t
            candidate, any_label_passed = None, False
            for s in range(draws):
                t = time.perf_counter()
                if opt.use_network:
                    labels, contacts = pred.labels(s), pred.contacts(s)
                    stats.timings_s["network"] += time.perf_counter() - t
                    t = time.perf_counter()
                    zones = zone_set(labels)
                else:
                    contacts = self._template_contacts(template, T_po, geo)
                    zones = set(contacts)
                ok = label_consistent(zones, template) if opt.label_check else True
                stats.label_checks += 1
                stats.label_passed += ok
                stats.timings_s["label_check"] += time.perf_counter() - t
                if not ok:
                    continue
                any_label_passed = True
                candidate = self._checked_candidate(contacts, zones, T_po, q_drawn, s, geo, obj, rng, stats,
                                                    "network" if opt.use_network else "template")
                if candidate is not None:
                    break
            if candidate is None and opt.use_network and opt.template_fallback and not any_label_passed:
                # The network put no consistent zone set on this pose in `draws` tries: the
                # template's. Off by default: on Shadow's weakest topologies these grasps held
                # 11 of 33 times under strict, the network's 83 of 163 (results.md).
                stats.template_fallbacks += 1
                t = time.perf_counter()
                contacts = self._template_contacts(template, T_po, geo)
                stats.timings_s["label_check"] += time.perf_counter() - t
                candidate = self._checked_candidate(contacts, set(contacts), T_po, q_drawn, draws, geo, obj, rng,
                                                    stats, "template")
            if candidate is not None:
                accepted.append(candidate)
        return accepted, attempts_left

    def _checked_candidate(self, contacts, zones, T_po, q_drawn, resamples, geo, obj, rng, stats, source):
        """The candidate of one label-passed contact set (zone -> (P, 3) palm-frame points) at
        pose T_po, or None when force closure refuses it or it has no targets."""
        opt = self.options
        t = time.perf_counter()
        targets, normals = self._zone_targets(contacts, T_po, geo, rng)
        fc = None
        if opt.force_closure:
            fc = self._force_closure(targets, normals, obj)
            stats.fc_checks += 1
            stats.fc_passed += fc
        stats.timings_s["force_closure"] += time.perf_counter() - t
        if (opt.force_closure and not fc) or not targets:
            return None
        return {"T_palm_objectcentred": T_po, "q_drawn": q_drawn, "targets": targets, "resamples": resamples,
                "label_check": True, "force_closure": fc, "predicted_zones": sorted(zones), "contacts_from": source}

    def _zone_targets(self, contacts, T_po, geo: ObjectGeometry, rng: np.random.Generator):
        """Per zone one target on the object: with `stable_targets`, the predicted point that best
        balances the contact wrenches (synthesis/stable_targets.py), else the barycentre of its
        predicted points (palm frame) projected onto the object. Returns zone -> point and
        zone -> inward normal, object centred frame."""
        T_op = np.linalg.inv(T_po)
        in_obj = {z: v.numpy() @ T_op[:3, :3].T + T_op[:3, 3] for z, v in contacts.items()}

        def nearest(x):
            p, n, d = geo.nearest_surface(torch.tensor(x, dtype=torch.float32))
            return p.numpy(), n.numpy(), d.numpy()

        if self.options.stable_targets:
            return stable_targets(in_obj, nearest, float(geo.obj.extents.max()) / 2, rng)
        return project_zone_barycentres(in_obj, nearest)

    def _force_closure(self, targets, normals, obj: GraspObject) -> bool:
        P = np.stack(list(targets.values())) if targets else np.zeros((0, 3))
        if distinct_contacts(P) < 3:  # point contacts with friction need 3 non-coincident ones in 3-D
            return False
        N = np.stack(list(normals.values()))
        return contacts_in_force_closure(P, N, float(obj.extents.max()) / 2)

    def _optimise(self, accepted, topo, geo, obj, stats) -> list[OptimisedCandidate]:
        """Optimise the accepted candidates in one batch (every start; per candidate the start of
        lowest energy is kept), each assessed for ranking (_assess); the final check and the
        record come after (_final_record), for those ranking reaches."""
        hand, opt, dev = self.hand, self.options, self.device
        t = time.perf_counter()
        energy = GraspEnergy(self._hand_on_device, geo.on(dev), wrench=opt.wrench_energy,
                             whole_surface=opt.whole_surface_penetration, touch=opt.touch_energy,
                             sliced_spen=opt.sliced_self_penetration)
        B = len(accepted)
        T_po = torch.tensor(np.stack([a["T_palm_objectcentred"] for a in accepted]), dtype=torch.float32)
        targets = ContactTargets.from_lists([a["targets"] for a in accepted])
        active = torch.zeros(B, NUM_CLASSES, dtype=torch.bool)
        active[:, sorted(topo.zones)] = True
        # The optimisation batch's rows: every candidate from each configured start, then an
        # opposition pose's candidate once more from its own drawn configuration (its parts
        # touch the object).
        row_candidate = [b for _ in opt.starts for b in range(B)]
        row_start = [s for s in opt.starts for _ in range(B)]
        start_q = {s: hand.model.pose(s) for s in opt.starts}  # (D,) radians each
        row_q0 = [start_q[s] for s in row_start]
        for b, a in enumerate(accepted):
            if a["q_drawn"] is not None:
                row_candidate.append(b)
                row_start.append("drawn")
                row_q0.append(torch.as_tensor(a["q_drawn"], dtype=torch.float32))
        rows = torch.tensor(row_candidate)
        q, T_refined, terms, iters = energy.optimise(torch.stack(row_q0).to(dev), T_po[rows].to(dev),
                                                     targets.select(rows).to(dev), active[rows].to(dev),
                                                     refine_pose=opt.refine_pose)
        q, T_refined, terms = q.cpu(), T_refined.cpu(), {k: v.cpu() for k, v in terms.items()}  # one crossing
        total = energy.total(terms)  # (R,)
        # Per candidate its lowest-energy row (the first of equals, in row order).
        pick = [int(torch.nonzero(rows == b)[:, 0][total[rows == b].argmin()]) for b in range(B)]
        stats.timings_s["optimisation"] += time.perf_counter() - t
        t = time.perf_counter()
        out = [self._assess(a, geo, obj, q[p], T_refined[p], {k: v[p:p + 1] for k, v in terms.items()},
                            float(total[p]), row_start[p], iters) for a, p in zip(accepted, pick)]
        stats.timings_s["recognition"] += time.perf_counter() - t
        return out

    def _squeezed(self, records: list[GraspRecord], optimised: list[OptimisedCandidate], geo, stats) -> list[GraspRecord]:
        """The kept records with their squeezed joints: computed for these only, not every
        optimised candidate (each row's squeeze is the same alone as in any batch)."""
        if not records:
            return []
        t = time.perf_counter()
        q = torch.stack([c.q for c in optimised]).to(self.device)  # (K, D)
        T_op = torch.linalg.inv(torch.stack([c.T for c in optimised])).to(self.device)  # (K, 4, 4)
        q_squeeze = self._squeeze(q, T_op, geo.on(self.device)).cpu()
        stats.timings_s["optimisation"] += time.perf_counter() - t
        return [r.model_copy(update={"squeezed_joints": self.hand.model.joint_dict(qs.numpy())})
                for r, qs in zip(records, q_squeeze)]

    def _assess(self, candidate, geo, obj, q, T, terms, energy_total, start, iterations) -> OptimisedCandidate:
        """An optimised candidate (joints q (D,), T = T_palm_objectcentred (4, 4), its energy terms
        (1,) each) with what ranking reads: the recognised topology, penetration of the mesh,
        the per-part contacts and fingers in reach (one FK), and the stability figures when a
        ranking reads them."""
        Ho = self.hand.handprint_in_object(q, T.double().numpy())  # recognition, penetration, balance share it
        touching = self.hand.contacts(Ho, geo)
        rec = recognise(observed_zones(self.hand.handprint.zone, touching), self.hand.topologies)
        sdf, grad = geo.signed_distance_and_gradient(Ho)
        parts = PartContacts.of(Ho, self.hand.handprint.zone, touching, sdf, grad)
        c = OptimisedCandidate(candidate, q, T, terms, energy_total, start, iterations, rec, float(torch.relu(-sdf).max()),
                               Ho, parts, round(parts.imbalance(), 4), fingers_in_reach(self.hand.handprint.zone, sdf))
        if self.options.rank_by_closure or self.options.rank_by_closing_balance:  # the ranking reads them
            self._stability(c, geo, obj)
        return c

    def _final_record(self, c: OptimisedCandidate, topo, geo, obj, stats) -> GraspRecord:
        """The final check of one optimised candidate (the penetration tests PyBullet's shapes
        need, for the candidates ranking reaches only) and its record."""
        hand = self.hand
        T_b = c.T.double().numpy()  # T_palm_objectcentred after refinement
        phys_pen = float(geo.physics_penetration(c.handprint).max())
        T_file = T_b @ np.linalg.inv(obj.T_original_centred)  # T_palm_objectfile
        approach = np.eye(4)
        approach[:3, 3] = np.asarray(hand.spec.palm_direction) * hand.spec.squeeze.approach_distance_m
        engine_pen, engine_self = self._probe_client().static_overlaps(c.q.numpy(), T_b, geo)
        wrong = topo.id not in c.recognition.tied
        penetrating = max(c.penetration_m, phys_pen, engine_pen) > FINAL_MAX_PENETRATION_M
        overlapping = engine_self > FINAL_MAX_SELF_OVERLAP_M
        final_ok = not (wrong or penetrating or overlapping)
        if not final_ok:
            stats.refused(wrong, penetrating, overlapping)
        a = c.candidate
        return GraspRecord(
            requested_topology=topo.id,
            T_palm_objectfile=T_file.tolist(),
            joints=hand.model.joint_dict(c.q.numpy()),
            pregrasp_joints=hand.model.joint_dict(hand.model.pose("open").numpy()),
            # The palm backed off along its normal: objects appear shifted along +palm_direction.
            T_palm_objectfile_approach=(approach @ T_file).tolist(),
            pose_refinement_m=float(np.linalg.norm(T_b[:3, 3] - a["T_palm_objectcentred"][:3, 3])),
            energy={k: float(v[0]) for k, v in c.terms.items()},
            energy_total=c.energy_total,
            start=c.start,
            optimiser_iterations=c.iterations,
            checks=Checks(label_check=a["label_check"], force_closure=a["force_closure"], final_check=bool(final_ok)),
            predicted_zones=a["predicted_zones"],
            resamples=a["resamples"],
            contacts_from=a["contacts_from"],
            recognition=RecognitionRecord(**c.recognition.to_dict()),
            max_penetration_mm=round(c.penetration_m * 1000, 3),
            physics_penetration_mm=round(phys_pen * 1000, 3),
            engine_penetration_mm=round(engine_pen * 1000, 3),
            engine_self_overlap_mm=round(engine_self * 1000, 3),
            contact_imbalance=c.contact_imbalance,
            fingers_in_reach=c.fingers_in_reach,
        )

    def _kept(self, pairs: list[tuple[GraspRecord, OptimisedCandidate]], geo, obj, stats) -> list[GraspRecord]:
        """The records of the grasps kept, from (record, candidate) pairs: with their stability
        figures (timed as recognition) and their squeezed joints."""
        t = time.perf_counter()
        pairs = [(self._with_stability(r, c, geo, obj), c) for r, c in pairs]
        stats.timings_s["recognition"] += time.perf_counter() - t
        return self._squeezed([r for r, _ in pairs], [c for _, c in pairs], geo, stats)

    def _closing_checked(self, record: GraspRecord, obj, geo, stats) -> tuple[GraspRecord, bool]:
        """The record with checks.closing_check: whether the physics check's approach, closing and
        settling under the strict preset (the headline's friction 0.6), no pushes, kept the object:
        still touched and moved less than the push test's 2 cm (physics/outcome.py lost_contact).
        The same steps from the same joints and pose as `coto bench`'s strict simulation of the
        record. Also whether the hand still touched the object at all (refused grasps' order)."""
        t = time.perf_counter()
        q = record.q(self.hand)
        # q as the squeezed joints too (not computed yet): strict's balanced closing does not read them
        sim = self._probe_client().run(q, q, record.T_palm_objectcentred(obj), geo, PROTOCOLS["strict"],
                                       record.max_penetration_mm / 1000.0, pushes=False)
        stats.closing_checks += 1
        stats.closing_passed += sim.success
        stats.timings_s["closing_check"] += time.perf_counter() - t
        checks = record.checks.model_copy(update={"closing_check": sim.success})
        return (record.model_copy(update={"checks": checks, "closing_contacts": sim.contacts}),
                not untouched_after_closing(sim))

    def _with_stability(self, record: GraspRecord, c: OptimisedCandidate, geo, obj) -> GraspRecord:
        """The record with its contact_closure (the per-finger contacts' Ferrari-Canny quality) and
        closing_balanced (PyBullet's closing contacts can press in balance). Computed for the
        grasps kept (for all six optimised per grasp it was 3 % of synthesis time), or already for
        every candidate when a ranking reads them."""
        self._stability(c, geo, obj)
        return record.model_copy(update={"contact_closure": round(c.contact_closure, 5),
                                         "closing_balanced": c.closing_balanced})

    def _stability(self, c: OptimisedCandidate, geo, obj) -> None:
        """Fill in c's contact_closure and closing_balanced, once."""
        if c.contact_closure is None:
            c.contact_closure = c.parts.force_closure(float(obj.extents.max()) / 2)
            c.closing_balanced = self._probe_client().closing_balance(c.q.numpy(), c.T.double().numpy(), geo,
                                                                      STABILITY_FRICTION_MU)

    def _probe_client(self):
        """The PyBullet scene of the final check and the stability figures: one client per
        synthesiser, made on first use."""
        if self._probe is None:
            from cotograsp_sdk.physics.simulate import HandSimulator

            self._probe = HandSimulator(self.hand)
        return self._probe

    def _squeeze(self, q: torch.Tensor, T_op: torch.Tensor, geo) -> torch.Tensor:
        """Execution aid (seed J): hand points near the object pushed `squeeze.distance_m` towards
        its centre (the object-frame origin), solved for q by a few gradient steps; on the
        synthesiser's device (q, T_op and geo there)."""
        hand = self._hand_on_device
        d = hand.spec.squeeze.distance_m
        hp = hand.handprint.subset(HANDPRINT_STRIDE)
        with torch.no_grad():
            H = hp.at(hand.model, q)[..., :3]
            Ho = H @ T_op[:, :3, :3].transpose(1, 2) + T_op[:, None, :3, 3]
            near = geo.signed_distance(Ho) < SQUEEZE_CONTACT_M
            goal_o = Ho - torch.nn.functional.normalize(Ho, dim=-1) * d
            T_po = torch.linalg.inv(T_op)
            goal = goal_o @ T_po[:, :3, :3].transpose(1, 2) + T_po[:, None, :3, 3]
        qs = q.clone().requires_grad_(True)
        opt = Adam([qs], [SQUEEZE_LEARNING_RATE_RAD])
        for _ in range(SQUEEZE_STEPS):
            Hs = hp.at(hand.model, qs)[..., :3]
            loss = (((Hs - goal) ** 2).sum(-1) * near).sum()
            opt.step(torch.autograd.grad(loss, [qs]))
        return hand.model.clamp(qs.detach())


def grasp_file_for(hand: Hand, obj: GraspObject, synth: GraspSynthesizer, seed: int, num: int,
                   result: SynthesisResult, wall_s: float) -> GraspFile:
    """The grasp file of one `coto grasp` run: its records and what made them."""
    s = result.stats
    predictor = synth.predictor
    return GraspFile(
        hand=hand.name,
        object=GraspedObject(path=str(obj.path), scale=obj.scale),
        grasps=result.grasps,
        requested_topology=result.topology,
        requested=num, found=len(result.grasps), seed=seed,
        sdk_version=__version__,
        checkpoint=str(predictor.weights_path) if predictor else None,
        checkpoint_commit=predictor.meta.get("commit") if predictor else None,
        options=synth.options.model_dump(mode="json"),
        stats=s.counts(),
        timings_s={"object_preprocessing": round(result.preprocess_s, 4),
                   **{k: round(v, 4) for k, v in s.timings_s.items()}, "total_wall": round(wall_s, 4),
                   "per_grasp_excluding_preprocessing": round(result.seconds_per_grasp, 4)},
    )
