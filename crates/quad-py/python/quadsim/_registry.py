"""Registration of quadsim's Gymnasium ids (``import quadsim`` calls
:func:`register` when gymnasium is installed; the environments themselves
are imported only when made)."""

from __future__ import annotations

from typing import List

#: Registered ids and their tasks.
ENV_IDS = {
    "quadsim/Hover-v0": "hover",
    "quadsim/Track-v0": "track",
    "quadsim/Recover-v0": "recover",
}


def register() -> List[str]:
    """Registers the ids of :data:`ENV_IDS` with ``quadsim.gym.QuadEnv`` as
    entry point and ``quadsim.gym.make_vec`` (the Rust vector env) as
    vector entry point; returns them. Ids already registered are kept."""
    from gymnasium.envs.registration import register as gym_register
    from gymnasium.envs.registration import registry

    for env_id, task in ENV_IDS.items():
        if env_id in registry:
            continue
        gym_register(
            id=env_id,
            entry_point="quadsim.gym:QuadEnv",
            vector_entry_point="quadsim.gym:make_vec",
            kwargs={"task": task},
        )
    return list(ENV_IDS)
