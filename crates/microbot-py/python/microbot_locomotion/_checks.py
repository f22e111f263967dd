"""Argument checks shared by the package's classes: every refusal names the argument and says
what was expected, as the ``microbot`` program does. ``TypeError`` for a value of the wrong kind,
``ValueError`` for one of the right kind out of range (or of the wrong shape, or not finite)."""

from __future__ import annotations

import math
import numbers

import numpy as np

U64_MAX = 2**64 - 1

# The kinds of context_detect::DetectorParams' fields ("?": None allowed), for the checks of
# ``Detector`` and ``ContextualPPO(detector=…)``: a value of the wrong kind is refused here, by
# name; ranges are the compiled detector's to refuse.
DETECTOR_KINDS = {
    "threshold": "real",
    "kappa": "real",
    "sigma_max": "real",
    "min_samples": "int",
    "density_floor": "real?",
    "variance_epsilon": "real",
    "standardise": "bool",
    "forget_on_switch": "int",
    "forget_after_change": "bool",
    "hold_while_suspect": "bool",
    "likelihood_on": "list?",
    "max_contexts": "int?",
}


def integer(name, value, lo=0, hi=U64_MAX):
    """``value`` as an ``int`` in ``lo..=hi`` (a bool is not an integer here)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name}: expected an integer, got {type(value).__name__} {value!r}")
    v = int(value)
    if not lo <= v <= hi:
        raise ValueError(f"{name}: must be in {lo}..={hi}, got {v}")
    return v


def real(name, value):
    """``value`` as a finite ``float``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name}: expected a number, got {type(value).__name__} {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name}: must be finite, got {v}")
    return v


def array(name, value, shape, dtype, what, built=None):
    """``value`` as a finite array of ``shape`` (reshaped from any array of as many values);
    ``what`` says what the values are (``"the arm rates"``), ``built`` (if given) what the shape
    comes from. The messages are only composed on a refusal."""
    try:
        a = np.asarray(value, dtype=dtype)
    except (TypeError, ValueError) as e:
        raise TypeError(f"{name}: expected {what} as numbers, got {type(value).__name__} ({e})") from None
    size = int(np.prod(shape))
    if a.size != size:
        because = f" ({built})" if built else ""
        raise ValueError(f"{name}: expected {size} {what}{because}, shape {tuple(shape)}; got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        bad = np.flatnonzero(~np.isfinite(a.ravel()))
        raise ValueError(
            f"{name}: must be finite; {len(bad)} of {size} values are not (first at index {int(bad[0])}: "
            f"{a.ravel()[bad[0]]})"
        )
    return a.reshape(shape)


def matrix(name, value, width, what, built):
    """``value`` as a finite ``(n, width)`` float64 array: rows of ``width`` values, or, for
    ``width == 1``, a flat array of ``n``; ``built`` says what the width comes from."""
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise TypeError(f"{name}: expected rows of {width} {what} as numbers ({e})") from None
    if a.ndim == 1 and width == 1:
        a = a.reshape(-1, 1)
    if a.ndim != 2 or a.shape[1] != width:
        raise ValueError(f"{name}: expected shape (n, {width}) ({built}); got shape {a.shape}")
    return array(name, a, a.shape, np.float64, f"rows of {width} {what}")
