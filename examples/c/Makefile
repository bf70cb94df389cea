# Build and run the virtual-wall example against the release static library.
#   make -C examples/c run        # 1 kHz and 10 kHz
ROOT    := ../..
TARGET  ?= $(ROOT)/target
CC      ?= cc
CFLAGS  ?= -O2 -std=c11 -Wall -Wextra -Werror
LIBS    := $(TARGET)/release/libparahaptic.a -lm -lpthread -ldl

wall: wall.c $(ROOT)/include/parahaptic.h lib
	$(CC) $(CFLAGS) -I$(ROOT)/include wall.c $(LIBS) -o $@

lib:
	cargo build -p parahaptic-ffi --release --manifest-path $(ROOT)/Cargo.toml

run: wall
	./wall --rate 1000
	./wall --rate 10000

clean:
	rm -f wall

.PHONY: lib run clean
