"""Every geometric tolerance the pipeline judges a grasp by, in one place, each with its unit
and the reason for its value. Modules import these; none repeats a literal."""

# -- contact ---------------------------------------------------------------------------
#: A handprint point touches the object when within this Euclidean distance of its surface,
#: or inside it (authors' code: 5 mm). The one contact rule: the final check, `coto classify`,
#: the bench and the dataset all recognise topologies with it (Hand.recognise).
CONTACT_DISTANCE_M = 0.005
#: Two force-closure contacts closer than this count as one (metres): point contacts with
#: friction need 3 distinct ones in 3-D, and zone barycentres 1-2 mm apart are one contact.
DISTINCT_CONTACT_M = 0.005

# -- optimisation ----------------------------------------------------------------------
#: Inactive hand points are pushed this far from the object (metres): the contact gate plus
#: 2 mm, so that a zone the optimiser pushed back does not read as touching.
REPULSION_MARGIN_M = CONTACT_DISTANCE_M + 0.002

# -- final check (synthesis/pipeline.py) -----------------------------------------------
#: Deepest hand point inside the object (metres): half the physics check's 1 cm
#: initial-penetration gate; deeper grasps made PyBullet report > 500 N contact forces.
FINAL_MAX_PENETRATION_M = 0.005
#: Deepest overlap between the hand's own links as PyBullet sees it (metres): overlapping
#: links make the simulated hand explode (joint speeds at pybullet's clamp in one step).
FINAL_MAX_SELF_OVERLAP_M = 0.002

# -- physics check's closing (physics/simulate.py) -------------------------------------
#: Fingers with a link this close to the object at the grasp close onto it (metres): in the
#: dev grasps a thumb meant to touch was left 2-14 mm off; farther fingers are not part of the
#: grasp. Synthesis ranks its grasps by how many fingers lie within it (synthesis/stability.py).
CLOSING_REACH_M = 0.02
# -- squeeze (execution aid, seed section J) -------------------------------------------
#: Hand points within this distance of the surface (or inside) are the ones pushed inwards
#: (metres): the contact gate, so exactly the contacts the recogniser counted squeeze.
SQUEEZE_CONTACT_M = CONTACT_DISTANCE_M
#: Adam steps and step size (radians) that move the contacts to their squeezed goals: 30
#: steps of 0.02 rad reach a 1 cm push on every shipped finger (residual < 1 mm).
SQUEEZE_STEPS = 30
SQUEEZE_LEARNING_RATE_RAD = 0.02
