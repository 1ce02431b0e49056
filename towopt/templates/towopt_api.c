/* towopt embedding API (see towopt_api.h): state, checks and retries around towopt's
 * stepper (stepper.c) on the CasADi-generated functions of towopt_model.c. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "towopt_api.h"
#include "towopt_data.h"
#include "towopt_model.h"
#include "towopt_stepper.h"
#include "towopt_work.h"

struct towopt_sim {
  double t, t_carry; /* time [s], summed with Kahan's compensation: after n steps of dt it
                       equals n * dt correctly rounded, as the Python driver's time does */
  double q[TOWOPT_NQ], v[TOWOPT_NQ], a[TOWOPT_NQ], tow[9], residual;
  double stats[6]; /* the stepper's counters (stepper.c) */
  towopt_work m;
  towopt_stepper *stepper;
};

towopt_sim *towopt_alloc(void) {
  static const towopt_work_fn work[] = {towopt_model_params_work, towopt_model_observe_work,
                                        towopt_model_tow_work};
  towopt_sim *s = calloc(1, sizeof(towopt_sim));
  if (!s) return NULL;
  s->stepper = towopt_stepper_new();
  if (!s->stepper || towopt_work_alloc(&s->m, work, 3)) {
    towopt_stepper_free(s->stepper);
    free(s);
    return NULL;
  }
  towopt_init_steady(s);
  return s;
}

void towopt_free(towopt_sim *s) {
  if (!s) return;
  towopt_work_free(&s->m);
  towopt_stepper_free(s->stepper);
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

/* The parameters at time t (a winch's schedule, else the fixed ones). */
static void params_at(towopt_sim *s, double t, double *p) {
  s->m.arg[0] = &t;
  s->m.arg[1] = TOWOPT_P;
  s->m.res[0] = p;
  towopt_model_params(s->m.arg, s->m.res, s->m.iw, s->m.w, 0);
}

/* One attempt from the current state to the tow state `end` at t + dt; on success the state
 * moves there. The step takes the tow state and the parameters averaged over the step as
 * the integrator weighs it (docs/model.md §7.1): x, v and p with alpha_f, a with alpha_m. */
static int attempt(towopt_sim *s, double dt, const double end[9]) {
  double q1[TOWOPT_NQ], v1[TOWOPT_NQ], a1[TOWOPT_NQ], r = 0.0, pitch = 0.0;
  double mid[9], p0[TOWOPT_NP], p1[TOWOPT_NP];
  int i;
  for (i = 0; i < 9; ++i) {
    double w = i < 6 ? TOWOPT_ALPHA_F : TOWOPT_ALPHA_M;
    mid[i] = (1.0 - w) * end[i] + w * s->tow[i];
  }
  params_at(s, s->t, p0);
  params_at(s, s->t + dt, p1);
  for (i = 0; i < TOWOPT_NP; ++i) p1[i] = (1.0 - TOWOPT_ALPHA_F) * p1[i] + TOWOPT_ALPHA_F * p0[i];
  towopt_stepper_block(s->stepper, s->q, s->v, s->a, mid, dt, p1, 0, 1, 1, TOWOPT_TOLERANCE,
                       TOWOPT_ACCEPT_RESIDUAL, TOWOPT_NEGLIGIBLE_STEP, TOWOPT_NEWTON_ITERATIONS,
                       TOWOPT_REFRESH, 1, q1, v1, a1, &r, &pitch, s->stats);
  s->residual = r;
  if (!(r <= TOWOPT_ACCEPT_RESIDUAL) || !finite_state(q1, v1)) return TOWOPT_NOT_CONVERGED;
  if (TOWOPT_PITCH_INDEX >= 0 && fabs(q1[TOWOPT_PITCH_INDEX]) >= TOWOPT_PITCH_LIMIT_RAD)
    return TOWOPT_PITCH_LIMIT;
  memcpy(s->q, q1, sizeof q1);
  memcpy(s->v, v1, sizeof v1);
  memcpy(s->a, a1, sizeof a1);
  memcpy(s->tow, end, sizeof s->tow);
  advance(s, dt);
  return TOWOPT_OK;
}

static int step_halving(towopt_sim *s, double dt, int halvings) {
  double end[9];
  int status;
  towopt_tow_state(s->t + dt, end);
  status = attempt(s, dt, end);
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
  return attempt(s, dt, tow);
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
