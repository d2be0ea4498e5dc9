"""The layering checker (tests/check_layers.py) passes on the tree and can fail."""
import importlib.util
import os
import textwrap

HERE = os.path.dirname(os.path.abspath(__file__))
spec = importlib.util.spec_from_file_location("check_layers",
                                              os.path.join(HERE, os.pardir, "check_layers.py"))
cl = importlib.util.module_from_spec(spec)
spec.loader.exec_module(cl)


def test_the_package_keeps_its_layers():
    errors = []
    cl.check_py(errors)
    cl.check_py_lengths(800, errors)
    assert not errors, errors


def test_a_circle_is_found():
    assert cl.find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert cl.find_cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None


def test_an_upward_import_and_a_long_function_are_refused(tmp_path, monkeypatch):
    pkg = tmp_path / "python" / "disph"
    (pkg / "exact").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "core.py").write_text("def f():\n    from . import cli  # lazy, still upward\n")
    (pkg / "cli.py").write_text("from . import core\n")
    (pkg / "exact" / "__init__.py").write_text("")
    monkeypatch.setattr(cl, "ROOT", str(tmp_path))
    errors = []
    cl.check_py(errors)
    assert any("disph.core (base) imports disph.cli (top)" in e for e in errors), errors
    assert any("circle" in e for e in errors), errors
    src = tmp_path / "libdisph" / "src" / "core"
    src.mkdir(parents=True)
    body = "\n".join("  x += %d;" % i for i in range(160))
    (src / "long.c").write_text(textwrap.dedent("int long_one(int x) {\n%s\n  return x;\n}\n" % body))
    errors = []
    cl.check_c_lengths(150, errors)
    assert any("long_one" in e and "over 150" in e for e in errors), errors
