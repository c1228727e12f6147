/* The controller's step in C: estimation/augmented_kf.py and rhc/controller.py, operation for operation.
 * Each function names the Python method it mirrors; keep them in step with it. Matrices are row-major. */
#include <math.h>
#include <string.h>

#include "rrs_controller.h"
#include "rrs_qp.h"

#define NX RRS_NX
#define NY RRS_NY
#define N RRS_N
/* math.pi; M_PI is not ISO C. */
#define PI 3.141592653589793

/* ---- The filter: AugmentedKalmanFilter ------------------------------------------------------------------- */

/* _check_stationary: P within 1e-9 (relative) of the stationary prior. */
static void check_stationary(rrs_filter *f)
{
    double scale = 0.0, dev = 0.0;
    for (int i = 0; i < NX * NX; i++) {
        double a = fabs(rrs_P_ss[i]), d = fabs(f->P[i] - rrs_P_ss[i]);
        if (a > scale) scale = a;
        if (d > dev || isnan(d)) dev = d;
    }
    f->stationary = dev <= 1e-9 * scale;
}

/* clear_counters(): the rejection, skipped and partial counts from zero, the estimate and screening kept. */
static void filter_clear_counters(rrs_filter *f)
{
    for (int k = 0; k < 4; k++) f->rejections[k] = 0;
    f->skipped_updates = f->partial_updates = 0;
}

/* reset(x0, P0); P0 NULL is the stationary prior. */
static void filter_reset(rrs_filter *f, const double *x0, const double *P0)
{
    for (int i = 0; i < NX; i++) f->x[i] = x0 ? x0[i] : 0.0;
    f->has_pending = 0;
    f->u_pending = 0.0;
    memcpy(f->P, P0 ? P0 : rrs_P_ss, sizeof f->P);
    check_stationary(f);
    /* innovation_covariance = C P0 C' + R; the running variances start at its diagonal. */
    for (int i = 0; i < NY; i++) {
        double s = 0.0;
        for (int k = 0; k < NX; k++) {
            double t = 0.0;
            for (int j = 0; j < NX; j++) t += rrs_C[i * NX + j] * f->P[j * NX + k];
            s += t * rrs_C[i * NX + k];
        }
        f->nu_var[i] = s + rrs_R[i * NY + i];
    }
    filter_clear_counters(f);
    for (int i = 0; i < NY; i++) {
        f->last_rejected[i] = 0;
        f->rejected_run[i] = 0;
    }
    f->any_rejected = 0;
    f->since_reset = 0;
}

void rrs_filter_reset(rrs_filter *f, const double *x0) { filter_reset(f, x0, NULL); }

/* reinitialise(y): restart from initial_state(y) (non-finite entries read as 0) with an inflated, symmetrised
 * covariance (reset passes P0 through _covariance, which returns (M + M')/2); the counters carry over. */
void rrs_filter_reinitialise(rrs_filter *f, const double *y)
{
    long rej[4], skipped = f->skipped_updates, partial = f->partial_updates;
    double x0[NX], P0[NX * NX], yy[NY];
    int finite = 1;
    memcpy(rej, f->rejections, sizeof rej);
    for (int i = 0; i < NX; i++) x0[i] = 0.0;
    if (y) {
        for (int j = 0; j < NY; j++) yy[j] = isfinite(y[j]) ? y[j] : 0.0;
        for (int i = 0; i < NX; i++) {
            double s = 0.0;
            for (int j = 0; j < NY; j++) s += rrs_initial_state[i * NY + j] * yy[j];
            x0[i] = s;
            if (!isfinite(s)) finite = 0;
        }
        if (!finite)
            for (int i = 0; i < NX; i++) x0[i] = 0.0;
    }
    for (int i = 0; i < NX; i++)
        for (int j = 0; j < NX; j++)
            P0[i * NX + j] = 0.5 * (RRS_REINIT_INFLATION * rrs_P_ss[i * NX + j]
                                    + RRS_REINIT_INFLATION * rrs_P_ss[j * NX + i]);
    filter_reset(f, x0, P0);
    memcpy(f->rejections, rej, sizeof rej);
    f->skipped_updates = skipped;
    f->partial_updates = partial;
    f->rejections[RRS_REJ_REINITIALISED] += 1;
}

