/* The receding-horizon rudder-roll controller's step in plain C (rhc.export): the same operations, on the same
 * constants (rrs_constants.h, written by rhc.export.codegen), in the same order as RHCController.step and
 * AugmentedKalmanFilter. No allocation; libc and libm only. Sizes are compile-time constants of the exported
 * controller. The QP solver behind rrs_qp_solve (rrs_qp.h) keeps one static workspace per library.
 */
#ifndef RRS_CONTROLLER_H
#define RRS_CONTROLLER_H

#include "rrs_constants.h"

/* Codes returned by rrs_step. */
#define RRS_OK 0
#define RRS_EPSIREF 1 /* psi_ref not finite: refused, as RHCController.step raises ValueError */

/* Kinds of the filter's rejection counters (estimation.augmented_kf.REJECTION_KINDS). */
#define RRS_REJ_NONFINITE 0
#define RRS_REJ_OUT_OF_RANGE 1
#define RRS_REJ_GATED 2
#define RRS_REJ_REINITIALISED 3

typedef struct {
    double x[RRS_NX];
    double P[RRS_NX * RRS_NX];
    double u_pending;
    int has_pending;
    int stationary;
    long rejections[4];
    long skipped_updates;
    long partial_updates;
    int last_rejected[RRS_NY];
    int any_rejected;
    long rejected_run[RRS_NY];
    long since_reset;
    double nu_var[RRS_NY];
} rrs_filter;

typedef struct {
    rrs_filter kf;
    double u_prev;
    double psi_ref;
    double plan[RRS_N];
    double slack[RRS_NSLACK + 1];
    double lower[RRS_NCON];
    double upper[RRS_NCON];
    double q[RRS_NVAR];
    double warm[RRS_NVAR];
    double last_heading_slack;
    long fallback_count;
    long faults[RRS_NFAULTS];
    long steps;
    long last_status;
    long last_iterations;
    int last_used_fallback;
} rrs_controller;

/* The filter (estimation.augmented_kf.AugmentedKalmanFilter). y is RRS_NY values or NULL (no measurement). */
void rrs_filter_reset(rrs_filter *f, const double *x0);
int rrs_filter_update(rrs_filter *f, const double *y);
void rrs_filter_predict(rrs_filter *f, double u);
void rrs_filter_reinitialise(rrs_filter *f, const double *y);
void rrs_filter_state(rrs_filter *f, double *x);

/* The controller (rhc.controller.RHCController). */
void rrs_reset(rrs_controller *c, const double *x0);
/* The hand-over from an open-loop record of n rows (y row-major n x RRS_NY, NaN a dropout; u the n commands):
 * RHCController.warm_start. Returns 0, or -1 (nothing changed) if n < 1 or a command is not finite. */
int rrs_warm_start(rrs_controller *c, const double *y, const double *u, long n);
int rrs_step(rrs_controller *c, const double *y, const double *u_prev, const double *psi_ref, double *u);
void rrs_fault_counts(const rrs_controller *c, long *counts);
double rrs_project(double u, double u_prev);

/* Sizes, for a host that allocates the structures itself. */
long rrs_sizeof_controller(void);
long rrs_sizeof_filter(void);

#endif
