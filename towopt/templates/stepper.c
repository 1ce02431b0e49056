/* towopt's compiled time stepper (docs/model.md §7.4): fixed steps of the implicit integrator,
 * each solved for the end acceleration a1 by Newton on g(a1, params) = 0, the step equation
 * that CasADi generated above this file (towopt_g: residual; towopt_jg: its Jacobian and
 * residual), which depends on the model's structure only: the tow point's state and the
 * parameters of every step come from the caller, so one library serves every tow path.
 * The Jacobian is banded (each node couples to its neighbours; the body to the last node)
 * but for a border of TOWOPT_BORDER trailing unknowns (a tension winch's length,
 * coupled to every element of the top section): it is factorized as a band with partial
 * pivoting plus a Schur complement on the border. The factorization is kept across
 * iterations and steps (modified Newton) and refreshed when an iteration contracts the
 * residual by less than `theta` (from the better of the last two iterates if the last
 * diverged), or when dt changes; an iteration with a fresh Jacobian that does not reduce
 * the residual backtracks along its direction. With `predict`, Newton starts from
 * a0 + w (a_prev - a0), a_prev the acceleration at the start of the step before, when the
 * stepper took that step with this dt and ended where this one starts (else from a0): the
 * integrator multiplies a stiff mode's acceleration by -rho_inf each step, and
 * w = rho_inf (TOWOPT_STIFF_RATIO) follows it; after the first such step, w is the one that
 * would have predicted the step before best; a step that fails from the prediction is
 * solved again from a0 (docs/model.md §7.4).
 * Convergence is the same test as elsewhere: |R|_inf <= tol, or an update below
 * `negligible`; a step that does not converge in max_iter iterations is reported by its
 * residual, and the caller replays it. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#ifdef TOWOPT_STANDALONE /* `towopt codegen`'s program: the model and its constants in headers */
#include "towopt_model.h"
#include "towopt_stepper.h"
#include "towopt_stepper_data.h"
#include "towopt_work.h"
#endif
#ifndef CASADI_SYMBOL_EXPORT
#define CASADI_SYMBOL_EXPORT
#endif

#define NB (TOWOPT_NQ - TOWOPT_BORDER)
#define KV (TOWOPT_KL + TOWOPT_KU)
#define LDAB (2 * TOWOPT_KL + TOWOPT_KU + 1)
#define NPARAMS (3 * TOWOPT_NQ + 10 + TOWOPT_NP) /* q0, v0, a0, tow [9], dt, p */
#define LINE_SEARCH 12 /* halvings of a Newton step at most */
#define AB(i, j) ab[KV + (i) - (j) + (j) * LDAB] /* A(i, j) of the band (LAPACK's layout) */

typedef struct towopt_stepper towopt_stepper;

struct towopt_stepper {
  double mat[LDAB * NB + 2 * NB * TOWOPT_BORDER + TOWOPT_BORDER * TOWOPT_BORDER + 1];
  double y[NB * TOWOPT_BORDER + 1];          /* A^-1 B, by column */
  double s[TOWOPT_BORDER * TOWOPT_BORDER + 1]; /* D - C A^-1 B, LU-factorized */
  int ipiv[NB + 1], spiv[TOWOPT_BORDER + 1];
  int factored;  /* a factorization is held ... */
  double dt; /* ... for this step */
  double params[NPARAMS], a1[TOWOPT_NQ], last[TOWOPT_NQ], best[TOWOPT_NQ], dir[TOWOPT_NQ], r[TOWOPT_NQ], jac[TOWOPT_JAC_NNZ + 1];
  double before[TOWOPT_NQ]; /* the acceleration at the start of the last step ... */
  double end[3 * TOWOPT_NQ]; /* ... that ended in this state (q, v, a) */
  int history;   /* `before` and `end` hold a step of this dt */
  double weight; /* the predictor's, for the next step */
  towopt_work m;
  double stats[6]; /* iterations, Jacobians, residuals, s in Jacobians, in residuals, in LU */
};

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

CASADI_SYMBOL_EXPORT void towopt_stepper_free(towopt_stepper *s) {
  if (!s) return;
  towopt_work_free(&s->m);
  free(s);
}