/* _materialise: apply a deferred stationary prediction x = [A, B] [x; u]. */
static void materialise(rrs_filter *f)
{
    double w[NX + 1], x[NX], ss = 0.0;
    if (!f->has_pending) return;
    f->has_pending = 0;
    memcpy(w, f->x, sizeof f->x);
    w[NX] = f->u_pending;
    for (int i = 0; i < NX; i++) {
        double s = 0.0;
        for (int j = 0; j <= NX; j++) s += rrs_AB[i * (NX + 1) + j] * w[j];
        x[i] = s;
    }
    memcpy(f->x, x, sizeof x);
    for (int i = 0; i < NX; i++) ss += x[i] * x[i];
    if (!isfinite(ss)) rrs_filter_reinitialise(f, NULL);
}

/* _guard(y) */
static void guard(rrs_filter *f, const double *y)
{
    for (int i = 0; i < NX; i++)
        if (!isfinite(f->x[i])) {
            rrs_filter_reinitialise(f, y);
            return;
        }
    for (int i = 0; i < NX * NX; i++)
        if (!isfinite(f->P[i])) {
            rrs_filter_reinitialise(f, y);
            return;
        }
}

void rrs_filter_state(rrs_filter *f, double *x)
{
    materialise(f);
    memcpy(x, f->x, sizeof f->x);
}

/* predict(u), slides eq. (17): deferred while stationary, else filterpy's x = A x + B u, P = A P A' + Q. */
void rrs_filter_predict(rrs_filter *f, double u)
{
    double x[NX], T[NX * NX];
    materialise(f);
    if (f->stationary) {
        f->u_pending = u;
        f->has_pending = 1;
        memcpy(f->P, rrs_P_ss, sizeof f->P);
        return;
    }
    for (int i = 0; i < NX; i++) {
        double s = 0.0;
        for (int j = 0; j < NX; j++) s += rrs_A[i * NX + j] * f->x[j];
        x[i] = s + rrs_B[i] * u;
    }
    memcpy(f->x, x, sizeof x);
    for (int i = 0; i < NX; i++)
        for (int k = 0; k < NX; k++) {
            double s = 0.0;
            for (int j = 0; j < NX; j++) s += rrs_A[i * NX + j] * f->P[j * NX + k];
            T[i * NX + k] = s;
        }
    for (int i = 0; i < NX; i++)
        for (int k = 0; k < NX; k++) {
            double s = 0.0;
            for (int j = 0; j < NX; j++) s += T[i * NX + j] * rrs_A[k * NX + j];
            f->P[i * NX + k] = s + rrs_Q[i * NX + k];
        }
    check_stationary(f);
    guard(f, NULL);
}

/* _screen(y, count): the usable channels (finite, in range, inside the gate); updates the running innovation
 * variances and the gate's counter, and (count != 0) the non-finite and out-of-range counters. */
static void screen(rrs_filter *f, const double *y, int *ok, int count)
{
    int any = 0;
    for (int i = 0; i < NY; i++) {
        int finite = isfinite(y[i]);
        ok[i] = finite && fabs(y[i]) <= rrs_limits[i];
        if (count && !finite) f->rejections[RRS_REJ_NONFINITE] += 1;
        else if (count && !ok[i]) f->rejections[RRS_REJ_OUT_OF_RANGE] += 1;
        any |= ok[i];
    }
    f->since_reset += 1;
    if (any && isfinite(RRS_GATE)) {
        double nu2[NY], S[NY];
        for (int i = 0; i < NY; i++) {
            double cx = 0.0;
            for (int j = 0; j < NX; j++) cx += rrs_C[i * NX + j] * f->x[j];
            double e = (ok[i] ? y[i] : 0.0) - cx;
            nu2[i] = e * e;
            if (f->stationary) {
                S[i] = rrs_S_ss_diag[i];
            } else {
                double s = 0.0;
                for (int k = 0; k < NX; k++) {
                    double t = 0.0;
                    for (int j = 0; j < NX; j++) t += rrs_C[i * NX + j] * f->P[j * NX + k];
                    s += t * rrs_C[i * NX + k];
                }
                S[i] = s + rrs_R[i * NY + i];
            }
        }
        if (f->since_reset > RRS_REINIT_AFTER) {
            int gated[NY], any_gated = 0;
            for (int i = 0; i < NY; i++) {
                double yard = S[i] > f->nu_var[i] ? S[i] : f->nu_var[i];
                gated[i] = ok[i] && nu2[i] > RRS_GATE * yard;
                any_gated |= gated[i];
            }
            for (int i = 0; i < NY; i++) {
                if (any_gated && RRS_FRAME_GATING) gated[i] = ok[i];
                if (gated[i]) {
                    f->rejections[RRS_REJ_GATED] += 1;
                    ok[i] = 0;
                }
            }
        }
        double a = 1.0 / (double)f->since_reset, m = 1.0 / (double)RRS_INNOVATION_MEMORY;
        double alpha = m > a ? m : a;
        for (int i = 0; i < NY; i++)
            if (ok[i]) f->nu_var[i] = f->nu_var[i] + alpha * (nu2[i] - f->nu_var[i]);
    }
    f->any_rejected = 0;
    for (int i = 0; i < NY; i++) {
        f->last_rejected[i] = !ok[i];
        f->any_rejected |= !ok[i];
        f->rejected_run[i] = ok[i] ? 0 : f->rejected_run[i] + 1;
    }
}

