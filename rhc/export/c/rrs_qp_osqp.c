/* rrs_qp.h on OSQP's generated workspace (codegen "matrices", embedded mode 2, which adapts rho without
 * allocation): rhc.backends.OSQPBackend.solve, update(q, l, u), warm_start(x) and solve, with the bounds
 * clipped to +-OSQP_INFTY as osqp's Python interface clips them. */
#include "osqp.h"
#include "rrs_constants.h"
#include "rrs_qp.h"
#include "rrs_workspace.h"

/* The step size of the setup, read before the first solve adapts it. */
static double rho0;
static int have_rho0;

static void remember_rho(void)
{
    if (!have_rho0) {
        rho0 = rrs_solver.settings->rho;
        have_rho0 = 1;
    }
}

int rrs_qp_solve(const double *q, const double *lower, const double *upper, const double *warm, double *x,
                 long *status, long *iterations)
{
    double l[RRS_NCON], u[RRS_NCON];
    OSQPInt flag;
    remember_rho();
    for (int i = 0; i < RRS_NCON; i++) {
        l[i] = lower[i] < -OSQP_INFTY ? -OSQP_INFTY : lower[i];
        u[i] = upper[i] > OSQP_INFTY ? OSQP_INFTY : upper[i];
    }
    *iterations = 0;
    flag = osqp_update_data_vec(&rrs_solver, q, l, u);
    if (!flag) flag = osqp_warm_start(&rrs_solver, warm, OSQP_NULL);
    if (!flag) flag = osqp_solve(&rrs_solver);
    if (flag) {
        *status = -(long)flag;
        return RRS_QP_ERROR;
    }
    *status = (long)rrs_solver.info->status_val;
    *iterations = (long)rrs_solver.info->iter;
    for (int i = 0; i < RRS_NVAR; i++) x[i] = rrs_solver.solution->x[i];
    if (*status == OSQP_SOLVED) return RRS_QP_SOLVED;
    /* rhc.backends._OSQP_BUDGET: "solved inaccurate" is reported only when a limit stopped the solve. */
    if (*status == OSQP_SOLVED_INACCURATE || *status == OSQP_MAX_ITER_REACHED || *status == OSQP_TIME_LIMIT_REACHED)
        return RRS_QP_BUDGET;
    return RRS_QP_NOT_SOLVED;
}

void rrs_qp_reset(void)
{
    double x[RRS_NVAR] = {0.0}, y[RRS_NCON] = {0.0};
    remember_rho();
    osqp_update_rho(&rrs_solver, rho0);
    osqp_warm_start(&rrs_solver, x, y);
}
