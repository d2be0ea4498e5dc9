"""The formulations the suite runs (the label is the CSV ``scheme`` column)."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Form:
    label: str      # the CSV "scheme" column
    scheme: str     # the library's scheme
    gradh: bool
    params: tuple = ()   # extra library parameters ((name, value), ...)


FORMS_QUICK = (Form("ssph", "ssph", False), Form("disph", "disph", False),
               Form("gdisph", "gdisph", False))
FORMS_FULL = FORMS_QUICK + (Form("ssph_gradh", "ssph", True), Form("disph_gradh", "disph", True),
                            Form("gdisph_gradh", "gdisph", True))
ALL_FORMS = {f.label: f for f in FORMS_FULL}


def forms_for(quick):
    return FORMS_QUICK if quick else FORMS_FULL