CASADI_SYMBOL_EXPORT towopt_stepper *towopt_stepper_new(void) {
  static const towopt_work_fn work[] = {towopt_g_work, towopt_jg_work};
  towopt_stepper *s = calloc(1, sizeof(towopt_stepper));
  if (!s) return NULL;
  if (towopt_work_alloc(&s->m, work, 2)) {
    free(s);
    return NULL;
  }
  return s;
}

/* LU with partial pivoting of the n x n band (kl below, ku above the diagonal; the kl rows
 * above are fill-in room, zero on entry), as LAPACK's dgbtf2. Returns 0, or j + 1 when the
 * pivot of column j is zero. */
static int band_factor(double *ab, int *ipiv) {
  int ju = 0;
  for (int j = 0; j < NB; ++j) {
    int km = TOWOPT_KL < NB - 1 - j ? TOWOPT_KL : NB - 1 - j, jp = 0;
    double *col = &AB(j, j), big = fabs(col[0]);
    for (int i = 1; i <= km; ++i)
      if (fabs(col[i]) > big) big = fabs(col[i]), jp = i;
    ipiv[j] = j + jp;
    if (!(big > 0.0)) return j + 1; /* zero or NaN */
    int last = j + TOWOPT_KU + jp < NB - 1 ? j + TOWOPT_KU + jp : NB - 1;
    if (last > ju) ju = last;
    if (jp)
      for (int c = j; c <= ju; ++c) {
        double t = AB(j, c);
        AB(j, c) = AB(j + jp, c);
        AB(j + jp, c) = t;
      }
    for (int i = 1; i <= km; ++i) col[i] /= col[0];
    for (int c = j + 1; c <= ju; ++c) {
      double u = AB(j, c);
      if (u != 0.0)
        for (int i = 1; i <= km; ++i) AB(j + i, c) -= col[i] * u;
    }
  }
  return 0;
}

static void band_solve(const double *ab, const int *ipiv, double *b) {
  for (int j = 0; j < NB; ++j) {
    int km = TOWOPT_KL < NB - 1 - j ? TOWOPT_KL : NB - 1 - j;
    if (ipiv[j] != j) {
      double t = b[j];
      b[j] = b[ipiv[j]];
      b[ipiv[j]] = t;
    }
    for (int i = 1; i <= km; ++i) b[j + i] -= AB(j + i, j) * b[j];
  }
  for (int j = NB - 1; j >= 0; --j) {
    b[j] /= AB(j, j);
    int top = j - KV > 0 ? j - KV : 0;
    for (int i = top; i < j; ++i) b[i] -= AB(i, j) * b[j];
  }
}

/* The border's blocks in mat after the band: B (NB x m, by column), C (m x NB, by row),
 * D (m x m, by row). */
#define BORDER_B (s->mat + LDAB * NB)
#define BORDER_C (BORDER_B + NB * TOWOPT_BORDER)
#define BORDER_D (BORDER_C + TOWOPT_BORDER * NB)

static int factor(towopt_stepper *s) {
  memset(s->mat, 0, sizeof s->mat);
  for (int k = 0; k < TOWOPT_JAC_NNZ; ++k) s->mat[TOWOPT_JAC_PLACE[k]] += s->jac[k];
  if (band_factor(s->mat, s->ipiv)) return 1;
  for (int c = 0; c < TOWOPT_BORDER; ++c) { /* Y = A^-1 B, S = D - C Y */
    memcpy(s->y + c * NB, BORDER_B + c * NB, NB * sizeof(double));
    band_solve(s->mat, s->ipiv, s->y + c * NB);
    for (int r = 0; r < TOWOPT_BORDER; ++r) {
      double sum = BORDER_D[r * TOWOPT_BORDER + c];
      for (int j = 0; j < NB; ++j) sum -= BORDER_C[r * NB + j] * s->y[c * NB + j];
      s->s[r * TOWOPT_BORDER + c] = sum;
    }
  }
  for (int j = 0; j < TOWOPT_BORDER; ++j) { /* dense LU of S, partial pivoting */
    int p = j;
    for (int i = j + 1; i < TOWOPT_BORDER; ++i)
      if (fabs(s->s[i * TOWOPT_BORDER + j]) > fabs(s->s[p * TOWOPT_BORDER + j])) p = i;
    s->spiv[j] = p; /* swapped from column j on: solve() applies the swaps as it goes */
    for (int c = j; c < TOWOPT_BORDER; ++c) {
      double t = s->s[j * TOWOPT_BORDER + c];
      s->s[j * TOWOPT_BORDER + c] = s->s[p * TOWOPT_BORDER + c];
      s->s[p * TOWOPT_BORDER + c] = t;
    }
    double pivot = s->s[j * TOWOPT_BORDER + j];
    if (!(fabs(pivot) > 0.0)) return 1;
    for (int i = j + 1; i < TOWOPT_BORDER; ++i) {
      double l = s->s[i * TOWOPT_BORDER + j] /= pivot;
      for (int c = j + 1; c < TOWOPT_BORDER; ++c)
        s->s[i * TOWOPT_BORDER + c] -= l * s->s[j * TOWOPT_BORDER + c];
    }
  }
  return 0;
}