/* _persistent(y): re-initialise from the usable channels when one has been rejected reinit_after times. */
static int persistent(rrs_filter *f, const double *y)
{
    long run = 0;
    double usable[NY];
    int any = 0;
    for (int i = 0; i < NY; i++)
        if (f->rejected_run[i] > run) run = f->rejected_run[i];
    if (run < RRS_REINIT_AFTER || !y) return 0;
    for (int i = 0; i < NY; i++) {
        int use = isfinite(y[i]) && fabs(y[i]) <= rrs_limits[i];
        usable[i] = use ? y[i] : NAN;
        any |= use;
    }
    if (!any) return 0;
    rrs_filter_reinitialise(f, usable);
    return 1;
}

/* Inverse of the k x k matrix S by LU with partial pivoting (numpy.linalg.inv); 0 if a pivot is zero. */
static int invert(int k, const double *S, double *out)
{
    double a[NY * NY];
    int piv[NY];
    memcpy(a, S, sizeof(double) * k * k);
    for (int i = 0; i < k; i++) piv[i] = i;
    for (int c = 0; c < k; c++) {
        int r = c;
        for (int i = c + 1; i < k; i++)
            if (fabs(a[i * k + c]) > fabs(a[r * k + c])) r = i;
        if (a[r * k + c] == 0.0) return 0;
        if (r != c) {
            for (int j = 0; j < k; j++) {
                double t = a[c * k + j];
                a[c * k + j] = a[r * k + j];
                a[r * k + j] = t;
            }
            int t = piv[c];
            piv[c] = piv[r];
            piv[r] = t;
        }
        for (int i = c + 1; i < k; i++) {
            a[i * k + c] /= a[c * k + c];
            for (int j = c + 1; j < k; j++) a[i * k + j] -= a[i * k + c] * a[c * k + j];
        }
    }
    for (int col = 0; col < k; col++) {
        double z[NY];
        for (int i = 0; i < k; i++) {
            double s = piv[i] == col ? 1.0 : 0.0;
            for (int j = 0; j < i; j++) s -= a[i * k + j] * z[j];
            z[i] = s;
        }
        for (int i = k - 1; i >= 0; i--) {
            double s = z[i];
            for (int j = i + 1; j < k; j++) s -= a[i * k + j] * z[j];
            z[i] = s / a[i * k + i];
        }
        for (int i = 0; i < k; i++) out[i * k + col] = z[i];
    }
    return 1;
}

/* filterpy's KalmanFilter.update on the channels `ok` (Joseph form), slides eq. (18). Returns 0, having
 * changed nothing, where numpy.linalg.inv would raise. */
