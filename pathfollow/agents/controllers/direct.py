"""`direct`: pure attraction toward the player, the baseline with no obstacle handling.

The attractive potential field of Khatib (1986), as used by Harsadi et al. (2021, eq. 1
and 2): U_att = 1/2 k1 rho^2, so F_att = -grad U_att points at the player with magnitude
k1 * rho. The force is taken as the desired velocity, which the world clips to the
follower's max speed. With no repulsion and no waypoints it stalls against any wall
between follower and player (APF's classic local minimum); it exists so the pipeline runs
end to end and as the floor every real controller must beat.
"""

from __future__ import annotations

import numpy as np

from pathfollow.agents.observation import Observation
from pathfollow.base.geometry import Vec
from pathfollow.model.scenario import Scenario
from pathfollow.nav.level_change import LevelChange


class DirectController:
    name = "direct"

    def __init__(self) -> None:
        self.k_attract = 1.0  # 1/s
        self.command: Vec = (0.0, 0.0)

    def reset(self, scenario: Scenario, follower: int, rng: np.random.Generator) -> None:
        self.k_attract = scenario.potential.k_attract
        self.command = (0.0, 0.0)

    def act(self, obs: Observation) -> Vec:
        dx = float(obs.player[0] - obs.follower[0])
        dy = float(obs.player[1] - obs.follower[1])
        self.command = (self.k_attract * dx, self.k_attract * dy)
        return self.command

    def debug(self) -> dict[str, Vec | None]:
        return {"force": self.command}

    def level_changed(self, change: LevelChange) -> None:
        """Nothing to bring up to date: pure attraction plans nothing."""