static void solve(towopt_stepper *s, double *x) { /* x <- J^-1 x */
  double *x2 = x + NB;
  band_solve(s->mat, s->ipiv, x);
  for (int r = 0; r < TOWOPT_BORDER; ++r)
    for (int j = 0; j < NB; ++j) x2[r] -= BORDER_C[r * NB + j] * x[j];
  for (int j = 0; j < TOWOPT_BORDER; ++j) { /* S x2 = rhs */
    double t = x2[j];
    x2[j] = x2[s->spiv[j]];
    x2[s->spiv[j]] = t;
    for (int i = j + 1; i < TOWOPT_BORDER; ++i) x2[i] -= s->s[i * TOWOPT_BORDER + j] * x2[j];
  }
  for (int j = TOWOPT_BORDER - 1; j >= 0; --j) {
    for (int c = j + 1; c < TOWOPT_BORDER; ++c) x2[j] -= s->s[j * TOWOPT_BORDER + c] * x2[c];
    x2[j] /= s->s[j * TOWOPT_BORDER + j];
  }
  for (int c = 0; c < TOWOPT_BORDER; ++c)
    for (int j = 0; j < NB; ++j) x[j] -= s->y[c * NB + j] * x2[c];
}

static double norm_inf(const double *x, int n) {
  double m = 0.0;
  for (int i = 0; i < n; ++i) {
    if (!(fabs(x[i]) <= m)) m = fabs(x[i]); /* NaN propagates */
    if (isnan(m)) return m;
  }
  return m;
}

/* R at s->a1 into s->r; with the Jacobian (and its factorization) when `jacobian`. */
static double evaluate(towopt_stepper *s, int jacobian) {
  double t0 = now();
  s->m.arg[0] = s->a1;
  s->m.arg[1] = s->params;
  if (jacobian) {
    s->m.res[0] = s->jac;
    s->m.res[1] = s->r;
    towopt_jg(s->m.arg, s->m.res, s->m.iw, s->m.w, 0);
    double t1 = now();
    s->stats[1] += 1, s->stats[3] += t1 - t0;
    s->factored = !factor(s);
    s->stats[5] += now() - t1;
  } else {
    s->m.res[0] = s->r;
    towopt_g(s->m.arg, s->m.res, s->m.iw, s->m.w, 0);
    s->stats[2] += 1, s->stats[4] += now() - t0;
  }
  return norm_inf(s->r, TOWOPT_NQ);
}

/* One step from params = (q0, v0, a0, tow, dt, p) for a1 (from a0); returns |R|_inf at the
 * best iterate, left in s->a1. An iteration with a fresh Jacobian that does not reduce |R|
 * backtracks along its direction (halving, as CasADi's Newton's line search); the step
 * stops converged, on a negligible update, or when even that makes no progress (within
 * `accept`: the round-off floor; above it: the step failed, and says so by its residual). */
