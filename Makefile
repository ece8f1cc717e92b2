# gait: build, test, benchmark.  `make help` lists the targets.

PKGS     := lua5.4 gsl
CC       ?= cc
OPT      ?= -O2 -ffp-contract=fast
CFLAGS   ?= $(OPT) -g
WARN     := -std=c11 -Wall -Wextra -Wpedantic -Wshadow -Wstrict-prototypes
CPPFLAGS += -D_POSIX_C_SOURCE=200809L $(shell pkg-config --cflags $(PKGS))
LIBS     := $(shell pkg-config --libs $(PKGS)) -lpthread -lm

CORE_SRC := $(filter-out src/main.c src/lgait%.c,$(wildcard src/*.c))
BIND_SRC := $(wildcard src/lgait*.c)
CORE_OBJ := $(CORE_SRC:src/%.c=build/%.o)
BIND_OBJ := $(BIND_SRC:src/%.c=build/%.o)

all: gait.so

build/%.o: src/%.c src/gait.h src/lgait.h | build
	$(CC) $(CPPFLAGS) $(WARN) $(CFLAGS) -fPIC -c $< -o $@

build:
	mkdir -p build

gait.so: $(CORE_OBJ) $(BIND_OBJ)
	$(CC) -shared -o $@ $^ $(shell pkg-config --libs gsl) -lpthread -lm

clean:
	rm -rf build gait gait.so

.PHONY: all clean
