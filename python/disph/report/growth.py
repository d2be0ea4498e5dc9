"""Growth-rate measures shared by the Kelvin-Helmholtz and Rayleigh-Taylor
problems."""
from __future__ import annotations

from .fmt import _g, _last


def growth_notes(problem, records, forms):
    """The measured growth rates at the largest n against linear theory."""
    out = []
    last = {f.label: _last(records, problem.name, f.label) for f in forms}
    last = {k: v for k, v in last.items() if v is not None and "growth_rate_linear" in v["extra"]}
    if last:
        sig = next(iter(last.values()))["extra"]["growth_rate_linear"]
        out.append(
            "**Measured growth rates at the largest n** (linear theory %.3f): %s." % (
                sig, ", ".join("%s %s (%s sigma)" % (
                    k, _g(v["extra"]["growth_rate_measured"]),
                    _g(v["extra"]["growth_rate_measured"] / sig, 2)) for k, v in last.items())))
    return out


def growth_footer(problem, prs):
    sig = prs[0]["extra"].get("growth_rate_linear")
    if sig:
        return "Linear theory sigma = %.4f.\n" % sig
    return None
