/* Work memory for CasADi-generated functions, shared by towopt's hand-written C (the
 * embedding API of `towopt codegen` and the simulator's stepper): argument and result
 * pointer arrays and integer and real work vectors large enough for every function. */
#ifndef TOWOPT_WORK_H
#define TOWOPT_WORK_H
#include <stdlib.h>

typedef int (*towopt_work_fn)(casadi_int *, casadi_int *, casadi_int *, casadi_int *);

typedef struct {
  const casadi_real **arg;
  casadi_real **res;
  casadi_int *iw;
  casadi_real *w;
} towopt_work;

static void towopt_work_free(towopt_work *m) {
  free(m->arg);
  free(m->res);
  free(m->iw);
  free(m->w);
}

/* Allocate for the n functions whose `_work` queries are given; 0 on success. */
static int towopt_work_alloc(towopt_work *m, const towopt_work_fn *work, int n) {
  casadi_int sz[4] = {0, 0, 0, 0};
  for (int i = 0; i < n; ++i) {
    casadi_int got[4];
    work[i](&got[0], &got[1], &got[2], &got[3]);
    for (int k = 0; k < 4; ++k)
      if (got[k] > sz[k]) sz[k] = got[k];
  }
  m->arg = calloc((size_t)sz[0] + 1, sizeof(*m->arg));
  m->res = calloc((size_t)sz[1] + 1, sizeof(*m->res));
  m->iw = calloc((size_t)sz[2] + 1, sizeof(*m->iw));
  m->w = calloc((size_t)sz[3] + 1, sizeof(*m->w));
  if (m->arg && m->res && m->iw && m->w) return 0;
  towopt_work_free(m);
  return 1;
}
#endif