static double newton(towopt_stepper *s, double tol, double accept, double negligible,
                     int max_iter, double theta) {
  int fresh = !s->factored;
  double norm = evaluate(s, fresh), previous = INFINITY;
  double best = isnan(norm) ? INFINITY : norm; /* a NaN start is no iterate to return */
  memcpy(s->best, s->a1, sizeof s->a1);
  for (int it = 0; it < max_iter && !(norm <= tol); ++it) {
    if (!fresh && !(norm <= theta * previous)) { /* slow or diverging: refresh */
      if (it > 0 && !(norm <= previous)) memcpy(s->a1, s->last, sizeof s->a1); /* the better */
      norm = evaluate(s, 1), fresh = 1;
      if (norm <= tol) break;
    }
    if (!s->factored) break; /* a singular Jacobian: the residual says the step failed */
    memcpy(s->last, s->a1, sizeof s->a1);
    solve(s, s->r);
    memcpy(s->dir, s->r, sizeof s->dir);
    s->stats[0] += 1;
    double step = norm_inf(s->dir, TOWOPT_NQ), alpha = 1.0;
    if (isnan(step)) break; /* a NaN in the factorization: the step failed */
    previous = norm;
    for (int k = 0;; ++k) {
      for (int i = 0; i < TOWOPT_NQ; ++i) s->a1[i] = s->last[i] - alpha * s->dir[i];
      norm = evaluate(s, 0);
      if (norm < best) best = norm, memcpy(s->best, s->a1, sizeof s->a1);
      if (!fresh || norm < previous || norm <= accept || k == LINE_SEARCH) break;
      alpha *= 0.5;
    }
    if (fresh && !(norm < previous)) break; /* no progress along Newton's direction */
    if (alpha * step < negligible) break;
    fresh = 0;
  }
  if (!(norm <= best)) memcpy(s->a1, s->best, sizeof s->a1), norm = best;
  return norm;
}

/* The w in [0, 1] that would have predicted a1 best from a0 and the acceleration before
 * it, a_prev: least squares of a1 - a0 - w (a_prev - a0). */
static double fitted_weight(const double *a1, const double *a0, const double *a_prev) {
  double num = 0.0, den = 0.0;
  for (int i = 0; i < TOWOPT_NQ; ++i) {
    double d = a_prev[i] - a0[i];
    num += (a1[i] - a0[i]) * d, den += d * d;
  }
  double w = den > 0.0 ? num / den : 0.0;
  return w < 0.0 || isnan(w) ? 0.0 : w > 1.0 ? 1.0 : w;
}

/* `steps` fixed steps of dt from (q, v, a): step i with the tow point's state tow[9 i ..]
 * (x, v, a, averaged over the step as the integrator weighs it) and the parameters
 * p[p_stride i ..] (p_stride 0: the same for every step). The state after them in
 * (q1, v1, a1), and after each step its residual [N] and the body's pitch [rad] (0 without
 * one); stats [6] accumulated. Returns the number of steps done: all, or up to the first
 * whose residual is above `accept` or not finite. */
