"""The formulations the suite runs (``disph.formulation.Formulation``; the
label is the CSV ``scheme`` column)."""
from __future__ import annotations

from ..formulation import Formulation

FORMS_QUICK = (Formulation("ssph", "ssph", False), Formulation("disph", "disph", False),
               Formulation("gdisph", "gdisph", False))
FORMS_FULL = FORMS_QUICK + (Formulation("ssph_gradh", "ssph", True),
                            Formulation("disph_gradh", "disph", True),
                            Formulation("gdisph_gradh", "gdisph", True))
ALL_FORMS = {f.label: f for f in FORMS_FULL}


def forms_for(quick):
    return FORMS_QUICK if quick else FORMS_FULL
