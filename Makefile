# anguilla: make build | test | bench | example | examples | clean
#           | sanitize | valgrind | fuzz | fuzz-smoke (docs/reliability.md)
CC      ?= cc
CFLAGS  ?= -O3 -g
# AVX2 where the processor has it (results are the same bits: ISO C mode
# contracts no FMA and no reduction is reordered)
ARCH    ?= $(shell grep -qw avx2 /proc/cpuinfo 2>/dev/null && echo -mavx2)
LAYERS   = engine chain config io run sweep
override CFLAGS += -std=c11 -Wall -Wextra -fno-math-errno $(ARCH) -D_DEFAULT_SOURCE -Iinclude $(addprefix -Isrc/,$(LAYERS))
LDLIBS   = -lyaml -lgsl -lgslcblas -lnlopt -lm -pthread
BUILD   ?= build

LIB_SRC  = $(wildcard $(addsuffix /*.c,$(addprefix src/,$(LAYERS))))
LIB_OBJ  = $(patsubst src/%.c,$(BUILD)/obj/%.o,$(LIB_SRC))
LIB_HDR  = $(wildcard include/*.h include/anguilla/*.h src/*/*.h)
APP_SRC  = $(wildcard app/*.c)
APP_OBJ  = $(patsubst app/%.c,$(BUILD)/obj/app_%.o,$(APP_SRC))
TESTS    = $(patsubst tests/%.c,$(BUILD)/%,$(wildcard tests/test_*.c))
MPICC   ?= $(shell command -v mpicc 2>/dev/null)
MPI_BIN  = $(if $(MPICC),$(BUILD)/anguilla-mpi)

.PHONY: all build mpi test bench bench-sweep bench-mujoco example examples deps clean sanitize valgrind fuzz fuzz-build fuzz-smoke
all: build
build: $(BUILD)/anguilla $(MPI_BIN)

$(BUILD)/obj/%.o: src/%.c $(LIB_HDR)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -c $< -o $@
$(BUILD)/obj/app_%.o: app/%.c $(LIB_HDR) $(wildcard app/*.h) | $(BUILD)/obj
	$(CC) $(CFLAGS) -c $< -o $@
$(BUILD)/libanguilla.a: $(LIB_OBJ)
	ar rcs $@ $^
$(BUILD)/anguilla: $(APP_OBJ) $(BUILD)/obj/view_assets.o $(BUILD)/libanguilla.a
	$(CC) $(CFLAGS) $(APP_OBJ) $(BUILD)/obj/view_assets.o $(BUILD)/libanguilla.a $(LDLIBS) -o $@
# anguilla view's page: viewer/ and three.js (Debian's libjs-three) as C arrays
THREE_DIR ?= /usr/share/javascript/three
VIEW_ASSETS = view_page_html viewer/page.html view_app_js viewer/view.js \
  view_capture_py viewer/capture.py view_three_js $(THREE_DIR)/build/three.min.js \
  view_orbit_js $(THREE_DIR)/examples/js/controls/OrbitControls.js
$(BUILD)/obj/view_assets.c: viewer/embed.sh $(wildcard viewer/*.html viewer/*.js viewer/*.py \
  $(THREE_DIR)/build/three.min.js $(THREE_DIR)/examples/js/controls/OrbitControls.js) | $(BUILD)/obj
	sh viewer/embed.sh $@ $(VIEW_ASSETS)
$(BUILD)/obj/view_assets.o: $(BUILD)/obj/view_assets.c
	$(CC) -c $< -o $@
$(BUILD)/test_%: tests/test_%.c $(wildcard tests/*.h) $(BUILD)/libanguilla.a
	$(CC) $(CFLAGS) $< $(BUILD)/libanguilla.a $(LDLIBS) -lcmocka -pthread -o $@
$(BUILD)/obj:
	mkdir -p $@

# the MPI variant build/anguilla-mpi (MPI_BIN), only where mpicc is (docs/sweeps.md)
$(BUILD)/obj/mpi/app_%.o: app/%.c $(LIB_HDR) $(wildcard app/*.h)
	@mkdir -p $(dir $@)
	$(MPICC) $(CFLAGS) -DAN_MPI -c $< -o $@
$(BUILD)/anguilla-mpi: $(patsubst app/%.c,$(BUILD)/obj/mpi/app_%.o,$(APP_SRC)) $(BUILD)/obj/view_assets.o $(BUILD)/libanguilla.a
	$(MPICC) $(CFLAGS) $^ $(LDLIBS) -o $@
mpi: $(BUILD)/anguilla-mpi

# every test program; the CLI tests need build/anguilla
test: $(TESTS) $(BUILD)/anguilla $(MPI_BIN)
	@fail=0; for t in $(TESTS); do echo "== $$t"; ANGUILLA=$(BUILD)/anguilla ANGUILLA_MPI=$(MPI_BIN) $$t || fail=1; done; \
	if [ $$fail -ne 0 ]; then echo "make test: some tests FAILED"; exit 1; fi

$(BUILD)/bench: bench/bench.c $(BUILD)/libanguilla.a
	$(CC) $(CFLAGS) $< $(BUILD)/libanguilla.a $(LDLIBS) -o $@
bench: $(BUILD)/bench bench-sweep
	$(BUILD)/bench

# sweep throughput and scheduler cost (docs/performance.md "Sweeps")
$(BUILD)/bench_sweep: bench/bench_sweep.c $(BUILD)/libanguilla.a
	$(CC) $(CFLAGS) $< $(BUILD)/libanguilla.a $(LDLIBS) -o $@
bench-sweep: $(BUILD)/bench_sweep $(MPI_BIN)
	$(BUILD)/bench_sweep $(BUILD)/anguilla-mpi

# side by side with MuJoCo (docs/benchmarks.md): installs libmujoco-dev where
# missing (bench/mujoco/install.sh); the library and its tests never need it
MJ_DIR = $(BUILD)/mujoco
MJ_HDR = bench/mujoco/eel.h bench/mujoco/mjeel.h include/anguilla.h
$(MJ_DIR)/gen: bench/mujoco/gen.c bench/mujoco/eel.c $(MJ_HDR) $(BUILD)/libanguilla.a
	@mkdir -p $(MJ_DIR)
	$(CC) $(CFLAGS) -Ibench/mujoco bench/mujoco/gen.c bench/mujoco/eel.c $(BUILD)/libanguilla.a $(LDLIBS) -o $@
$(MJ_DIR)/compare: bench/mujoco/compare.c bench/mujoco/driver.c bench/mujoco/eel.c $(MJ_HDR) $(BUILD)/libanguilla.a
	@mkdir -p $(MJ_DIR)
	$(CC) $(CFLAGS) -Ibench/mujoco bench/mujoco/compare.c bench/mujoco/driver.c bench/mujoco/eel.c $(BUILD)/libanguilla.a -lmujoco $(LDLIBS) -o $@
bench-mujoco: $(BUILD)/libanguilla.a
	sh bench/mujoco/install.sh
	$(MAKE) --no-print-directory $(MJ_DIR)/gen $(MJ_DIR)/compare
	sh bench/mujoco/run.sh $(MJ_DIR) $(MJ_REPS)
MJ_REPS ?= 5

example: $(BUILD)/anguilla
	$(BUILD)/anguilla run examples/spiral.yaml -o out --plot

# the four paper examples into out/examples/NAME, figures into docs/figures/NAME
# (docs/examples.md)
examples: $(BUILD)/anguilla
	ANGUILLA=$(BUILD)/anguilla sh scripts/examples.sh

# ---- reliability (docs/reliability.md)
# sanitize: the library, the program and every test with ASan and UBSan in
# build-asan, then the whole suite (a sanitizer report exits 86); valgrind: the
# main example under memcheck, no error and no leak; fuzz: each libFuzzer
# harness of tests/fuzz for FUZZ_SECONDS with clang, new inputs kept in
# build-fuzz/corpus; fuzz-smoke: the same for 10 s each.
SAN_FLAGS     = -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all
SAN_ENV       = ASAN_OPTIONS=exitcode=86:detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:exitcode=86
FUZZ_CC      ?= clang
FUZZ_SECONDS ?= 60
FUZZ_BUILD   ?= build-fuzz
ASAN_BUILD   ?= build-asan
FUZZERS       = $(patsubst tests/fuzz/%.c,%,$(wildcard tests/fuzz/fuzz_*.c))
FUZZ_OPTS     = -dict=tests/fuzz/yaml.dict -max_len=4096 -timeout=10 -rss_limit_mb=2048 \
                -close_fd_mask=2 -print_final_stats=1

sanitize:
	$(SAN_ENV) $(MAKE) --no-print-directory BUILD=$(ASAN_BUILD) CFLAGS="$(SAN_FLAGS)" test

valgrind: $(BUILD)/anguilla
	valgrind --error-exitcode=99 --leak-check=full --show-leak-kinds=all \
	  --errors-for-leak-kinds=all $(BUILD)/anguilla run examples/spiral.yaml \
	  -o $(BUILD)/valgrind-out --quiet

$(BUILD)/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz.h $(BUILD)/libanguilla.a
	$(CC) $(CFLAGS) -fsanitize=fuzzer $< $(BUILD)/libanguilla.a $(LDLIBS) -o $@
# (ARCH comes after -Wall: clang does not know the GCC ivdep pragmas)
fuzz-build:
	$(MAKE) --no-print-directory BUILD=$(FUZZ_BUILD) CC=$(FUZZ_CC) \
	  CFLAGS="$(SAN_FLAGS) -fsanitize=fuzzer-no-link" ARCH="$(ARCH) -Wno-unknown-pragmas" \
	  $(addprefix $(FUZZ_BUILD)/,$(FUZZERS))
fuzz: fuzz-build
	@for h in $(FUZZERS); do n=$${h#fuzz_}; mkdir -p $(FUZZ_BUILD)/corpus/$$n; \
	  echo "== $$h: $(FUZZ_SECONDS) s"; \
	  $(FUZZ_BUILD)/$$h $(FUZZ_OPTS) -max_total_time=$(FUZZ_SECONDS) \
	    -artifact_prefix=$(FUZZ_BUILD)/$$n- $(FUZZ_BUILD)/corpus/$$n tests/fuzz/corpus/$$n \
	    || { echo "make fuzz: $$h FAILED (input in $(FUZZ_BUILD)/$$n-*)"; exit 1; }; done
fuzz-smoke:
	$(MAKE) --no-print-directory fuzz FUZZ_SECONDS=10

deps:
	sh scripts/install-deps.sh

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(FUZZ_BUILD)
