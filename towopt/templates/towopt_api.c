/* towopt embedding API (see towopt_api.h): state, work memory, checks and retries around
 * the CasADi-generated functions of towopt_model.c. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "towopt_api.h"
#include "towopt_data.h"
#include "towopt_model.h"
#include "towopt_work.h"

struct towopt_sim {
  double t, t_carry; /* time [s], summed with Kahan's compensation: after n steps of dt it
                       equals n * dt correctly rounded, as the Python driver's time does */
  double q[TOWOPT_NQ], v[TOWOPT_NQ], a[TOWOPT_NQ], tow[9], residual;
  towopt_work m;
};

towopt_sim *towopt_alloc(void) {
  static const towopt_work_fn work[] = {towopt_model_step_work, towopt_model_step_tow_work,
                                        towopt_model_observe_work, towopt_model_tow_work};
  towopt_sim *s = calloc(1, sizeof(towopt_sim));
  if (!s) return NULL;
  if (towopt_work_alloc(&s->m, work, 4)) {
    free(s);
    return NULL;
  }
  towopt_init_steady(s);
  return s;
}

void towopt_free(towopt_sim *s) {
  if (!s) return;
  towopt_work_free(&s->m);
  free(s);
}

void towopt_init_steady(towopt_sim *s) {
  s->t = s->t_carry = 0.0;
  memcpy(s->q, TOWOPT_Q0, sizeof s->q);
  memcpy(s->v, TOWOPT_V0, sizeof s->v);
  memcpy(s->a, TOWOPT_A0, sizeof s->a);
  towopt_tow_state(0.0, s->tow);
  s->residual = 0.0;
}

void towopt_tow_state(double t, double tow[9]) {
  casadi_real *res[3];
  const casadi_real *arg[1];
  casadi_int iw[TOWOPT_TOW_IW + 1];
  casadi_real w[TOWOPT_TOW_W + 1];
  arg[0] = &t;
  res[0] = tow;
  res[1] = tow + 3;
  res[2] = tow + 6;
  towopt_model_tow(arg, res, iw, w, 0);
}

static int finite_state(const double *q, const double *v) {
  int i;
  for (i = 0; i < TOWOPT_NQ; ++i)
    if (!isfinite(q[i]) || !isfinite(v[i])) return 0;
  return 1;
}

static void advance(towopt_sim *s, double dt) {
  double y = dt - s->t_carry, t = s->t + y;
  s->t_carry = (t - s->t) - y;
  s->t = t;
}

/* One attempt from the current state; on success the state moves to t + dt. */
static int attempt(towopt_sim *s, double dt, const double *time_or_tow, int host) {
  double q1[TOWOPT_NQ], v1[TOWOPT_NQ], a1[TOWOPT_NQ], r = 0.0;
  s->m.arg[0] = s->q;
  s->m.arg[1] = s->v;
  s->m.arg[2] = s->a;
  s->m.arg[3] = time_or_tow;
  s->m.arg[4] = &dt;
  s->m.arg[5] = TOWOPT_P;
  s->m.res[0] = q1;
  s->m.res[1] = v1;
  s->m.res[2] = a1;
  s->m.res[3] = &r;
  if (host)
    towopt_model_step_tow(s->m.arg, s->m.res, s->m.iw, s->m.w, 0);
  else
    towopt_model_step(s->m.arg, s->m.res, s->m.iw, s->m.w, 0);
  s->residual = r;
  if (!(r <= TOWOPT_ACCEPT_RESIDUAL) || !finite_state(q1, v1)) return TOWOPT_NOT_CONVERGED;
  if (TOWOPT_PITCH_INDEX >= 0 && fabs(q1[TOWOPT_PITCH_INDEX]) >= TOWOPT_PITCH_LIMIT_RAD)
    return TOWOPT_PITCH_LIMIT;
  memcpy(s->q, q1, sizeof q1);
  memcpy(s->v, v1, sizeof v1);
  memcpy(s->a, a1, sizeof a1);
  advance(s, dt);
  return TOWOPT_OK;
}

static int step_halving(towopt_sim *s, double dt, int halvings) {
  double t0 = s->t;
  int status = attempt(s, dt, &t0, 0);
  if (status != TOWOPT_NOT_CONVERGED || halvings <= 0) return status;
  status = step_halving(s, dt / 2, halvings - 1);
  if (status != TOWOPT_OK) return status;
  return step_halving(s, dt / 2, halvings - 1);
}

int towopt_step(towopt_sim *s, double dt) {
  double q[TOWOPT_NQ], v[TOWOPT_NQ], a[TOWOPT_NQ], t = s->t, carry = s->t_carry;
  int status;
  memcpy(q, s->q, sizeof q);
  memcpy(v, s->v, sizeof v);
  memcpy(a, s->a, sizeof a);
  status = step_halving(s, dt, TOWOPT_MAX_HALVINGS);
  if (status != TOWOPT_OK) { /* back to the last good state */
    memcpy(s->q, q, sizeof q);
    memcpy(s->v, v, sizeof v);
    memcpy(s->a, a, sizeof a);
    s->t = t;
    s->t_carry = carry;
  }
  towopt_tow_state(s->t, s->tow);
  return status;
}

int towopt_step_with_tow(towopt_sim *s, double dt, const double tow[9]) {
  double mid[10]; /* the averaged tow state, then the step's start time (a winch schedule) */
  int i, status;
  for (i = 0; i < 9; ++i) { /* averaged as the nodes are: x, v with alpha_f, a with alpha_m */
    double w = i < 6 ? TOWOPT_ALPHA_F : TOWOPT_ALPHA_M;
    mid[i] = (1.0 - w) * tow[i] + w * s->tow[i];
  }
  mid[9] = s->t;
  status = attempt(s, dt, mid, 1);
  if (status == TOWOPT_OK) memcpy(s->tow, tow, sizeof s->tow);
  return status;
}

double towopt_time(const towopt_sim *s) { return s->t; }

double towopt_residual(const towopt_sim *s) { return s->residual; }

void towopt_outputs(const towopt_sim *s, double out[TOWOPT_N_OUTPUTS]) {
  s->m.arg[0] = s->q;
  s->m.arg[1] = s->v;
  s->m.arg[2] = s->a;
  s->m.arg[3] = s->tow;
  s->m.arg[4] = TOWOPT_P;
  s->m.arg[5] = &s->t; /* parameters prescribed in time (a winch's length) are taken at t */
  s->m.res[0] = out;
  towopt_model_observe(s->m.arg, s->m.res, s->m.iw, s->m.w, 0);
}
