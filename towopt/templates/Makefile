# Build the generated towopt simulator: plain C, libc and libm only.
# CasADi's generated model code is compiled with its known-harmless warnings silenced; the
# hand-written API and driver are built with -Wall -Wextra -Werror.
CC ?= cc
CFLAGS ?= -O1
WARN = -Wall -Wextra -Werror
MODEL_WARN = -Wall -Werror -Wno-unused-parameter -Wno-unused-variable -Wno-unused-function \
             -Wno-unused-but-set-variable -Wno-maybe-uninitialized

all: towopt_sim libtowopt.a

towopt_model.o: towopt_model.c towopt_model.h
	$(CC) $(CFLAGS) $(MODEL_WARN) -c towopt_model.c -o $@

towopt_api.o: towopt_api.c towopt_api.h towopt_data.h towopt_model.h towopt_work.h towopt_stepper.h
	$(CC) $(CFLAGS) $(WARN) -c towopt_api.c -o $@

stepper.o: stepper.c towopt_stepper.h towopt_stepper_data.h towopt_model.h towopt_work.h
	$(CC) $(CFLAGS) $(WARN) -DTOWOPT_STANDALONE -c stepper.c -o $@

main.o: main.c towopt_api.h towopt_data.h
	$(CC) $(CFLAGS) $(WARN) -c main.c -o $@

libtowopt.a: towopt_model.o towopt_api.o stepper.o
	ar rcs $@ $^

towopt_sim: main.o libtowopt.a
	$(CC) $(CFLAGS) main.o libtowopt.a -lm -o $@

clean:
	rm -f *.o libtowopt.a towopt_sim

.PHONY: all clean
