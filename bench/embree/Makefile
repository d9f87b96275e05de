# Embree 3 reference harness for benches/trace.rs. Needs Debian's libembree-dev
# (apt-get install -y libembree-dev). `make run` exports the scene from mottle and traces it.
CC ?= cc
CFLAGS ?= -O2 -march=x86-64 -Wall -Wextra
DATA ?= /tmp/mottle-terrain.bin

trace_embree: trace_embree.c
	$(CC) $(CFLAGS) -o $@ $< -lembree3 -lpthread -lm

$(DATA):
	cd ../.. && MOTTLE_TRACE_EXPORT=$(DATA) cargo bench --bench trace

run: trace_embree $(DATA)
	./trace_embree $(DATA) 2 5

clean:
	rm -f trace_embree

.PHONY: run clean