static int full_update(rrs_filter *f, const double *y, const int *ok)
{
    int idx[NY], k = 0;
    double H[NY * NX], Rk[NY * NY], nu[NY], PHT[NX * NY], S[NY * NY], SI[NY * NY], K[NX * NY];
    double IKH[NX * NX], T[NX * NX], KR[NX * NY], P[NX * NX];
    for (int i = 0; i < NY; i++)
        if (ok[i]) idx[k++] = i;
    for (int a = 0; a < k; a++) {
        for (int j = 0; j < NX; j++) H[a * NX + j] = rrs_C[idx[a] * NX + j];
        for (int b = 0; b < k; b++) Rk[a * k + b] = rrs_R[idx[a] * NY + idx[b]];
    }
    for (int a = 0; a < k; a++) {
        double s = 0.0;
        for (int j = 0; j < NX; j++) s += H[a * NX + j] * f->x[j];
        nu[a] = y[idx[a]] - s;
    }
    for (int i = 0; i < NX; i++)
        for (int a = 0; a < k; a++) {
            double s = 0.0;
            for (int j = 0; j < NX; j++) s += f->P[i * NX + j] * H[a * NX + j];
            PHT[i * k + a] = s;
        }
    for (int a = 0; a < k; a++)
        for (int b = 0; b < k; b++) {
            double s = 0.0;
            for (int j = 0; j < NX; j++) s += H[a * NX + j] * PHT[j * k + b];
            S[a * k + b] = s + Rk[a * k + b];
        }
    if (!invert(k, S, SI)) return 0;
    for (int i = 0; i < NX; i++)
        for (int b = 0; b < k; b++) {
            double s = 0.0;
            for (int a = 0; a < k; a++) s += PHT[i * k + a] * SI[a * k + b];
            K[i * k + b] = s;
        }
    for (int i = 0; i < NX; i++) {
        double s = 0.0;
        for (int a = 0; a < k; a++) s += K[i * k + a] * nu[a];
        f->x[i] = f->x[i] + s;
    }
    for (int i = 0; i < NX; i++)
        for (int j = 0; j < NX; j++) {
            double s = 0.0;
            for (int a = 0; a < k; a++) s += K[i * k + a] * H[a * NX + j];
            IKH[i * NX + j] = (i == j ? 1.0 : 0.0) - s;
        }
    for (int i = 0; i < NX; i++)
        for (int j = 0; j < NX; j++) {
            double s = 0.0;
            for (int l = 0; l < NX; l++) s += IKH[i * NX + l] * f->P[l * NX + j];
            T[i * NX + j] = s;
        }
    for (int i = 0; i < NX; i++)
        for (int b = 0; b < k; b++) {
            double s = 0.0;
            for (int a = 0; a < k; a++) s += K[i * k + a] * Rk[a * k + b];
            KR[i * k + b] = s;
        }
    for (int i = 0; i < NX; i++)
        for (int j = 0; j < NX; j++) {
            double s = 0.0, t = 0.0;
            for (int l = 0; l < NX; l++) s += T[i * NX + l] * IKH[j * NX + l];
            for (int a = 0; a < k; a++) t += KR[i * k + a] * K[j * k + a];
            P[i * NX + j] = s + t;
        }
    memcpy(f->P, P, sizeof P);
    return 1;
}

/* _fast_update(y): the stationary update of a clean measurement in one product, or 0 having changed nothing. */
static int fast_update(rrs_filter *f, const double *y)
{
    double z[NY + NX], w[NX + 1 + NY];
    int cols;
    if (!(f->stationary && f->since_reset >= RRS_REINIT_AFTER && !f->any_rejected)) return 0;
    for (int i = 0; i < NY; i++)
        if (!(fabs(y[i]) <= rrs_limits[i])) return 0;
    memcpy(w, f->x, sizeof f->x);
    if (f->has_pending) {
        w[NX] = f->u_pending;
        memcpy(w + NX + 1, y, sizeof(double) * NY);
        cols = NX + 1 + NY;
    } else {
        memcpy(w + NX, y, sizeof(double) * NY);
        cols = NX + NY;
    }
    for (int i = 0; i < NY + NX; i++) {
        double s = 0.0;
        for (int j = 0; j < cols; j++) s += (f->has_pending ? rrs_M_pred : rrs_M_ss)[i * cols + j] * w[j];
        z[i] = s;
    }
    for (int i = 0; i < NY; i++) {
        double s = rrs_S_ss_diag[i], v = f->nu_var[i], e = z[i];
        if (!(e * e <= RRS_GATE * (s > v ? s : v))) return 0;
    }
    f->since_reset += 1;
    f->has_pending = 0;
    double a = 1.0 / (double)f->since_reset, m = 1.0 / (double)RRS_INNOVATION_MEMORY;
    double alpha = m > a ? m : a;
    for (int i = 0; i < NY; i++) f->nu_var[i] = f->nu_var[i] + alpha * (z[i] * z[i] - f->nu_var[i]);
    memcpy(f->x, z + NY, sizeof f->x);
    memcpy(f->P, rrs_P_post_ss, sizeof f->P);
    return 1;
}

