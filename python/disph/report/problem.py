"""The shape every problem module fills in: ``Problem``.

A problem module (``sod``, ``sedov``, ``square``, ``gresho``, ``kh``,
``kh_mcnally``, ``rt``, ``eos``) defines its Problem objects and lists them
in its ``PROBLEMS`` tuple; each Problem says how to build the scene at
resolution n, how long to run it, how to measure its errors, the text of its
section in REPORT.md, and the extra columns, observations and closing line
of that section.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional


@dataclass
class Problem:
    """One verification problem: how to build it at resolution n, how long to
    run it, and how to measure its errors."""

    name: str
    title: str
    error_names: tuple
    error_labels: dict
    ladder_full: tuple
    ladder_quick: tuple
    build: Callable            # (n, quick) -> scene
    t_end: Callable            # (scene, quick) -> float
    # (scene, result, quick, threads, form=, kernel=, params=) -> (errors dict, extra dict)
    measure: Callable
    resolution: Callable       # scene -> n per dimension actually used
    setup_text: Callable       # (quick, scene_example) -> markdown paragraph
    measure_text: str
    sample_times: Optional[Callable] = None   # (scene, quick) -> times
    sampler: Optional[Callable] = None        # (ctx, t) -> value
    params: dict = field(default_factory=dict)
    probe: Optional[Callable] = None          # (forms, quick, threads) -> markdown sentence
    kernel: Optional[str] = None              # overrides the report's kernel for this problem
    # which formulations can run it (None: all); the EOS problems leave out
    # the ideal-gas DISPH, which refuses non-ideal materials (their probe
    # quotes its refusal)
    accepts: Optional[Callable] = None        # Formulation -> bool
    # REPORT.md: extra columns of the run table [(extra key, header)], the
    # observations after the cheapest sentences ((problem, records, forms) ->
    # [markdown paragraphs]) and the closing line ((problem, records) -> str)
    table_columns: tuple = ()
    notes: Optional[Callable] = None
    footer: Optional[Callable] = None
    # figures beyond the two standard ones: (problem, records, forms, out_dir,
    # mode_text) -> [paths]
    extra_plots: Optional[Callable] = None
    # the summary table at the top of REPORT.md: problems of one family
    # (variants with other settings) are compared together on their first
    # error name (or `primary`)
    family: Optional[str] = None
    primary: Optional[str] = None
    # run in full mode also with the formulations whose label is in
    # `full_skip` of the report (DISPH_EOS, which for an ideal gas is DISPH)
    ideal_gas: bool = True
    # full mode only: {formulation label: largest n} for formulations whose
    # runs at the top of the ladder cost too much for what they show (the
    # section says why)
    full_max_n: dict = field(default_factory=dict)

    def ladder(self, quick):
        return self.ladder_quick if quick else self.ladder_full

    @property
    def family_name(self):
        return self.family or self.name

    @property
    def primary_error(self):
        return self.primary or self.error_names[0]

    def runs_at(self, form, n, quick):
        """Whether `form` runs at rung n of this problem's ladder."""
        return quick or n <= self.full_max_n.get(form.label, n)

    def formulations(self, forms):
        """The formulations of `forms` this problem is run with."""
        return [f for f in forms if self.accepts is None or self.accepts(f)]
