"""A rooted tree on preallocated numpy arrays, with vectorised nearest and near queries.

Nodes are rows of ``X`` (coordinates), ``parent`` (index, -1 at the root) and ``cost``
(cost-to-come from the root along the tree, metres). Arrays double in size when full,
so nodes are never Python objects. Children are kept as small per-node index lists: they
are only walked when a rewire changes a subtree's cost-to-come (no array structure does
that walk faster in pure Python).

Distances are Euclidean: our planners work in ``RealVectorStateSpace``, whose
``distance`` is exactly this. Squared distances are summed column by column with
element-wise numpy operations (each IEEE-rounded, in a fixed order), not with
``einsum``, whose summation order is an implementation detail of the numpy build
(measured: it rounds about a quarter of the squared distances differently from the
column sum), so every comparison a tree makes rounds the same way on any machine
(``docs/planners.md``, "Determinism").
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

__all__ = ["Tree"]

#: Initial capacity (rows); doubled on demand.
_INITIAL_CAPACITY = 512


class Tree:
    """Rooted tree with cost-to-come.

    Parameters
    ----------
    root : sequence of float
        Root coordinates.
    capacity : int
        Initial number of preallocated rows.
    """

    def __init__(
        self, root: Sequence[float] | np.ndarray, capacity: int = _INITIAL_CAPACITY
    ) -> None:
        root = np.asarray(root, dtype=float)
        self.dim = root.shape[0]
        cap = max(int(capacity), 2)
        self.X = np.empty((cap, self.dim))
        self.parent = np.full(cap, -1, dtype=np.int64)
        self.cost = np.zeros(cap)
        self.children: list[list[int]] = [[]]
        self.X[0] = root
        self.n = 1
        #: index of the most recently inserted node (-1: only the root)
        self.newest = -1

    def _grow(self) -> None:
        cap = 2 * self.X.shape[0]
        X = np.empty((cap, self.dim))
        X[: self.n] = self.X[: self.n]
        parent = np.full(cap, -1, dtype=np.int64)
        parent[: self.n] = self.parent[: self.n]
        cost = np.zeros(cap)
        cost[: self.n] = self.cost[: self.n]
        self.X, self.parent, self.cost = X, parent, cost

    def add(self, x: Sequence[float] | np.ndarray, parent: int, cost: float) -> int:
        """Insert ``x`` under ``parent`` (-1: another root) with cost ``cost``; return its index."""
        if self.n == self.X.shape[0]:
            self._grow()
        i = self.n
        self.X[i] = x
        self.parent[i] = parent
        self.cost[i] = cost
        self.children.append([])
        if parent >= 0:
            self.children[parent].append(i)
        self.n = i + 1
        self.newest = i
        return i

    def sq_dists(self, x: Sequence[float] | np.ndarray) -> np.ndarray:
        """Squared distances from ``x`` to every node, shape ``(n,)``."""
        X = self.X
        n = self.n
        d = X[:n, 0] - x[0]
        out = d * d
        for k in range(1, self.dim):
            d = X[:n, k] - x[k]
            out += d * d
        return out

    def nearest(self, x: Sequence[float] | np.ndarray) -> tuple[int, float]:
        """Index of the node nearest to ``x`` and its distance."""
        d2 = self.sq_dists(x)
        i = int(d2.argmin())
        return i, math.sqrt(d2[i])

    def near(self, x: Sequence[float] | np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
        """Indices of nodes within ``radius`` of ``x`` and their distances."""
        d2 = self.sq_dists(x)
        idx = np.flatnonzero(d2 <= radius * radius)
        return idx, np.sqrt(d2[idx])

    def rewire(self, i: int, new_parent: int, new_cost: float) -> None:
        """Re-parent node ``i`` and shift its subtree's cost-to-come by the change."""
        old = int(self.parent[i])
        self.children[old].remove(i)
        self.children[new_parent].append(i)
        self.parent[i] = new_parent
        delta = new_cost - self.cost[i]
        stack = [i]
        sub = []
        children = self.children
        while stack:
            j = stack.pop()
            sub.append(j)
            stack.extend(children[j])
        self.cost[sub] += delta

    def path_to_root(self, i: int) -> list[int]:
        """Node indices from ``i`` up to the root (inclusive)."""
        out = [i]
        parent = self.parent
        while parent[i] >= 0:
            i = int(parent[i])
            out.append(i)
        return out

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """Copies of ``(X[:n], parent[:n])`` (for plotting)."""
        return self.X[: self.n].copy(), self.parent[: self.n].copy()