/* update(y), slides eq. (18) on the channels that pass the screening. Returns 0, or -1 where the Python
 * filter raises (numpy.linalg.inv of a singular innovation covariance). */
int rrs_filter_update(rrs_filter *f, const double *y)
{
    int ok[NY], all = 1, any = 0;
    if (!y) {
        materialise(f);
        f->skipped_updates += 1;
        f->stationary = 0;
        f->any_rejected = 1;
        for (int i = 0; i < NY; i++) {
            f->last_rejected[i] = 1;
            f->rejected_run[i] += 1;
        }
        return 0;
    }
    if (fast_update(f, y)) return 0;
    materialise(f);
    screen(f, y, ok, 1);
    if (persistent(f, y)) screen(f, y, ok, 0);
    for (int i = 0; i < NY; i++) {
        all &= ok[i];
        any |= ok[i];
    }
    if (all && f->stationary) {
        /* filterpy's update_steadystate with the stationary gain: x = x + K (y - C x). */
        double nu[NY], x[NX];
        for (int i = 0; i < NY; i++) {
            double s = 0.0;
            for (int j = 0; j < NX; j++) s += rrs_C[i * NX + j] * f->x[j];
            nu[i] = y[i] - s;
        }
        for (int i = 0; i < NX; i++) {
            double s = 0.0;
            for (int a = 0; a < NY; a++) s += rrs_K_ss[i * NY + a] * nu[a];
            x[i] = f->x[i] + s;
        }
        memcpy(f->x, x, sizeof x);
        memcpy(f->P, rrs_P_post_ss, sizeof f->P);
        guard(f, y);
        return 0;
    }
    if (!any) {
        f->skipped_updates += 1;
        f->stationary = 0;
        return 0;
    }
    if (!all) {
        f->partial_updates += 1;
        f->stationary = 0;
    }
    if (!full_update(f, y, ok)) return -1;
    double masked[NY];
    for (int i = 0; i < NY; i++) masked[i] = ok[i] ? y[i] : NAN;
    guard(f, masked);
    return 0;
}

/* ---- The controller: RHCController ----------------------------------------------------------------------- */

/* _project(u, u_prev): the closest v to u with |v| <= u_max and |v - u_prev| <= du_max in floating point. */
double rrs_project(double u, double u_prev)
{
    double lo = u_prev - RRS_DU_MAX, hi = u_prev + RRS_DU_MAX, v;
    if (-RRS_U_MAX > lo) lo = -RRS_U_MAX;
    if (RRS_U_MAX < hi) hi = RRS_U_MAX;
    v = lo > u ? lo : u;
    if (hi < v) v = hi;
    while (fabs(v - u_prev) > RRS_DU_MAX) v = nextafter(v, u_prev);
    return v;
}

/* _feasible(plan, u_prev): within the bounds to the solver's tolerance. */
static int feasible(const double *plan, double u_prev)
{
    const double tol = 1e-5;
    double prev = u_prev;
    for (int j = 0; j < N; j++) {
        if (!isfinite(plan[j]) || !(fabs(plan[j]) <= RRS_U_MAX + tol) || !(fabs(plan[j] - prev) <= RRS_DU_MAX + tol))
            return 0;
        prev = plan[j];
    }
    return 1;
}

/* _fallback(u_prev): the previous plan shifted if still reachable, else zero, projected move by move. */
static void fallback(const rrs_controller *c, double u_prev, double *plan)
{
    double target[N], u = u_prev;
    for (int j = 0; j + 1 < N; j++) target[j] = c->plan[j + 1];
    target[N - 1] = c->plan[N - 1];
    if (!feasible(target, u_prev))
        for (int j = 0; j < N; j++) target[j] = 0.0;
    for (int j = 0; j < N; j++) {
        u = rrs_project(target[j], u);
        plan[j] = u;
    }
}

