# The firmware-in-the-loop harness: `make -C firmware/sim` builds firmware/build/sim/loopbook-fil
# (C, on Debian's libsimavr-dev).
ROOT := $(abspath ../..)
BUILD ?= $(ROOT)/firmware/build/sim
CC ?= gcc
CFLAGS ?= -std=c11 -O2 -g -Wall -Wextra -Werror

$(BUILD)/loopbook-fil: fil.c $(ROOT)/firmware/loopbook/config.h
	@mkdir -p $(BUILD)
	$(CC) $(CFLAGS) -o $@ fil.c -lsimavr -lsimavrparts -lutil -lm

.PHONY: clean
clean:
	rm -f $(BUILD)/loopbook-fil
