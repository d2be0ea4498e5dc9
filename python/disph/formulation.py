"""One formulation type for runs, the work-precision report and the stability suite.

A :class:`Formulation` names a library scheme with or without grad-h terms and
any extra library parameters (e.g. a GDISPH zeta); its ``label`` is the
``scheme`` column of every CSV the package writes (``"ssph"``,
``"disph_gradh"``, ...).  :func:`formulations` lists those of the loaded
library in its scheme order.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Formulation:
    label: str           # the CSV "scheme" column: "ssph", "ssph_gradh", "disph", ...
    scheme: str          # the library's scheme name
    gradh: bool
    params: tuple = ()   # extra library parameters ((name, value), ...)

    def run_params(self):
        """The keyword arguments a scene's ``make_context`` takes for this formulation."""
        out = {"scheme": self.scheme, "gradh": self.gradh}
        out.update(dict(self.params))
        return out


def formulations(schemes=None, gradh=(False, True)):
    """Every formulation of the loaded library (or of ``schemes``, names in
    the library's scheme order): each without and with grad-h terms."""
    from .core import SCHEME_IDS

    names = [n for n, _ in sorted(SCHEME_IDS.items(), key=lambda kv: kv[1])]
    if schemes is not None:
        names = [n for n in names if n in set(schemes)]
    return [Formulation(n + ("_gradh" if g else ""), n, bool(g)) for n in names for g in gradh]
