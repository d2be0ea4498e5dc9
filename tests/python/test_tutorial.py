"""The documentation's Python code runs and its claims hold.

docs/tutorial.md and docs/choosing.md are executed here: their ```python
blocks run in order in one namespace, in a temporary directory, and every
exception (including the blocks' own asserts of the physics they describe)
fails the test with the page and line of the failing statement.
"""
import os
import re
import time

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DOCS = os.path.join(ROOT, "docs")

_FENCE = re.compile(r"^```python[ \t]*\n(.*?)^```[ \t]*$", re.S | re.M)


def python_blocks(path):
    """[(first line number, code)] of the ```python blocks of a Markdown file."""
    with open(path, encoding="utf-8") as f:
        text = f.read()
    out = []
    for m in _FENCE.finditer(text):
        line = text.count("\n", 0, m.start(1)) + 1
        out.append((line, m.group(1)))
    return out


def run_blocks(blocks, filename, workdir):
    """Execute the blocks in order in one namespace with workdir as the current
    directory; tracebacks name filename and its real line numbers."""
    ns = {"__name__": "__docs__"}
    old = os.getcwd()
    os.chdir(workdir)
    try:
        for line, code in blocks:
            exec(compile("\n" * (line - 1) + code, filename, "exec"), ns)
    finally:
        os.chdir(old)
    return ns


def test_blocks_are_found():
    blocks = python_blocks(os.path.join(DOCS, "tutorial.md"))
    assert len(blocks) >= 8
    assert sum(code.count("assert ") for _, code in blocks) >= 6


def test_runner_fails_on_a_failing_block(tmp_path):
    # the harness itself must be able to fail: a false assert in the second block
    blocks = [(1, "x = 1\n"), (3, "assert x == 2, 'x is %d' % x\n")]
    with pytest.raises(AssertionError, match="x is 1"):
        run_blocks(blocks, "fake.md", str(tmp_path))
    with pytest.raises(NameError):
        run_blocks([(1, "undefined_name\n")], "fake.md", str(tmp_path))


def test_tutorial(tmp_path):
    path = os.path.join(DOCS, "tutorial.md")
    t0 = time.perf_counter()
    ns = run_blocks(python_blocks(path), path, str(tmp_path))
    elapsed = time.perf_counter() - t0
    print("docs/tutorial.md ran in %.1f s" % elapsed)
    # what the page says it made
    for f in ("contact_pressure.png", "blast_profiles.png", "blast_out/conserved.csv"):
        assert os.path.getsize(os.path.join(str(tmp_path), f)) > 100, f
    assert ns["blip"]["disph"] < ns["blip"]["ssph"]



@pytest.mark.slow
def test_choosing(tmp_path):
    path = os.path.join(DOCS, "choosing.md")
    t0 = time.perf_counter()
    run_blocks(python_blocks(path), path, str(tmp_path))
    print("docs/choosing.md ran in %.1f s" % (time.perf_counter() - t0))
