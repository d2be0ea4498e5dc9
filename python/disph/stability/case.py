"""The shape every case family module fills in: ``Family`` and ``Case``.

A family module (``toro``, ``leblanc``, ``noh``, ``sedov``, ``square``,
``kh``, ``stream``, ``slab``, ``blob``, ``scale``, ``degenerate``) defines
one :class:`Family` -- its title, the figure ``stability_<family>.png``
(``plot``), the measured prose of its section in STABILITY.md (``notes``)
and of the findings (``findings``) -- and its :class:`Case` objects: how to
build each one (``build``), how to measure a completed run (``measure``),
the settings it is run with (``variants``), the scale-1 run it is compared
with (``reference``).  :func:`register` puts a family and its cases into the
one registry; :func:`all_cases` lists them in registration order (the order
of the CSV rows).  The runner, the CSV writer, the plots and the markdown
ask the case and its family; none of them tests a family's name.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional

from ..scenes import Scene


@dataclass
class Setup:
    """A built case: the scene, how long to run it, events during the run."""

    scene: Scene
    t_end: float
    events: tuple = ()          # ((t, fn(ctx, store)), ...) called when the run reaches t
    params: dict = field(default_factory=dict)   # library parameters every run gets
    meta: dict = field(default_factory=dict)     # what measure() and the plots need
    describe: str = ""


@dataclass
class Measure:
    error_name: str = ""
    error: float = float("nan")
    extras: dict = field(default_factory=dict)
    profile: dict = field(default_factory=dict)   # arrays for the plots (not written to CSV)


@dataclass
class Family:
    """What the cases of one family share: the section of STABILITY.md and its figure."""

    name: str                  # the "family" of the records and of --cases patterns
    title: str                 # the section heading in STABILITY.md
    # the figure stability_<name>.png: (plt, records, cases, path, quick) -> None
    plot: Optional[Callable] = None
    # the family's table or prose after its set-ups:
    # (completed records of the family, cases) -> [markdown lines]
    notes: Optional[Callable] = None
    # its lines in the Findings list: (base records, cases) -> [markdown lines]
    findings: Optional[Callable] = None
    # list the energy that clipped kicks added (E_clipped / |E(0)|) in the section
    clipped_note: bool = True


@dataclass(eq=False)
class Case:
    name: str
    family: Family
    build: Callable                 # quick -> Setup
    measure: Optional[Callable] = None   # (setup, state, store, ref) -> Measure
    variants: Callable = None       # quick -> tuple of settings dicts (default ({},))
    reference: Optional[Callable] = None  # quick -> Setup whose run (same form) ref compares to
    expect_failure: bool = False    # degenerate input: a clear error is the right answer
    rescue: bool = True             # retry a failed run with the rescue settings
    _setups: dict = field(default_factory=dict, repr=False)

    def settings_list(self, quick):
        return tuple(self.variants(quick)) if self.variants else ({},)

    def setup(self, quick, fresh=False):
        """The case built for `quick` (the one the last run used, so the plots
        and the markdown describe the same set-up; built anew if `fresh`)."""
        if fresh or quick not in self._setups:
            self._setups[quick] = self.build(quick)
        return self._setups[quick]

    def reference_case(self):
        """The case whose run `measure` compares with (no measure of its own)."""
        return Case(self.name + "@scale1", self.family, self.reference)


_FAMILIES = []      # [(Family, [Case, ...]), ...] in registration order


def register(family, cases):
    """Add `family` and its `cases` to the suite (after those registered
    before); returns the cases."""
    cases = list(cases)
    for c in cases:
        if c.family is not family:
            raise ValueError("case %s is not of family %s" % (c.name, family.name))
    known = {c.name for _, cs in _FAMILIES for c in cs}
    dup = [c.name for c in cases if c.name in known]
    if dup or any(f.name == family.name for f, _ in _FAMILIES):
        raise ValueError("family %s or cases %s registered twice" % (family.name, dup))
    _FAMILIES.append((family, cases))
    return cases


def all_cases():
    """Every case of the suite, family by family in registration order."""
    return [c for _, cs in _FAMILIES for c in cs]


def families_of(cases):
    """The families of `cases`, each once, in the order of their first case."""
    out = []
    for c in cases:
        if all(f is not c.family for f in out):
            out.append(c.family)
    return out
