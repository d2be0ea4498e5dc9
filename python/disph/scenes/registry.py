"""The one registry of scenes: every scene function registers itself with
:func:`register` (its name, the aliases it answers to), and
:func:`run_configuration` says what ``python -m disph run`` uses for a scene
unless told otherwise."""
from __future__ import annotations

#: name -> scene function, in the order the scene modules register them
SCENES = {}

#: alias -> scene name
ALIASES = {}

#: what ``run`` uses for a scene that names no formulation or kernel
RUN_DEFAULTS = {"scheme": "disph", "kernel": "cubic"}


def register(name, aliases=()):
    """Decorator: register a scene function under ``name`` (and ``aliases``)."""
    def deco(fn):
        if name in SCENES or name in ALIASES:
            raise ValueError("scene %r is registered twice" % (name,))
        SCENES[name] = fn
        for a in aliases:
            ALIASES[a] = name
        return fn
    return deco


def get_scene(name, **kwargs):
    """Build a scene by name (see SCENES) with keyword arguments (n, t_end, ...)."""
    key = ALIASES.get(name, name)
    if key not in SCENES:
        raise KeyError("unknown scene %r; known: %s" % (name, ", ".join(SCENES)))
    kwargs = {k: v for k, v in kwargs.items() if v is not None}
    return SCENES[key](**kwargs)


def describe():
    """[(name, first paragraph of the docstring)] of every scene."""
    out = []
    for name, f in SCENES.items():
        doc = (f.__doc__ or "").strip().split("\n\n")[0]
        out.append((name, " ".join(line.strip() for line in doc.splitlines())))
    return out


def run_configuration(scene, scheme=None, kernel=None, param=()):
    """(scheme, kernel, params) that ``run`` uses: what the user gave, else the
    scene's ``defaults`` ({"scheme", "kernel", "params"}), else disph and the
    cubic kernel; the user's --param entries are added to the scene's default
    parameters and override them."""
    d = getattr(scene, "defaults", None) or scene.metadata.get("defaults") or {}
    params = dict(d.get("params", {}))
    params.update(dict(param))
    default = d.get("scheme", scene.metadata.get("default_scheme", RUN_DEFAULTS["scheme"]))
    return scheme or default, kernel or d.get("kernel", RUN_DEFAULTS["kernel"]), params
