# gait: build, test, benchmark.  `make help` lists the targets.

PKGS     := lua5.4 gsl
CC       ?= cc
SAN_CC   ?= clang
# The default build runs on any x86-64 (or other) machine.  Opt-in, not
# portable: MARCH=x86-64-v3 (AVX2 and FMA) or NATIVE=1 (-march=native);
# objects do not track flags, so touch src/*.c (or make clean) on switching.
MARCH    ?=
ifeq ($(NATIVE),1)
MARCH    := native
endif
OPT      ?= -O2 -ffp-contract=fast $(if $(MARCH),-march=$(MARCH))
CFLAGS   ?= $(OPT) -g
WARN     := -std=c11 -Wall -Wextra -Wpedantic -Wshadow -Wstrict-prototypes
# WERROR=1 (CI): any warning fails the build.
WERROR   ?=
ifeq ($(WERROR),1)
WARN     += -Werror
endif
SANFLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
PREFIX   ?= /usr/local
DESTDIR  ?=
LUA      ?=
SAN      ?=
TESTS    ?=

# pkg-config runs on first use, not when the Makefile is read: on a fresh
# machine it (and the .pc files) only exist once mk/deps.sh has run.
PKG_CFLAGS = $(eval PKG_CFLAGS := $(shell pkg-config --cflags $(PKGS)))$(PKG_CFLAGS)
GSL_LIBS   = $(eval GSL_LIBS := $(shell pkg-config --libs gsl))$(GSL_LIBS)
LUA_LIBS   = $(eval LUA_LIBS := $(shell pkg-config --libs lua5.4))$(LUA_LIBS)
CPPFLAGS  += -D_POSIX_C_SOURCE=200809L -Isrc $(PKG_CFLAGS)
LIBS       = $(GSL_LIBS) $(MPI_LIBS) -lpthread -lm
EXE_LIBS   = $(LUA_LIBS) $(LIBS) -lreadline

# Open MPI, optional (mk/deps.sh installs it where it can): found with
# pkg-config ompi-c, else mpicc --showme; MPI=0 builds without it.  Only
# src/lua/lgait_mpi.c includes mpi.h; build/mpi records the choice so that
# object is rebuilt when it changes.
MPI        ?=
MPI_FOUND   = $(eval MPI_FOUND := $(if $(filter 0,$(MPI)),,$(shell pkg-config --exists ompi-c 2>/dev/null && echo yes || { command -v mpicc >/dev/null 2>&1 && echo yes; })))$(MPI_FOUND)
MPI_CFLAGS  = $(eval MPI_CFLAGS := $(if $(MPI_FOUND),-DGAIT_HAVE_MPI $(shell pkg-config --cflags ompi-c 2>/dev/null || mpicc --showme:compile)))$(MPI_CFLAGS)
MPI_LIBS    = $(eval MPI_LIBS := $(if $(MPI_FOUND),$(shell pkg-config --libs ompi-c 2>/dev/null || mpicc --showme:link)))$(MPI_LIBS)

# The layers, each on the ones before (tests/layers.lua checks the
# includes): engine, quadruped, analysis (the core, no Lua), lua (the
# binding), then the front: the command line (main.c), the prompt
# (prompt.c) and the interruptible calls both make (interrupt.c).
CORE_SRC := $(wildcard src/engine/*.c src/quadruped/*.c src/analysis/*.c)
BIND_SRC := $(wildcard src/lua/*.c)
FRONT_SRC := $(wildcard src/*.c)
HEADERS  := $(wildcard src/*.h src/*/*.h)
CORE_OBJ := $(CORE_SRC:src/%.c=build/%.o)
BIND_OBJ := $(BIND_SRC:src/%.c=build/%.o)
SAN_OBJ  := $(CORE_SRC:src/%.c=build-san/%.o) $(BIND_SRC:src/%.c=build-san/%.o)

# The executable `make test` runs: the sanitized one lives in build-san/ so
# the two builds never overwrite each other.
ifeq ($(SAN),1)
EXE := build-san/gait
else
EXE := ./gait
endif

# GAIT_SANITIZED=1 tells the suites they run under ASan/UBSan (several
# times slower), so the few that repeat whole searches over stored gaits
# the plain run already judges can leave those repeats to it.
ifeq ($(LUA),)
TEST_CMD = $(if $(filter 1,$(SAN)),GAIT_SANITIZED=1 )$(EXE) tests/run.lua $(TESTS)
else
TEST_CMD = LUA_PATH='$(CURDIR)/lua/?.lua;$(CURDIR)/lua/?/init.lua;;' LUA_CPATH='$(CURDIR)/?.so;;' $(LUA) tests/run.lua $(TESTS)
endif