/* Python's float modulo (floored: the result takes the divisor's sign). */
static double py_mod(double a, double b)
{
    double m = fmod(a, b);
    if (m != 0.0) {
        if ((b < 0) != (m < 0)) m += b;
    } else {
        m = copysign(0.0, b);
    }
    return m;
}

/* _solve(x0, u_prev): the QP (16) for the filter's estimate, its first move projected, or the fallback. */
static void solve(rrs_controller *c, double *x0, double u_prev, double *plan)
{
    double qfull[RRS_NFO], sol[RRS_NVAR];
    int outcome, kind = -1;
    double d = x0[RRS_I_PSI] - c->psi_ref;
    if (!(-PI <= d && d < PI)) d = py_mod(d + PI, 2 * PI) - PI;
    x0[RRS_I_PSI] = d;
    c->lower[RRS_RATE_ROW] = u_prev - RRS_DU_MAX;
    c->upper[RRS_RATE_ROW] = u_prev + RRS_DU_MAX;
    for (int i = 0; i < RRS_NFO; i++) {
        double s = 0.0;
        for (int j = 0; j < NX; j++) s += rrs_FO[i * NX + j] * x0[j];
        qfull[i] = s;
    }
    for (int i = 0; i < RRS_NH; i++) {
        c->lower[RRS_HEADING_ROW + i] = rrs_lower[RRS_HEADING_ROW + i] - qfull[N + i];
        c->upper[RRS_HEADING_ROW + i] = rrs_upper[RRS_HEADING_ROW + i] - qfull[N + i];
    }
    for (int i = 0; i < RRS_NVAR; i++) c->q[i] = i < N ? qfull[i] : rrs_q_template[i];
    for (int j = 0; j + 1 < N; j++) c->warm[j] = c->plan[j + 1];
    c->warm[N - 1] = c->plan[N - 1];
    for (int i = 0; i < RRS_NSLACK; i++) c->warm[N + i] = c->slack[i];
    outcome = rrs_qp_solve(c->q, c->lower, c->upper, c->warm, sol, &c->last_status, &c->last_iterations);
    if (outcome == RRS_QP_SOLVED) {
        double sum = 0.0;
        for (int i = 0; i < RRS_NVAR; i++) sum += sol[i];
        if (!isfinite(sum)) kind = RRS_FAULT_SOLVER_NONFINITE;
    } else {
        kind = outcome == RRS_QP_BUDGET ? RRS_FAULT_BUDGET_EXCEEDED
             : outcome == RRS_QP_ERROR ? RRS_FAULT_SOLVER_EXCEPTION : RRS_FAULT_SOLVER_NOT_SOLVED;
    }
    if (kind < 0) {
        int clip = 0;
        for (int j = 0; j < N; j++) {
            plan[j] = sol[j];
            if (sol[j] > RRS_U_MAX || sol[j] < -RRS_U_MAX) clip = 1;
        }
        if (clip)
            for (int j = 0; j < N; j++) {
                double v = plan[j] < -RRS_U_MAX ? -RRS_U_MAX : plan[j];
                plan[j] = v > RRS_U_MAX ? RRS_U_MAX : v;
            }
        plan[0] = rrs_project(sol[0], u_prev);
        c->last_used_fallback = 0;
        for (int i = 0; i < RRS_NSLACK; i++) c->slack[i] = sol[N + i] < 0.0 ? 0.0 : sol[N + i];
        if (RRS_NSLACK > 0) c->last_heading_slack = (sol[N] > 0.0 ? sol[N] : 0.0) * RRS_SLACK_SCALE;
    } else {
        for (int i = 0; i < RRS_NSLACK; i++) c->slack[i] = 0.0;
        c->last_heading_slack = 0.0;
        fallback(c, u_prev, plan);
        c->fallback_count += 1;
        c->faults[kind] += 1;
        c->last_used_fallback = 1;
    }
}

/* reset(x0) */
void rrs_reset(rrs_controller *c, const double *x0)
{
    memcpy(c->lower, rrs_lower, sizeof c->lower);
    memcpy(c->upper, rrs_upper, sizeof c->upper);
    rrs_qp_reset();
    rrs_filter_reset(&c->kf, x0);
    c->u_prev = 0.0;
    c->psi_ref = 0.0;
    c->last_heading_slack = 0.0;
    for (int j = 0; j < N; j++) c->plan[j] = 0.0;
    for (int i = 0; i <= RRS_NSLACK; i++) c->slack[i] = 0.0;
    for (int i = 0; i < RRS_NVAR; i++) c->warm[i] = 0.0;
    c->fallback_count = 0;
    for (int k = 0; k < RRS_NFAULTS; k++) c->faults[k] = 0;
    c->steps = 0;
    c->last_status = 0;
    c->last_iterations = 0;
    c->last_used_fallback = 0;
}

