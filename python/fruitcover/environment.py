"""A step-by-step fruit-coverage environment with the reset/step shape Gymnasium users know.

No dependency on gymnasium (Debian does not package it): ``reset`` returns ``(observation, info)``
and ``step`` returns ``(observation, reward, terminated, truncated, info)`` as in Gymnasium 0.26+.
"""

from __future__ import annotations

from typing import Any, Optional, Sequence, Union

import numpy as np

from ._core import _Environment

Action = Union[int, np.ndarray, str]


class Environment:
    """Fruit coverage on a simulated UR arm, one motion per step.

    The action is one of
      * an ``int``: an index into ``info["candidates"]`` (the global planner's scored viewpoints at
        the current state: the ROI list, then the exploration list, each best first);
      * a 4×4 camera pose (``numpy.ndarray``): planned around the structure and the map, executed;
      * ``"planner"``: one step of the configured built-in planner (Algorithm 1 for ``combined``),
        so a Python policy can hand over to the C++ planners and back.

    A step plans and executes the motion, renders the RGB-D camera (and the array for planners that
    use it), inserts the frame into the ROI map and returns the new observation. The reward is the
    gain of ``reward`` (a summary.json metric: ``covered_roi_volume``, ``detected_fruits``,
    ``mean_surface_coverage``, ...) over the step; a refused motion costs nothing and changes
    nothing (``info["moved"]`` is False, ``info["message"]`` says why). ``truncated`` is True once
    the plan-duration budget (``budget`` seconds of motion, REFERENCE §7) is spent; ``terminated``
    when every ground-truth fruit is detected as an instance. Once either is True the episode is
    over: ``step`` raises ``RuntimeError`` until ``reset`` (as Gymnasium's checker expects). Same
    seed, same episode.

    Keyword arguments are those of ``run_trial`` (scenario, world, model_path, planner, budget,
    seed, base, config, set) plus ``reward``, ``images`` (include the colour and depth images in
    observations; False is faster) and ``candidates`` (sample candidates after every step for
    ``info["candidates"]``; they cost a sampling round, ~0.1 s).
    """

    def __init__(self, *, scenario: Optional[str] = None, world: Optional[str] = None,
                 model_path: Sequence[str] = (), planner: Optional[str] = None, budget: Optional[float] = None,
                 seed: Optional[int] = None, base: Optional[str] = None, config: Optional[str] = None,
                 set: Sequence[str] = (), reward: str = "covered_roi_volume", images: bool = True,
                 candidates: bool = True) -> None:
        if scenario is None and world is None and config is None:
            scenario = "paper-1"
        self._env = _Environment(scenario=scenario, world=world, model_path=list(model_path), planner=planner,
                                 budget=budget, seed=seed, base=base, config=config, set=list(set), reward=reward)
        self._images = images
        self._candidates = candidates
        self._last_candidates: list = []
        self._over = False
        self.reward_metric = reward

    # -- Gymnasium-shaped API ---------------------------------------------------------------------
    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None) -> tuple[dict, dict]:
        """Starts an episode at the arm's start pose with an empty map and the first view integrated."""
        del options  # accepted for Gymnasium compatibility
        self._env.reset(seed)
        self._over = False
        return self._observation(), self._info({"moved": False, "kind": "reset", "message": "reset",
                                                "motion_duration": 0.0, "plan_duration": 0.0, "reward": 0.0,
                                                "truncated": False, "metrics": self._env.metrics()})

    def step(self, action: Action) -> tuple[dict, float, bool, bool, dict]:
        """One motion: see the class documentation for the action's forms."""
        if self._over:
            raise RuntimeError("step: the episode is over (terminated or truncated); call reset() first")
        if isinstance(action, str) and action == "planner":
            result = self._env.step_planner()
        elif isinstance(action, (int, np.integer)) and not isinstance(action, bool):
            if action < 0:
                raise ValueError(f"action: candidate {action}, expected an index ≥ 0")
            result = self._env.step_candidate(int(action))
        elif isinstance(action, np.ndarray):
            result = self._env.step_to(action)
        else:
            raise TypeError(f"action: {action!r}; expected a candidate index, a 4×4 pose or 'planner'")
        metrics = result["metrics"]
        terminated = metrics["gt_fruits"] > 0 and metrics["detected_fruits"] == metrics["gt_fruits"]
        self._over = bool(terminated) or bool(result["truncated"])
        return self._observation(), float(result["reward"]), bool(terminated), bool(result["truncated"]), self._info(result)

    # -- what else a policy may want ---------------------------------------------------------------
    def candidates(self) -> list[dict]:
        """The global planner's scored viewpoints at the current state (pose, target, kind, gain, cost, utility)."""
        self._last_candidates = self._env.candidates()
        return self._last_candidates

    @property
    def map(self):
        """The ROI map (a ``RoiMap``, valid until the next reset)."""
        return self._env.map

    @property
    def plan_duration(self) -> float:
        return self._env.plan_duration

    @property
    def budget(self) -> float:
        return self._env.budget

    def metrics(self) -> dict:
        """The current metrics against the scene's ground truth (as summary.json names them)."""
        return self._env.metrics()

    def config_yaml(self) -> str:
        """The resolved configuration the environment runs (config.yaml of a trial)."""
        return self._env.config_yaml()

    def _observation(self) -> dict[str, Any]:
        return self._env.observation(self._images)

    def _info(self, result: dict) -> dict:
        info = dict(result)
        if self._candidates:
            info["candidates"] = self.candidates()
        return info
