"""Build hook: copy the one public header into the package.

The cffi cdef is extracted at import time from the region between
``/* DISPH_CDEF_BEGIN */`` and ``/* DISPH_CDEF_END */`` of
``libdisph/include/disph.h``.  An editable install (``pip install -e python``)
reads the header in-tree (``../libdisph/include/disph.h`` relative to this
directory); a regular install gets a copy placed in the built package here, so
there is still exactly one source of truth (the copy is never edited).
"""
import os
import shutil

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = os.path.dirname(os.path.abspath(__file__))
HEADER = os.path.join(HERE, os.pardir, "libdisph", "include", "disph.h")


class build_py_with_header(build_py):
    def run(self):
        super().run()
        if os.path.exists(HEADER) and not self.editable_mode:
            dest = os.path.join(self.build_lib, "disph", "disph.h")
            os.makedirs(os.path.dirname(dest), exist_ok=True)
            shutil.copyfile(HEADER, dest)


setup(cmdclass={"build_py": build_py_with_header})