all: gait gait.so gait.3

# Missing Debian packages are installed (or named) before anything compiles.
build/.deps: mk/deps.sh | build
	sh mk/deps.sh
	@touch $@
build-san/.deps: mk/deps.sh | build-san
	sh mk/deps.sh san
	@touch $@

build/%.o: src/%.c $(HEADERS) | build build/.deps
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(WARN) $(CFLAGS) -MMD -MP -fPIC -c $< -o $@

build-san/%.o: src/%.c $(HEADERS) | build-san build-san/.deps
	@mkdir -p $(dir $@)
	$(SAN_CC) $(CPPFLAGS) $(WARN) $(CFLAGS) $(SANFLAGS) -MMD -MP -fPIC -c $< -o $@

build build-san:
	mkdir -p $@

# The install prefix is compiled into main.o; this file changes (and main.o
# is rebuilt) only when PREFIX does.
build/prefix: FORCE | build
	@echo '$(PREFIX)' | cmp -s - $@ || echo '$(PREFIX)' > $@
build-san/prefix: FORCE | build-san
	@echo '$(PREFIX)' | cmp -s - $@ || echo '$(PREFIX)' > $@
build/main.o: build/prefix
build-san/main.o: build-san/prefix
build/main.o build-san/main.o: CPPFLAGS += -DGAIT_PREFIX='"$(PREFIX)"'
build/mpi: FORCE | build build/.deps
	@echo '$(MPI_CFLAGS)' | cmp -s - $@ || echo '$(MPI_CFLAGS)' > $@
build-san/mpi: FORCE | build-san build-san/.deps
	@echo '$(MPI_CFLAGS)' | cmp -s - $@ || echo '$(MPI_CFLAGS)' > $@
build/lua/lgait_mpi.o: build/mpi
build-san/lua/lgait_mpi.o: build-san/mpi
build/lua/lgait_mpi.o build-san/lua/lgait_mpi.o: CPPFLAGS += $(MPI_CFLAGS)

gait.so: $(CORE_OBJ) $(BIND_OBJ)
	$(CC) -shared -o $@ $^ $(LIBS)

gait: $(CORE_OBJ) $(BIND_OBJ) $(FRONT_SRC:src/%.c=build/%.o)
	$(CC) $(LDFLAGS) -o $@ $^ $(EXE_LIBS)

