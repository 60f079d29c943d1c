"""How well a robot predicts measured joint torques (``rnea validate``).

:func:`torque_metrics` compares measured and predicted torques joint by joint;
:class:`MetricsAccumulator` does the same over a stream of row blocks in flat memory (per
joint: the count, the means and the centred sums of squares of the measured torque and of
the residual, merged block by block as Chan et al. do, and the largest residual), so a file
of any length is validated at the speed of ``rnea torques``.

Per joint j, with residual e = tau_meas - tau_pred over the N rows:

- ``rms``: sqrt(mean(e^2)), N m (N for a prismatic joint);
- ``max``: max |e|;
- ``bias``: mean(e);
- ``r2``: 1 - sum(e^2) / sum((tau_meas - mean(tau_meas))^2), the share of the measured
  torque's variance the prediction explains (1 perfect, 0 no better than the mean, below 0
  worse); NaN when the measured torque is constant;
- ``nrms``: rms / sqrt(mean(tau_meas^2)), the residual relative to the measured torque's
  RMS (0 perfect, 1 as large as the torque itself); NaN when the measured torque is 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class TorqueMetrics:
    """Per-joint agreement of predicted with measured torques; every array (n,).

    rows           the rows compared
    rms            RMS of the residual tau_meas - tau_pred (N m or N)
    max            largest |residual|
    bias           mean residual
    r2             coefficient of determination, 1 - SS_res / SS_tot
    nrms           rms / RMS of the measured torque
    measured_rms   RMS of the measured torque
    """

    rows: int
    rms: np.ndarray
    max: np.ndarray
    bias: np.ndarray
    r2: np.ndarray
    nrms: np.ndarray
    measured_rms: np.ndarray

    def as_dict(self, names=None) -> dict:
        """JSON-ready: {"rows": N, "joints": [{"joint": name, "rms": ..., ...}, ...]}
        (NaN as None); ``names`` the joints' names (default 1..n)."""
        n = self.rms.shape[0]
        names = list(names) if names is not None else [str(i + 1) for i in range(n)]

        def num(x):
            x = float(x)
            return None if not np.isfinite(x) else x

        keys = ("rms", "max", "bias", "r2", "nrms", "measured_rms")
        return {"rows": int(self.rows),
                "joints": [{"joint": names[j], **{k: num(getattr(self, k)[j]) for k in keys}}
                           for j in range(n)]}


class MetricsAccumulator:
    """:func:`torque_metrics` over blocks of rows: :meth:`add` each block, :meth:`result`
    at the end. Memory and precision do not depend on the row count (each block's mean and
    centred sum of squares, merged)."""

    def __init__(self, n: int):
        self.n = n
        self.rows = 0
        self._m_mean = np.zeros(n)   # measured torque: mean, centred sum of squares
        self._m_ss = np.zeros(n)
        self._e_mean = np.zeros(n)   # residual: mean, centred sum of squares
        self._e_ss = np.zeros(n)
        self._max = np.zeros(n)
        self._nan = np.zeros(n, dtype=bool)

    @staticmethod
    def _merge(mean, ss, na, block):
        nb = block.shape[0]
        bm = block.mean(axis=0)
        bss = ((block - bm) ** 2).sum(axis=0)
        tot = na + nb
        d = bm - mean
        return mean + d * (nb / tot), ss + bss + d * d * (na * nb / tot)

    def add(self, measured, predicted):
        """One block: measured and predicted torques, (rows, n) each."""
        m = np.asarray(measured, dtype=np.float64)
        p = np.asarray(predicted, dtype=np.float64)
        if m.ndim == 1:
            m, p = m[:, None], p[:, None]
        if m.shape != p.shape or m.shape[1] != self.n:
            raise ValueError(f"measured {m.shape} and predicted {p.shape} must both be "
                             f"(rows, {self.n})")
        if not m.shape[0]:
            return
        e = m - p
        self._m_mean, self._m_ss = self._merge(self._m_mean, self._m_ss, self.rows, m)
        self._e_mean, self._e_ss = self._merge(self._e_mean, self._e_ss, self.rows, e)
        a = np.abs(e)
        self._nan |= np.isnan(a).any(axis=0)
        self._max = np.fmax(self._max, np.nanmax(a, axis=0) if a.size else 0.0)
        self.rows += m.shape[0]

    def result(self) -> TorqueMetrics:
        N = self.rows
        if N == 0:
            nan = np.full(self.n, np.nan)
            return TorqueMetrics(0, nan, nan.copy(), nan.copy(), nan.copy(), nan.copy(),
                                 nan.copy())
        sse = self._e_ss + N * self._e_mean ** 2          # sum of e^2
        smm = self._m_ss + N * self._m_mean ** 2          # sum of tau_meas^2
        rms = np.sqrt(sse / N)
        mrms = np.sqrt(smm / N)
        with np.errstate(divide="ignore", invalid="ignore"):
            r2 = np.where(self._m_ss > 0, 1.0 - sse / self._m_ss, np.nan)
            nrms = np.where(mrms > 0, rms / mrms, np.nan)
        mx = np.where(self._nan, np.nan, self._max)
        return TorqueMetrics(N, rms, mx, self._e_mean.copy(), r2, nrms, mrms)


def torque_metrics(measured, predicted) -> TorqueMetrics:
    """Per-joint RMS, max, bias, R^2 and normalised RMS of ``measured - predicted`` (both
    (rows, n), torques in N m or forces in N; see the module docstring)."""
    m = np.asarray(measured, dtype=np.float64)
    acc = MetricsAccumulator(1 if m.ndim == 1 else m.shape[1])
    acc.add(m, predicted)
    return acc.result()


__all__ = ["MetricsAccumulator", "TorqueMetrics", "torque_metrics"]
