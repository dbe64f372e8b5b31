"""How many threads a BEM solve uses, and a faster block-circulant product.

The rule: **BLAS runs on one thread during a solve; OpenMP keeps its default.**

Why, measured on a 2-core machine (3,072-panel axisymmetric hull, 48 wedges): a symmetric
capytaine solve is thousands of small products and LU solves on blocks of a few dozen panels
(48 × 48 block products of 64 × 64 per right-hand side).  Waking OpenBLAS's worker threads
costs far more than such a product takes, and when the cores are busy (capytaine's OpenMP
threads, other processes) each wake-up waits for a time slice: 6.7 s at the default two BLAS
threads against 0.95 s at one (and 66 s against 4.7 s on an 11,712-panel hull).  The Green
function assembly is the part that does parallelise — capytaine's Fortran loops under OpenMP —
so OpenMP is left as installed (one thread for both: 1.02 s).  An explicit
``OMP_NUM_THREADS``/``OPENBLAS_NUM_THREADS`` still caps both: a limit only ever lowers.

The product of a block-circulant matrix with a vector is, in capytaine, a Python loop over
n² block products; it is a circular convolution over the block index, so it is done here with
FFTs over that index (n block products of the transformed blocks): the same numbers to
rounding, a few milliseconds instead of tenths of a second.  Two nested mirror planes (four
blocks, the group Z2 × Z2) are done with the Walsh–Hadamard transform the same way.
"""
from __future__ import annotations

import contextlib

import numpy as np


@contextlib.contextmanager
def solve_threads():
    """BLAS at one thread for the duration of a solve (see the module's rule)."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:                    # the bem extra installs it; without it: as installed
        yield
        return
    with threadpool_limits(limits=1, user_api="blas"):
        yield


def circulant_matvec(blocks: np.ndarray, x: np.ndarray) -> np.ndarray:
    """y_k = Σ_i blocks[(k − i) mod n] @ x_i for blocks of shape (n, m, m) and x of length n·m.

    The block index is a circular convolution: transform it, multiply block by block, and
    transform back.  Real inputs give a real result (the imaginary part is rounding)."""
    n, m = blocks.shape[0], blocks.shape[1]
    xs = np.asarray(x).reshape(n, blocks.shape[2])
    y = np.fft.ifft(np.einsum("kab,kb->ka", np.fft.fft(blocks, axis=0), np.fft.fft(xs, axis=0)),
                    axis=0)
    if not (np.iscomplexobj(blocks) or np.iscomplexobj(x)):
        y = y.real
    return y.reshape(n * m).astype(np.result_type(blocks.dtype, np.asarray(x).dtype), copy=False)


# the characters of Z2 × Z2: the four blocks [a, b, c, d] of two nested mirror planes
WALSH = np.array([[1, 1, 1, 1], [1, -1, 1, -1], [1, 1, -1, -1], [1, -1, -1, 1]], float)


def nested_matvec(blocks: np.ndarray, x: np.ndarray) -> np.ndarray:
    """y_k = Σ_i blocks[k xor i] @ x_i for the four blocks (4, m, m) of two mirror planes.

    The group is Z2 × Z2, so the Walsh–Hadamard transform diagonalises it: four block
    products instead of sixteen (the same sums as capytaine's ``block_diagonalize``)."""
    m = blocks.shape[2]
    xs = np.asarray(x).reshape(4, m)
    hat = np.einsum("ki,iab->kab", WALSH, blocks)
    y = WALSH @ np.einsum("kab,kb->ka", hat, WALSH @ xs) / 4.0     # WALSH² = 4 I
    return y.reshape(4 * m)


def _stacked(blocks):
    if not isinstance(blocks, np.ndarray) and all(isinstance(b, np.ndarray) for b in blocks):
        blocks = np.stack(blocks)
    return blocks if isinstance(blocks, np.ndarray) and blocks.ndim == 3 else None


@contextlib.contextmanager
def fast_circulant_product():
    """Route capytaine's block-circulant matrix–vector product through :func:`circulant_matvec`
    while active (only for plain stacks of 2-D blocks and 1-D vectors; anything else, such as
    nested circulant blocks, keeps capytaine's own product)."""
    from capytaine.tools import block_circulant_matrices as bcm
    plain, nested = bcm.BlockCirculantMatrix, bcm.NestedBlockCirculantMatrix
    originals = {plain: plain.__matmul__, nested: nested.__matmul__}

    def plain_matmul(self, other):
        if isinstance(other, np.ndarray) and other.ndim == 1 and self.nb_blocks > 3:
            blocks = _stacked(self.blocks)
            if blocks is not None:
                return circulant_matvec(blocks, other)
        return originals[plain](self, other)

    def nested_matmul(self, other):
        if isinstance(other, np.ndarray) and other.ndim == 1 and self.nb_blocks == 4:
            blocks = _stacked(self.blocks)
            if blocks is not None:
                return nested_matvec(blocks, other)
        return originals[nested](self, other)

    plain.__matmul__, nested.__matmul__ = plain_matmul, nested_matmul
    try:
        yield
    finally:
        for cls, fn in originals.items():
            cls.__matmul__ = fn
