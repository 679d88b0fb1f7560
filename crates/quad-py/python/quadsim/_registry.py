"""Registration of quadsim's Gymnasium ids (``import quadsim`` calls
:func:`register` when gymnasium is installed; the wheel's
``quadsim-gymnasium.pth`` does it on any ``import gymnasium``). One list:
the top-level ``_quadsim_gymnasium`` module, which the ``.pth`` hook imports
without importing quadsim."""

from __future__ import annotations

from _quadsim_gymnasium import ENV_IDS, MAX_EPISODE_STEPS, register

__all__ = ["ENV_IDS", "MAX_EPISODE_STEPS", "register"]
