"""Observation and action spaces with the attributes of Gymnasium's Box and Discrete.

Where gymnasium is importable, mapless.ParallelEnv and mapless.VectorEnv hand out real
gymnasium.spaces objects instead; these stand in for them otherwise (Gymnasium is not a
Debian package).
"""

import numpy as np


class Box:
    """Numbers of a fixed shape and dtype between low and high (Gymnasium's Box)."""

    def __init__(self, low, high, shape, dtype=np.float32, seed=None):
        self.shape = tuple(int(n) for n in shape)
        self.dtype = np.dtype(dtype)
        self.low = np.full(self.shape, low, dtype=self.dtype)
        self.high = np.full(self.shape, high, dtype=self.dtype)
        self._rng = np.random.default_rng(seed)

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)
        return [seed]

    def sample(self):
        low = np.where(np.isfinite(self.low), self.low, -1.0)
        high = np.where(np.isfinite(self.high), self.high, 1.0)
        return self._rng.uniform(low, high).astype(self.dtype)

    def contains(self, x):
        x = np.asarray(x)
        return x.shape == self.shape and x.dtype == self.dtype and bool(np.all(x >= self.low) and np.all(x <= self.high))

    __contains__ = contains

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


class Discrete:
    """The integers start, ..., start + n - 1 (Gymnasium's Discrete)."""

    def __init__(self, n, seed=None, start=0):
        self.n = int(n)
        self.start = int(start)
        self.shape = ()
        self.dtype = np.dtype(np.int64)
        self._rng = np.random.default_rng(seed)

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)
        return [seed]

    def sample(self, mask=None):
        """A uniform draw; with `mask` (n numbers, 1 = allowed) among the allowed, else any."""
        if mask is not None:
            allowed = np.flatnonzero(np.asarray(mask))
            if allowed.size:
                return np.int64(self.start + self._rng.choice(allowed))
        return np.int64(self.start + self._rng.integers(self.n))

    def contains(self, x):
        try:
            v = int(x)
        except (TypeError, ValueError):
            return False
        return v == x and self.start <= v < self.start + self.n

    __contains__ = contains

    def __repr__(self):
        return f"Discrete({self.n})"


def box(low, high, shape, dtype=np.float32):
    """A gymnasium.spaces.Box where gymnasium is importable, else a mapless.spaces.Box."""
    try:
        import gymnasium
        return gymnasium.spaces.Box(low, high, shape, dtype)
    except ImportError:
        return Box(low, high, shape, dtype)


def discrete(n):
    """A gymnasium.spaces.Discrete where gymnasium is importable, else a mapless.spaces.Discrete."""
    try:
        import gymnasium
        return gymnasium.spaces.Discrete(n)
    except ImportError:
        return Discrete(n)
