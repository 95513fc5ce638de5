"""Checked numeric arrays shared by the anchoring values (percepts, measurements)."""

from __future__ import annotations

import numpy as np

from anchoring._typing import FloatArray

__all__ = ["checked_covariance"]


def checked_covariance(
    raw: object, dim: int, where: str, error: type[Exception], hint: str = ""
) -> FloatArray:
    """A read-only symmetric positive definite ``(dim, dim)`` matrix, or ``error``.

    ``where`` starts every message (``"percept 'pi1'"``); ``hint`` follows the
    expected shape (``" to match the position"``).
    """
    try:
        cov = np.array(raw, dtype=np.float64)
    except (TypeError, ValueError):
        raise error(f"{where}: covariance is not numeric") from None
    if cov.shape != (dim, dim):
        raise error(f"{where}: covariance must have shape ({dim}, {dim}){hint}, got {cov.shape}")
    if not np.all(np.isfinite(cov)):
        raise error(f"{where}: covariance is not finite")
    if not np.allclose(cov, cov.T, atol=1e-9, rtol=1e-7):
        raise error(f"{where}: covariance is not symmetric")
    try:
        np.linalg.cholesky(cov)
    except np.linalg.LinAlgError:
        raise error(
            f"{where}: covariance is not positive definite (eigenvalues "
            f"{np.round(np.linalg.eigvalsh(cov), 6).tolist()})"
        ) from None
    cov = 0.5 * (cov + cov.T)
    cov.flags.writeable = False
    return cov
