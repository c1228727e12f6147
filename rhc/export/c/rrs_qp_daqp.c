/* rrs_qp.h on DAQP (its C sources, MIT): rhc.backends.DAQPBackend, i.e. daqp.Model's setup, then per solve
 * update(f=q, bupper=upper, blower=lower) and solve. The first RRS_NVAR rows are simple bounds on z, the rest
 * rows of A. The workspace is allocated at setup (rrs_qp_reset), never during a solve. */
#include <stdlib.h>
#include <string.h>

#include "api.h"
#include "constants.h"
#include "rrs_constants.h"
#include "rrs_qp.h"
#include "types.h"
#include "utils.h"

static DAQPWorkspace work;
static DAQPProblem qp;
static int have_setup;
/* The problem's arrays, which DAQP reads through qp's pointers. */
static double H[RRS_NVAR * RRS_NVAR], A[(RRS_NCON - RRS_NVAR) * RRS_NVAR], f[RRS_NVAR];
static double bupper[RRS_NCON], blower[RRS_NCON], lam[RRS_NCON], sol[RRS_NVAR];
static int sense[RRS_NCON];

/* daqp.Model(): a zeroed workspace with default settings; setup(H, 0, A, upper, lower, 0) with the settings
 * restored afterwards (as daqp.pyx does); then settings = {iter_limit: budget, time_limit: 0}. */
void rrs_qp_reset(void)
{
    DAQPSettings defaults;
    double setup_time = 0.0;
    if (have_setup) {
        free_daqp_workspace(&work);
        free_daqp_ldp(&work);
    }
    memset(&work, 0, sizeof work);
    allocate_daqp_settings(&work);
    defaults = *work.settings;
    memcpy(H, rrs_H, sizeof H);
    memcpy(A, rrs_A_con + RRS_NVAR * RRS_NVAR, sizeof A);
    memset(f, 0, sizeof f);
    memcpy(bupper, rrs_upper, sizeof bupper);
    memcpy(blower, rrs_lower, sizeof blower);
    memset(sense, 0, sizeof sense);
    qp.n = RRS_NVAR;
    qp.m = RRS_NCON;
    qp.ms = RRS_NVAR;
    qp.H = H;
    qp.f = f;
    qp.A = A;
    qp.bupper = bupper;
    qp.blower = blower;
    qp.sense = sense;
    qp.break_points = NULL;
    qp.nh = 0;
    qp.problem_type = 0;
    have_setup = setup_daqp_main(&qp, &work, &setup_time, 0) >= 0;
    if (!have_setup) allocate_daqp_settings(&work);
    *work.settings = defaults;
    work.settings->iter_limit = RRS_ITERATION_BUDGET;
    work.settings->time_limit = 0.0;
}

int rrs_qp_solve(const double *q, const double *lower, const double *upper, const double *warm, double *x,
                 long *status, long *iterations)
{
    DAQPResult res = {sol, lam, 0.0, 0.0, 0, 0, 0, 0.0, 0.0};
    (void)warm; /* DAQP warm-starts from its own working set, as the Python backend does */
    *iterations = 0;
    if (!have_setup) rrs_qp_reset();
    if (!have_setup) {
        *status = 0;
        return RRS_QP_ERROR;
    }
    memcpy(f, q, sizeof f);
    memcpy(bupper, upper, sizeof bupper);
    memcpy(blower, lower, sizeof blower);
    /* The Python backend ignores update's flag: a failed update shows in the solve's exit flag. */
    daqp_update_ldp(DAQP_UPDATE_v | DAQP_UPDATE_d, &work, &qp);
    daqp_solve(&res, &work);
    *status = res.exitflag;
    *iterations = res.iter;
    memcpy(x, sol, sizeof sol);
    if (res.exitflag == DAQP_EXIT_OPTIMAL) return RRS_QP_SOLVED;
    /* rhc.backends._DAQP_BUDGET */
    if (res.exitflag == DAQP_EXIT_ITERLIMIT || res.exitflag == DAQP_EXIT_TIMELIMIT) return RRS_QP_BUDGET;
    return RRS_QP_NOT_SOLVED;
}
