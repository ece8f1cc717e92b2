# gait: build, test, benchmark.  `make help` lists the targets.

PKGS     := lua5.4 gsl
CC       ?= cc
SAN_CC   ?= clang
OPT      ?= -O2 -ffp-contract=fast
CFLAGS   ?= $(OPT) -g
WARN     := -std=c11 -Wall -Wextra -Wpedantic -Wshadow -Wstrict-prototypes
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
CPPFLAGS  += -D_POSIX_C_SOURCE=200809L $(PKG_CFLAGS)
LIBS       = $(GSL_LIBS) -lpthread -lm
EXE_LIBS   = $(LUA_LIBS) $(LIBS) -lreadline

CORE_SRC := $(filter-out src/main.c src/lgait%.c,$(wildcard src/*.c))
BIND_SRC := $(wildcard src/lgait*.c)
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

ifeq ($(LUA),)
TEST_CMD = $(EXE) tests/run.lua $(TESTS)
else
TEST_CMD = LUA_PATH='$(CURDIR)/lua/?.lua;;' LUA_CPATH='$(CURDIR)/?.so;;' $(LUA) tests/run.lua $(TESTS)
endif

all: gait gait.so

# Missing Debian packages are installed (or named) before anything compiles.
build/.deps: mk/deps.sh | build
	sh mk/deps.sh
	@touch $@
build-san/.deps: mk/deps.sh | build-san
	sh mk/deps.sh san
	@touch $@

build/%.o: src/%.c src/gait.h src/lgait.h | build build/.deps
	$(CC) $(CPPFLAGS) $(WARN) $(CFLAGS) -MMD -MP -fPIC -c $< -o $@

build-san/%.o: src/%.c src/gait.h src/lgait.h | build-san build-san/.deps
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

gait.so: $(CORE_OBJ) $(BIND_OBJ)
	$(CC) -shared -o $@ $^ $(LIBS)

gait: $(CORE_OBJ) $(BIND_OBJ) build/main.o
	$(CC) $(LDFLAGS) -o $@ $^ $(EXE_LIBS)

build-san/gait: $(SAN_OBJ) build-san/main.o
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
# PAPER_ARGS= passes more options (e.g. --quick, --jobs 1).
OUT        ?= out
PAPER_ARGS ?=
paper: gait
	./gait scripts/paper.lua --out '$(OUT)' $(PAPER_ARGS)

BINDIR   = $(DESTDIR)$(PREFIX)/bin
LMODDIR  = $(DESTDIR)$(PREFIX)/lib/lua/5.4
SHAREDIR = $(DESTDIR)$(PREFIX)/share/gait
MANDIR   = $(DESTDIR)$(PREFIX)/share/man/man1

install: gait gait.so
	install -d $(BINDIR) $(LMODDIR) $(SHAREDIR)/lua $(SHAREDIR)/animals $(MANDIR)
	install -m 755 gait $(BINDIR)/gait
	install -m 644 gait.so $(LMODDIR)/gait.so
	cd lua && find . -name '*.lua' -exec install -D -m 644 {} $(SHAREDIR)/lua/{} \;
	cd animals && find . -name '*.lua' -exec install -D -m 644 {} $(SHAREDIR)/animals/{} \;
	install -m 644 gait.1 $(MANDIR)/gait.1

uninstall:
	rm -f $(BINDIR)/gait $(LMODDIR)/gait.so $(MANDIR)/gait.1
	rm -rf $(SHAREDIR)

clean:
	rm -rf build build-san gait gait.so

help:
	@echo 'make                 build ./gait (executable) and gait.so (module for lua5.4)'
	@echo 'make test            run every tests/*.lua suite with ./gait (TESTS=tests/x.lua: one)'
	@echo 'make test LUA=lua5.4 the same suites under stock lua5.4 loading ./gait.so'
	@echo 'make test SAN=1      the suites with an ASan/UBSan build (clang, build-san/)'
	@echo 'make bench           run scripts/bench.lua'
	@echo 'make paper           reproduce the paper (scripts/paper.lua; OUT=dir, default out/)'
	@echo 'make install         install under PREFIX=$(PREFIX) (DESTDIR= for staging)'
	@echo 'make uninstall       remove what make install installed'
	@echo 'make clean           remove build products'

-include $(wildcard build/*.d build-san/*.d)

FORCE:
.PHONY: all test bench paper install uninstall clean help FORCE
