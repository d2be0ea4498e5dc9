"""The scenes' default settings (what `python -m disph run SCENE` uses) are
no worse than the library's plain defaults they replaced (DISPH, cubic
spline, constant alpha = 1: what `run` used before per-scene defaults) on
the shock problems, by the same ruler for both: Sod's L1 density against
the exact Riemann solution, Sedov's shell-binned L1 of each formulation's
own density against the Sedov-Taylor solution."""
import pytest

from disph import scenes
from disph.cli import run_configuration
from disph.report.runner import Formulation, run_scene
from disph.report.sedov import sedov_errors
from disph.report.sod import sod_errors

OLD = ("disph", "cubic", {})  # the library defaults, before Scene.defaults


def _run(scene, scheme, kernel, params):
    form = Formulation(scheme, scheme, True)  # grad-h on, the library default
    res = run_scene(scene, form, scene.t_end, kernel=kernel, params=params)
    assert res.ok, res.message
    return res


@pytest.mark.parametrize("name, n, error", [("sod1d", 200, "rho_l1"),
                                            ("sedov", 16, "rho_binned_l1")])
def test_defaults_no_worse_than_the_old_ones(name, n, error):
    sc = scenes.get_scene(name, n=n)
    measure = (lambda res: sod_errors(sc, res.state, sc.t_end)[0]) if name == "sod1d" else \
        (lambda res: sedov_errors(sc, res.state, sc.t_end)[0])
    new = measure(_run(sc, *run_configuration(sc)))[error]
    old = measure(_run(sc, *OLD))[error]
    assert new <= 1.05 * old, (name, run_configuration(sc), new, old)
