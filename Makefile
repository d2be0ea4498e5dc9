# libdisph -- see README.md.  Targets: all (shared + static lib), check (check-c,
# check-fortran, check-exports, check-python), check-fast (under two minutes), asan,
# bench, demo, examples, fuzz, fuzz-build, install, uninstall, clean.
CC      ?= cc
OPENMP  ?= 1
PREFIX  ?= /usr/local
LIBDIR  ?= $(PREFIX)/lib
INCLUDEDIR ?= $(PREFIX)/include
BUILD   ?= build
PYTHON  ?= python3
VENV    ?= .venv

ABI     := $(shell sed -n 's/^\#define DISPH_ABI_VERSION \([0-9]*\).*/\1/p' libdisph/include/disph.h)
VMAJ    := $(shell sed -n 's/^\#define DISPH_VERSION_MAJOR \([0-9]*\).*/\1/p' libdisph/include/disph.h)
VMIN    := $(shell sed -n 's/^\#define DISPH_VERSION_MINOR \([0-9]*\).*/\1/p' libdisph/include/disph.h)
VPAT    := $(shell sed -n 's/^\#define DISPH_VERSION_PATCH \([0-9]*\).*/\1/p' libdisph/include/disph.h)
VERSION := $(VMAJ).$(VMIN).$(VPAT)

WARN    := -Wall -Wextra -Wpedantic -Wshadow
OPT     ?= -O3
CFLAGS_BASE := -std=c99 $(OPT) -g $(WARN) -fPIC -fvisibility=hidden -fno-fast-math \
               -ffp-contract=off -D_POSIX_C_SOURCE=200809L
ifeq ($(OPENMP),1)
  OMPFLAG := -fopenmp
else
  OMPFLAG := -Wno-unknown-pragmas
endif
GITHASH := $(shell git rev-parse --short HEAD 2>/dev/null || echo unknown)
CFLAGS_ALL = $(CFLAGS_BASE) $(OMPFLAG) $(EXTRA_CFLAGS) -Ilibdisph/include -Ilibdisph/src \
             -DDISPH_BUILD_FLAGS='"$(OPT) $(OMPFLAG) $(EXTRA_CFLAGS)"' -DDISPH_GIT_HASH='"$(GITHASH)"'
LDLIBS  := -lm

# The sources sit in one folder per layer (docs/architecture.md); headers are
# included by their path under libdisph/src ("core/disph_internal.h").
SRC     := $(wildcard libdisph/src/*/*.c)
HDR     := $(wildcard libdisph/src/*/*.h)
OBJ     := $(patsubst %.c,$(BUILD)/obj/%.o,$(notdir $(SRC)))
vpath %.c $(sort $(dir $(SRC)))
SOLIB   := $(BUILD)/libdisph.so.$(VERSION)
SONAME  := libdisph.so.$(ABI)
STLIB   := $(BUILD)/libdisph.a