# gait(3), the Lua functions' page, is written from the help entries that
# ?name shows (scripts/manpage.lua); it is committed, and tests/manpage.lua
# fails when the committed page is not what the entries give.
gait.3: gait scripts/manpage.lua $(wildcard lua/gait/*.lua)
	./gait scripts/manpage.lua > $@.tmp && mv $@.tmp $@

build-san/gait: $(SAN_OBJ) $(FRONT_SRC:src/%.c=build-san/%.o)
	$(SAN_CC) $(SANFLAGS) $(LDFLAGS) -o $@ $^ $(EXE_LIBS)

# gait.so is needed in every mode: tests/repl.lua checks stock lua5.4 too.
test: $(if $(LUA),,$(EXE)) gait.so
	$(TEST_CMD)

# The MuJoCo peer of the benchmark (bench/mujoco_chain.c) is built only when
# MuJoCo's headers are installed (Debian: libmujoco-dev); it is no dependency
# of gait.  Without it the chain comparison prints that the peer is skipped.
MUJOCO_H := $(wildcard /usr/include/mujoco/mujoco.h /usr/local/include/mujoco/mujoco.h)
MUJOCO_CFLAGS = $(eval MUJOCO_CFLAGS := $(shell pkg-config --cflags mujoco 2>/dev/null))$(MUJOCO_CFLAGS)
MUJOCO_LIBS = $(eval MUJOCO_LIBS := $(or $(shell pkg-config --libs mujoco 2>/dev/null),-lmujoco))$(MUJOCO_LIBS)
ifneq ($(MUJOCO_H),)
BENCH_PEER := build/mujoco_chain
BENCH_ARGS := --mujoco build/mujoco_chain
else
BENCH_PEER :=
BENCH_ARGS := --no-mujoco "MuJoCo headers not found: install libmujoco-dev (Debian) to compare"
endif

build/mujoco_chain: bench/mujoco_chain.c | build
	$(CC) $(WARN) $(OPT) $(MUJOCO_CFLAGS) -o $@ $< $(MUJOCO_LIBS)

bench: gait $(BENCH_PEER)
	@if [ -f scripts/bench.lua ]; then ./gait scripts/bench.lua $(BENCH_ARGS); \
	else echo "make bench: scripts/bench.lua comes with the engine issue"; fi

# The paper's experiments; OUT= names the output directory (default out/),
# PAPER_ARGS= passes more options (e.g. --quick, --jobs 1).  The gaits
# other seeds' searches found, kept in animals/seeds/seed_N/, and the
# stored ones (seed 1's, animals/) give each exponent's median and range
# over the seeds (--seeds).
OUT        ?= out
PAPER_ARGS ?=
empty :=
space := $(empty) $(empty)
comma := ,
OTHER_SEEDS := $(sort $(wildcard animals/seeds/seed_*))
PAPER_SEEDS := $(if $(OTHER_SEEDS),animals $(OTHER_SEEDS))
paper: gait
	./gait scripts/paper.lua --out '$(OUT)' $(if $(PAPER_SEEDS),--seeds $(subst $(space),$(comma),$(PAPER_SEEDS))) $(PAPER_ARGS)

# The stability map (scripts/stability_map.lua, doc/stability.md): 6 animals
# x 3 families of limit cycles, figures and table into $(OUT)/map*;
# MAP_ARGS= passes more options (e.g. --points 9, --animals goat).
MAP_ARGS ?=
map: gait
	./gait scripts/stability_map.lua --out '$(OUT)' $(MAP_ARGS)

# Animals from body mass (scripts/allometry.lua, doc/animals.md): ten masses
# 0.05-1000 kg by gait.allometric, both gaits, beside the six; table, CSV and
# Figs. 2 and 3 into $(OUT)/allometry/ (about a minute untuned; a:tune is
# given up to 120 s per gait and 12 min in all, on 2 cores: 8 min in all);
# ALLOMETRY_ARGS= passes more options (e.g. --masses 5, --no-tune).
ALLOMETRY_ARGS ?=
allometry: gait
	./gait scripts/allometry.lua --out '$(OUT)' $(ALLOMETRY_ARGS)

# Does a flexing back give the small animals their gallop stride frequency?
# (scripts/spine.lua, doc/spine.md): chipmunk, dog_small and the goat's
# gallops followed along the back stiffness by gait.family, each point
# judged by gait.acceptance; table, CSV and figure into $(OUT)/spine/;
# SPINE_ARGS= passes more options (e.g. --tune, --animals chipmunk).
SPINE_ARGS ?=
spine: gait
	nice -n 5 ./gait scripts/spine.lua --out '$(OUT)' $(SPINE_ARGS)

# All twelve gaits searched from scratch (gait.starting), timed; the found
# animals go to $(OUT)/search_all/ and, from the run with no SEARCH_ARGS
# (the default seed and options) when all twelve pass, over animals/
# (--install); SEARCH_ARGS= passes options instead (e.g. --seed 2).
SEARCH_ARGS ?=
search-all: gait
	./gait scripts/search_all.lua --out '$(OUT)/search_all' $(if $(SEARCH_ARGS),$(SEARCH_ARGS),--install)

# Are the stored gaits what the recipe writes?  search_all with the default
# seed and options into $(OUT)/verify_gaits/, compared with animals/*.lua
# to 1e-12 on the code class the files record, else 1e-6
# (scripts/verify_gaits.lua); as long as search-all, and not in the tests.
VERIFY_ARGS ?=
verify-gaits: gait
	./gait scripts/verify_gaits.lua --out '$(OUT)/verify_gaits' $(VERIFY_ARGS)

# Fuzzing (fuzz/, tests/fuzz/): libFuzzer harnesses over the model builder,
# animal loading and the separate-state loader alone (sandbox), built with
# clang and ASan/UBSan in build-fuzz/.
# `make fuzz` runs each for FUZZ_TIME seconds from the seed corpus in
# tests/fuzz/seed_* (the sandbox shares seed_animal: both read animal files;
# the grown corpus stays in build-fuzz/corpus_*), after
# replaying the regression inputs tests/fuzz/regress_*; `make fuzz-regress`
# only replays them.  A finding is written to build-fuzz/ (crash-*, leak-*,
# timeout-*) and fails the target.
FUZZ_CC    ?= clang
FUZZ_TIME  ?= 60
FUZZ_SAN   := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
FUZZ_OPTS  ?= -timeout=10 -rss_limit_mb=2048
FUZZ_OBJ   := $(CORE_SRC:src/%.c=build-fuzz/%.o)
FUZZ_BOBJ  := $(BIND_SRC:src/%.c=build-fuzz/%.o)
FUZZ_BIN   := build-fuzz/fuzz_model build-fuzz/fuzz_animal build-fuzz/fuzz_sandbox
FUZZ_HARNESSES := model animal sandbox

build-fuzz:
	mkdir -p $@

build-fuzz/%.o: src/%.c $(HEADERS) | build-fuzz build-san/.deps
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(CPPFLAGS) $(WARN) $(CFLAGS) $(FUZZ_SAN) -fsanitize=fuzzer-no-link -MMD -MP -c $< -o $@

build-fuzz/fuzz_model: fuzz/fuzz_model.c $(FUZZ_OBJ)
	$(FUZZ_CC) $(CPPFLAGS) -Isrc $(WARN) $(CFLAGS) $(FUZZ_SAN) -fsanitize=fuzzer -o $@ $^ $(LIBS)

build-fuzz/fuzz_animal: fuzz/fuzz_animal.c fuzz/fuzz_lua.h $(FUZZ_OBJ) $(FUZZ_BOBJ)
	$(FUZZ_CC) $(CPPFLAGS) -Isrc -DGAIT_SRCDIR='"$(CURDIR)"' $(WARN) $(CFLAGS) $(FUZZ_SAN) -fsanitize=fuzzer \
	    -o $@ $(filter-out %.h,$^) $(LUA_LIBS) $(LIBS)

build-fuzz/fuzz_sandbox: fuzz/fuzz_sandbox.c fuzz/fuzz_lua.h $(FUZZ_OBJ) $(FUZZ_BOBJ)
	$(FUZZ_CC) $(CPPFLAGS) -Isrc -DGAIT_SRCDIR='"$(CURDIR)"' $(WARN) $(CFLAGS) $(FUZZ_SAN) -fsanitize=fuzzer \
	    -o $@ $(filter-out %.h,$^) $(LUA_LIBS) $(LIBS)

fuzz-regress: $(FUZZ_BIN)
	@for h in $(FUZZ_HARNESSES); do \
	    set -- tests/fuzz/regress_$$h/*; [ -e "$$1" ] || continue; \
	    echo "fuzz-regress: $$h: $$# inputs"; \
	    build-fuzz/fuzz_$$h $(FUZZ_OPTS) -artifact_prefix=build-fuzz/ "$$@" >build-fuzz/regress_$$h.log 2>&1 || \
	        { tail -40 build-fuzz/regress_$$h.log; exit 1; }; \
	done

fuzz: $(FUZZ_BIN) fuzz-regress
	@for h in $(FUZZ_HARNESSES); do \
	    mkdir -p build-fuzz/corpus_$$h; \
	    echo "fuzz: $$h for $(FUZZ_TIME) s (log: build-fuzz/fuzz_$$h.log)"; \
	    build-fuzz/fuzz_$$h $(FUZZ_OPTS) -max_total_time=$(FUZZ_TIME) -print_final_stats=1 \
	        $$([ -f fuzz/$$h.dict ] && echo -dict=fuzz/$$h.dict) -max_len=$$([ $$h = model ] && echo 1024 || echo 8192) \
	        -artifact_prefix=build-fuzz/ build-fuzz/corpus_$$h tests/fuzz/seed_$$([ $$h = sandbox ] && echo animal || echo $$h) \
	        >build-fuzz/fuzz_$$h.log 2>&1 || { tail -40 build-fuzz/fuzz_$$h.log; exit 1; }; \
	    grep -E '^stat::(number_of_executed_units|average_exec_per_sec|peak_rss_mb)' build-fuzz/fuzz_$$h.log; \
	    echo "corpus: $$(ls build-fuzz/corpus_$$h | wc -l) inputs"; \
	done

# Every suite under valgrind (memcheck): leaks and memory errors fail it.
# Child processes the suites start (./gait -e ..., lua5.4) are followed too.
# fuzz/valgrind.supp holds suppressions for third-party noise only, each
# with the reason.  MPI ranks (tests/jobs_mpi.lua's mpirun) run natively
# here; doc/sweeps.md gives the command that runs them under memcheck.
VALGRIND ?= valgrind
VG_FLAGS := --error-exitcode=1 --leak-check=full --show-leak-kinds=definite,indirect \
	--errors-for-leak-kinds=definite,indirect --suppressions=fuzz/valgrind.supp \
	--trace-children=yes --trace-children-skip='*/sh,*/bash,*/tmux,*/ls,*/rm,*/mkdir,*/gnuplot*,*/cat,*/sleep,*/kill,*/timeout,*/mpirun' \
	--child-silent-after-fork=yes -q
memcheck: gait gait.so
	$(VALGRIND) $(VG_FLAGS) ./gait tests/run.lua $(TESTS)

# LuaRocks (gait-*.rockspec, build type make): `luarocks make` runs
# `make rock` and `make rock-install` with the tree's directories, so that
# require "gait" finds ROCK_LUADIR/gait/init.lua and it finds
# ROCK_LIBDIR/gait/core.so.  The animals go beside the Lua layer
# (gait.find_animal looks there).
ROCK_LIBDIR ?=
ROCK_LUADIR ?=
ROCK_BINDIR ?=
rock: gait gait.so

rock-install: rock
	@[ -n '$(ROCK_LIBDIR)' ] && [ -n '$(ROCK_LUADIR)' ] || { echo 'rock-install: set ROCK_LIBDIR and ROCK_LUADIR (luarocks make does)'; exit 2; }
	install -D -m 755 gait.so '$(ROCK_LIBDIR)/gait/core.so'
	cd lua && find gait -name '*.lua' -exec install -D -m 644 {} '$(ROCK_LUADIR)/'{} \;
	cd animals && find . -name '*.lua' -exec install -D -m 644 {} '$(ROCK_LUADIR)/gait/animals/'{} \;
	if [ -n '$(ROCK_BINDIR)' ]; then install -D -m 755 gait '$(ROCK_BINDIR)/gait'; fi

BINDIR   = $(DESTDIR)$(PREFIX)/bin
LMODDIR  = $(DESTDIR)$(PREFIX)/lib/lua/5.4
SHAREDIR = $(DESTDIR)$(PREFIX)/share/gait
MANDIR   = $(DESTDIR)$(PREFIX)/share/man/man1
MAN3DIR  = $(DESTDIR)$(PREFIX)/share/man/man3

install: gait gait.so gait.3
	install -d $(BINDIR) $(LMODDIR) $(SHAREDIR)/lua $(SHAREDIR)/animals $(MANDIR) $(MAN3DIR)
	install -m 755 gait $(BINDIR)/gait
	install -m 644 gait.so $(LMODDIR)/gait.so
	cd lua && find . -name '*.lua' -exec install -D -m 644 {} $(SHAREDIR)/lua/{} \;
	cd animals && find . -name '*.lua' -exec install -D -m 644 {} $(SHAREDIR)/animals/{} \;
	install -m 644 gait.1 $(MANDIR)/gait.1
	install -m 644 gait.3 $(MAN3DIR)/gait.3

uninstall:
	rm -f $(BINDIR)/gait $(LMODDIR)/gait.so $(MANDIR)/gait.1 $(MAN3DIR)/gait.3
	rm -rf $(SHAREDIR)

clean:
	rm -rf build build-san build-fuzz gait gait.so

help:
	@echo 'make                 build ./gait (executable) and gait.so (module for lua5.4)'
	@echo 'make map             the stability map: families of limit cycles, out/map_* (a few minutes)'
	@echo 'make test            run every tests/*.lua suite with ./gait (TESTS=tests/x.lua: one)'
	@echo 'make test LUA=lua5.4 the same suites under stock lua5.4 loading ./gait.so'
	@echo 'make test SAN=1      the suites with an ASan/UBSan build (clang, build-san/)'
	@echo 'make test WERROR=1   the suites with warnings as errors (CI)'
	@echo 'make fuzz-regress    replay tests/fuzz/regress_* through the fuzz harnesses (clang)'
	@echo 'make fuzz            run the libFuzzer harnesses FUZZ_TIME=$(FUZZ_TIME) s each (clang)'
	@echo 'make memcheck        run the suites under valgrind (leaks and errors fail)'
	@echo 'make bench           run scripts/bench.lua'
	@echo 'make paper           reproduce the paper (scripts/paper.lua; OUT=dir, default out/)'
	@echo 'make spine           gallops along the back stiffness: does a flexing back lower the stride frequency? out/spine/'
	@echo 'make allometry       animals from body mass at ten sizes, both gaits, table and figures (scripts/allometry.lua)'
	@echo 'make search-all      search all twelve gaits from scratch, timed (scripts/search_all.lua)'
	@echo 'make verify-gaits    rerun the recipe (default seed) and compare with animals/*.lua'
	@echo 'make gait.3          the Lua functions'"'"' man page, from the help entries'
	@echo 'make install         install under PREFIX=$(PREFIX) (DESTDIR= for staging)'
	@echo 'make uninstall       remove what make install installed'
	@echo 'luarocks make        build and install gait into a LuaRocks tree (gait-*.rockspec)'
	@echo 'make clean           remove build products'

-include $(wildcard build/*.d build/*/*.d build-san/*.d build-san/*/*.d build-fuzz/*.d build-fuzz/*/*.d)

FORCE:
.PHONY: all test bench paper map allometry spine search-all verify-gaits install uninstall clean help fuzz fuzz-regress memcheck rock rock-install FORCE