/* warm_start(y, u): reset, the filter run over the record (update with y_k, predict with u_k) and kept as it
 * leaves it (its gate then open from the first step), its counters cleared, the previous command the record's
 * last clipped to the magnitude bound. */
int rrs_warm_start(rrs_controller *c, const double *y, const double *u, long n)
{
    if (n < 1) return -1;
    for (long k = 0; k < n; k++)
        if (!isfinite(u[k])) return -1;
    rrs_reset(c, NULL);
    for (long k = 0; k < n; k++) {
        rrs_filter_update(&c->kf, y + k * NY);
        rrs_filter_predict(&c->kf, u[k]);
    }
    filter_clear_counters(&c->kf);
    c->u_prev = u[n - 1] < -RRS_U_MAX ? -RRS_U_MAX : u[n - 1] > RRS_U_MAX ? RRS_U_MAX : u[n - 1];
    return 0;
}

/* _override(u_prev): NaN ignored, beyond the magnitude bound clipped; both counted. */
static void override(rrs_controller *c, double u_prev)
{
    double clipped;
    if (isnan(u_prev)) {
        c->faults[RRS_FAULT_U_PREV_IGNORED] += 1;
        return;
    }
    clipped = -RRS_U_MAX > u_prev ? -RRS_U_MAX : u_prev;
    if (RRS_U_MAX < clipped) clipped = RRS_U_MAX;
    if (clipped != u_prev) c->faults[RRS_FAULT_U_PREV_CLIPPED] += 1;
    c->u_prev = clipped;
}

/* step(y, u_prev, psi_ref) without preview; NULL for an argument not given. With RRS_COMMAND_DELAY the
   prediction with the committed command comes before the QP (RHCController.command_delay). */
int rrs_step(rrs_controller *c, const double *y, const double *u_prev, const double *psi_ref, double *u)
{
    double x[NX], plan[N];
    if (u_prev) override(c, *u_prev);
    if (psi_ref) {
        if (!isfinite(*psi_ref)) return RRS_EPSIREF;
        c->psi_ref = *psi_ref;
    }
    if (rrs_filter_update(&c->kf, y) != 0) {
        c->faults[RRS_FAULT_FILTER_EXCEPTION] += 1;
        rrs_filter_reinitialise(&c->kf, y);
    }
#if RRS_COMMAND_DELAY
    /* The committed command acts over this period: predict across it, then plan from k + 1. */
    rrs_filter_predict(&c->kf, c->u_prev);
#endif
    rrs_filter_state(&c->kf, x);
    solve(c, x, c->u_prev, plan);
    memcpy(c->plan, plan, sizeof plan);
    c->u_prev = plan[0];
#if !RRS_COMMAND_DELAY
    rrs_filter_predict(&c->kf, plan[0]);
#endif
    c->steps += 1;
    *u = plan[0];
    return RRS_OK;
}

/* fault_counts: the controller's own counters with the filter's four rejection kinds. */
void rrs_fault_counts(const rrs_controller *c, long *counts)
{
    for (int k = 0; k < RRS_NFAULTS; k++) counts[k] = c->faults[k];
    counts[RRS_FAULT_MEASUREMENT_NONFINITE] = c->kf.rejections[RRS_REJ_NONFINITE];
    counts[RRS_FAULT_MEASUREMENT_OUT_OF_RANGE] = c->kf.rejections[RRS_REJ_OUT_OF_RANGE];
    counts[RRS_FAULT_MEASUREMENT_GATED] = c->kf.rejections[RRS_REJ_GATED];
    counts[RRS_FAULT_FILTER_REINITIALISED] = c->kf.rejections[RRS_REJ_REINITIALISED];
}

long rrs_sizeof_controller(void) { return (long)sizeof(rrs_controller); }
long rrs_sizeof_filter(void) { return (long)sizeof(rrs_filter); }
