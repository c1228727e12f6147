/* One QP (16) of the slides [DeDona2004] per call, min 1/2 z'Hz + q'z, lower <= A z <= upper, on the solver's
 * static workspace (rhc.backends: OSQPBackend / DAQPBackend). */
#ifndef RRS_QP_H
#define RRS_QP_H

/* Outcome of a solve, as rhc.backends reports it to the controller. */
#define RRS_QP_SOLVED 1
#define RRS_QP_NOT_SOLVED 0
#define RRS_QP_BUDGET 2 /* stopped by the iteration budget */
#define RRS_QP_ERROR 3  /* the solver reported an error instead of a result */

/* Solve warm-started from `warm` (the primal start); x receives RRS_NVAR values, status the solver's own
 * status code, iterations its count. Returns one of RRS_QP_*. */
int rrs_qp_solve(const double *q, const double *lower, const double *upper, const double *warm, double *x,
                 long *status, long *iterations);

/* The workspace as a fresh setup leaves it (RHCController.reset builds its backend afresh). */
void rrs_qp_reset(void);

#endif
