/* towopt's compiled time stepper (stepper.c, docs/model.md §7.4): steps of the implicit
 * integrator solved by modified Newton with a banded factorization of the Jacobian. */
#ifndef TOWOPT_STEPPER_H
#define TOWOPT_STEPPER_H

typedef struct towopt_stepper towopt_stepper;

towopt_stepper *towopt_stepper_new(void); /* NULL if out of memory */
void towopt_stepper_free(towopt_stepper *s);

/* `chunks` chunks of `every` steps of dt from (q, v, a): step i with the tow point's state
 * tow[9 i ..] (averaged over the step as the integrator weighs it) and the parameters
 * p[p_stride i ..]; each step's Newton from the predictor when `predict`, else from its start
 * acceleration. The state after each chunk in q1, v1, a1 [chunks x nq], each step's
 * residual [N] and pitch [rad]; stats[6] accumulated. Returns the number of steps done: all,
 * or up to the first whose residual is above `accept` or not finite. */
int towopt_stepper_block(towopt_stepper *s, const double *q, const double *v, const double *a,
                         const double *tow, double dt, const double *p, int p_stride,
                         int chunks, int every, double tol, double accept, double negligible,
                         int max_iter, double theta, int predict, double *q1, double *v1,
                         double *a1, double *residual, double *pitch, double *stats);

#endif
