"""quadsim's Gymnasium ids, registered without importing quadsim.

Gymnasium 1.x has no plugin entry points (its ``gymnasium.envs`` group is
gone), so ``gym.make("quadsim/Hover-v0")`` in a fresh interpreter finds the
ids only if something registered them. The wheel ships
``quadsim-gymnasium.pth``, which imports this module at interpreter start:
it adds one finder to ``sys.meta_path`` that waits for ``gymnasium`` to be
imported and then registers the ids, with string entry points, so quadsim
itself (and its Rust extension) is imported only when an env is made. An
interpreter that never imports gymnasium pays one small module import; a
failure here never breaks the import of gymnasium. ``import quadsim``
registers the same ids through :func:`register` (``quadsim._registry``).
"""

from __future__ import annotations

import sys

# NOTE: nothing else at import: this module loads in every interpreter of
# the environment (the .pth hook), so typing and importlib.abc, which
# interpreter start-up does not otherwise import, are names for annotations
# only.
TYPE_CHECKING = False
if TYPE_CHECKING:  # pragma: no cover
    from importlib.machinery import ModuleSpec
    from typing import Any, List, Optional, Sequence

#: Registered ids and their tasks.
ENV_IDS = {
    "quadsim/Hover-v0": "hover",
    "quadsim/Track-v0": "track",
    "quadsim/Recover-v0": "recover",
}

#: ``spec.max_episode_steps`` of the registered ids: the Rust env's default
#: episode length (``EnvConfig::max_episode_steps``; a test checks that they
#: agree).
MAX_EPISODE_STEPS = 500


def register() -> List[str]:
    """Registers the ids of :data:`ENV_IDS`: ``gym.make`` builds
    ``quadsim.gym.make_env`` (a ``QuadEnv`` whose episodes Gymnasium's
    ``TimeLimit`` cuts at ``spec.max_episode_steps``, 500, or at ``make``'s
    own ``max_episode_steps``), ``gym.make_vec`` ``quadsim.gym.make_vec``
    (the Rust vector env, cut at the same length). Ids already registered
    are kept; returns the ids."""
    from gymnasium.envs.registration import register as gym_register
    from gymnasium.envs.registration import registry

    for env_id, task in ENV_IDS.items():
        if env_id in registry:
            continue
        gym_register(
            id=env_id,
            entry_point="quadsim.gym:make_env",
            vector_entry_point="quadsim.gym:make_vec",
            max_episode_steps=MAX_EPISODE_STEPS,
            kwargs={"task": task},
        )
    return list(ENV_IDS)


def _register_quietly() -> None:
    try:
        register()
    except Exception:  # noqa: BLE001 - never break `import gymnasium`
        pass


class _Finder:
    """Finds ``gymnasium`` through the other finders and has its loader
    call :func:`register` once the module has run; removes itself then."""

    def find_spec(
        self, name: str, path: Optional[Sequence[str]] = None, target: Any = None
    ) -> Optional[ModuleSpec]:
        if name != "gymnasium":
            return None
        sys.meta_path.remove(self)
        spec = None
        for finder in sys.meta_path:
            find = getattr(finder, "find_spec", None)
            if find is not None:
                spec = find(name, path, target)
                if spec is not None:
                    break
        loader = None if spec is None else spec.loader
        run = getattr(loader, "exec_module", None)
        if run is None:
            return spec

        def exec_module(module: Any) -> None:
            run(module)
            _register_quietly()

        # NOTE: the loader itself is kept (its resource readers and the
        # rest); only this instance's exec_module is wrapped.
        loader.exec_module = exec_module  # type: ignore[union-attr]
        return spec


def install() -> None:
    """Registers now if gymnasium is already imported, else when it is."""
    if "gymnasium" in sys.modules:
        _register_quietly()
    elif not any(isinstance(f, _Finder) for f in sys.meta_path):
        sys.meta_path.insert(0, _Finder())
