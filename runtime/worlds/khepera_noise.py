"""Seeded sensor and motor noise that is a pure function of (seed, tick).

The noise of tick t is row t of an endless table of standard normal deviates, generated in
blocks of `BLOCK` ticks from ``numpy.random.default_rng((seed, block))``.  Because a tick's
noise depends only on the seed and the tick number, the world's noise "state" is just its
tick counter: saving and restoring the world needs no generator state at all, and a restored
world draws exactly the noise the original drew.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

BLOCK = 4096
IR_COLUMNS = slice(0, 8)
LIGHT_COLUMNS = slice(8, 16)
MOTOR_COLUMNS = slice(16, 18)
COLUMNS = 18


@dataclass(frozen=True)
class NoiseConfig:
    """Standard deviations of the noise; all zero means a noise-free world.

    ``ir`` is additive, in IR units (readings stay within 0..1023); ``light`` additive in
    light units (readings stay within 0..500); ``motor`` is relative: a wheel commanded to
    speed v turns at v * (1 + motor * z)."""

    ir: float = 0.0
    light: float = 0.0
    motor: float = 0.0

    @property
    def enabled(self) -> bool:
        return self.ir > 0.0 or self.light > 0.0 or self.motor > 0.0


NO_NOISE = NoiseConfig()
DEFAULT_NOISE = NoiseConfig(ir=10.0, light=0.5, motor=0.05)


class NoiseTable:
    """Standard normal deviates addressed by tick: ``row(t)`` is a list of `COLUMNS` floats."""

    def __init__(self, seed: int) -> None:
        self.seed = int(seed)
        self._blocks: dict[int, list[list[float]]] = {}

    def row(self, tick: int) -> list[float]:
        """The deviates of ``tick`` (do not modify the list: it is shared)."""
        block, offset = divmod(tick, BLOCK)
        rows = self._blocks.get(block)
        if rows is None:
            if len(self._blocks) > 8:          # a run only moves forward: keep memory bounded
                self._blocks.clear()
            rows = np.random.default_rng((self.seed, block)).standard_normal((BLOCK, COLUMNS)).tolist()
            self._blocks[block] = rows
        return rows[offset]