CASADI_SYMBOL_EXPORT int towopt_stepper_chunk(towopt_stepper *s, const double *q,
                                              const double *v, const double *a,
                                              const double *tow, double dt, const double *p,
                                              int p_stride, int steps, double tol,
                                              double accept, double negligible, int max_iter,
                                              double theta, int predict, double *q1,
                                              double *v1, double *a1, double *residual,
                                              double *pitch, double *stats) {
  double *Q = s->params, *V = Q + TOWOPT_NQ, *A = V + TOWOPT_NQ, *T = A + TOWOPT_NQ;
  if (s->dt != dt) s->factored = 0, s->history = 0;
  s->dt = dt;
  if (s->history && (memcmp(s->end, q, TOWOPT_NQ * sizeof(double)) ||
                     memcmp(s->end + TOWOPT_NQ, v, TOWOPT_NQ * sizeof(double)) ||
                     memcmp(s->end + 2 * TOWOPT_NQ, a, TOWOPT_NQ * sizeof(double))))
    s->history = 0; /* not where the last step ended */
  memcpy(Q, q, TOWOPT_NQ * sizeof(double));
  memcpy(V, v, TOWOPT_NQ * sizeof(double));
  memcpy(A, a, TOWOPT_NQ * sizeof(double));
  T[9] = dt;
  memset(s->stats, 0, sizeof s->stats);
  int done = 0;
  for (; done < steps; ++done) {
    memcpy(T, tow + 9 * done, 9 * sizeof(double));
    memcpy(T + 10, p + p_stride * done, TOWOPT_NP * sizeof(double));
    const int predicted = predict && s->history;
    for (int i = 0; i < TOWOPT_NQ; ++i) /* Newton's start */
      s->a1[i] = predicted ? A[i] + s->weight * (s->before[i] - A[i]) : A[i];
    double norm = newton(s, tol, accept, negligible, max_iter, theta);
    if (predicted && !(norm <= accept)) { /* failed from the prediction: again from a0 */
      memcpy(s->a1, A, TOWOPT_NQ * sizeof(double));
      norm = newton(s, tol, accept, negligible, max_iter, theta);
    }
    s->weight = predicted ? fitted_weight(s->a1, A, s->before) : TOWOPT_STIFF_RATIO;
    memcpy(s->before, A, TOWOPT_NQ * sizeof(double));
    s->history = 1;
    for (int i = 0; i < TOWOPT_NQ; ++i) { /* the Newmark update, in place */
      double a0 = A[i], an = s->a1[i];
      Q[i] += dt * V[i] + dt * dt * ((0.5 - TOWOPT_BETA) * a0 + TOWOPT_BETA * an);
      V[i] += dt * ((1.0 - TOWOPT_GAMMA) * a0 + TOWOPT_GAMMA * an);
      A[i] = an;
    }
    residual[done] = norm;
#if TOWOPT_PITCH_INDEX >= 0
    pitch[done] = Q[TOWOPT_PITCH_INDEX];
#else
    pitch[done] = 0.0;
#endif
    if (!(norm <= accept)) {
      s->factored = 0, s->history = 0;
      ++done;
      break;
    }
  }
  memcpy(q1, Q, TOWOPT_NQ * sizeof(double));
  memcpy(v1, V, TOWOPT_NQ * sizeof(double));
  memcpy(a1, A, TOWOPT_NQ * sizeof(double));
  memcpy(s->end, Q, 3 * TOWOPT_NQ * sizeof(double)); /* params: q, v, a in a row */
  for (int k = 0; k < 6; ++k) stats[k] += s->stats[k];
  return done;
}

/* x <- J^-1 x for the Jacobian nonzeros `jac` (CasADi's order): the linear algebra alone, for
 * tests. Returns 0, or 1 when the factorization met a zero pivot. */
CASADI_SYMBOL_EXPORT int towopt_stepper_solve(towopt_stepper *s, const double *jac, double *x) {
  memcpy(s->jac, jac, TOWOPT_JAC_NNZ * sizeof(double));
  s->factored = 0;
  if (factor(s)) return 1;
  solve(s, x);
  return 0;
}

/* `chunks` chunks of `every` steps (as towopt_stepper_chunk, tow and p for all of them): the
 * state after each chunk in q1, v1, a1 [chunks x NQ]. Stops after the first chunk with a
 * failed step; returns the number of steps done. */
CASADI_SYMBOL_EXPORT int towopt_stepper_block(towopt_stepper *s, const double *q,
                                              const double *v, const double *a,
                                              const double *tow, double dt, const double *p,
                                              int p_stride, int chunks, int every, double tol,
                                              double accept, double negligible, int max_iter,
                                              double theta, int predict, double *q1,
                                              double *v1, double *a1, double *residual,
                                              double *pitch, double *stats) {
  int done = 0;
  if (every <= 0) return 0;
  for (int c = 0; c < chunks; ++c) {
    const int n = TOWOPT_NQ * c;
    const double *q0 = c ? q1 + n - TOWOPT_NQ : q, *v0 = c ? v1 + n - TOWOPT_NQ : v,
                 *a0 = c ? a1 + n - TOWOPT_NQ : a;
    int steps = towopt_stepper_chunk(s, q0, v0, a0, tow + 9 * done, dt, p + p_stride * done,
                                     p_stride, every, tol, accept, negligible, max_iter, theta,
                                     predict, q1 + n, v1 + n, a1 + n, residual + done, pitch + done, stats);
    done += steps;
    if (steps < every || !(residual[done - 1] <= accept)) break;
  }
  return done;
}
