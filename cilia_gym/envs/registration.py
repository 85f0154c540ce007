"""The registered CiliaBot ids (see the Version History in :class:`~cilia_gym.envs.ciliabot.CiliaBotEnv`).

``-v1`` and ``-v2`` ids have a native vector env: ``gym.make_vec("CiliaBot-v1", num_envs=K,
vectorization_mode="vector_entry_point")``. Worker processes that never import cilia_gym
(e.g. SB3's ``SubprocVecEnv`` with the spawn/forkserver start methods) find the ids through
the module prefix, ``"cilia_gym:CiliaBot-v1"`` (Gymnasium 1.x has no plugin entry points).
"""

from __future__ import annotations

import math

from gymnasium.envs.registration import register, registry

CONTROL_DT = 0.05
EPISODE_SECONDS = 20.0
ENTRY_POINT = "cilia_gym.envs.ciliabot:CiliaBotEnv"
VECTOR_ENTRY_POINT = "cilia_gym.envs.vector:CiliaBotVectorEnv"

ACTUATIONS = {
    # all nine legs actuated by base moments
    "CiliaBot": {"action_mode": "moment"},
    # only 3 of the 9 legs (1, 5, 9) actuated; the others passive
    "CiliaBotReduced": {"action_mode": "moment", "actuated_legs": 3},
    # target basal rates tracked by the continuous P-law
    "CiliaBotRate": {"action_mode": "rate"},
    # internal shear densities only (cilia-like actuation), no base moments
    "CiliaBotShear": {"action_mode": "shear"},
}
# v0: the thesis dynamics and the defaults these ids had when models were trained on them
V0_KWARGS = {"control_dt": CONTROL_DT, "episode_seconds": EPISODE_SECONDS, "max_moment": 50.0,
             "max_leg_stretch": math.inf}
# v1: motors in the body, Kelvin-Voigt damping, the local penalty (the class defaults do the rest)
V1_KWARGS = {"internal_damping": 1e-3, "reaction_on_body": True, "penalty_mode": "local"}
# v2: v1 with the tip friction ramped in over the first millimetre of depth
V2_KWARGS = {**V1_KWARGS, "friction_depth": 1e-3}


def register_envs() -> None:
    for name, actuation in ACTUATIONS.items():
        if f"{name}-v0" not in registry:
            register(id=f"{name}-v0", entry_point=ENTRY_POINT,
                     max_episode_steps=int(round(EPISODE_SECONDS / CONTROL_DT)), kwargs={**actuation, **V0_KWARGS})
        # the env ends its episodes itself after episode_seconds, whatever control_dt is
        for version, kwargs in (("v1", V1_KWARGS), ("v2", V2_KWARGS)):
            if f"{name}-{version}" not in registry:
                register(id=f"{name}-{version}", entry_point=ENTRY_POINT, vector_entry_point=VECTOR_ENTRY_POINT,
                         kwargs={**actuation, **kwargs})