TEST_SRC  := $(wildcard tests/c/test_*.c)
TEST_BIN  := $(patsubst tests/c/%.c,$(BUILD)/tests/%,$(TEST_SRC))
TEST_HELP := $(filter-out $(TEST_SRC),$(wildcard tests/c/*.c))
EX_SRC    := $(wildcard examples/c/*.c)
EX_BIN    := $(patsubst examples/c/%.c,$(BUILD)/examples/%,$(EX_SRC))

.PHONY: FORCE all lib check check-fast check-fingerprint fingerprint-baseline check-nosimd check-c check-fortran check-exports check-python asan fuzz fuzz-build bench demo examples install uninstall clean report

all: lib
lib: $(SOLIB) $(BUILD)/libdisph.so $(STLIB)

$(BUILD)/obj/%.o: %.c libdisph/include/disph.h $(HDR) | $(BUILD)/obj
	$(CC) $(CFLAGS_ALL) -c $< -o $@

# disph_build_info() carries the git hash: rebuild context.o when HEAD moves.
$(BUILD)/githash: FORCE | $(BUILD)/obj
	@echo '$(GITHASH)' | cmp -s - $@ || echo '$(GITHASH)' > $@
$(BUILD)/obj/context.o: $(BUILD)/githash
FORCE:

$(SOLIB): $(OBJ)
	$(CC) -shared $(OMPFLAG) $(EXTRA_CFLAGS) -Wl,-soname,$(SONAME) -o $@ $(OBJ) $(LDLIBS)

$(BUILD)/libdisph.so: $(SOLIB)
	ln -sf libdisph.so.$(VERSION) $(BUILD)/$(SONAME)
	ln -sf libdisph.so.$(VERSION) $@

$(STLIB): $(OBJ)
	rm -f $@ && ar rcs $@ $(OBJ)

$(BUILD)/obj $(BUILD)/tests $(BUILD)/examples:
	mkdir -p $@

# C unit tests link the static library (internal headers visible to them).
$(BUILD)/tests/%: tests/c/%.c $(TEST_HELP) $(wildcard tests/c/*.h) $(STLIB) | $(BUILD)/tests
	$(CC) $(CFLAGS_ALL) -Itests/c -o $@ $< $(TEST_HELP) $(STLIB) $(LDLIBS)

$(BUILD)/examples/%: examples/c/%.c $(BUILD)/libdisph.so | $(BUILD)/examples
	$(CC) $(CFLAGS_ALL) -o $@ $< -L$(BUILD) -ldisph -Wl,-rpath,'$$ORIGIN/..' $(LDLIBS)

examples: $(EX_BIN)

check-c: $(TEST_BIN) $(EX_BIN)
	@set -e; for t in $(TEST_BIN); do echo "== $$t"; OMP_NUM_THREADS=2 $$t; done
	@set -e; for e in $(EX_BIN); do echo "== $$e"; $$e > /dev/null; done
	@echo "C tests passed"

# The Fortran example (examples/fortran: the iso_c_binding module and a lattice
# run), built and run when $(FORTRAN) is installed, skipped with a message if not.
FORTRAN ?= gfortran
check-fortran: $(BUILD)/libdisph.so
	@if command -v $(FORTRAN) >/dev/null 2>&1; then \
	  mkdir -p $(BUILD)/fortran && \
	  $(FORTRAN) -std=f2008 -Wall -O2 -J$(BUILD)/fortran -o $(BUILD)/fortran/lattice \
	    examples/fortran/disph.f90 examples/fortran/lattice.f90 \
	    -L$(BUILD) -ldisph -Wl,-rpath,'$$ORIGIN/..' && \
	  echo "== $(BUILD)/fortran/lattice" && $(BUILD)/fortran/lattice; \
	else echo "check-fortran: $(FORTRAN) not found, the Fortran example is skipped"; fi

check-exports: lib
	sh tests/check_exports.sh $(BUILD)/libdisph.so libdisph/include/disph.h
	sh tests/check_install.sh
	$(CXX) -std=c++11 -Wall -Wextra -Werror -fsyntax-only -x c++ libdisph/include/disph.h
	$(CC) -std=c99 -Wall -Wextra -Wpedantic -Werror -fsyntax-only -x c libdisph/include/disph.h

check-python: lib
	@if [ -f python/pyproject.toml ]; then $(MAKE) --no-print-directory venv && \
	  DISPH_LIBRARY=$(CURDIR)/$(BUILD)/libdisph.so $(VENV)/bin/python -m pytest -q tests/python; fi

check: check-c check-fortran check-exports check-layers check-python

# The layering rule of docs/architecture.md (C: what each object file uses,
# read with nm, and the includes; Python: every import), no circle, no C
# function over 150 lines, no Python module over 800.
check-layers: lib
	$(PYTHON) tests/check_layers.py --obj $(BUILD)/obj

# The fast tier, under two minutes: the C unit tests and the Python tests not
# marked slow (@pytest.mark.slow, registered in tests/python/conftest.py: the
# quick report, the 3D and KH physics runs, the CLI round trips, most example
# scripts).  `make check` runs them all.
check-fast: check-c check-layers
	@if [ -f python/pyproject.toml ]; then $(MAKE) --no-print-directory venv && \
	  DISPH_LIBRARY=$(CURDIR)/$(BUILD)/libdisph.so $(VENV)/bin/python -m pytest -q -m "not slow" tests/python; fi

venv: $(VENV)/.stamp
$(VENV)/.stamp: python/pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install -q --upgrade pip
	$(VENV)/bin/pip install -q -e python[test]
	@# mpi4py (the mpi extra) where an MPI is installed; tests/python/test_mpi.py
	@# skips with the reason otherwise
	if command -v mpicc >/dev/null 2>&1; then $(VENV)/bin/pip install -q -e 'python[test,mpi]'; \
	else echo "venv: no mpicc, mpi4py not installed (tests/python/test_mpi.py will skip)"; fi
	touch $@

# The bitwise fingerprint (tests/fingerprint): every formulation, grad-h, h
# weight, kernel, switch, time-step mode, active subsets, EOS, restarts, at
# every SIMD level of this CPU and on 1 and 2 threads, against the committed
# baseline; then the same in a build without SIMD (-DDISPH_NO_SIMD).  A refactor
# that keeps results must leave it passing; a change of results on purpose
# rewrites the baseline (make fingerprint-baseline) and says why in its commit.
FP_BASELINE := tests/fingerprint/baseline.txt
$(BUILD)/tests/fingerprint: tests/fingerprint/fingerprint.c $(STLIB) | $(BUILD)/tests
	$(CC) $(CFLAGS_ALL) -o $@ $< $(STLIB) $(LDLIBS)

check-fingerprint: $(BUILD)/tests/fingerprint
	$(BUILD)/tests/fingerprint --check $(FP_BASELINE)
	$(MAKE) --no-print-directory BUILD=build-nosimd EXTRA_CFLAGS="-DDISPH_NO_SIMD -DDISPH_NO_SIMD_DISPATCH" \
	  build-nosimd/tests/fingerprint
	build-nosimd/tests/fingerprint --check $(FP_BASELINE)

fingerprint-baseline: $(BUILD)/tests/fingerprint
	$(BUILD)/tests/fingerprint --write $(FP_BASELINE)

# The C tests in the build without SIMD (no vector extensions, no dispatch).
check-nosimd:
	$(MAKE) --no-print-directory BUILD=build-nosimd EXTRA_CFLAGS="-DDISPH_NO_SIMD -DDISPH_NO_SIMD_DISPATCH" check-c

asan:
	$(MAKE) BUILD=build-asan OPT=-O1 OPENMP=0 \
	  EXTRA_CFLAGS="-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all -fno-omit-frame-pointer" check-c

# libFuzzer harness over the C ABI (tests/fuzz/fuzz_abi.c), the library sources
# compiled in with ASan + UBSan (float-cast-overflow named: the NaN -> integer
# class), no OpenMP (n <= 64 runs every loop on one thread anyway), no
# fast-math.  make fuzz runs it for FUZZ_SECONDS on one job; a finding stops
# it (non-zero exit) and leaves the input in $(BUILD)/fuzz/artifacts/.
FUZZ_CC      ?= clang
FUZZ_SECONDS ?= 60
FUZZ_ARGS    ?=
FUZZ_CFLAGS  := -std=c99 -g -O1 -Wall -Wextra -Wno-unknown-pragmas -ffp-contract=off -fno-fast-math \
                -fno-omit-frame-pointer -D_POSIX_C_SOURCE=200809L \
                -fsanitize=fuzzer,address,undefined,float-cast-overflow -fno-sanitize-recover=all \
                -fno-sanitize-coverage=trace-cmp
FUZZ_BIN     := $(BUILD)/fuzz/fuzz_abi
FUZZ_OBJ     := $(patsubst %.c,$(BUILD)/fuzz/obj/%.o,$(notdir $(SRC))) $(BUILD)/fuzz/obj/fuzz_abi.o

$(BUILD)/fuzz/obj/%.o: %.c libdisph/include/disph.h $(HDR) Makefile
	@mkdir -p $(BUILD)/fuzz/obj
	$(FUZZ_CC) $(FUZZ_CFLAGS) -Ilibdisph/include -Ilibdisph/src -DDISPH_BUILD_FLAGS='"fuzz"' -c $< -o $@
$(BUILD)/fuzz/obj/fuzz_abi.o: tests/fuzz/fuzz_abi.c libdisph/include/disph.h Makefile
	@mkdir -p $(BUILD)/fuzz/obj
	$(FUZZ_CC) $(FUZZ_CFLAGS) -Ilibdisph/include -c $< -o $@
$(FUZZ_BIN): $(FUZZ_OBJ)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -o $@ $(FUZZ_OBJ) -lm

fuzz-build: $(FUZZ_BIN)

fuzz: $(FUZZ_BIN)
	mkdir -p $(BUILD)/fuzz/corpus $(BUILD)/fuzz/artifacts
	UBSAN_OPTIONS=print_stacktrace=1 ASAN_OPTIONS=detect_leaks=1 $(FUZZ_BIN) \
	  -max_total_time=$(FUZZ_SECONDS) -max_len=2048 -len_control=0 -timeout=20 -rss_limit_mb=2048 \
	  -print_final_stats=1 -artifact_prefix=$(BUILD)/fuzz/artifacts/ $(FUZZ_ARGS) \
	  $(BUILD)/fuzz/corpus tests/fuzz/corpus

bench: $(BUILD)/bench/bench_eval $(BUILD)/bench/bench_step
	OMP_PROC_BIND=false $(BUILD)/bench/bench_eval
	OMP_PROC_BIND=false $(BUILD)/bench/bench_step
	$(BUILD)/bench/bench_step --memory 128

$(BUILD)/bench/bench_step: bench/bench_step.c bench/bench_common.h $(STLIB)
	mkdir -p $(BUILD)/bench
	$(CC) $(CFLAGS_ALL) -o $@ $< $(STLIB) $(LDLIBS)

$(BUILD)/bench/bench_eval: bench/bench_eval.c bench/bench_common.h $(STLIB)
	mkdir -p $(BUILD)/bench
	$(CC) $(CFLAGS_ALL) -o $@ $< $(STLIB) $(LDLIBS)

demo: lib venv
	OMP_WAIT_POLICY=$${OMP_WAIT_POLICY:-PASSIVE} DISPH_LIBRARY=$(CURDIR)/$(BUILD)/libdisph.so $(VENV)/bin/python examples/python/demo.py --out demo_out

report: lib venv
	OMP_WAIT_POLICY=$${OMP_WAIT_POLICY:-PASSIVE} DISPH_LIBRARY=$(CURDIR)/$(BUILD)/libdisph.so $(VENV)/bin/python -m disph report --out report

install: lib
	install -d $(DESTDIR)$(LIBDIR) $(DESTDIR)$(INCLUDEDIR) $(DESTDIR)$(LIBDIR)/pkgconfig
	sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@LIBDIR@|$(LIBDIR)|' -e 's|@INCLUDEDIR@|$(INCLUDEDIR)|' \
	    -e 's|@VERSION@|$(VERSION)|' -e 's|@OMPLIB@|$(if $(filter 1,$(OPENMP)),-lgomp,)|' \
	    libdisph/disph.pc.in > $(DESTDIR)$(LIBDIR)/pkgconfig/disph.pc
	install -m 644 libdisph/include/disph.h $(DESTDIR)$(INCLUDEDIR)/
	install -m 755 $(SOLIB) $(DESTDIR)$(LIBDIR)/
	install -m 644 $(STLIB) $(DESTDIR)$(LIBDIR)/
	ln -sf libdisph.so.$(VERSION) $(DESTDIR)$(LIBDIR)/$(SONAME)
	ln -sf libdisph.so.$(VERSION) $(DESTDIR)$(LIBDIR)/libdisph.so

uninstall:
	rm -f $(DESTDIR)$(INCLUDEDIR)/disph.h $(DESTDIR)$(LIBDIR)/libdisph.* $(DESTDIR)$(LIBDIR)/pkgconfig/disph.pc

clean:
	rm -rf $(BUILD) build-asan build-nosimd python/build python/dist
